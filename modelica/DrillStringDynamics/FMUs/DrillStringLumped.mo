within DrillStringDynamics.FMUs;
model DrillStringLumped "5-DOF lumped drill string with signal interface: inputs rotary_speed, wob; outputs bit_speed, bit_torque, surface_torque"
  parameter Units.Length pipe_length = 2000 "Length of the drill pipe section (top)";
  parameter Units.Diameter pipe_outer_diameter = 0.1270 "Outer diameter D of the drill pipe";
  parameter Units.Diameter pipe_inner_diameter = 0.1086 "Inner diameter d of the drill pipe (0 <= d < D)";
  parameter Units.Density pipe_density = 7850 "Steel density rho of the string (the lumped model assumes one density)";
  parameter Units.ShearModulus pipe_shear_modulus = 7.96e10 "Shear modulus G of the drill pipe";
  parameter Units.Length collar_length = 150 "Length of the drill collar section (BHA, at the bit)";
  parameter Units.Diameter collar_outer_diameter = 0.2286 "Outer diameter D of the drill collars";
  parameter Units.Diameter collar_inner_diameter = 0.0762 "Inner diameter d of the drill collars (0 <= d < D)";
  parameter Units.DampingPerLength c_hat = 0.0378 "Viscous damping per unit pipe length: c_p = c_hat L_p/4, c_b = c_hat L_p/8";
  parameter Real mu_static(unit="1", min=0) = 0.8 "Static friction coefficient mu_s of the bit-rock contact [1]";
  parameter Real mu_kinetic(unit="1", min=0) = 0.5 "Kinetic (Coulomb) friction coefficient mu_c, 0 < mu_c <= mu_s [1]";
  parameter Units.DecayCoefficient gamma(min=0) = 0.9 "Decay coefficient gamma: s/rad (friction_speed = 0) or s/m (friction_speed = 1)";
  parameter Units.Length bit_radius = 0.1555 "Bit radius R_b";
  parameter Integer friction_speed(min=0, max=1) = 0 "Speed the decay uses: 0 = bit angular speed (paper Eq. 2), 1 = slip rate R_b |omega_b|";
  Interfaces.RealInput rotary_speed(unit="rad/s") "Rotary table (top) angular speed, prescribed [rad/s]";
  Interfaces.RealInput wob(unit="N") "Weight on bit [N], >= 0";
  Interfaces.RealOutput bit_speed(unit="rad/s") "Angular speed of the bit [rad/s]";
  Interfaces.RealOutput bit_torque(unit="N.m") "Torque on bit (> 0 resists forward rotation) [N.m]";
  Interfaces.RealOutput surface_torque(unit="N.m") "Torque the string applies to the top drive (> 0 in normal drilling); connect to TopDrive.load_torque [N.m]";
  Interfaces.RealOutput twist(unit="rad") "Twist of the string: top angle minus bit angle [rad]";
  output Integer bit_mode "Bit mode: -1 backward slip, 0 stuck, 1 forward slip";
  Sources.Speed rotaryTable(exact=true) "Massless rotary table at the rotary_speed input";
  DrillStrings.LumpedFiveDOF string(L_p=pipe_length, D_p=pipe_outer_diameter, d_p=pipe_inner_diameter, rho=pipe_density, G=pipe_shear_modulus,
    L_c=collar_length, D_c=collar_outer_diameter, d_c=collar_inner_diameter, c_hat=c_hat) "5-DOF lumped drill string";
  Components.BitRockFriction bitRock(mu_s=mu_static, mu_c=mu_kinetic, gamma=gamma, R_b=bit_radius,
    frictionSpeed=if friction_speed == 1 then Units.FrictionSpeed.SlipRate else Units.FrictionSpeed.Angular) "Bit-rock friction";
equation
  connect(rotary_speed, rotaryTable.w_ref);
  connect(rotaryTable.flange, string.flange_top);
  connect(string.flange_bit, bitRock.flange);
  connect(wob, bitRock.wob);
  bit_speed = string.w_bit;
  bit_torque = bitRock.tau;
  surface_torque = string.tau_surface;
  twist = string.twist;
  bit_mode = bitRock.mode;
  annotation (experiment(StartTime=0, StopTime=110, Interval=0.01),
    Documentation(info="<html>
<p>Signal-interface wrapper of <a href=\"modelica://DrillStringDynamics.DrillStrings.LumpedFiveDOF\">LumpedFiveDOF</a>
with the variable names and units of the project's <code>DrillStringLumped.fmu</code>. The rotary
table is massless, so it follows <code>rotary_speed</code> exactly.</p>
</html>"));
end DrillStringLumped;
