within DrillStringDynamics.Sources;
model Torque "Input signal acting as external torque on a flange"
  Interfaces.Flange_b flange "Flange the torque acts on"
    annotation (Placement(transformation(extent={{90,-10},{110,10}})));
  Interfaces.RealInput tau(unit="N.m") "Accelerating torque acting at the flange [N.m]"
    annotation (Placement(transformation(extent={{-140,-20},{-100,20}})));
equation
  flange.tau = -tau;
  annotation (Documentation(info="<html>
<p>As <code>Modelica.Mechanics.Rotational.Sources.Torque</code>: a positive <code>tau</code>
accelerates the flange in the positive direction.</p>
</html>"));
end Torque;
