within DrillStringDynamics;
package Types "Enumeration types of the library's choices"
  annotation (Documentation(info="<html>
<p>Choices of the components as Modelica enumerations, in the style of <code>Modelica.Blocks.Types</code>.
Where an FMU encodes the same choice as an Integer, its code is the enumeration's
<code>Integer(...) - 1</code>.</p>
</html>"));
end Types;
