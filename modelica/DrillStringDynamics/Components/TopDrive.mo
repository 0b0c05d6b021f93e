within DrillStringDynamics.Components;
model TopDrive "Top drive: quill inertia, speed controller (stiff, SoftSpeed, SoftTorque, Z-Torque) with torque feedback, torque limit, clamping anti-windup, drive lag and encoder filter"
  parameter Units.Inertia J = 2900 "Top-drive inertia at the quill";
  parameter Units.Inertia J_motor = 0 "Motor rotor inertia (reflected to the quill as gearRatio^2*J_motor)";
  parameter Real gearRatio(unit="1", min=0) = 1 "Motor speed / quill speed [1]";
  parameter Types.TopDriveController controller = Types.TopDriveController.Stiff "Speed controller (its gains: Functions.topDriveGains)";
  parameter Boolean softMode = false "With controller = Stiff: true gives SoftSpeed (the former soft mode)";
  parameter Boolean gainsFromMode = true "true: kp, ki, Z from the controller; false: kp_user, ki_user, Z_user";
  parameter Units.RotationalDampingConstant kp_user = 58000 "Proportional gain when gainsFromMode = false";
  parameter Units.IntegralGain ki_user = 232000 "Integral gain when gainsFromMode = false";
  parameter Units.TorqueFeedbackGain Z_user(min=0) = 0 "Torque feedback when gainsFromMode = false";
  parameter Units.AngularVelocity stiffBandwidth = 20 "Speed-loop bandwidth w_c of the stiff tuning [rad/s]";
  parameter Units.TorsionalImpedance pipeImpedance = Constants.pi/32*(0.127^4 - 0.1086^4)*sqrt(7.96e10*7850) "Characteristic impedance I_p sqrt(G rho) of the drill pipe (soft and Z-Torque tunings; default: the paper's 5 in pipe)";
  parameter Units.Frequency stickSlipFrequency = 0.178 "Stick-slip frequency f_s the soft tunings aim at";
  parameter Units.Torque tauMax(min=0) = 60000 "Maximum |motor torque| at the quill";
  parameter Units.Time lag(min=0) = 0.01 "Drive-torque (VFD) time constant t_vfd (0: no lag)" annotation (Evaluate=true);
  parameter Units.Time encoderLag(min=0) = 0 "Time constant t_enc of the speed encoder's filter (0: none)" annotation (Evaluate=true);
  parameter Units.Time highpassTime(min=0) = 10 "Time constant t_hp of the band-pass's high-pass (with Z > 0)";
  parameter Units.Time lowpassTime(min=0) = 0.001 "Time constant t_lp of the band-pass's low-pass (with Z > 0)";
  parameter Units.RotationalDampingConstant d_bearing = 0 "Viscous loss of the top drive to ground";
  final parameter Units.Inertia J_total = J + gearRatio^2*J_motor "Inertia at the quill";
  final parameter Types.TopDriveController controllerInUse = if controller == Types.TopDriveController.Stiff and softMode then Types.TopDriveController.SoftSpeed else controller "Controller in use (softMode turns Stiff into SoftSpeed)";
  final parameter Records.TopDriveGains preset = Functions.topDriveGains(controllerInUse, J_total, pipeImpedance, stickSlipFrequency, stiffBandwidth) "Gains of the controller in use";
  final parameter Units.RotationalDampingConstant kp = if gainsFromMode then preset.kp else kp_user "Proportional gain in use";
  final parameter Units.IntegralGain ki = if gainsFromMode then preset.ki else ki_user "Integral gain in use";
  final parameter Units.TorqueFeedbackGain Z = if gainsFromMode then preset.Z else Z_user "Torque feedback in use (0: no band-pass)";
  final parameter Boolean bandPass = if gainsFromMode then controllerInUse == Types.TopDriveController.ZTorque else Z_user > 0 "true: the band-pass is on (Z > 0)" annotation (Evaluate=true);
  Interfaces.Flange_b flange "Quill flange (connect to the top of the string)"
    annotation (Placement(transformation(extent={{90,-10},{110,10}})));
  Interfaces.RealInput w_ref(unit="rad/s") "Quill speed set-point [rad/s]"
    annotation (Placement(transformation(extent={{-140,-20},{-100,20}})));
  Units.Angle phi(start=0, fixed=true) "Quill angle";
  Units.AngularVelocity w(start=0, fixed=true) "Quill angular speed";
  Units.AngularVelocity w_meas(start=0) "Measured quill speed (after the encoder filter)";
  Units.Torque tau_meas "Measured string torque: the torque the string loads the quill with";
  Units.Torque x_hp(start=0) "State of the high-pass (tau_meas low-passed with highpassTime)";
  Units.Torque y_bp(start=0) "Band-passed measured string torque BP(s) tau_meas";
  Units.AngularVelocity e "Controller error w_ref - w_meas - Z y_bp";
  Real x_i(unit="rad", start=0, fixed=true) "Integral of the error (PI integrator state)";
  Units.Torque tau_c "Unsaturated torque command kp e + ki x_i";
  Units.Torque tau_sat "Saturated torque command";
  Units.Torque tau_m(start=0) "Drive torque at the quill (after the lag)";
initial equation
  if lag > 0 then
    tau_m = 0;
  end if;
  if encoderLag > 0 then
    w_meas = w;
  end if;
  if bandPass then
    x_hp = 0;
    y_bp = 0;
  end if;
equation
  assert(Z <= 0 or highpassTime > 0 and lowpassTime > 0, "TopDrive: highpassTime and lowpassTime must be > 0 with torque feedback Z > 0");
  flange.phi = phi;
  w = der(phi);
  tau_meas = -flange.tau;
  if encoderLag > 0 then
    encoderLag*der(w_meas) = w - w_meas;
  else
    w_meas = w;
  end if;
  if bandPass then
    highpassTime*der(x_hp) = tau_meas - x_hp;
    lowpassTime*der(y_bp) = tau_meas - x_hp - y_bp;
  else
    x_hp = 0;
    y_bp = 0;
  end if;
  e = w_ref - w_meas - Z*y_bp;
  tau_c = kp*e + ki*x_i;
  tau_sat = min(max(tau_c, -tauMax), tauMax);
  der(x_i) = if abs(tau_c) <= tauMax then e else 0;
  if lag > 0 then
    lag*der(tau_m) = tau_sat - tau_m;
  else
    tau_m = tau_sat;
  end if;
  J_total*der(w) = tau_m - d_bearing*w + flange.tau;
  annotation (Documentation(info="<html>
<p>The top drive of the C core (<code>core/ds_controller.c</code>, <code>core/ds_topdrive.c</code>;
docs/topdrive.md):</p>
<pre>  J_total dw/dt = T_m - d_bearing w - tau_meas      tau_meas = -flange.tau, the torque the string loads the quill with
  e   = w_ref - w_meas - Z BP(s) tau_meas,          BP(s) = s / ((s + 1/t_hp) (1 + t_lp s))
  T_c = kp e + ki x_i,   dx_i/dt = e while |T_c| &lt;= tauMax, else 0   (clamping anti-windup)
  lag dT_m/dt = sat(T_c, tauMax) - T_m              (lag = t_vfd; 0: T_m = sat(T_c, tauMax))
  encoderLag dw_meas/dt = w - w_meas                (encoderLag = t_enc; 0: w_meas = w)
  J_total = J + gearRatio^2 J_motor</pre>
<p>The band-pass is two first-order stages: the high-pass tau_meas - x_hp with
<code>highpassTime dx_hp/dt = tau_meas - x_hp</code>, then the low-pass
<code>lowpassTime dy_bp/dt = (tau_meas - x_hp) - y_bp</code>. It exists (two more states) only with Z &gt; 0,
the encoder filter only with <code>encoderLag</code> &gt; 0, as in the core. The core holds tau_meas over its
0.5 ms step (the surface torque of the previous step); here it is the instantaneous flange torque.</p>
<p>Gains (unless <code>gainsFromMode = false</code>) from
<a href=\"modelica://DrillStringDynamics.Functions.topDriveGains\">Functions.topDriveGains</a>, zeta =
<code>pipeImpedance</code>, w_s = 2 pi <code>stickSlipFrequency</code>:</p>
<ul>
<li>Stiff: kp = J_total w_c, ki = kp w_c / 5 (w_c = <code>stiffBandwidth</code>), Z = 0;</li>
<li>SoftSpeed (Kyllingstad and Nessjoen 2009; also Stiff with <code>softMode = true</code>): kp = zeta,
    ki = w_s^2 J_total, Z = 0;</li>
<li>SoftTorque: kp = 4 zeta, ki = w_s^2 J_total, Z = 0;</li>
<li>ZTorque (Dwars 2015): kp = 100 zeta, ki = 5 J_total [1/s2], Z = 1/zeta, with t_hp = 10 s, t_lp = 1 ms.</li>
</ul>
<p>For the soft tunings f_s is the first torsional mode of the string (<code>drillstring tune</code> prints it).</p>
</html>"));
end TopDrive;
