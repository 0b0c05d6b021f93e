within DrillStringDynamics;
package Sources "Prescribed speed and torque, and signal sources (constant, ramp)"
  annotation (Documentation(info="<html>
<p>Drivers of the flanges, as <code>Modelica.Mechanics.Rotational.Sources</code>, and the two
signal sources the examples need, as <code>Modelica.Blocks.Sources</code>.</p>
</html>"));
end Sources;
