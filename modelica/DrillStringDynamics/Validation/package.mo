within DrillStringDynamics;
package Validation "Validation models with stored reference results of the Python core"
  annotation (Documentation(info="<html>
<p>Each model runs a case, computes its figures online (event based) with
<a href=\"modelica://DrillStringDynamics.Validation.StickSlipStatistics\">StickSlipStatistics</a> and
compares them with reference values stored as parameters; <code>passed</code> is true at the end of
the run when all figures are within <code>relTol</code> (2 %). The reference values were produced by the
project's Python core (<code>modelica/scripts/make_reference.py</code> regenerates them and the stored
time series in <code>Resources/Reference/</code>); the project's tests check that the stored values still
agree with a live run of the core.</p>
</html>"));
end Validation;
