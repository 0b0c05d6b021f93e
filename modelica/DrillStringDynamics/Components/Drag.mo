within DrillStringDynamics.Components;
model Drag "Linear viscous drag of a flange against ground (mud damping)"
  parameter Units.RotationalDampingConstant d(min=0, start=0) "Damping constant to ground";
  Interfaces.Flange_a flange "Flange the drag acts on"
    annotation (Placement(transformation(extent={{-110,-10},{-90,10}})));
  Units.AngularVelocity w "Absolute angular velocity of the flange";
  Units.Torque tau "Drag torque on the flange (> 0 resists forward rotation)";
equation
  w = der(flange.phi);
  tau = d*w;
  flange.tau = tau;
  annotation (Documentation(info="<html>
<p>Absolute viscous damping, <code>tau = d w</code> (a <code>Damper</code> whose other flange is
fixed). In the lumped model these are the terms c_p w_i and c_b w_b of Eq. 7; in the FE model
it is the mass-proportional part of Rayleigh damping, alpha M: with lumped (diagonal) mass the drag
of node i is <code>d = alpha J_i</code>.</p>
</html>"));
end Drag;
