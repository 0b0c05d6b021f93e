within DrillStringDynamics.Components;
model SpringDamper "Linear torsional spring and linear damper in parallel (one torsional finite element)"
  extends Interfaces.PartialCompliant;
  parameter Units.RotationalSpringConstant c(min=0, start=1.0e5) "Spring constant";
  parameter Units.RotationalDampingConstant d(min=0, start=0) "Damping constant";
  parameter Units.Angle phi_rel0 = 0 "Unstretched spring angle";
  Units.AngularVelocity w_rel(start=0) "Relative angular velocity (= der(phi_rel))";
  Units.Torque tau_c "Spring torque";
  Units.Torque tau_d "Damping torque";
equation
  w_rel = der(phi_rel);
  tau_c = c*(phi_rel - phi_rel0);
  tau_d = d*w_rel;
  tau = tau_c + tau_d;
  annotation (Documentation(info="<html>
<p>As <code>Modelica.Mechanics.Rotational.Components.SpringDamper</code>:</p>
<pre>  tau = c (phi_rel - phi_rel0) + d w_rel,   phi_rel = flange_b.phi - flange_a.phi</pre>
<p><b>As a torsional finite element.</b> A 2-node element of length L_e with linear shape
functions has the stiffness matrix k_e [[1, -1], [-1, 1]] with</p>
<pre>  k_e = G I_p / L_e,   I_p = pi/32 (D^4 - d^4)</pre>
<p>which is exactly this spring with <code>c = k_e</code>. The stiffness-proportional part of
Rayleigh damping, beta K (paper Eq. 3), acts only on the element twist rate, i.e. it is the damper
<code>d = beta k_e</code> in parallel with the spring. In the 5-DOF lumped model
<code>d = 0</code> and <code>c = k_p</code>.</p>
</html>"));
end SpringDamper;
