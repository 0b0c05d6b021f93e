within DrillStringDynamics.FMUs;
model DrillString "FE drill string with signal interface: inputs rotary_speed, wob; outputs bit_speed, bit_torque, surface_torque, virtual sensors, well loads"
  parameter Integer n_sections(min=1, max=8) = 2 "Number of sections, top to bit (DrillString.fmu: 1 .. 8 section slots)";
  parameter Records.Section section[n_sections](length={2000, 150}, outer_diameter={0.1270, 0.2286},
    inner_diameter={0.1086, 0.0762}, contact_diameter={0, 0}, density={7850, 7850}, shear_modulus={7.96e10, 7.96e10},
    elements={64, 32}) "Sections from the top (the FMU's section slots 1 .. n_sections)";
  parameter Integer n_nodes(min=2) = 97 "Number of FE nodes, = 1 + sum(section.elements) (as the FMI 3.0 structural parameter)";
  parameter Records.PointInertia point_inertia[4] "Point inertias (the FMU's 4 point-inertia slots; inertia 0: slot unused)";
  parameter Records.Well well "The well: hole (mud, casing shoe, wall friction) and parametric profile";
  parameter Integer n_stations(min=0, max=200) = 0 "Number of survey stations (0: the path is the profile of well), as the FMI 3.0 structural parameter";
  parameter Records.Survey survey(n_stations=n_stations) "Survey stations of the path (with n_stations > 0): survey.md, survey.inclination, survey.azimuth";
  parameter Boolean wall_contact = n_stations > 0 or well.hold_inclination > 0 "true: set-valued wall contact at the interior nodes (default: with survey stations, or when the profile leaves the vertical; a vertical well has no normal force)";
  parameter Units.Force contact_wob = 40000 "Weight on bit the soft-string normal forces are computed with (the FMU uses the wob input of each step)";
  parameter Integer n_sensors(min=2) = 16 "Number of virtual sensors (DrillString.fmu: 16)";
  parameter Real mu_static(unit="1", min=0) = 0.8 "Static friction coefficient mu_s of the bit-rock contact [1]";
  parameter Real mu_kinetic(unit="1", min=0) = 0.5 "Kinetic (Coulomb) friction coefficient mu_c, 0 < mu_c <= mu_s [1]";
  parameter Units.DecayCoefficient gamma(min=0) = 0.9 "Decay coefficient gamma: s/rad (friction_speed = 0) or s/m (friction_speed = 1)";
  parameter Units.Length bit_radius = 0.1555 "Bit radius R_b";
  parameter Integer friction_speed(min=0, max=1) = 0 "Speed the decay uses: 0 = bit angular speed (paper Eq. 2), 1 = slip rate R_b |omega_b|";
  parameter Boolean damping_from_ratio = true "true: Rayleigh coefficients from xi, omega_i, omega_j (Eq. 6); false: rayleigh_alpha, rayleigh_beta";
  parameter Real xi(unit="1") = 0.03 "Damping ratio xi at omega_i and omega_j [1]";
  parameter Units.AngularVelocity omega_i = 2*Constants.pi*0.19188 "First angular frequency of the Rayleigh fit";
  parameter Units.AngularVelocity omega_j = 44.2 "Second angular frequency of the Rayleigh fit";
  parameter Units.DampingCoefficientMass rayleigh_alpha = 0.070416 "Mass-proportional Rayleigh coefficient (used when damping_from_ratio = false)";
  parameter Units.DampingCoefficientStiffness rayleigh_beta = 0.00132142 "Stiffness-proportional Rayleigh coefficient (used when damping_from_ratio = false)";
  parameter Units.AngularVelocity w_crit = 2000 "Inverse time constant [1/s] with which the top node follows the rotary_speed input";
  final parameter Integer N = n_nodes - 1 "Number of elements";
  final parameter Integer eSensor[n_sensors] = {min(N, max({if string.md_node[i] <= sensor[k].depth then i else 1 for i in 1:N + 1})) for k in 1:n_sensors} "Element each sensor lies in (the one below a node it lies on)";
  final parameter Real wSensor[n_sensors](each unit="1") = {(sensor[k].depth - string.md_node[eSensor[k]])/(string.md_node[eSensor[k] + 1] - string.md_node[eSensor[k]]) for k in 1:n_sensors} "Position of each sensor in its element, 0 (top node) .. 1 (bottom node) [1]";
  final parameter Units.Length mdSurveyEnd = if n_stations > 0 then survey.md[n_stations] else sum(section.length) "Measured depth of the last survey station (without a survey: the string's length)";
  final parameter Units.Length mdSurveyNode[N + 1] = {min(string.md_node[i], mdSurveyEnd) for i in 1:N + 1} "Node depths within the survey (a node past the last station, within 1e-12 of the length, taken on it, as the core)";
  final parameter Units.Angle incAziSurvey[N + 1, 2] = if n_stations > 1 then Functions.surveyInclinationAzimuth(mdSurveyNode, survey.md, survey.inclination, survey.azimuth) else zeros(N + 1, 2) "Inclination and azimuth at the nodes from the survey (n_stations >= 2; zeros otherwise)";
  final parameter Units.Force W_axial = sum({string.W_e[e]*cos((string.inc[e] + string.inc[e + 1])/2) for e in 1:N}) "Axial component of the string's buoyed weight (the hook load at zero WOB)";
  Interfaces.RealInput rotary_speed(unit="rad/s") "Rotary table (top) angular speed, prescribed [rad/s]";
  Interfaces.RealInput wob(unit="N") "Weight on bit [N], >= 0";
  Interfaces.RealOutput bit_speed(unit="rad/s") "Angular speed of the bit [rad/s]";
  Interfaces.RealOutput bit_torque(unit="N.m") "Torque on bit (> 0 resists forward rotation) [N.m]";
  Interfaces.RealOutput surface_torque(unit="N.m") "Torque the string applies to the top drive (> 0 in normal drilling); connect to TopDrive.load_torque [N.m]";
  Interfaces.RealOutput twist(unit="rad") "Twist of the string: top angle minus bit angle [rad]";
  Interfaces.RealOutput hook_load(unit="N") "Static hook load (rotating string, no axial friction): the tension at the top at the wob input [N]";
  Interfaces.RealOutput contact_torque(unit="N.m") "Total wall contact torque (> 0 resists forward rotation) [N.m]";
  output Integer bit_mode "Bit mode: -1 backward slip, 0 stuck, 1 forward slip";
  output Integer stuck_contact_nodes "Number of stuck wall-contact nodes";
  Interfaces.SensorOutput sensor[n_sensors](depth={2150*(k - 1)/(n_sensors - 1) for k in 1:n_sensors}) "Virtual sensors: speed and torque at measured depths (default: evenly from the top to 2150 m)";
  Sources.Speed rotaryTable(exact=false, w_crit=w_crit) "Top node driven at the rotary_speed input (first-order follower, the input's derivative is not needed)";
  DrillStrings.FEString string(nSections=n_sections, L=section.length, D=section.outer_diameter,
    d=section.inner_diameter, rho=section.density, G=section.shear_modulus,
    D_contact={if section[s].contact_diameter > 0 then section[s].contact_diameter else section[s].outer_diameter for s in 1:n_sections},
    nElements=section.elements, N=N, nPoints=4, pointDepth=point_inertia.depth, pointInertia=point_inertia.inertia,
    xi=xi, omega_i=omega_i, omega_j=omega_j,
    alpha=if damping_from_ratio then xi*2*omega_i*omega_j/(omega_i + omega_j) else rayleigh_alpha,
    beta=if damping_from_ratio then xi*2/(omega_i + omega_j) else rayleigh_beta,
    enableContact=wall_contact, inc={if n_stations > 0 then incAziSurvey[i, 1] else Functions.profileInclination(string.md_node[i], well) for i in 1:N + 1},
    azi={if n_stations > 0 then incAziSurvey[i, 2] else well.azimuth for i in 1:N + 1}, rho_mud=well.mud_density, wob=contact_wob, shoeDepth=well.shoe_depth,
    mu_sCased=well.mu_static_cased, mu_kCased=well.mu_kinetic_cased, mu_sOpen=well.mu_static_open,
    mu_kOpen=well.mu_kinetic_open) "FE drill string (lumped mass) in the well";
  Components.BitRockFriction bitRock(mu_s=mu_static, mu_c=mu_kinetic, gamma=gamma, R_b=bit_radius,
    frictionSpeed=if friction_speed == 1 then Units.FrictionSpeed.SlipRate else Units.FrictionSpeed.Angular) "Bit-rock friction";
equation
  assert(n_nodes == 1 + sum(section.elements), "DrillString: n_nodes must equal 1 + sum(section.elements)");
  if n_stations > 0 then
    assert(n_stations >= 2, "DrillString: n_stations = " + String(n_stations) + ": at least two survey stations are needed (0: the profile of well)");
    assert(survey.md[1] == 0, "DrillString: survey.md[1] = " + String(survey.md[1]) + " m: the first station must be at the string's top (md 0)");
    assert(survey.md[n_stations] >= sum(section.length)*(1 - 1e-12), "DrillString: survey.md[" + String(n_stations) + "] = "
      + String(survey.md[n_stations]) + " m: the well path is shorter than the string (" + String(sum(section.length)) + " m)");
  end if;
  for k in 1:n_sensors loop
    assert(sensor[k].depth >= 0 and sensor[k].depth <= string.md_node[N + 1], "DrillString: a sensor depth must lie on the string");
    sensor[k].speed = (1 - wSensor[k])*(if eSensor[k] == 1 then string.top.w else string.node[max(eSensor[k] - 1, 1)].w)
      + wSensor[k]*string.node[eSensor[k]].w;
    sensor[k].torque = string.k_e[eSensor[k]]*((if eSensor[k] == 1 then string.top.phi else string.node[max(eSensor[k] - 1, 1)].phi)
      - string.node[eSensor[k]].phi);
  end for;
  connect(rotary_speed, rotaryTable.w_ref);
  connect(rotaryTable.flange, string.flange_top);
  connect(string.flange_bit, bitRock.flange);
  connect(wob, bitRock.wob);
  bit_speed = string.w_bit;
  bit_torque = bitRock.tau;
  surface_torque = string.tau_surface;
  twist = string.twist;
  bit_mode = bitRock.mode;
  hook_load = W_axial - wob;
  contact_torque = string.tau_contact;
  stuck_contact_nodes = string.nStuck;
  annotation (experiment(StartTime=0, StopTime=110, Interval=0.01),
    Documentation(info="<html>
<p>Signal-interface wrapper of <a href=\"modelica://DrillStringDynamics.DrillStrings.FEString\">FEString</a>
with the variable names and units of the project's <code>DrillString.fmu</code> (FMI 2.0 names):
the sections <code>section[k].length</code>, <code>.outer_diameter</code>, <code>.inner_diameter</code>,
<code>.contact_diameter</code>, <code>.density</code>, <code>.shear_modulus</code>,
<code>.elements</code> (<a href=\"modelica://DrillStringDynamics.Records.Section\">Records.Section</a>,
an array of <code>n_sections</code>: the FMU's used slots), the point inertias
<code>point_inertia[k].depth</code>, <code>.inertia</code> (k = 1..4,
<a href=\"modelica://DrillStringDynamics.Records.PointInertia\">Records.PointInertia</a>; inertia 0: slot unused), the well <code>well.mud_density</code>,
<code>well.shoe_depth</code>, <code>well.mu_static_cased</code>, ..., <code>well.kickoff_depth</code>,
... (<a href=\"modelica://DrillStringDynamics.Records.Well\">Records.Well</a>), the survey stations
<code>n_stations</code>, <code>survey.md</code>, <code>survey.inclination</code>,
<code>survey.azimuth</code> (<a href=\"modelica://DrillStringDynamics.Records.Survey\">Records.Survey</a>,
the FMI 3.0 names), the virtual sensors
<code>sensor[k].depth</code> with the outputs <code>sensor[k].speed</code> and
<code>sensor[k].torque</code>, and the outputs <code>hook_load</code>, <code>contact_torque</code> and
<code>stuck_contact_nodes</code>. <code>n_nodes</code> = 1 + sum(section.elements) is given as in
the FMI 3.0 FMU (a tool may not size arrays from an Integer array).</p>
<p>The well path: with <code>n_stations</code> = 0 (the default) the profile of <code>well</code>
(<a href=\"modelica://DrillStringDynamics.Functions.profileInclination\">profileInclination</a>, in the
plane of <code>well.azimuth</code>); with <code>n_stations</code> &gt; 0 the survey stations, the
inclination and azimuth at the nodes by minimum curvature between them
(<a href=\"modelica://DrillStringDynamics.Functions.surveyInclinationAzimuth\">surveyInclinationAzimuth</a>),
as the FMU does: the first station at md 0, the last at or below the string's length (within 1e-12;
a node past it is taken on it), else an assert stops the model, as the FMU refuses the survey.</p>
<p>The top node follows <code>rotary_speed</code> through a first-order lag of time constant
1/w_crit (0.5 ms by default, the internal step of the Python core) so that the exported FMU needs no
derivative of its input.</p>
<p>Differences from the FMU: the wall contact is built with survey stations or when the profile leaves
the vertical (<code>wall_contact</code>; in a vertical well the FMU's contact torque is 0 too, and a
vertical stretch of a survey has no normal force), and its
soft-string normal forces are computed once, with the parameter <code>contact_wob</code>, where the
FMU uses each step's <code>wob</code> input (the hook load follows the input in both).</p>
</html>"));
end DrillString;
