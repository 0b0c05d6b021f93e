within DrillStringDynamics;
package Examples "Simulation examples: the paper's Fig. 6 lumped case, the FE case at 7.33 rad/s, top drive + string"
  annotation (Documentation(info="<html>
<p>Each example has an <code>experiment</code> annotation with the paper's 110 s protocol.</p>
</html>"));
end Examples;
