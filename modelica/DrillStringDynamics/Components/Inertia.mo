within DrillStringDynamics.Components;
model Inertia "1D-rotational component with inertia"
  extends Interfaces.PartialTwoFlanges;
  parameter Units.Inertia J(min=0, start=1) "Moment of inertia";
  Units.Angle phi(start=0) "Absolute rotation angle of component";
  Units.AngularVelocity w(start=0) "Absolute angular velocity of component (= der(phi))";
  Units.AngularAcceleration a "Absolute angular acceleration of component (= der(w))";
equation
  phi = flange_a.phi;
  phi = flange_b.phi;
  w = der(phi);
  a = der(w);
  J*a = flange_a.tau + flange_b.tau;
  annotation (Documentation(info="<html>
<p>Rigid rotating body, as <code>Modelica.Mechanics.Rotational.Components.Inertia</code>:</p>
<pre>  J der(w) = flange_a.tau + flange_b.tau,   w = der(phi)</pre>
<p>The nodes of the drill-string models (pipe inertias J_p, the collar/bit inertia J_b, the FE
nodal inertias) are instances of this class.</p>
</html>"));
end Inertia;
