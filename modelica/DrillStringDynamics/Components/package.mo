within DrillStringDynamics;
package Components "Rotational components: inertia, torsional elements, drag, bit-rock friction, top drive"
  annotation (Documentation(info="<html>
<p>Lumped rotational elements, in the style of <code>Modelica.Mechanics.Rotational.Components</code>.
Sign convention: angles and speeds positive in the drilling direction; a flange torque is positive
when it acts on the component in the positive direction.</p>
</html>"));
end Components;
