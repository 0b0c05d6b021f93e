within DrillStringDynamics;
package FMUs "Signal-interface wrappers with the variable names and units of the project's FMUs"
  annotation (Documentation(info="<html>
<p>Top-level models with <code>input</code>/<code>output</code> signals only, ready to be exported as
FMUs by a Modelica tool. Their variable names and units are those of the project's pythonfmu FMUs
(<code>DrillString.fmu</code>, <code>DrillStringLumped.fmu</code>, <code>TopDrive.fmu</code>), so an
FMU exported from them is a drop-in replacement in a co-simulation that couples</p>
<pre>  TopDrive.rotary_speed -&gt; DrillString.rotary_speed,   DrillString.surface_torque -&gt; TopDrive.load_torque</pre>
<p>Differences to the pythonfmu FMUs: the Modelica string always uses the lumped (diagonal) FE mass
(the pythonfmu DrillString defaults to the consistent mass, <code>lumped_mass = true</code> selects the
same discretisation); torques are instantaneous values rather than averages over the internal step;
<code>energy_dissipated</code> and <code>node_speed[i]</code> of the pythonfmu FMUs are not
provided (node speeds are available as <code>string.node[i].w</code>).</p>
</html>"));
end FMUs;
