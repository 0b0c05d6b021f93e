within DrillStringDynamics.FMUs;
model TopDrive "Top drive with signal interface: inputs speed_setpoint, load_torque; outputs rotary_speed, motor_torque, setpoint_error"
  parameter Units.Inertia inertia = 2900 "Top-drive inertia at the quill";
  parameter Units.Inertia motor_inertia = 0 "Motor rotor inertia (reflected to the quill as gear_ratio^2 * motor_inertia)";
  parameter Real gear_ratio(unit="1", min=0) = 1 "Motor speed / quill speed [1]";
  parameter Integer controller(min=0, max=3) = 0 "Speed controller: 0 = stiff, 1 = soft_speed, 2 = soft_torque, 3 = z_torque (Types.TopDriveController in this order)";
  parameter Boolean soft_mode = false "With controller = 0: false: stiff high-gain PI (kp = J w_c, ki = kp w_c/5); true: SoftSpeed tuning (kp = pipe_impedance, ki = (2 pi f_s)^2 J)";
  parameter Boolean gains_from_mode = true "true: kp, ki and torque_feedback from the controller; false: the kp, ki and torque_feedback parameters are used";
  parameter Units.RotationalDampingConstant kp = 58000 "Proportional gain (used when gains_from_mode = false)";
  parameter Units.IntegralGain ki = 232000 "Integral gain (used when gains_from_mode = false)";
  parameter Units.TorqueFeedbackGain torque_feedback(min=0) = 0 "Torque feedback Z on the band-passed measured string torque (used when gains_from_mode = false)";
  parameter Units.Torque torque_limit = 60000 "Maximum |motor torque| at the quill";
  parameter Units.Time lag = 0.01 "Drive-torque time constant (0: none)";
  parameter Units.TorsionalImpedance pipe_impedance = Constants.pi/32*(0.127^4 - 0.1086^4)*sqrt(7.96e10*7850) "Characteristic impedance zeta = I_p sqrt(G rho) of the drill pipe, the soft mode's kp";
  parameter Units.Frequency stick_slip_frequency = 0.178 "Stick-slip frequency f_s the soft tuning damps";
  parameter Units.AngularVelocity stiff_bandwidth = 20 "Speed-loop bandwidth w_c of the stiff tuning";
  parameter Units.RotationalDampingConstant bearing_damping = 0 "Viscous loss of the top drive to ground";
  parameter Units.Time encoder_lag(min=0) = 0 "Time constant t_enc of the speed encoder's first-order filter (0: none)";
  parameter Units.Time highpass_time(min=0) = 10 "Time constant t_hp of the band-pass's high-pass (with Z > 0)";
  parameter Units.Time lowpass_time(min=0) = 0.001 "Time constant t_lp of the band-pass's low-pass (with Z > 0)";
  Interfaces.RealInput speed_setpoint(unit="rad/s") "Quill speed set-point of the speed controller [rad/s]";
  Interfaces.RealInput load_torque(unit="N.m") "Torque the string loads the quill with; connect to DrillString.surface_torque [N.m]";
  Interfaces.RealOutput rotary_speed(unit="rad/s") "Quill angular speed; connect to DrillString.rotary_speed [rad/s]";
  Interfaces.RealOutput motor_torque(unit="N.m") "Drive torque at the quill (after the lag) [N.m]";
  Interfaces.RealOutput setpoint_error(unit="rad/s") "Controller error: set-point - measured speed - Z BP(s) load_torque (set-point minus quill speed with the filters off) [rad/s]";
  Components.TopDrive topDrive(J=inertia, J_motor=motor_inertia, gearRatio=gear_ratio,
    controller=if controller == 1 then Types.TopDriveController.SoftSpeed elseif controller == 2 then Types.TopDriveController.SoftTorque
      elseif controller == 3 then Types.TopDriveController.ZTorque else Types.TopDriveController.Stiff,
    softMode=soft_mode, gainsFromMode=gains_from_mode, kp_user=kp, ki_user=ki, Z_user=torque_feedback, tauMax=torque_limit, lag=lag,
    encoderLag=encoder_lag, highpassTime=highpass_time, lowpassTime=lowpass_time, pipeImpedance=pipe_impedance,
    stickSlipFrequency=stick_slip_frequency, stiffBandwidth=stiff_bandwidth, d_bearing=bearing_damping) "Top drive";
  Sources.Torque load "Load torque of the string on the quill";
  Units.Torque negLoad = -load_torque "Load torque as an accelerating torque on the quill";
equation
  assert(controller >= 0 and controller <= 3, "TopDrive: controller = " + String(controller) + " must be 0 (stiff), 1 (soft_speed), 2 (soft_torque) or 3 (z_torque)");
  connect(speed_setpoint, topDrive.w_ref);
  load.tau = negLoad;
  connect(load.flange, topDrive.flange);
  rotary_speed = topDrive.w;
  motor_torque = topDrive.tau_m;
  setpoint_error = topDrive.e;
  annotation (experiment(StartTime=0, StopTime=20, Interval=0.01),
    Documentation(info="<html>
<p>Signal-interface wrapper of <a href=\"modelica://DrillStringDynamics.Components.TopDrive\">TopDrive</a>
with the variable names, units and parameters of the project's <code>TopDrive.fmu</code>. The load
torque acts against the quill: <code>J dw/dt = motor_torque - bearing_damping w - load_torque</code>; it is
also the measured string torque the Z-Torque controller feeds back (as in the FMU). <code>controller</code>
is the FMU's Integer code 0..3, mapped onto
<a href=\"modelica://DrillStringDynamics.Types.TopDriveController\">Types.TopDriveController</a>.</p>
</html>"));
end TopDrive;
