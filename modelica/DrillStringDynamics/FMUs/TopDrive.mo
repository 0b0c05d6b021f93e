within DrillStringDynamics.FMUs;
model TopDrive "Top drive with signal interface: inputs speed_setpoint, load_torque; outputs rotary_speed, motor_torque, setpoint_error"
  parameter Units.Inertia inertia = 2900 "Top-drive inertia at the quill";
  parameter Units.Inertia motor_inertia = 0 "Motor rotor inertia (reflected to the quill as gear_ratio^2 * motor_inertia)";
  parameter Real gear_ratio(unit="1", min=0) = 1 "Motor speed / quill speed [1]";
  parameter Boolean soft_mode = false "false: stiff high-gain PI (kp = J w_c, ki = kp w_c/5); true: SoftSpeed tuning (kp = pipe_impedance, ki = (2 pi f_s)^2 J)";
  parameter Boolean gains_from_mode = true "true: kp and ki from the controller mode; false: the kp and ki parameters are used";
  parameter Units.RotationalDampingConstant kp = 58000 "Proportional gain (used when gains_from_mode = false)";
  parameter Units.IntegralGain ki = 232000 "Integral gain (used when gains_from_mode = false)";
  parameter Units.Torque torque_limit = 60000 "Maximum |motor torque| at the quill";
  parameter Units.Time lag = 0.01 "Drive-torque time constant (0: none)";
  parameter Units.TorsionalImpedance pipe_impedance = Constants.pi/32*(0.127^4 - 0.1086^4)*sqrt(7.96e10*7850) "Characteristic impedance zeta = I_p sqrt(G rho) of the drill pipe, the soft mode's kp";
  parameter Units.Frequency stick_slip_frequency = 0.178 "Stick-slip frequency f_s the soft tuning damps";
  parameter Units.AngularVelocity stiff_bandwidth = 20 "Speed-loop bandwidth w_c of the stiff tuning";
  parameter Units.RotationalDampingConstant bearing_damping = 0 "Viscous loss of the top drive to ground";
  Interfaces.RealInput speed_setpoint(unit="rad/s") "Quill speed set-point of the speed controller [rad/s]";
  Interfaces.RealInput load_torque(unit="N.m") "Torque the string loads the quill with; connect to DrillString.surface_torque [N.m]";
  Interfaces.RealOutput rotary_speed(unit="rad/s") "Quill angular speed; connect to DrillString.rotary_speed [rad/s]";
  Interfaces.RealOutput motor_torque(unit="N.m") "Drive torque at the quill (after the lag) [N.m]";
  Interfaces.RealOutput setpoint_error(unit="rad/s") "Speed error: set-point minus quill speed [rad/s]";
  Components.TopDrive topDrive(J=inertia, J_motor=motor_inertia, gearRatio=gear_ratio, softMode=soft_mode, gainsFromMode=gains_from_mode,
    kp_user=kp, ki_user=ki, tauMax=torque_limit, lag=lag, pipeImpedance=pipe_impedance, stickSlipFrequency=stick_slip_frequency,
    stiffBandwidth=stiff_bandwidth, d_bearing=bearing_damping) "Top drive";
  Sources.Torque load "Load torque of the string on the quill";
  Units.Torque negLoad = -load_torque "Load torque as an accelerating torque on the quill";
equation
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
torque acts against the quill: <code>J dw/dt = motor_torque - bearing_damping w - load_torque</code>.</p>
</html>"));
end TopDrive;
