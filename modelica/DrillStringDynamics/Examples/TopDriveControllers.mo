within DrillStringDynamics.Examples;
model TopDriveControllers "Paper's Fig. 6 case driven through the top drive with a stick-slip mitigation controller (default Z-Torque)"
  parameter Types.TopDriveController controller = Types.TopDriveController.ZTorque "Speed controller of the top drive";
  parameter Units.AngularVelocity speedSetpoint = 7.33 "Quill speed set-point after the ramp";
  parameter Units.Time rampTime = 10 "Duration of the set-point ramp";
  parameter Units.Force weightOnBit = 40000 "Weight on bit";
  parameter Integer nPipe = 64 "Number of elements in the drill pipe (the paper's mesh)";
  parameter Integer nCollar = 32 "Number of elements in the drill collars (the paper's mesh)";
  parameter Units.Frequency firstMode = 0.178398 "First torsional mode of the string (top clamped, bit free), the soft tunings' f_s";
  Sources.Ramp setpoint(height=speedSetpoint, duration=rampTime) "Speed set-point of the top drive";
  Sources.Constant wobSignal(k=weightOnBit) "Weight on bit";
  Components.TopDrive topDrive(controller=controller, stickSlipFrequency=firstMode) "Top drive: 2900 kg.m2, 60 kN.m limit, 10 ms lag, gains of the controller";
  DrillStrings.FEString string(nElements={nPipe, nCollar}, N=nPipe + nCollar, xi=0.03) "FE drill string (Table 1 geometry, lumped mass)";
  Components.BitRockFriction bitRock(frictionSpeed=Units.FrictionSpeed.SlipRate) "Bit-rock friction, decay on the slip rate R_b |w|";
equation
  connect(setpoint.y, topDrive.w_ref);
  connect(topDrive.flange, string.flange_top);
  connect(string.flange_bit, bitRock.flange);
  connect(wobSignal.y, bitRock.wob);
  annotation (experiment(StartTime=0, StopTime=110, Interval=0.0125, Tolerance=1e-08),
    Documentation(info="<html>
<p>The paper's FE case (64 + 32 elements, xi = 0.03, W_b = 40 kN, friction decay on the slip rate) with
the quill driven by <a href=\"modelica://DrillStringDynamics.Components.TopDrive\">Components.TopDrive</a>
instead of a prescribed speed; the set-point ramps to 7.33 rad/s over 10 s. <code>controller</code>
chooses the tuning (<code>ZTorque</code> by default, <code>SoftTorque</code>, <code>SoftSpeed</code> or
<code>Stiff</code>); the soft tunings aim at <code>firstMode</code>, the string's first torsional mode
(0.178398 Hz for this lumped-mass mesh; <code>drillstring tune</code>, with the consistent mass,
gives 0.178400 Hz).</p>
<p>With the stiff PI the bit sticks and slips (stuck fraction about 0.19, as with the rotary table of
<a href=\"modelica://DrillStringDynamics.Examples.FEString733\">FEString733</a>); SoftTorque and
Z-Torque absorb the torsional wave at the surface and the bit ends on steady sliding (docs/topdrive.md
has the core's figures for every controller).</p>
</html>"));
end TopDriveControllers;
