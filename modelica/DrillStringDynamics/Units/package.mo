within DrillStringDynamics;
package Units "SI units used by the library (self-contained subset, same names and units as Modelica.Units.SI where one exists)"
  annotation (Documentation(info="<html>
<p>Type definitions with SI units. The library does not need the Modelica Standard Library, so
it declares the few SI types it uses here; <code>quantity</code> and <code>unit</code> are the
same strings as in <code>Modelica.Units.SI</code>, so values connect to MSL models without
conversion.</p>
</html>"));
end Units;
