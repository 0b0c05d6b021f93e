within DrillStringDynamics.Functions;
function softStringNormalForces "Soft-string (Johancsik) normal force of each element, from the bit up, while rotating"
  input Units.Force W[:] "Buoyed weight of each element, top to bit";
  input Units.Angle inc[size(W, 1) + 1] "Inclination at the nodes 0..N, top to bit";
  input Units.Angle azi[size(W, 1) + 1] "Azimuth at the nodes 0..N, top to bit";
  input Units.Force wob "Weight on bit: the axial compression at the bit, >= 0";
  output Units.Force Fn[size(W, 1)] "Normal (side) force of each element on the borehole wall, >= 0";
protected
  Units.Force Ft "Axial tension at the lower end of the current element (< 0: compression)";
  Units.Angle incMean "Mean inclination of the current element";
  Units.Angle dAzi "Change of azimuth over the current element, top minus bottom, in -pi .. pi";
algorithm
  Ft := -wob;
  for e in size(W, 1):-1:1 loop
    incMean := (inc[e] + inc[e + 1])/2;
    dAzi := azi[e] - azi[e + 1] - 2*Constants.pi*floor((azi[e] - azi[e + 1])/(2*Constants.pi) + 0.5);
    Fn[e] := sqrt((Ft*dAzi*sin(incMean))^2 + (Ft*(inc[e] - inc[e + 1]) + W[e]*sin(incMean))^2);
    Ft := Ft + W[e]*cos(incMean);
  end for;
  annotation (Documentation(info="<html>
<p>Johancsik, Friesen and Dawson (1984, SPE 11380), soft-string model while rotating (no axial
friction), element e between nodes e-1 (top) and e (bottom), computed from the bit up:</p>
<pre>  F_t(bit)   = -wob                                 (the WOB is the compression at the bit)
  F_n,e      = sqrt((F_t dAzi sin(inc_mean))^2 + (F_t dInc + W_e sin(inc_mean))^2)
  F_t(top e) = F_t(bottom e) + W_e cos(inc_mean)
  inc_mean   = (inc[e-1] + inc[e])/2,  dInc = inc[e-1] - inc[e],  dAzi = azi[e-1] - azi[e] (modulo 2 pi)</pre>
<p>F_t is the tension at the lower end of the element. dInc and dAzi are the changes over the element
in the direction of the calculation (upwards): in a build section (inclination growing with depth)
dInc &lt; 0, so tension pulls the pipe off the low side, as it does physically. dAzi is taken into
-pi .. pi (the core's <code>remainder(azi[e-1] - azi[e], 2 pi)</code>), so that a path turning through
north (azimuth from 350 deg to 10 deg, or from atan2's pi to -pi) turns by the small angle. W_e is the buoyed
weight of the element, rho g A L_e (1 - rho_mud/rho). In a straight hole F_n,e = W_e sin(inc).</p>
</html>"));
end softStringNormalForces;
