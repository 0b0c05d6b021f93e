within DrillStringDynamics.Validation;
model LumpedFig6Reference "Fig. 6 lumped case against the stored Python reference (RK45 with Karnopp events)"
  extends Examples.LumpedFig6;
  parameter Real relTol(unit="1") = 0.02 "Relative tolerance of the comparison [1]";
  parameter Units.AngularVelocity peak_ref = 16.00273 "Reference bit-speed peak, steady window 70-110 s";
  parameter Units.Time period_ref = 5.76228 "Reference stick-slip period, steady window 70-110 s";
  parameter Real stuckFraction_ref(unit="1") = 0.181796 "Reference stuck fraction, statistics window 10-110 s [1]";
  StickSlipStatistics stats "Online figures of the bit";
  Boolean passed "All figures within relTol of the reference (meaningful at the end of the run)";
equation
  stats.w = string.bit.w;
  stats.a = string.bit.a;
  stats.mode = bitRock.mode;
  passed = abs(stats.peak - peak_ref) <= relTol*abs(peak_ref) and abs(stats.period - period_ref) <= relTol*abs(period_ref)
    and abs(stats.stuckFraction - stuckFraction_ref) <= relTol*abs(stuckFraction_ref);
  annotation (experiment(StartTime=0, StopTime=110, Interval=0.0125, Tolerance=1e-08),
    Documentation(info="<html>
<p>The <a href=\"modelica://DrillStringDynamics.Examples.LumpedFig6\">LumpedFig6</a> example with its
figures compared to the project's standalone Python reference
(<code>drillstring.reference.simulate_lumped_reference</code>: scipy RK45, rtol = atol = 1e-10, Karnopp
switch model with V_d = 1e-6, same start from rest with 7.33 rad/s applied at once, W_b = 40 kN).
The bit speed of that reference is stored at 10 Hz in
<code>modelica://DrillStringDynamics/Resources/Reference/LumpedFig6.csv</code> (columns time [s],
bit_speed [rad/s], bit_mode).</p>
</html>"));
end LumpedFig6Reference;
