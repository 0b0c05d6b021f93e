within DrillStringDynamics.Examples;
model LumpedFig6 "Paper Fig. 6(b): 5-DOF lumped string, rotary speed 7.33 rad/s applied at once, WOB 40 kN"
  parameter Units.AngularVelocity rotarySpeed = 7.33 "Rotary table speed (70 rpm)";
  parameter Units.Force weightOnBit = 40000 "Weight on bit";
  Sources.Constant speedSignal(k=rotarySpeed) "Rotary speed, applied at t = 0";
  Sources.Constant wobSignal(k=weightOnBit) "Weight on bit";
  Sources.Speed rotaryTable "Rotary table (prescribed speed)";
  DrillStrings.LumpedFiveDOF string "5-DOF lumped drill string (Table 3 from Table 1)";
  Components.BitRockFriction bitRock "Bit-rock friction";
equation
  connect(speedSignal.y, rotaryTable.w_ref);
  connect(rotaryTable.flange, string.flange_top);
  connect(string.flange_bit, bitRock.flange);
  connect(wobSignal.y, bitRock.wob);
  annotation (experiment(StartTime=0, StopTime=110, Interval=0.0125, Tolerance=1e-08),
    Documentation(info="<html>
<p>The lumped-parameter run of the paper's Fig. 6: all states zero at t = 0 with the rotary speed
7.33 rad/s applied at once, W_b = 40 kN, Table 3 parameters. The bit sticks and slips on a limit
cycle (bit-speed peak about 16 rad/s, period about 5.8 s, about 18 % of the time stuck).</p>
</html>"));
end LumpedFig6;
