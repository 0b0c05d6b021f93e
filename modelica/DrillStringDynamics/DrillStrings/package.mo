within DrillStringDynamics;
package DrillStrings "Drill-string models: the paper's 5-DOF lumped model and the finite-element string"
  annotation (Documentation(info="<html>
<p>Both models have a top flange <code>flange_top</code> (rotary table / quill: connect a
<a href=\"modelica://DrillStringDynamics.Sources.Speed\">Speed</a> source or a
<a href=\"modelica://DrillStringDynamics.Components.TopDrive\">TopDrive</a>) and a bit flange
<code>flange_bit</code> (connect a
<a href=\"modelica://DrillStringDynamics.Components.BitRockFriction\">BitRockFriction</a>). Node
numbering runs from the top to the bit, as in the Python core.</p>
</html>"));
end DrillStrings;
