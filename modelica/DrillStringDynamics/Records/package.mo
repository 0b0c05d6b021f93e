within DrillStringDynamics;
package Records "Parameter records of the FMU wrappers (a string section, a point inertia, the well) and the top drive's gains"
  annotation (Documentation(info="<html>
<p>Records that group the parameters of
<a href=\"modelica://DrillStringDynamics.FMUs.DrillString\">FMUs.DrillString</a> (a section, a point inertia, the well) under the names the
project's <code>DrillString.fmu</code> gives them: <code>section[k].length</code>,
<code>well.shoe_depth</code>, ... (FMI 2.0 names). The defaults are those of the project's parameter
schema (<code>model/parameters.py</code>).</p>
</html>"));
end Records;
