within DrillStringDynamics;
package UsersGuide "User's Guide"
  annotation (DocumentationClass=true, Documentation(info="<html>
<p>DrillStringDynamics models the torsional stick-slip vibration of oil-well drill strings: a top drive
or rotary table turns a long, slender drill pipe; heavy drill collars and the bit at the bottom are
braked by the rock with a velocity-weakening friction; the string winds up while the bit is stuck and
releases in a slip phase in which the bit can reach more than twice the surface speed.</p>
<p>The library is the Modelica mirror of the project's Python core and is held to it by the project's
tests (see <a href=\"modelica://DrillStringDynamics.UsersGuide.Verification\">Verification</a>).</p>
</html>"));
end UsersGuide;
