within DrillStringDynamics.Components;
model Fixed "Flange fixed in housing at a given angle"
  parameter Units.Angle phi0 = 0 "Fixed offset angle of housing";
  Interfaces.Flange_b flange "Flange fixed in housing at a given angle"
    annotation (Placement(transformation(extent={{-10,-10},{10,10}})));
equation
  flange.phi = phi0;
  annotation (Documentation(info="<html>
<p>Ground: <code>flange.phi = phi0</code>. Used to clamp the top of the string for the modal
(natural frequency) analysis.</p>
</html>"));
end Fixed;
