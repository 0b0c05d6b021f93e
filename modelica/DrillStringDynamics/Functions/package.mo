within DrillStringDynamics;
package Functions "Functions of the models (soft-string normal forces, well profile, top-drive gains)"
  annotation (Documentation(info="<html>
<p>Functions evaluated at parameter time by the string models.</p>
</html>"));
end Functions;
