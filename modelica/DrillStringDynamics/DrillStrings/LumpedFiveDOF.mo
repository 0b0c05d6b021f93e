within DrillStringDynamics.DrillStrings;
model LumpedFiveDOF "The paper's 5-DOF lumped-parameter drill string (Eq. 7-10), parameters derived from the geometry (Table 3)"
  parameter Units.Length L_p = 2000 "Drill pipe length";
  parameter Units.Diameter D_p = 0.1270 "Drill pipe outer diameter";
  parameter Units.Diameter d_p = 0.1086 "Drill pipe inner diameter";
  parameter Units.Length L_c = 150 "Drill collar length";
  parameter Units.Diameter D_c = 0.2286 "Drill collar outer diameter";
  parameter Units.Diameter d_c = 0.0762 "Drill collar inner diameter";
  parameter Units.Density rho = 7850 "Steel density";
  parameter Units.ShearModulus G = 7.96e10 "Shear modulus";
  parameter Units.DampingPerLength c_hat = 0.0378 "Viscous damping coefficient per unit length of drill pipe";
  parameter Boolean initialRest = true "true: all inertias start at rest with zero angle";
  final parameter Units.SecondMomentOfArea I_p = Constants.pi/32*(D_p^4 - d_p^4) "Polar moment of the pipe section (Eq. 9)";
  final parameter Units.SecondMomentOfArea I_c = Constants.pi/32*(D_c^4 - d_c^4) "Polar moment of the collar section (Eq. 9)";
  final parameter Units.Inertia J_p = rho*I_p*L_p/4 "Inertia of one pipe quarter (Eq. 8)";
  final parameter Units.Inertia J_c = rho*I_c*L_c "Inertia of the collars (Eq. 8)";
  final parameter Units.Inertia J_b = J_c + J_p/2 "Inertia of the collar/bit node (Eq. 8)";
  final parameter Units.RotationalSpringConstant k_p = G*I_p/(L_p/4) "Torsional stiffness of one pipe quarter (Eq. 8)";
  final parameter Units.RotationalDampingConstant c_p = c_hat*L_p/4 "Viscous damping of a pipe inertia (Eq. 10)";
  final parameter Units.RotationalDampingConstant c_b = c_hat*L_p/8 "Viscous damping of the collar/bit inertia (Eq. 10)";
  Interfaces.Flange_a flange_top "Rotary table (massless; connect the speed source or the top drive)"
    annotation (Placement(transformation(extent={{-110,-10},{-90,10}})));
  Interfaces.Flange_b flange_bit "Bit (connect the bit-rock friction)"
    annotation (Placement(transformation(extent={{90,-10},{110,10}})));
  Components.SpringDamper spring[4](each c=k_p, each d=0) "Pipe quarters k_p: table-1, 1-2, 2-3, 3-bit";
  Components.Inertia pipe[3](each J=J_p, each phi(fixed=initialRest), each w(fixed=initialRest)) "Drill pipe inertias J_p (nodes 1-3)";
  Components.Inertia bit(J=J_b, phi(fixed=initialRest), w(fixed=initialRest)) "Collar/bit inertia J_b";
  Components.Drag pipeDrag[3](each d=c_p) "Absolute damping c_p of the pipe inertias";
  Components.Drag bitDrag(d=c_b) "Absolute damping c_b of the collar/bit inertia";
  Units.AngularVelocity w_bit = bit.w "Bit angular speed";
  Units.Torque tau_surface = flange_top.tau "Surface torque T_r = k_p (phi_r - phi_1), the torque the string loads the rotary table with (> 0 in drilling)";
  Units.Angle twist = flange_top.phi - bit.phi "Twist of the string (top angle - bit angle)";
equation
  connect(flange_top, spring[1].flange_a);
  for i in 1:3 loop
    connect(spring[i].flange_b, pipe[i].flange_a);
    connect(pipe[i].flange_b, spring[i + 1].flange_a);
    connect(pipe[i].flange_a, pipeDrag[i].flange);
  end for;
  connect(spring[4].flange_b, bit.flange_a);
  connect(bit.flange_a, bitDrag.flange);
  connect(bit.flange_b, flange_bit);
  annotation (Documentation(info="<html>
<p>Rotary table (massless, at <code>flange_top</code>) -- k_p -- J_p -- k_p -- J_p -- k_p -- J_p -- k_p --
J_b (at <code>flange_bit</code>), with absolute viscous damping c_p on each pipe inertia and c_b on
the collar/bit inertia (paper Eq. 7):</p>
<pre>  k_p (phi_r - phi_1) - T_r = 0
  J_p phi_1'' + c_p phi_1' + k_p (phi_1 - phi_r) + k_p (phi_1 - phi_2) = 0
  J_p phi_2'' + c_p phi_2' + k_p (phi_2 - phi_1) + k_p (phi_2 - phi_3) = 0
  J_p phi_3'' + c_p phi_3' + k_p (phi_3 - phi_2) + k_p (phi_3 - phi_b) = 0
  J_b phi_b'' + c_b phi_b' + k_p (phi_b - phi_3) + T_b = 0</pre>
<p>with (Eq. 8-10)</p>
<pre>  J_p = rho I_p L_p/4,  J_c = rho I_c L_c,  J_b = J_c + J_p/2,  k_p = G I_p/(L_p/4),
  c_p = c_hat L_p/4,  c_b = c_hat L_p/8,  I = pi/32 (D^4 - d^4)</pre>
<p>The defaults (paper Table 1, c_hat = 0.0378) give Table 3: J_p = 46.6438 kg.m2,
J_b = 335.1180 kg.m2, k_p = 1891.8971 N.m/rad, c_p = 18.9, c_b = 9.45 N.m.s/rad.</p>
</html>"));
end LumpedFiveDOF;
