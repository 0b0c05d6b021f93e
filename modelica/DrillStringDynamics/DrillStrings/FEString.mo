within DrillStringDynamics.DrillStrings;
model FEString "Finite-element drill string: sections of 2-node torsional elements, lumped mass, Rayleigh damping, optional wall contact"
  parameter Integer nSections(min=1) = 2 "Number of sections, top to bit";
  parameter Units.Length L[nSections] = {2000, 150} "Section lengths, top to bit";
  parameter Units.Diameter D[nSections] = {0.1270, 0.2286} "Section outer diameters";
  parameter Units.Diameter d[nSections] = {0.1086, 0.0762} "Section inner diameters (0 <= d < D)";
  parameter Units.Density rho[nSections] = fill(7850, nSections) "Section steel densities";
  parameter Units.ShearModulus G[nSections] = fill(7.96e10, nSections) "Section shear moduli";
  parameter Units.Diameter D_contact[nSections] = D "Section contact diameters with the borehole wall (tool-joint OD), >= D";
  parameter Integer nElements[nSections] = {64, 32} "Number of finite elements of each section, >= 1";
  parameter Integer N(min=1) = 96 "Total number of elements, = sum(nElements) (given as well: see the documentation)";
  parameter Real xi(unit="1") = 0.03 "Rayleigh damping ratio at omega_i and omega_j [1] (paper Eq. 6)";
  parameter Units.AngularVelocity omega_i = 2*Constants.pi*0.19188 "First angular frequency of the Rayleigh fit";
  parameter Units.AngularVelocity omega_j = 44.2 "Second angular frequency of the Rayleigh fit";
  parameter Units.DampingCoefficientMass alpha = xi*2*omega_i*omega_j/(omega_i + omega_j) "Mass-proportional Rayleigh coefficient (Eq. 6)";
  parameter Units.DampingCoefficientStiffness beta = xi*2/(omega_i + omega_j) "Stiffness-proportional Rayleigh coefficient (Eq. 6)";
  parameter Boolean initialRest = true "true: nodes 1..N start at rest with zero angle (node 0 follows the drive)";
  parameter Boolean enableContact = false "true: set-valued wall contact friction at the interior nodes 1..N-1 (soft-string normal forces)";
  parameter Units.Angle inc[N + 1] = zeros(N + 1) "Well inclination at the nodes 0..N (used with enableContact)";
  parameter Units.Angle azi[N + 1] = zeros(N + 1) "Well azimuth at the nodes 0..N (used with enableContact)";
  parameter Units.Density rho_mud = 1200 "Mud density: buoyancy factor 1 - rho_mud/rho (used with enableContact)";
  parameter Units.Force wob = 0 "Weight on bit for the soft-string tension: axial compression at the bit (used with enableContact)";
  parameter Units.Length shoeDepth(min=0) = 0 "Measured depth of the casing shoe: cased hole above, open hole below, by the element's mid depth (used with enableContact)";
  parameter Real mu_sCased(unit="1", min=0) = 0.25 "Static wall friction coefficient in the cased hole [1] (used with enableContact)";
  parameter Real mu_kCased(unit="1", min=0) = 0.2 "Kinetic wall friction coefficient in the cased hole, <= mu_sCased [1] (used with enableContact)";
  parameter Real mu_sOpen(unit="1", min=0) = 0.35 "Static wall friction coefficient in the open hole [1] (used with enableContact)";
  parameter Real mu_kOpen(unit="1", min=0) = 0.3 "Kinetic wall friction coefficient in the open hole, <= mu_sOpen [1] (used with enableContact)";
  parameter Integer nPoints(min=0) = 0 "Number of point inertias (a motor, a stabiliser, a jar, a lab rig's disk)";
  parameter Units.Length pointDepth[nPoints] = zeros(nPoints) "Measured depth of each point inertia from the top, 0 <= depth <= the string's length";
  parameter Units.Inertia pointInertia[nPoints] = zeros(nPoints) "Polar mass moment of inertia of each point inertia, >= 0 (0: the entry is unused, as an empty slot of the FMU)";
  final parameter Integer nContact = if enableContact then N - 1 else 0 "Number of contact nodes (1..N-1, or none)";
  final parameter Integer lastElement[nSections] = {sum({(if i <= s then nElements[i] else 0) for i in 1:nSections}) for s in 1:nSections} "Index of the last element of each section";
  final parameter Integer sec[N] = {1 + sum({(if e > lastElement[s] then 1 else 0) for s in 1:nSections}) for e in 1:N} "Section of each element, top to bit";
  final parameter Units.SecondMomentOfArea I_s[nSections] = {Constants.pi/32*(D[s]^4 - d[s]^4) for s in 1:nSections} "Polar moment of each section";
  final parameter Units.Length L_e[N] = {L[sec[e]]/nElements[sec[e]] for e in 1:N} "Element lengths, top to bit";
  final parameter Units.RotationalSpringConstant k_e[N] = {G[sec[e]]*I_s[sec[e]]/L_e[e] for e in 1:N} "Element stiffnesses G I_p / L_e";
  final parameter Units.Inertia J_e[N] = {rho[sec[e]]*I_s[sec[e]]*L_e[e] for e in 1:N} "Element inertias rho I_p L_e";
  final parameter Units.Inertia J_string[N + 1] = {((if i > 1 then J_e[max(i - 1, 1)] else 0) + (if i <= N then J_e[min(i, N)] else 0))/2 for i in 1:N + 1} "Lumped nodal inertias of the string's elements, top (node 0) to bit (node N)";
  final parameter Units.Force W_e[N] = {rho[sec[e]]*Constants.g_n*Constants.pi/4*(D[sec[e]]^2 - d[sec[e]]^2)*L_e[e]*(1 - rho_mud/rho[sec[e]]) for e in 1:N} "Buoyed weight of each element";
  final parameter Units.Force Fn_e[N] = Functions.softStringNormalForces(W_e, inc, azi, wob) "Soft-string normal force of each element";
  final parameter Units.Length mdTop[nSections] = {sum({(if i < s then L[i] else 0) for i in 1:nSections}) for s in 1:nSections} "Measured depth of the top of each section";
  final parameter Units.Length md_node[N + 1] = {if i == 0 then 0 else mdTop[sec[max(i, 1)]] + (i - lastElement[sec[max(i, 1)]] + nElements[sec[max(i, 1)]])*L_e[max(i, 1)] for i in 0:N} "Measured depth of the nodes 0..N from the top";
  final parameter Units.Length mdMid_e[N] = {mdTop[sec[e]] + (e - lastElement[sec[e]] + nElements[sec[e]] - 0.5)*L_e[e] for e in 1:N} "Measured depth of the middle of each element";
  final parameter Integer ePoint[nPoints] = {min(N, max({if md_node[i] <= pointDepth[k] then i else 1 for i in 1:N + 1})) for k in 1:nPoints} "Element holding each point inertia (the one below a node it lies on; the last one at the bit)";
  final parameter Real wPoint[nPoints](each unit="1") = {(pointDepth[k] - md_node[ePoint[k]])/(md_node[ePoint[k] + 1] - md_node[ePoint[k]]) for k in 1:nPoints} "Position of each point inertia in its element, 0 (top node) .. 1 (bottom node) [1]";
  final parameter Units.Inertia J_point[N + 1] = {sum({(if ePoint[k] == i then (1 - wPoint[k])*pointInertia[k] else 0) + (if ePoint[k] + 1 == i then wPoint[k]*pointInertia[k] else 0) for k in 1:nPoints}) for i in 1:N + 1} "Shares of the point inertias at the nodes 0..N: (1 - w) J to the element's top node, w J to its bottom node";
  final parameter Units.Inertia J_node[N + 1] = {J_string[i] + J_point[i] for i in 1:N + 1} "Nodal inertias (string and point inertias), top (node 0) to bit (node N)";
  final parameter Real mu_s_e[N](each unit="1") = {if mdMid_e[e] >= shoeDepth then mu_sOpen else mu_sCased for e in 1:N} "Static wall friction coefficient of each element (open hole from the shoe down) [1]";
  final parameter Real mu_k_e[N](each unit="1") = {if mdMid_e[e] >= shoeDepth then mu_kOpen else mu_kCased for e in 1:N} "Kinetic wall friction coefficient of each element [1]";
  final parameter Units.Length r_e[N] = {D_contact[sec[e]]/2 for e in 1:N} "Contact radius of each element";
  final parameter Real above[nContact](each unit="1") = {if i == 1 then 1 else 0.5 for i in 1:nContact} "Share of element i (above contact node i) the node carries: all of the first element's [1]";
  final parameter Real below[nContact](each unit="1") = {if i == N - 1 then 1 else 0.5 for i in 1:nContact} "Share of element i+1 (below contact node i) the node carries: all of the last element's [1]";
  final parameter Units.Force fn_node[nContact] = {above[i]*Fn_e[i] + below[i]*Fn_e[min(i + 1, N)] for i in 1:nContact} "Normal force of contact node i: half of each adjacent element's (all of the end elements' at nodes 1 and N-1)";
  final parameter Units.Torque rFn_node[nContact] = {above[i]*r_e[i]*Fn_e[i] + below[i]*r_e[min(i + 1, N)]*Fn_e[min(i + 1, N)] for i in 1:nContact} "Contact radius times normal force of contact node i (same shares)";
  final parameter Units.Torque tau0_node[nContact] = {above[i]*mu_s_e[i]*r_e[i]*Fn_e[i] + below[i]*mu_s_e[min(i + 1, N)]*r_e[min(i + 1, N)]*Fn_e[min(i + 1, N)] for i in 1:nContact} "Break-away torque of contact node i: the shares of mu_s r F_n of its elements";
  final parameter Units.Torque tauK_node[nContact] = {above[i]*mu_k_e[i]*r_e[i]*Fn_e[i] + below[i]*mu_k_e[min(i + 1, N)]*r_e[min(i + 1, N)]*Fn_e[min(i + 1, N)] for i in 1:nContact} "Kinetic torque of contact node i: the shares of mu_k r F_n of its elements";
  Interfaces.Flange_a flange_top "Node 0: rotary table / quill (connect the speed source or the top drive)"
    annotation (Placement(transformation(extent={{-110,-10},{-90,10}})));
  Interfaces.Flange_b flange_bit "Node N: bit (connect the bit-rock friction)"
    annotation (Placement(transformation(extent={{90,-10},{110,10}})));
  Components.Inertia top(J=J_node[1]) "Node 0 inertia (half of the first element)";
  Components.Inertia node[N](J={J_node[i + 1] for i in 1:N}, each phi(fixed=initialRest), each w(fixed=initialRest)) "Nodes 1..N (node N is the bit)";
  Components.SpringDamper element[N](c=k_e, d={beta*k_e[e] for e in 1:N}) "Torsional elements: spring k_e in parallel with the damper beta k_e";
  Components.Drag topDrag(d=alpha*J_node[1]) "Mass-proportional Rayleigh damping of node 0";
  Components.Drag drag[N](d={alpha*J_node[i + 1] for i in 1:N}) "Mass-proportional Rayleigh damping alpha J_i of nodes 1..N";
  Components.ContactFriction contact[nContact](mu_s={if rFn_node[i] > 0 then tau0_node[i]/rFn_node[i] else mu_s_e[i] for i in 1:nContact},
    mu_k={if rFn_node[i] > 0 then tauK_node[i]/rFn_node[i] else mu_k_e[i] for i in 1:nContact},
    r={if fn_node[i] > 0 then rFn_node[i]/fn_node[i] else r_e[i] for i in 1:nContact}) "Wall contact friction of the interior nodes 1..N-1 (enableContact): the node's mean coefficients and radius, so that mu r fn = tau0_node, tauK_node";
  Units.AngularVelocity w_bit = node[N].w "Bit angular speed";
  Units.Torque tau_surface = flange_top.tau "Reaction torque at the top flange (torque the string loads the drive with, > 0 in drilling)";
  Units.Angle twist = top.phi - node[N].phi "Twist of the string (top angle - bit angle)";
  Units.Torque tau_node[nContact] "Wall contact torque of each contact node (> 0 resists forward rotation)";
  Integer stuck_node[nContact] "1 if the contact node is stuck, else 0";
  Units.Torque tau_contact = sum(tau_node) "Total wall contact torque (> 0 resists forward rotation)";
  Integer nStuck = sum(stuck_node) "Number of stuck contact nodes";
equation
  assert(N == sum(nElements), "FEString: N must equal sum(nElements)");
  assert(not enableContact or N >= 2, "FEString: wall contact needs N >= 2 (interior nodes)");
  assert(mu_kCased <= mu_sCased and mu_kOpen <= mu_sOpen, "FEString: a kinetic wall friction coefficient exceeds its static one");
  for k in 1:nPoints loop
    assert(pointInertia[k] >= 0, "FEString: pointInertia[" + String(k) + "] = " + String(pointInertia[k]) + " must be >= 0 (0: unused)");
    assert(pointInertia[k] == 0 or pointDepth[k] >= 0 and pointDepth[k] <= md_node[N + 1]*(1 + 1e-12),
      "FEString: pointDepth[" + String(k) + "] = " + String(pointDepth[k]) + " must lie on the string: 0 <= depth <= " + String(md_node[N + 1]) + " m");
  end for;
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
  for i in 1:nContact loop
    connect(node[i].flange_a, contact[i].flange);
    contact[i].fn = fn_node[i];
    tau_node[i] = contact[i].tau;
    stuck_node[i] = if contact[i].mode == 0 then 1 else 0;
  end for;
  connect(node[N].flange_b, flange_bit);
  annotation (Documentation(info="<html>
<p>The string has <code>nSections</code> sections, top to bit; section s has length L[s], outer/inner
diameter D[s]/d[s], density rho[s], shear modulus G[s], contact diameter D_contact[s] (default D[s])
and <code>nElements[s]</code> equal 2-node torsional elements with linear shape functions;
<code>N</code> = sum(nElements) nodes below the top. Element e of length L_e:</p>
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
<p><b>Wall contact</b> (<code>enableContact = true</code>): the well's inclination and azimuth at
the nodes (<code>inc</code>, <code>azi</code>, e.g. a survey's stations interpolated by minimum
curvature with <a href=\"modelica://DrillStringDynamics.Functions.surveyInclinationAzimuth\">surveyInclinationAzimuth</a>,
as <a href=\"modelica://DrillStringDynamics.FMUs.DrillString\">FMUs.DrillString</a> does) give each element's soft-string normal force F_n,e
(<a href=\"modelica://DrillStringDynamics.Functions.softStringNormalForces\">softStringNormalForces</a>:
buoyed weight W_e = rho g A L_e (1 - rho_mud/rho), tension from the bit up with <code>wob</code> as the
compression at the bit). Element e carries the torque limits mu_s,e r_e F_n,e and mu_k,e r_e F_n,e
(r_e = D_contact/2; the cased-hole pair <code>mu_sCased</code>, <code>mu_kCased</code> if the element's
mid depth lies above <code>shoeDepth</code>, else the open-hole pair <code>mu_sOpen</code>,
<code>mu_kOpen</code>) and gives half of them to each of its nodes; the halves at the driven top node 0
and at the bit node N go to nodes 1 and N-1, so that the torque limits add up over the whole string
(the core's lumping). The interior nodes 1..N-1 carry a
<a href=\"modelica://DrillStringDynamics.Components.ContactFriction\">ContactFriction</a>
(<code>contact[i]</code>, set-valued: |tau| &lt;= <code>tau0_node[i]</code> stuck,
<code>tauK_node[i]</code> against the rotation sliding; its coefficients and radius are the node's
means, mu r fn = tau0_node, tauK_node): in steady rotation sum(contact.tau) = sum_e mu_k,e r_e F_n,e. <code>tau_contact</code> and <code>nStuck</code> give the
total contact torque and the number of stuck contact nodes. Without contact (the default) the
string is the vertical one and has no contact component.</p>
<p><b>Point inertias</b> (<code>nPoints</code>, <code>pointDepth</code>, <code>pointInertia</code>: a motor,
a stabiliser, a jar): the inertia J at measured depth d goes to the two nodes of the element holding d (the element
below a node d lies on; the last element at the bit), (1 - w) J to its top node and w J to its bottom node,
w = (d - md of the top node)/L_e (the FE shape functions: the total inertia and its centre are kept, on a node all
of it goes there). It adds to <code>J_node</code> and so to the drag alpha J_i: the core's
<code>ds_chain_add_point_inertias</code>. An inertia 0 leaves its entry unused (an empty slot of the FMU); a
negative inertia or, for a used entry, a depth off the string stops with an assert.</p>
<p><code>N</code> is a parameter of its own (checked against sum(nElements)) because some tools
(rumoca 0.10.2) cannot size arrays from the elements of an Integer parameter array.</p>
<p>Defaults: the paper's Table 1 string (2000 m of 5 in drill pipe, 150 m of 9 in collars) with
its mesh of 64 + 32 elements and xi = 0.03 (alpha = 0.070416 1/s, beta = 0.00132142 s, Table 6,
with omega_i = 2 pi 0.19188 Hz).</p>
</html>"));
end FEString;
