within DrillStringDynamics;
package Interfaces "Connectors and partial models"
  annotation (Documentation(info="<html>
<p>Rotational flanges, signal connectors and partial models.</p>
<p><b>Plug compatibility with the Modelica Standard Library.</b> <code>Flange_a</code> and
<code>Flange_b</code> carry the potential variable <code>phi</code> [rad] and the flow variable
<code>tau</code> [N.m] with exactly the names, units and sign convention of
<code>Modelica.Mechanics.Rotational.Interfaces.Flange_a/Flange_b</code>; <code>RealInput</code> and
<code>RealOutput</code> are <code>input Real</code> / <code>output Real</code> like
<code>Modelica.Blocks.Interfaces.RealInput/RealOutput</code>. Modelica connects connectors that have
the same variables, so a flange of this library can be connected directly to an MSL rotational
flange (e.g. an MSL <code>Inertia</code>, <code>Torque</code> source or <code>Speed</code> source), and
a signal connector to an MSL block.</p>
</html>"));
end Interfaces;
