within DrillStringDynamics.UsersGuide;
class Overview "Overview of the library"
  annotation (DocumentationClass=true, Documentation(info="<html>
<h4>Packages</h4>
<ul>
<li><b>Interfaces</b>: rotational flanges (plug compatible with the Modelica Standard Library),
    signal connectors, partial models, and <code>PartialFriction</code>, a friction element with the
    modes Backward = -1, Stuck = 0, Forward = 1 and event-driven switching.</li>
<li><b>Components</b>: <code>Inertia</code>, <code>SpringDamper</code> (a torsional finite element),
    <code>Drag</code> (viscous mud damping to ground), <code>Fixed</code>,
    <code>BitRockFriction</code> (paper Eq. 1-2, 11-12 with a true stick state),
    <code>ContactFriction</code> (borehole-wall friction of one node, static/kinetic with a true
    stick state, as MSL <code>BearingFriction</code>) and
    <code>TopDrive</code> (speed controller chosen by <code>controller</code>: stiff PI, SoftSpeed,
    SoftTorque or Z-Torque with band-passed torque feedback; torque limit, clamping anti-windup,
    first-order drive lag, encoder filter).</li>
<li><b>Types</b>: <code>TopDriveController</code> (Stiff, SoftSpeed, SoftTorque, ZTorque: the TopDrive
    FMU's codes 0..3 in this order).</li>
<li><b>Sources</b>: prescribed <code>Speed</code> and <code>Torque</code>; <code>Constant</code> and
    <code>Ramp</code> signals.</li>
<li><b>DrillStrings</b>: <code>LumpedFiveDOF</code> (paper Eq. 7-10, Table 3 derived from the
    geometry) and <code>FEString</code> (any number of sections of 2-node torsional elements, lumped
    mass, Rayleigh damping; section arrays and element counts are parameters; optional wall contact
    friction at the nodes with soft-string normal forces from the well's inclination and azimuth, and
    the cased-hole friction pair above a casing shoe, the open-hole pair below).</li>
<li><b>Records</b>: <code>Section</code>, <code>Well</code> and <code>Survey</code>, the parameter groups
    of the DrillString FMU (<code>section[k].length</code>, <code>well.shoe_depth</code>,
    <code>survey.md</code>, ...); <code>TopDriveGains</code>
    (kp, ki, Z of a top-drive controller).</li>
<li><b>Functions</b>: <code>softStringNormalForces</code> (Johancsik's soft-string model),
    <code>profileInclination</code> (a parametric J/S well profile), <code>surveyInclinationAzimuth</code>
    (inclination and azimuth between survey stations by minimum curvature), <code>topDriveGains</code> (the
    gains of each top-drive controller, as the C core computes them).</li>
<li><b>FMUs</b>: signal-interface wrappers with the variable names and units of the project's
    FMUs (for DrillString: its section slots, well parameters, virtual sensors and well loads), to be
    exported as FMUs by a Modelica tool.</li>
<li><b>Examples</b>: the paper's Fig. 6 lumped case, the FE case at 7.33 rad/s, top drive coupled
    to the FE string (stiff PI; and with SoftTorque or Z-Torque on the paper's mesh), a 4 km vertical well with three sections, the paper's string in a J-shaped
    well with wall contact, and in a surveyed 3-D well (build and turn).</li>
<li><b>Validation</b>: the examples against stored reference results of the Python core, the
    natural frequencies of the FE string, and the torque split of a straight inclined hole.</li>
</ul>
<h4>Typical assembly</h4>
<pre>  Sources.Speed (or Components.TopDrive) -- flange_top | DrillStrings.FEString | flange_bit -- Components.BitRockFriction
                                                                                                    ^ wob (signal)</pre>
<p>The library needs no other library. Its flanges and signal connectors connect directly to the
Modelica Standard Library (<code>Modelica.Mechanics.Rotational</code>, <code>Modelica.Blocks</code>),
e.g. to drive the string with an MSL electric motor model.</p>
</html>"));
end Overview;
