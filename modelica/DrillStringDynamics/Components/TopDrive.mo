within DrillStringDynamics.Components;
model TopDrive "Top drive: quill inertia, PI speed controller with torque limit and clamping anti-windup, first-order torque lag"
  parameter Units.Inertia J = 2900 "Top-drive inertia at the quill";
  parameter Units.Inertia J_motor = 0 "Motor rotor inertia (reflected to the quill as gearRatio^2*J_motor)";
  parameter Real gearRatio(unit="1", min=0) = 1 "Motor speed / quill speed [1]";
  parameter Boolean softMode = false "false: stiff high-gain PI; true: SoftSpeed tuning (kp = pipe impedance, ki = (2 pi f_s)^2 J)";
  parameter Boolean gainsFromMode = true "true: kp, ki from the tuning mode; false: kp_user, ki_user";
  parameter Units.RotationalDampingConstant kp_user = 58000 "Proportional gain when gainsFromMode = false";
  parameter Units.IntegralGain ki_user = 232000 "Integral gain when gainsFromMode = false";
  parameter Units.AngularVelocity stiffBandwidth = 20 "Speed-loop bandwidth w_c of the stiff tuning [rad/s]";
  parameter Units.TorsionalImpedance pipeImpedance = Constants.pi/32*(0.127^4 - 0.1086^4)*sqrt(7.96e10*7850) "Characteristic impedance I_p sqrt(G rho) of the drill pipe (soft tuning; default: the paper's 5 in pipe)";
  parameter Units.Frequency stickSlipFrequency = 0.178 "Stick-slip frequency f_s the soft tuning damps";
  parameter Units.Torque tauMax(min=0) = 60000 "Maximum |motor torque| at the quill";
  parameter Units.Time lag(min=0) = 0.01 "Drive-torque time constant (0: no lag)" annotation (Evaluate=true);
  parameter Units.RotationalDampingConstant d_bearing = 0 "Viscous loss of the top drive to ground";
  final parameter Units.Inertia J_total = J + gearRatio^2*J_motor "Inertia at the quill";
  final parameter Units.RotationalDampingConstant kp = if not gainsFromMode then kp_user else if softMode then pipeImpedance else J_total*stiffBandwidth "Proportional gain in use";
  final parameter Units.IntegralGain ki = if not gainsFromMode then ki_user else if softMode then (2*Constants.pi*stickSlipFrequency)^2*J_total else J_total*stiffBandwidth^2/5 "Integral gain in use";
  Interfaces.Flange_b flange "Quill flange (connect to the top of the string)"
    annotation (Placement(transformation(extent={{90,-10},{110,10}})));
  Interfaces.RealInput w_ref(unit="rad/s") "Quill speed set-point [rad/s]"
    annotation (Placement(transformation(extent={{-140,-20},{-100,20}})));
  Units.Angle phi(start=0, fixed=true) "Quill angle";
  Units.AngularVelocity w(start=0, fixed=true) "Quill angular speed";
  Units.AngularVelocity e "Speed error w_ref - w";
  Real x_i(unit="rad", start=0, fixed=true) "Integral of the speed error (PI integrator state)";
  Units.Torque tau_c "Unsaturated torque command kp e + ki x_i";
  Units.Torque tau_sat "Saturated torque command";
  Units.Torque tau_m(start=0) "Drive torque at the quill (after the lag)";
initial equation
  if lag > 0 then
    tau_m = 0;
  end if;
equation
  flange.phi = phi;
  w = der(phi);
  e = w_ref - w;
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
<p>The top drive of the Python core (<code>drillstring.topdrive</code>):</p>
<pre>  J_total dw/dt = T_m - d_bearing w - T_load          T_load = -flange.tau, the torque the string loads the quill with
  e   = w_ref - w
  T_c = kp e + ki x_i,   dx_i/dt = e while |T_c| &lt;= tauMax, else 0   (clamping anti-windup)
  lag dT_m/dt = sat(T_c, tauMax) - T_m              (lag = 0: T_m = sat(T_c, tauMax))
  J_total = J + gearRatio^2 J_motor</pre>
<p>Tuning (unless <code>gainsFromMode = false</code>):</p>
<ul>
<li>stiff: kp = J_total w_c, ki = kp w_c / 5 (w_c = <code>stiffBandwidth</code>);</li>
<li>soft (SoftSpeed, Kyllingstad and Nessjoen 2009): kp = zeta = I_p sqrt(G rho) of the drill pipe,
    ki = (2 pi f_s)^2 J_total.</li>
</ul>
</html>"));
end TopDrive;
