within DrillStringDynamics.Interfaces;
partial model PartialCompliant "Compliant connection of two rotational flanges (as Modelica.Mechanics.Rotational.Interfaces.PartialCompliant)"
  extends PartialTwoFlanges;
  Units.Angle phi_rel(start=0) "Relative rotation angle (= flange_b.phi - flange_a.phi)";
  Units.Torque tau "Torque between flanges (= flange_b.tau)";
equation
  phi_rel = flange_b.phi - flange_a.phi;
  flange_b.tau = tau;
  flange_a.tau = -tau;
  annotation (Documentation(info="<html>
<p>Massless compliant element: the torque <code>tau</code> is transmitted unchanged,</p>
<pre>  phi_rel = flange_b.phi - flange_a.phi,   flange_b.tau = tau,   flange_a.tau = -tau</pre>
<p>so <code>tau &gt; 0</code> when the element is twisted positively (it then pulls
<code>flange_a</code> forward and holds <code>flange_b</code> back).</p>
</html>"));
end PartialCompliant;
