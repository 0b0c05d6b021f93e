within DrillStringDynamics.Functions;
function topDriveGains "Gains of each top-drive controller (the core's ds_topdrive_gains and its torque feedback)"
  input Types.TopDriveController controller "Speed controller";
  input Units.Inertia J "Total top-drive inertia at the quill";
  input Units.TorsionalImpedance zeta "Characteristic impedance I_p sqrt(G rho) of the top pipe section";
  input Units.Frequency f_s "Stick-slip frequency f_s the soft tunings aim at (the string's first mode)";
  input Units.AngularVelocity w_c "Speed-loop bandwidth w_c of the stiff tuning";
  output Records.TopDriveGains gains "kp, ki and Z of the controller";
protected
  Real ws2(unit="1/s2") = (2*Constants.pi*f_s)^2 "(2 pi f_s)^2";
algorithm
  if controller == Types.TopDriveController.SoftSpeed then
    gains.kp := zeta;
    gains.ki := ws2*J;
  elseif controller == Types.TopDriveController.SoftTorque then
    gains.kp := 4*zeta;
    gains.ki := ws2*J;
  elseif controller == Types.TopDriveController.ZTorque then
    gains.kp := 100*zeta;
    gains.ki := 5*J;
  else
    gains.kp := J*w_c;
    gains.ki := gains.kp*w_c/5;
  end if;
  gains.Z := if controller == Types.TopDriveController.ZTorque then 1/zeta else 0;
  annotation (Documentation(info="<html>
<p>The presets of the C core (<code>core/ds_controller.c</code>, <code>ds_topdrive_gains</code>), with
zeta the pipe impedance, J the total inertia and w_s = 2 pi f_s:</p>
<table border=\"1\" cellspacing=\"0\" cellpadding=\"2\">
<tr><th>controller</th><th>kp [N.m.s/rad]</th><th>ki [N.m/rad]</th><th>Z [rad/(N.m.s)]</th></tr>
<tr><td>Stiff</td><td>J w_c</td><td>kp w_c / 5</td><td>0</td></tr>
<tr><td>SoftSpeed</td><td>zeta</td><td>w_s^2 J</td><td>0</td></tr>
<tr><td>SoftTorque</td><td>4 zeta</td><td>w_s^2 J</td><td>0</td></tr>
<tr><td>ZTorque</td><td>100 zeta</td><td>5 J [1/s2]</td><td>1/zeta</td></tr>
</table>
</html>"));
end topDriveGains;
