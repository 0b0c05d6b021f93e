within DrillStringDynamics.UsersGuide;
class Conventions "Units, sign conventions and node numbering"
  annotation (DocumentationClass=true, Documentation(info="<html>
<ul>
<li>SI units throughout (rad, rad/s, N.m, kg.m2, N, m, s); the types are in
    <a href=\"modelica://DrillStringDynamics.Units\">Units</a> with the quantity and unit strings of
    <code>Modelica.Units.SI</code>.</li>
<li>Angles and speeds are positive in the drilling direction (clockwise seen from above).</li>
<li>Flange torques follow <code>Modelica.Mechanics.Rotational</code>: <code>flange.tau</code> is the cut
    torque acting on the component in the positive direction.</li>
<li>Torque on bit <code>bitRock.tau</code> &gt; 0 resists forward rotation; surface torque
    <code>string.tau_surface</code> &gt; 0 is the torque the drive delivers in normal drilling.</li>
<li>Nodes are numbered from the top (node 0: rotary table / quill) to the bit (node N), as in the
    Python core. In <code>FEString</code>, node 0 is <code>top</code> and nodes 1..N are
    <code>node[1..N]</code>; <code>node[N]</code> is the bit.</li>
<li>Initial state: the string at rest and untwisted (<code>initialRest = true</code>); the bit starts
    stuck.</li>
</ul>
</html>"));
end Conventions;
