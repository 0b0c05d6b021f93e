within DrillStringDynamics.Records;
record TopDriveGains "Gains of a top-drive speed controller: e = w_ref - w_meas - Z BP(s) tau_meas, T_c = kp e + ki int e dt"
  Units.RotationalDampingConstant kp "Proportional gain";
  Units.IntegralGain ki "Integral gain";
  Units.TorqueFeedbackGain Z "Torque feedback on the band-passed measured string torque (0: none)";
  annotation (Documentation(info="<html>
<p>The output of <a href=\"modelica://DrillStringDynamics.Functions.topDriveGains\">Functions.topDriveGains</a>:
the gains a controller of <a href=\"modelica://DrillStringDynamics.Types.TopDriveController\">Types.TopDriveController</a>
gives.</p>
</html>"));
end TopDriveGains;
