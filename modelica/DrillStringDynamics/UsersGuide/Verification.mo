within DrillStringDynamics.UsersGuide;
class Verification "What was verified, with which tool"
  annotation (DocumentationClass=true, Documentation(info="<html>
<p>The project's tests (<code>tests/test_modelica*.py</code>) check the library with the Modelica
compiler <b>rumoca 0.10.2</b> (Python API):</p>
<ul>
<li>every class parses and validates without diagnostics; every non-partial model is structurally
    balanced; the .mo files are ASCII, without tabs or trailing blanks;</li>
<li>Examples.LumpedFig6 against the Python RK45/Karnopp reference: bit-speed peak, stick-slip period
    and stuck fraction within 2 % (measured: agreement to better than 0.2 %);</li>
<li>Examples.FEString733 (64 + 32 elements and 16 + 8 elements) against the Python core's run of
    the same lumped-mass discretisation: peak and period within 2 %;</li>
<li>Validation.FEModes: the first natural frequency from the simulated free vibration, and the ten
    lowest natural frequencies of the nodal inertias and element stiffnesses of the model, against
    the Python core's modal analysis;</li>
<li>Examples.TopDriveString: the quill speed settles on the set-point;</li>
<li>the top-drive controllers: Functions.topDriveGains (through Components.TopDrive and FMUs.TopDrive)
    equals the core's gains of every controller to 1e-12; FMUs.TopDrive with SoftTorque and Z-Torque
    (with and without the encoder filter) against a 5 kN.m load and Examples.TopDriveControllers
    (16 + 8 elements, 40 s; the paper's 64 + 32 mesh, 110 s, slow test) against the core's monolithic
    run with the same controller: speeds within 2 % of the set-point, torques within 2 % of their range
    (measured: at most 0.1 % for the speeds, 0.8 % for the torques), the bit's stick/slip mode the same at every 80 Hz sample; both controllers
    cure the stick-slip of the Fig. 6 case;</li>
<li>multi-section strings: FEString with the 4 km well's three sections has the Python core's nodal
    inertias and element stiffnesses (1e-12) and modes (1e-9); Validation.VerticalWell4kmReference
    against the core's run of the same discretisation (peak, period, stuck fraction within 2 %,
    measured 0.1 %);</li>
<li>wall contact: the soft-string normal forces against Johancsik's recursion (1e-12);
    Validation.InclinedHoleTorque (surface torque - torque on bit = sum mu_k r w_b sin(inc) L to
    1e-6, measured 2e-8); stuck contact nodes with zero speed and the holding torque inside the
    static cone; Examples.DeviatedWell (nodes stick and slip with the bit);</li>
<li>a J-well with a casing shoe part-way down (FMUs.DrillString, 16 + 8 elements, both friction pairs
    acting): the per-element friction pair, the profile's inclinations, the contact nodes' static and
    kinetic torque bounds and the hook load equal the core's to 1e-12; the virtual sensors agree with
    the core's within 2 %; a 110 s stick-slip run against the core's: bit-speed peak, period, stuck
    fraction and the mean surface torque, contact torque and stuck contact node count within 2 %;</li>
<li>survey stations: surveyInclinationAzimuth at 90 depths of a survey with every case of the core's
    interpolation (a vertical stretch whose azimuth changes, a straight hold, a dogleg below 1e-9 rad,
    azimuths outside -pi .. pi, past horizontal) equals the core's ds_well_min_curvature to 1e-12 rad;
    Examples.SurveyedWell (16 + 8): the inclination and azimuth at the nodes, the normal forces, the
    contact nodes' torque bounds and the hook load equal the core's to 1e-12, and a 15 s stick-slip run
    against the core's in the same survey: bit speed, surface torque and mean contact torque within
    2 % (the core's run with the turn left out differs by more); impossible surveys stop with an
    assert;</li>
<li>point inertias: FEString's nodal inertias and damping diagonal with one on a node and one between
    nodes equal the core's chain (ds_chain_add_point_inertias) to 1e-12; FMUs.DrillString (16 + 8) with a
    heavy point inertia near the bit against the core's stepper with the same one over 15 s of stick-slip:
    bit speed and surface torque within 2 % (without the point inertia the core's run differs by more);</li>
<li>the FMU wrappers: variable names, units and defaults (DrillString's section slots, point-inertia
    slots, well parameters and sensors as in the project's parameter schema), and their runs against the
    examples and the core.</li>
<li>plug compatibility: connectors defined as in the MSL connect to the flanges and signal inputs.</li>
</ul>
<p>OpenModelica and Dymola were not available where the library was written; the library is standard
Modelica 3.x and uses no tool-specific annotations.</p>
</html>"));
end Verification;
