within DrillStringDynamics.DrillStrings;
model FEString "Finite-element drill string: sections of 2-node torsional elements, lumped mass, Rayleigh damping"
  parameter Units.Length L_p = 2000 "Drill pipe section length (top section)";
  parameter Units.Diameter D_p = 0.1270 "Drill pipe outer diameter";
  parameter Units.Diameter d_p = 0.1086 "Drill pipe inner diameter";
  parameter Units.Density rho_p = 7850 "Drill pipe density";
  parameter Units.ShearModulus G_p = 7.96e10 "Drill pipe shear modulus";
  parameter Integer nPipe(min=1) = 64 "Number of finite elements in the drill pipe";
  parameter Units.Length L_c = 150 "Drill collar section length (bottom section, at the bit)";
  parameter Units.Diameter D_c = 0.2286 "Drill collar outer diameter";
  parameter Units.Diameter d_c = 0.0762 "Drill collar inner diameter";
  parameter Units.Density rho_c = 7850 "Drill collar density";
  parameter Units.ShearModulus G_c = 7.96e10 "Drill collar shear modulus";
  parameter Integer nCollar(min=1) = 32 "Number of finite elements in the drill collars";
  parameter Real xi(unit="1") = 0.03 "Rayleigh damping ratio at omega_i and omega_j [1] (paper Eq. 6)";
  parameter Units.AngularVelocity omega_i = 2*Constants.pi*0.19188 "First angular frequency of the Rayleigh fit";
  parameter Units.AngularVelocity omega_j = 44.2 "Second angular frequency of the Rayleigh fit";
  parameter Units.DampingCoefficientMass alpha = xi*2*omega_i*omega_j/(omega_i + omega_j) "Mass-proportional Rayleigh coefficient (Eq. 6)";
  parameter Units.DampingCoefficientStiffness beta = xi*2/(omega_i + omega_j) "Stiffness-proportional Rayleigh coefficient (Eq. 6)";
  parameter Boolean initialRest = true "true: nodes 1..N start at rest with zero angle (node 0 follows the drive)";
  final parameter Integer N = nPipe + nCollar "Number of elements (nodes 0..N)";
  final parameter Units.SecondMomentOfArea I_pipe = Constants.pi/32*(D_p^4 - d_p^4) "Polar moment of the pipe section";
  final parameter Units.SecondMomentOfArea I_collar = Constants.pi/32*(D_c^4 - d_c^4) "Polar moment of the collar section";
  final parameter Units.Length L_e[N] = {if e <= nPipe then L_p/nPipe else L_c/nCollar for e in 1:N} "Element lengths, top to bit";
  final parameter Units.RotationalSpringConstant k_e[N] = {if e <= nPipe then G_p*I_pipe*nPipe/L_p else G_c*I_collar*nCollar/L_c for e in 1:N} "Element stiffnesses G I_p / L_e";
  final parameter Units.Inertia J_e[N] = {if e <= nPipe then rho_p*I_pipe*L_p/nPipe else rho_c*I_collar*L_c/nCollar for e in 1:N} "Element inertias rho I_p L_e";
  final parameter Units.Inertia J_node[N + 1] = {((if i > 1 then J_e[max(i - 1, 1)] else 0) + (if i <= N then J_e[min(i, N)] else 0))/2 for i in 1:N + 1} "Lumped nodal inertias, top (node 0) to bit (node N)";
  Interfaces.Flange_a flange_top "Node 0: rotary table / quill (connect the speed source or the top drive)"
    annotation (Placement(transformation(extent={{-110,-10},{-90,10}})));
  Interfaces.Flange_b flange_bit "Node N: bit (connect the bit-rock friction)"
    annotation (Placement(transformation(extent={{90,-10},{110,10}})));
  Components.Inertia top(J=J_node[1]) "Node 0 inertia (half of the first element)";
  Components.Inertia node[N](J=J_node[2:N + 1], each phi(fixed=initialRest), each w(fixed=initialRest)) "Nodes 1..N (node N is the bit)";
  Components.SpringDamper element[N](c=k_e, d={beta*k_e[e] for e in 1:N}) "Torsional elements: spring k_e in parallel with the damper beta k_e";
  Components.Drag topDrag(d=alpha*J_node[1]) "Mass-proportional Rayleigh damping of node 0";
  Components.Drag drag[N](d={alpha*J_node[i + 1] for i in 1:N}) "Mass-proportional Rayleigh damping alpha J_i of nodes 1..N";
  Units.AngularVelocity w_bit = node[N].w "Bit angular speed";
  Units.Torque tau_surface = flange_top.tau "Reaction torque at the top flange (torque the string loads the drive with, > 0 in drilling)";
  Units.Angle twist = top.phi - node[N].phi "Twist of the string (top angle - bit angle)";
equation
  connect(flange_top, top.flange_a);
  connect(top.flange_a, topDrag.flange);
  connect(top.flange_b, element[1].flange_a);
  for i in 1:N loop
    connect(element[i].flange_b, node[i].flange_a);
    connect(node[i].flange_a, drag[i].flange);
  end for;
  for i in 1:N - 1 loop
    connect(node[i].flange_b, element[i + 1].flange_a);
  end for;
  connect(node[N].flange_b, flange_bit);
  annotation (Documentation(info="<html>
<p>The string has two sections, top to bit: the drill pipe (length L_p, outer/inner diameter
D_p/d_p, density rho_p, shear modulus G_p, <code>nPipe</code> elements) and the drill collars
(L_c, D_c, d_c, rho_c, G_c, <code>nCollar</code> elements). Each section is divided into equal 2-node
torsional elements with linear shape functions. Element e of length L_e:</p>
<pre>  k_e = G I_p / L_e                 stiffness  K_e = k_e [[1, -1], [-1, 1]]
  m_e = rho I_p L_e                 lumped mass: m_e/2 to each of its two nodes
  C   = alpha M + beta K            Rayleigh damping (paper Eq. 3)
  alpha = xi 2 w_i w_j/(w_i + w_j), beta = xi 2/(w_i + w_j)   (Eq. 6)</pre>
<p>Built from arrays of components: <code>node[i]</code> (<a href=\"modelica://DrillStringDynamics.Components.Inertia\">Inertia</a>,
J_i = sum of the adjacent half-element inertias), <code>element[e]</code>
(<a href=\"modelica://DrillStringDynamics.Components.SpringDamper\">SpringDamper</a>, c = k_e and the
stiffness-proportional damping d = beta k_e acting on the element twist rate) and
<code>drag[i]</code> (<a href=\"modelica://DrillStringDynamics.Components.Drag\">Drag</a>, the
mass-proportional damping alpha J_i acting on the absolute speed, i.e. mud drag to ground).
Node 0 (<code>top</code>) is at <code>flange_top</code>. This is exactly the Python core's
<code>fe_system(geometry, Rayleigh(alpha, beta), mass=\"lumped\")</code>.</p>
<p>Defaults: the paper's Table 1 string (2000 m of 5 in drill pipe, 150 m of 9 in collars) with
its mesh of 64 + 32 elements and xi = 0.03 (alpha = 0.070416 1/s, beta = 0.00132142 s, Table 6,
with omega_i = 2 pi 0.19188 Hz).</p>
</html>"));
end FEString;
