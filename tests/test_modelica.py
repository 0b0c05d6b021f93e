"""The Modelica library (modelica/DrillStringDynamics) checked with the rumoca compiler and held to
the Python core.

* every .mo file parses and validates without diagnostics; every non-partial model/block compiles
  and is structurally balanced; every Real variable and parameter has a description and a unit;
* Examples.LumpedFig6 against the standalone RK45/Karnopp reference (Fig. 6 case): bit-speed peak,
  stick-slip period and stuck fraction within 2 %;
* Examples.FEString733 (16 + 8 and the paper's 64 + 32 elements) against the core's run of the same
  lumped-mass discretisation: peak and period within 2 %;
* natural frequencies of the model's own nodal inertias and element stiffnesses against the core's
  modal analysis; the first one also from the simulated free vibration (Validation.FEModes);
* Examples.TopDriveString: the quill speed settles on the set-point, as the core's run does;
* the top-drive controllers: Functions.topDriveGains against the core's gains of every controller (1e-12);
  FMUs.TopDrive with soft_torque and z_torque, and Examples.TopDriveControllers (16 + 8, 40 s; 64 + 32, 110 s,
  slow), against the core's stepper with the same controller (2 % of the set-point / of the torque range);
* FMU wrappers: names and units of the project's FMUs; their runs against the examples and the core;
* Validation models: their online figures agree with the stored references, and the stored
  references with a live run of the core;
* multi-section strings: FEString's section arrays (the 4 km well) against the core's mesh, modes
  and run (Examples.VerticalWell4km);
* wall contact: soft-string normal forces against Johancsik's recursion; the straight inclined hole's
  torque split (Validation.InclinedHoleTorque); stuck contact nodes; Examples.DeviatedWell (slow);
* a J-well with a casing shoe part-way down (both friction pairs) through FMUs.DrillString against the
  core's stepper with the same Well: per-element friction, inclinations, node torque bounds, hook load
  (1e-12), virtual sensors (2 %), and a 110 s stick-slip run (slow, 2 %); an S profile's inclinations;
* point inertias: FEString's nodal inertias and damping diagonal against the core's chain (1e-12), its asserts on
  impossible values, and FMUs.DrillString's point-inertia slots in a 15 s stick-slip run against the core's stepper
  (2 %, and the run without the point inertia differs by more);
* survey stations: Functions.surveyInclinationAzimuth against the core's minimum curvature (1e-12 rad);
  Examples.SurveyedWell (a 3-D survey through south) through FMUs.DrillString against the core: the path at the
  nodes, normal forces, torque bounds and hook load (1e-12), a 15 s stick-slip run (2 %); impossible surveys stop;
* FMUs.DrillString's section slots, point-inertia slots, well.* parameters, survey parameters and sensor depths
  against the parameter schema.
  ``modelica_contact_run(ContactCase(...))`` is the Modelica side of a core-vs-Modelica comparison.

The comparisons' runs and figures are helpers of this module (``fe_example``, ``core_fe_run``, ``modal_frequencies``,
``controllers_differences``, ``shoe_well_run_figures``, ``run_differences``, ``surveyed_well_run_figures``, ...),
which benchmarks/modelica_compare.py also runs to write the figures the docs quote to docs/results/modelica.md.

rumoca's Python API has no time-varying ``inputs=`` yet, so models with top-level inputs are driven
by a small harness model (``Session.loads``) that binds the inputs.
"""

from __future__ import annotations

import math
import re
import subprocess
import sys
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

rumoca = pytest.importorskip("rumoca")

from drillstring.analysis.protocol import bit_metrics  # noqa: E402

ROOT = Path(__file__).resolve().parents[1] / "modelica"
LIB = ROOT / "DrillStringDynamics"
PACKAGE = str(LIB / "package.mo")
RTOL = 0.02          # the 2 %
RATE = 80.0          # [Hz] the paper's sampling rate, used for the protocol statistics

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_modelica_lint import ALL_CLASSES, MO_FILES  # noqa: E402


# ----------------------------------------------------------------------------- helpers
@lru_cache(maxsize=None)
def compiled(model: str):
    # one Session per model: a second load() in a Session whose roots are given as a relative path
    # reports the library's classes as duplicates (see docs/modelica.md), so no shared roots here
    return rumoca.Session().load(PACKAGE, model=model)


def harness(body: str, name: str = "Harness"):
    session = rumoca.Session(roots=[str(ROOT)])
    return session.loads(f"model {name}\n{body}\nend {name};\n", model=name)


def simulate(model, t_end: float, dt: float = 1.0 / RATE):
    r = model.simulate(t=(0.0, t_end), dt=dt, config=rumoca.SimConfig(max_wall_seconds=600))
    assert r.termination in (None, "completed", "finished"), r.termination
    return r


def uniform(result, name: str, t_end: float, rate: float = RATE, hold: bool = False):
    """A result channel on the uniform grid k/rate: linear interpolation, or sample-and-hold of the
    value after the last event at or before the grid time (``hold``, for discrete modes)."""
    t = np.asarray(result.time, float)
    y = np.asarray(result[name], float)
    tg = np.arange(int(round(t_end * rate)) + 1) / rate
    if hold:
        idx = np.searchsorted(t, tg + 1e-9, side="right") - 1
        return tg, y[np.clip(idx, 0, y.size - 1)]
    return tg, np.interp(tg, t, y)


def metrics(result, speed: str, mode: str, t_end: float = 110.0):
    tg, w = uniform(result, speed, t_end)
    _, m = uniform(result, mode, t_end, hold=True)
    return bit_metrics(tg, w, np.rint(m).astype(int))


def rel(a, b):
    return abs(a - b) / abs(b)


def final(result, name):
    return float(np.asarray(result[name])[-1])


# ----------------------------------------------------------------------------- reference runs (Python)
@lru_cache(maxsize=None)
def lumped_reference():
    from drillstring.model.friction import BitRockFriction
    from drillstring.model.geometry import paper_string
    from drillstring.model.lumped import LumpedParameters
    from drillstring.model.profiles import Ramp
    from drillstring.integrate.reference import simulate_lumped_reference

    return simulate_lumped_reference(LumpedParameters.from_geometry(paper_string()), BitRockFriction(),
                                     Ramp(7.33), 40000.0, 110.0)


@lru_cache(maxsize=None)
def core_fe_run(n_pipe: int, n_collar: int, friction_speed: str = "slip_rate", ramp: float = 10.0):
    from drillstring.model.damping import Rayleigh
    from drillstring.model.fe import fe_system
    from drillstring.model.friction import BitRockFriction
    from drillstring.model.geometry import paper_string
    from drillstring.model.profiles import Ramp, constant
    from drillstring.integrate.simulate import run_profile
    from drillstring.integrate.stepper import Stepper

    system = fe_system(paper_string(n_pipe, n_collar), Rayleigh.from_ratio(0.03), mass="lumped")
    return run_profile(Stepper(system, BitRockFriction(friction_speed=friction_speed)), Ramp(7.33, ramp),
                       constant(40000.0), 110.0)


# ----------------------------------------------------------------------------- static checks
@pytest.mark.parametrize("path", MO_FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_file_validates_without_diagnostics(path):
    diags = rumoca.validate(str(path))
    assert diags == [], [(d.level, d.message, d.line) for d in diags]


def test_validate_reports_errors():
    """validate is not a no-op: a syntax error gives a diagnostic."""
    assert rumoca.validate_source("model A Real x equation der(x) = 1; end A;", model="A")


NON_PARTIAL = [c[0] for c in ALL_CLASSES if c[1] in ("model", "block") and not c[2]]
PARTIAL = [c[0] for c in ALL_CLASSES if c[2]]
# Real variables whose unit is deliberately open: generic signal blocks, and the decay law's gamma
# and speed, whose unit depends on frictionSpeed (s/rad or s/m; rad/s or m/s)
UNITLESS_OK = re.compile(r"(^|\.)(k|y|height|offset|gamma|v)$")
UNITLESS_BLOCKS = ("Sources.Constant", "Sources.Ramp")


def test_class_inventory():
    kinds = {c[0].split(".")[1] for c in ALL_CLASSES}
    for pkg in ("UsersGuide", "Interfaces", "Components", "DrillStrings", "FMUs", "Examples", "Validation"):
        assert pkg in kinds
    assert "DrillStringDynamics.Interfaces.PartialFriction" in PARTIAL
    assert len(NON_PARTIAL) >= 20


# large by default (64 + 32 elements): the flat-model inventory (to_dict) of these is checked on a
# small mesh of the same class, which has the same declarations
SMALL_MESH = {
    "DrillStringDynamics.DrillStrings.FEString": "nElements={2, 1}, N=3",
    "DrillStringDynamics.Examples.FEString733": "nPipe=2, nCollar=1",
    "DrillStringDynamics.Validation.FEString733Reference": "nPipe=2, nCollar=1",
    "DrillStringDynamics.FMUs.DrillString": "section(elements={2, 1}), n_nodes=4",
    "DrillStringDynamics.Examples.TopDriveControllers": "nPipe=2, nCollar=1",
}


@pytest.mark.parametrize("name", NON_PARTIAL)
def test_model_compiles_and_is_balanced(name):
    """Compiling to the DAE already rejects an unbalanced model (rumoca raises 'unbalanced model:
    n equations, m unknowns'); structure() then matches equations to unknowns (BLT). The matching
    costs about 20 s for the 64 + 32 element string, so for the models that default to that mesh
    it runs on a small mesh of the same class (the DAE of the default mesh is still built)."""
    model = compiled(name)
    assert model.summary().startswith(name)
    if name in SMALL_MESH:
        model = harness(f"  extends {name}({SMALL_MESH[name]});", name="Small")
    st = model.structure()
    assert st.is_balanced, (st.n_equations, st.n_unknowns)
    assert st.n_equations == st.n_unknowns > 0
    if any(f".{p}." in name for p in ("Examples", "Validation", "FMUs")):
        # complete systems: every equation matched to an unknown (a component on its own, e.g. a
        # spring with two free flanges, is balanced but singular, as in any Modelica tool)
        assert st.is_matched


@pytest.mark.parametrize("name", NON_PARTIAL)
def test_every_variable_has_description_and_unit(name):
    if name in SMALL_MESH:
        model = harness(f"  extends {name}({SMALL_MESH[name]});", name="Small")
        assert model.structure().is_balanced
    else:
        model = compiled(name)
    flat = model.to_dict("flat")
    types = flat["variable_type_names"]
    missing_desc, missing_unit = [], []
    for vname, info in flat["variables"].items():
        if not info.get("description"):
            missing_desc.append(vname)
        if types.get(vname) == "Real" and not info.get("unit") and not UNITLESS_OK.search(vname) \
                and not name.endswith(UNITLESS_BLOCKS):
            missing_unit.append(vname)
    assert len(flat["variables"]) > 0
    assert not missing_desc, f"variables without description: {missing_desc[:10]}"
    assert not missing_unit, f"Real variables without unit: {missing_unit[:10]}"


def test_partial_friction_modes():
    flat = compiled("DrillStringDynamics.Components.BitRockFriction").to_dict("flat")
    consts = {k: v["binding"]["Literal"]["value"]["Integer"] for k, v in flat["variables"].items()
              if k in ("Backward", "Stuck", "Forward")}
    assert consts == {"Backward": -1, "Stuck": 0, "Forward": 1}


# ----------------------------------------------------------------------------- FMU interfaces
FMU_INTERFACES = {
    "DrillStringDynamics.FMUs.DrillString": (
        {"rotary_speed": "rad/s", "wob": "N"},
        {"bit_speed": "rad/s", "bit_torque": "N.m", "surface_torque": "N.m", "twist": "rad"}),
    "DrillStringDynamics.FMUs.DrillStringLumped": (
        {"rotary_speed": "rad/s", "wob": "N"},
        {"bit_speed": "rad/s", "bit_torque": "N.m", "surface_torque": "N.m", "twist": "rad"}),
    "DrillStringDynamics.FMUs.TopDrive": (
        {"speed_setpoint": "rad/s", "load_torque": "N.m"},
        {"rotary_speed": "rad/s", "motor_torque": "N.m", "setpoint_error": "rad/s"}),
}


# DrillString's Real outputs beyond the shared ones: the well's loads and the 16 virtual sensors (its
# Integer output stuck_contact_nodes, like bit_mode, is not among rumoca's Real outputs)
WRAPPER_EXTRA = {"DrillStringDynamics.FMUs.DrillString": {
    "hook_load": "N", "contact_torque": "N.m",
    **{f"sensor[{k}].{f}": u for k in range(1, 17) for f, u in (("speed", "rad/s"), ("torque", "N.m"))}}}


@pytest.mark.parametrize("name", sorted(FMU_INTERFACES))
def test_fmu_wrapper_interface(name):
    model = compiled(name)
    ins, outs = FMU_INTERFACES[name]
    outs = {**outs, **WRAPPER_EXTRA.get(name, {})}
    assert sorted(model.inputs.names) == sorted(ins)
    for v in model.inputs:
        assert v.unit == ins[v.name]
    real_outs = {v.name: v.unit for v in model.outputs}
    for k, unit in outs.items():
        assert real_outs.get(k) == unit, (k, real_outs.get(k))
    extra = set(real_outs) - set(outs) - {"bit_mode"}
    assert not extra, extra


def test_fe_fmu_wrapper_parameters_match_schema():
    """FMUs.DrillString has the DrillString FMU's section slots (section[k].<field>, k <= n_sections),
    sensor depths, point-inertia slots and well.* parameters under the schema's names, with the schema's units
    and defaults; the point-inertia slots also with the schema's descriptions (the slot's number left out)."""
    from drillstring.model.parameters import POINT_INERTIAS, SCHEMA, SENSORS

    slots = ("well.", "section[1].", "section[2].", "sensor[", "point_inertia[")
    names = [p for p in SCHEMA if p.name.startswith(slots)
             and p.name != "well.survey"]   # the FMI 2.0 survey text: the wrapper takes the FMI 3.0 arrays (below)
    assert len(names) == 13 + 2 * 7 + SENSORS + 2 * POINT_INERTIAS
    flat = compiled("DrillStringDynamics.FMUs.DrillString").to_dict("flat")["variables"]
    for p in names:
        if p.name.startswith("point_inertia["):
            k = p.name[len("point_inertia["):p.name.index("]")]
            text = p.description.replace(f"point inertia {k}", "the point inertia")
            assert flat[p.name]["description"] == text[0].upper() + text[1:], (p.name, flat[p.name]["description"])
    lines = [f"  Real v{i}(unit=\"{p.unit}\") = fmu.{p.name} \"{p.name}\";" for i, p in enumerate(names)]
    body = ("  DrillStringDynamics.FMUs.DrillString fmu(section(elements={2, 1}), n_nodes=4);\n" + "\n".join(lines)
            + "\nequation\n  fmu.rotary_speed = 0;\n  fmu.wob = 0;")
    r = simulate(harness(body, name="Schema"), 0.02, dt=0.01)
    for i, p in enumerate(names):
        assert p.name in flat, p.name
        assert flat[p.name].get("unit", "1") == p.unit or p.unit == "1", (p.name, flat[p.name].get("unit"), p.unit)
        default = p.default if not p.name.endswith(".elements") else {"section[1]": 2, "section[2]": 1}[p.name[:10]]
        assert final(r, f"v{i}") == pytest.approx(default, rel=1e-15, abs=0), p.name


def test_fe_fmu_wrapper_survey_matches_schema():
    """FMUs.DrillString takes the survey under the FMI 3.0 DrillString FMU's names: the structural parameter n_stations
    (the schema's default 0, the profile, and range 0 .. 200) and the arrays survey.md, survey.inclination,
    survey.azimuth of n_stations entries with the schema's units."""
    from drillstring.model.parameters import SURVEY_ARRAYS, parameter

    literal = lambda v: v["Literal"]["value"]["Integer"]  # noqa: E731
    n = parameter("structure.n_stations")
    flat = compiled("DrillStringDynamics.FMUs.DrillString").to_dict("flat")["variables"]
    assert n.fmu == "n_stations" and literal(flat["n_stations"]["start"]) == n.default == 0
    assert (literal(flat["n_stations"]["min"]), literal(flat["n_stations"]["max"])) == n.fmu_range
    body = "  extends DrillStringDynamics.FMUs.DrillString(section(elements={2, 1}), n_nodes=4, n_stations=3);"
    flat = harness(body, name="Stations").to_dict("flat")["variables"]
    for p in SURVEY_ARRAYS:
        assert flat[p.fmu]["unit"] == p.unit and flat[p.fmu]["dims"] == [3], (p.fmu, flat[p.fmu]["unit"])


def test_fmu_wrapper_names_match_pythonfmu_sources():
    """The Modelica wrappers use the variable names the pythonfmu slaves declare."""
    pkg = Path(__file__).resolve().parents[1] / "fmu_src" / "drillstring"
    # the slaves and their plumbing declare the outputs; the parameter schema declares inputs and parameters
    sources = [*sorted((pkg / "fmi").glob("*.py")), *sorted((pkg / "fmi" / "models").glob("*/*.py")),
               pkg / "model" / "parameters.py"]
    text = "".join(p.read_text(encoding="utf-8") for p in sources)
    for ins, outs in FMU_INTERFACES.values():
        for n in [*ins, *outs]:
            assert re.search(rf"\"{n}\"", text), n


# ----------------------------------------------------------------------------- lumped Fig. 6
@lru_cache(maxsize=None)
def lumped_example():
    return simulate(compiled("DrillStringDynamics.Examples.LumpedFig6"), 110.0)


def test_lumped_fig6_matches_python_reference():
    ref = lumped_reference()
    mr = bit_metrics(ref.time, ref.data["bit_speed"], ref.data["bit_mode"])
    mm = metrics(lumped_example(), "string.bit.w", "bitRock.mode")
    assert mr["stick_slip"] and mm["stick_slip"]
    for key in ("bit_speed_peak", "stick_slip_period", "stuck_fraction"):
        assert rel(mm[key], mr[key]) <= RTOL, (key, mm[key], mr[key])
    assert mm["stick_events"] == mr["stick_events"]


def test_lumped_fig6_matches_core_stepper():
    """The same case on the core's fixed-step stepper (lumped ChainSystem, h = 0.5 ms)."""
    from drillstring.model.friction import BitRockFriction
    from drillstring.model.geometry import paper_string
    from drillstring.model.lumped import LumpedParameters
    from drillstring.model.profiles import Ramp, constant
    from drillstring.integrate.simulate import run_profile
    from drillstring.integrate.stepper import Stepper

    system = LumpedParameters.from_geometry(paper_string()).system()
    run = run_profile(Stepper(system, BitRockFriction()), Ramp(7.33), constant(40000.0), 110.0)
    mc = bit_metrics(run.time, run.data["bit_speed"], run.data["bit_mode"])
    mm = metrics(lumped_example(), "string.bit.w", "bitRock.mode")
    for key in ("bit_speed_peak", "stick_slip_period", "stuck_fraction"):
        assert rel(mm[key], mc[key]) <= RTOL, (key, mm[key], mc[key])


def test_lumped_fig6_true_stick_state():
    """While the bit is stuck its speed is zero (to the event tolerance) and the torque on bit is
    within the static cone |T_b| <= T0; at break-away it reaches T0 = mu_s R_b W."""
    r = lumped_example()
    mode = np.rint(np.asarray(r["bitRock.mode"]))
    w = np.asarray(r["string.bit.w"])
    tau = np.asarray(r["bitRock.tau"])
    t0 = 0.8 * 0.1555 * 40000.0
    stuck = mode == 0
    assert stuck.mean() > 0.1
    assert np.max(np.abs(w[stuck])) < 1e-8
    assert np.max(np.abs(tau[stuck])) <= t0 * (1 + 1e-9)
    assert np.max(np.abs(tau[stuck])) > 0.99 * t0
    sliding = mode == 1
    assert np.all(w[sliding] >= -1e-8)


def test_lumped_table3_parameters():
    """The string derives Table 3 from the geometry (checked against the core's derivation)."""
    from drillstring.model.geometry import paper_string
    from drillstring.model.lumped import LumpedParameters

    lp = LumpedParameters.from_geometry(paper_string())
    body = ("  DrillStringDynamics.DrillStrings.LumpedFiveDOF s;\n"
            "  Real J_p = s.J_p; Real J_b = s.J_b; Real k_p = s.k_p; Real c_p = s.c_p; Real c_b = s.c_b;\n"
            "  DrillStringDynamics.Components.Fixed f;\nequation\n  connect(f.flange, s.flange_top);")
    r = simulate(harness(body), 0.1, dt=0.05)
    for key in ("J_p", "J_b", "k_p", "c_p", "c_b"):
        assert rel(final(r, key), getattr(lp, key)) < 1e-12, key


def test_stored_lumped_reference_series():
    """The stored reference series (Resources/Reference/LumpedFig6.csv) is a live reference run,
    and the Modelica bit speed follows it."""
    data = np.loadtxt(LIB / "Resources" / "Reference" / "LumpedFig6.csv", delimiter=",", skiprows=1)
    ref = lumped_reference()
    t = data[:, 0]
    assert np.max(np.abs(np.interp(t, ref.time, ref.data["bit_speed"]) - data[:, 1])) < 1e-6
    r = lumped_example()
    w = np.interp(t, np.asarray(r.time), np.asarray(r["string.bit.w"]))
    m = t >= 10.0
    rms = math.sqrt(np.mean((w[m] - data[m, 1]) ** 2))
    assert rms <= RTOL * np.max(data[:, 1]), rms


# ----------------------------------------------------------------------------- FE case 7.33 rad/s
def fe_example(n_pipe: int, n_collar: int):
    body = (f"  extends DrillStringDynamics.Examples.FEString733(nPipe={n_pipe}, nCollar={n_collar});")
    return simulate(harness(body, name=f"FE{n_pipe}x{n_collar}"), 110.0)


@pytest.mark.parametrize("mesh", [(16, 8), pytest.param((64, 32), marks=pytest.mark.slow)], ids=["16+8", "64+32"])
def test_fe_example_matches_core_same_discretisation(mesh):
    r = fe_example(*mesh)
    n = sum(mesh)
    mm = metrics(r, f"string.node[{n}].w", "bitRock.mode")
    run = core_fe_run(*mesh)
    mc = bit_metrics(run.time, run.data["bit_speed"], run.data["bit_mode"])
    assert mm["stick_slip"] and mc["stick_slip"]
    for key in ("bit_speed_peak", "stick_slip_period"):
        assert rel(mm[key], mc[key]) <= RTOL, (key, mm[key], mc[key])
    assert rel(mm["stuck_fraction"], mc["stuck_fraction"]) <= RTOL
    # the top node follows the 10 s ramp to 7.33 rad/s
    tg, wtop = uniform(r, "string.top.w", 110.0)
    assert abs(wtop[tg == 5.0][0] - 7.33 / 2) < 1e-6 and abs(wtop[-1] - 7.33) < 1e-6


def test_fe_angular_friction_ramp_ends_sliding_like_core():
    """With the decay on the angular speed (Eq. 2 as printed) the ramped FE string at 7.33 rad/s
    settles on steady sliding, in the Modelica model as in the core (the bistability of this case)."""
    body = ("  extends DrillStringDynamics.Examples.FEString733(nPipe=16, nCollar=8,\n"
            "    bitRock(frictionSpeed=DrillStringDynamics.Units.FrictionSpeed.Angular));")
    r = simulate(harness(body, name="FEAngular"), 110.0)
    mm = metrics(r, "string.node[24].w", "bitRock.mode")
    run = core_fe_run(16, 8, "angular", 10.0)
    mc = bit_metrics(run.time, run.data["bit_speed"], run.data["bit_mode"])
    assert not mm["stick_slip"] and not mc["stick_slip"]
    tg, w = uniform(r, "string.node[24].w", 110.0)
    wc = run.data["bit_speed"]
    steady = tg >= 70.0
    assert np.max(np.abs(w[steady] - wc[steady])) <= RTOL * 7.33


def test_fe_example_default_is_paper_mesh():
    text = (LIB / "Examples" / "FEString733.mo").read_text(encoding="ascii")
    assert re.search(r"Integer nPipe = 64", text) and re.search(r"Integer nCollar = 32", text)


# ----------------------------------------------------------------------------- natural frequencies
def model_matrices(n_pipe: int, n_collar: int):
    """Nodal inertias and element stiffnesses as the Modelica model computes them."""
    body = (f"  extends DrillStringDynamics.Validation.FEModes(nPipe={n_pipe}, nCollar={n_collar});")
    r = simulate(harness(body, name=f"Modes{n_pipe}x{n_collar}"), 0.02, dt=0.01)
    n = n_pipe + n_collar
    J = np.array([final(r, f"J_node[{i}]") for i in range(1, n + 2)])
    k = np.array([final(r, f"k_element[{i}]") for i in range(1, n + 1)])
    return J, k


def modal_frequencies(J, k, system, n_modes: int = 10):
    """The ``n_modes`` lowest angular frequencies of nodal inertias J and element stiffnesses k (top clamped, bit free),
    and the core's modal analysis of ``system`` (fe_frequencies)."""
    from scipy.linalg import eigh

    from drillstring.model.modal import fe_frequencies

    n = k.size
    K = np.zeros((n + 1, n + 1))
    for e in range(n):
        K[e:e + 2, e:e + 2] += k[e] * np.array([[1.0, -1.0], [-1.0, 1.0]])
    w_model = np.sqrt(eigh(K[1:, 1:], np.diag(J[1:]), eigvals_only=True)[:n_modes])  # top clamped
    return w_model, fe_frequencies(system, n_modes)


@pytest.mark.parametrize("mesh", [(16, 8), pytest.param((64, 32), marks=pytest.mark.slow)], ids=["16+8", "64+32"])
def test_natural_frequencies_match_core_modal_analysis(mesh):
    from drillstring.model.fe import fe_system
    from drillstring.model.geometry import paper_string

    J, k = model_matrices(*mesh)
    system = fe_system(paper_string(*mesh), None, mass="lumped")
    w_model, w_core = modal_frequencies(J, k, system)
    assert np.max(np.abs(w_model / w_core - 1.0)) < 1e-9
    assert np.allclose(J, system.m_diag, rtol=1e-12) and np.allclose(k, system.k_el, rtol=1e-12)


@lru_cache(maxsize=None)
def free_vibration():
    """Validation.FEModes (16 + 8, 40 s) and the core's first natural frequency of that mesh [Hz]."""
    from drillstring.model.fe import fe_system
    from drillstring.model.geometry import paper_string
    from drillstring.model.modal import fe_frequencies

    r = simulate(compiled("DrillStringDynamics.Validation.FEModes"), 40.0, dt=0.01)
    return r, fe_frequencies(fe_system(paper_string(16, 8), None, mass="lumped"), 1)[0] / (2 * math.pi)


def test_first_mode_from_free_vibration():
    r, f1_core = free_vibration()
    f1 = final(r, "f1")
    assert final(r, "crossings") >= 5
    assert rel(f1, f1_core) <= 1e-3, (f1, f1_core)
    assert final(r, "passed") == 1.0


# ----------------------------------------------------------------------------- top drive
def core_topdrive_string(n_pipe=16, n_collar=8):
    from drillstring.model.damping import Rayleigh
    from drillstring.model.fe import fe_system
    from drillstring.model.friction import BitRockFriction
    from drillstring.model.geometry import paper_string
    from drillstring.model.profiles import Ramp, constant
    from drillstring.integrate.simulate import run_profile
    from drillstring.integrate.stepper import Stepper
    from drillstring.model.topdrive import TopDriveParams

    system = fe_system(paper_string(n_pipe, n_collar), Rayleigh.from_ratio(0.03), mass="lumped")
    st = Stepper(system, BitRockFriction(), topdrive=TopDriveParams(mode="stiff"))
    return run_profile(st, Ramp(7.33, 10.0), constant(40000.0), 110.0)


@lru_cache(maxsize=None)
def topdrive_string():
    """Examples.TopDriveString (110 s) and the core's run of its case: (Modelica result, core Run)."""
    return simulate(compiled("DrillStringDynamics.Examples.TopDriveString"), 110.0), core_topdrive_string()


def test_topdrive_string_settles_on_setpoint():
    r, run = topdrive_string()
    tg, w = uniform(r, "topDrive.w", 110.0)
    _, w_ref = uniform(r, "topDrive.w_ref", 110.0)
    steady = tg >= 100.0
    assert abs(np.mean(w[steady]) - 7.33) <= 1e-3 * 7.33
    assert np.max(np.abs(w[steady] - w_ref[steady])) <= 2e-3 * 7.33
    wc = run.data["rotary_speed"][run.time >= 100.0]
    assert abs(np.mean(w[steady]) - np.mean(wc)) <= 1e-3 * 7.33
    # no stick-slip at the end (steady sliding, as in the core)
    _, mode = uniform(r, "bitRock.mode", 110.0, hold=True)
    assert np.all(mode[tg >= 70.0] == 1) and np.all(run.data["bit_mode"][run.time >= 70.0] == 1)


def topdrive_fmu_vs_core(modifiers: str, params):
    """FMUs.TopDrive(``modifiers``) from rest to 7.33 rad/s against a 5 kN.m load, 20 s, and the core's TopDrive
    stepper with ``params``: quill speed, motor torque, set-point error (Modelica) and quill speed, motor torque
    (core) on the 80 Hz grid."""
    from drillstring.integrate.stepper import Stepper
    from drillstring.model.topdrive import topdrive_system

    body = (f"  DrillStringDynamics.FMUs.TopDrive fmu({modifiers});\nequation\n"
            "  fmu.speed_setpoint = 7.33;\n  fmu.load_torque = 5000;")
    r = simulate(harness(body), 20.0, dt=0.0125)
    tg, w = uniform(r, "fmu.rotary_speed", 20.0)
    _, tm = uniform(r, "fmu.motor_torque", 20.0)
    _, err = uniform(r, "fmu.setpoint_error", 20.0)
    st = Stepper(topdrive_system(params), None, topdrive=params)
    wc, tmc = [st.rotary_speed], [st.motor_torque]
    for _ in range(tg.size - 1):
        st.advance(25, speed_setpoint=7.33, load_torque=5000.0)
        wc.append(st.rotary_speed)
        tmc.append(st.motor_torque)
    return w, tm, err, np.array(wc), np.array(tmc)


def topdrive_controller_fmu_vs_core(controller: str, encoder_lag: float):
    """topdrive_fmu_vs_core with the top drive's ``controller`` and encoder filter."""
    from drillstring.model.topdrive import CONTROLLERS, TopDriveParams

    return topdrive_fmu_vs_core(f"controller={CONTROLLERS.index(controller)}, encoder_lag={encoder_lag}",
                                TopDriveParams(controller=controller, encoder_lag=encoder_lag))


@pytest.mark.parametrize("lag", [0.01, 0.0], ids=["lag10ms", "nolag"])
def test_topdrive_fmu_limit_and_antiwindup_match_core(lag):
    """TopDrive wrapper from rest to 7.33 rad/s against a 5 kN.m load: the torque command saturates
    at the limit, the clamping anti-windup keeps the overshoot small, and the speed trace follows
    the core's top drive."""
    from drillstring.model.topdrive import TopDriveParams

    params = TopDriveParams(lag=lag)
    w, tm, err, wc, tmc = topdrive_fmu_vs_core(f"lag={lag}", params)
    assert np.max(tm) <= params.torque_limit * (1 + 1e-6)
    assert np.max(tm) >= params.torque_limit * (1 - 1e-3)          # the limit is reached
    assert np.max(np.abs(w - wc)) <= RTOL * 7.33
    assert rel(np.max(w), np.max(wc)) <= RTOL                      # same (small) overshoot
    assert np.max(w) < 7.33 * 1.05
    assert abs(w[-1] - 7.33) < 1e-4 and abs(err[-1]) < 1e-4 and rel(tm[-1], 5000.0) < 1e-4


@pytest.mark.parametrize("soft", [False, True], ids=["stiff", "soft"])
def test_topdrive_gains_match_core_tuning(soft):
    from drillstring.model.topdrive import TopDriveParams

    body = (f"  DrillStringDynamics.FMUs.TopDrive fmu(soft_mode={'true' if soft else 'false'});\n"
            "  Real kp = fmu.topDrive.kp \"gain in use\";\n  Real ki = fmu.topDrive.ki \"gain in use\";\n"
            "equation\n  fmu.speed_setpoint = 0;\n  fmu.load_torque = 0;")
    r = simulate(harness(body), 0.02, dt=0.01)
    gains = TopDriveParams(mode="soft" if soft else "stiff").gains()
    assert rel(final(r, "kp"), gains["kp"]) < 1e-9
    assert rel(final(r, "ki"), gains["ki"]) < 1e-9


CONTROLLER_ENUM = {"stiff": "Stiff", "soft_speed": "SoftSpeed", "soft_torque": "SoftTorque", "z_torque": "ZTorque"}


@pytest.mark.parametrize("controller", sorted(CONTROLLER_ENUM))
def test_topdrive_controller_gains_match_core(controller):
    """Functions.topDriveGains through FMUs.TopDrive (the FMU's Integer code) and through Components.TopDrive
    (Types.TopDriveController) against the core's ds_topdrive_controller: kp, ki and Z to 1e-12."""
    from drillstring.model.topdrive import CONTROLLERS, TopDriveParams

    enum = f"DrillStringDynamics.Types.TopDriveController.{CONTROLLER_ENUM[controller]}"
    body = (f"  DrillStringDynamics.FMUs.TopDrive fmu(controller={CONTROLLERS.index(controller)}, inertia=3100, "
            "stick_slip_frequency=0.1784);\n"
            f"  DrillStringDynamics.Components.TopDrive td(controller={enum}, J=3100, stickSlipFrequency=0.1784);\n"
            + "".join(f"  Real {k}{i} = {c}.{k} \"gain in use\";\n" for k in ("kp", "ki", "Z")
                      for i, c in ((1, "fmu.topDrive"), (2, "td")))
            + "equation\n  fmu.speed_setpoint = 0;\n  fmu.load_torque = 0;\n  td.w_ref = 0;")
    r = simulate(harness(body), 0.02, dt=0.01)
    gains = TopDriveParams(controller=controller, inertia=3100.0, stick_slip_frequency=0.1784).gains()
    for k, core_key in (("kp", "kp"), ("ki", "ki"), ("Z", "torque_feedback")):
        for i in (1, 2):
            assert final(r, f"{k}{i}") == pytest.approx(gains[core_key], rel=1e-12, abs=0), (k, i)
    assert (gains["torque_feedback"] > 0) == (controller == "z_torque")


def test_topdrive_fmu_wrapper_parameters_match_schema():
    """FMUs.TopDrive has the TopDrive FMU's parameters (all but the internal step h) under the schema's names,
    with its units and start values (kp, ki, pipe_impedance, torque_feedback: the FMU's derived starts)."""
    from drillstring.model.parameters import fmu_kind, fmu_parameters, fmu_start
    from drillstring.model.topdrive import TopDriveParams

    params = [p for p in fmu_parameters("TopDrive") if p.fmu != "h"]
    d = TopDriveParams()
    derived = {"kp": d.gains()["kp"], "ki": d.gains()["ki"], "pipe_impedance": d.pipe_impedance, "torque_feedback": 0.0}
    flat = compiled("DrillStringDynamics.FMUs.TopDrive").to_dict("flat")["variables"]
    lines = [f"  Real v{i} = {'if fmu.' + p.fmu + ' then 1 else 0' if fmu_kind(p) is bool else 'fmu.' + p.fmu} \"{p.fmu}\";"
             for i, p in enumerate(params)]
    body = ("  DrillStringDynamics.FMUs.TopDrive fmu;\n" + "\n".join(lines)
            + "\nequation\n  fmu.speed_setpoint = 0;\n  fmu.load_torque = 0;")
    r = simulate(harness(body, name="Schema"), 0.02, dt=0.01)
    for i, p in enumerate(params):
        assert p.fmu in flat, p.fmu
        if fmu_kind(p) is float:
            assert flat[p.fmu].get("unit", "1") == p.unit, (p.fmu, flat[p.fmu].get("unit"), p.unit)
        start = fmu_start(p) if fmu_start(p) is not None else derived[p.fmu]
        assert final(r, f"v{i}") == pytest.approx(float(start), rel=1e-15, abs=0), p.fmu


def test_topdrive_fmu_refuses_unknown_controller_code():
    """An Integer code outside 0..3 stops with the wrapper's assert naming the parameter and the value."""
    body = ("  DrillStringDynamics.FMUs.TopDrive fmu(controller=4);\nequation\n  fmu.speed_setpoint = 0;\n"
            "  fmu.load_torque = 0;")
    with pytest.raises(rumoca.SimulationError, match=r"controller = 4 must be 0 \(stiff\)"):
        harness(body).simulate(t=(0.0, 0.02), dt=0.01)


@pytest.mark.parametrize("controller", ["soft_torque", "z_torque"])
@pytest.mark.parametrize("encoder_lag", [0.0, 0.005], ids=["enc0", "enc5ms"])
def test_topdrive_fmu_controller_matches_core(controller, encoder_lag):
    """FMUs.TopDrive from rest to 7.33 rad/s against a 5 kN.m load with the controller's gains, the band-pass on
    the load torque (z_torque) and the encoder filter: speed and motor torque against the core's TopDrive stepper
    (the FMU's model) within the stiff test's 2 % of the set-point."""
    w, tm, _, wc, tmc = topdrive_controller_fmu_vs_core(controller, encoder_lag)
    assert np.max(np.abs(w - wc)) <= RTOL * 7.33
    assert np.max(np.abs(tm - tmc)) <= RTOL * np.max(np.abs(tmc))
    if controller == "z_torque":   # the quill yields to the load: below the set-point while the high-pass passes it
        assert w[-1] < 0.8 * 7.33 and wc[-1] < 0.8 * 7.33


def controllers_example(controller: str, n_pipe: int, n_collar: int, f1: float, t_end: float):
    body = ("  extends DrillStringDynamics.Examples.TopDriveControllers(controller="
            f"DrillStringDynamics.Types.TopDriveController.{CONTROLLER_ENUM[controller]}, nPipe={n_pipe}, "
            f"nCollar={n_collar}, firstMode={f1!r});")
    return simulate(harness(body, name="Controllers"), t_end)


def core_controllers_run(controller: str, n_pipe: int, n_collar: int, t_end: float):
    """The core's monolithic run of Examples.TopDriveControllers' case: the same lumped-mass FE string, the
    controller tuned as ``drillstring tune`` does with f_c = the first mode of that mesh."""
    from drillstring.cosim.master import run_monolithic
    from drillstring.model.damping import Rayleigh
    from drillstring.model.fe import fe_system
    from drillstring.model.friction import BitRockFriction
    from drillstring.model.geometry import paper_string
    from drillstring.model.profiles import Ramp, constant
    from drillstring.model.topdrive import TopDriveParams
    from drillstring.studies.tune import first_modes, tuned

    g = paper_string(n_pipe, n_collar)
    f1 = float(first_modes(g, "lumped")[0])
    td = tuned(TopDriveParams.for_string(g), controller, f1)
    run = run_monolithic(fe_system(g, Rayleigh.from_ratio(0.03), mass="lumped"),
                         BitRockFriction(friction_speed="slip_rate"), td, Ramp(7.33, 10.0), constant(40e3), t_end)
    return f1, run


CONTROLLERS_SERIES = (("topDrive.w", "rotary_speed", 7.33), ("string.w_bit", "bit_speed", 7.33),
                      ("string.tau_surface", "surface_torque", None), ("topDrive.tau_m", "motor_torque", None))


def controllers_differences(r, run, t_end: float):
    """Largest difference of each compared series (Modelica name, core name, scale: the set-point for the speeds,
    None: the core's largest value) from the core's, as {core name: (difference, scale)}, and the bit modes."""
    out = {}
    for name, core_name, scale in CONTROLLERS_SERIES:
        tg, y = uniform(r, name, t_end)
        yc = run.data[core_name]
        assert np.allclose(tg, run.time)
        out[core_name] = (float(np.max(np.abs(y - yc))), scale or float(np.max(np.abs(yc))))
    _, mode = uniform(r, "bitRock.mode", t_end, hold=True)
    return out, np.rint(mode).astype(int)


def compare_controllers_run(r, run, t_end: float):
    """Quill and bit speed within 2 % of the set-point, surface and motor torque within 2 % of their range,
    the bit's mode the same at (nearly) every 80 Hz sample; returns the bit modes."""
    diffs, mode = controllers_differences(r, run, t_end)
    for name, (diff, scale) in diffs.items():
        assert diff <= RTOL * scale, (name, diff, scale)
    assert np.mean(mode != run.data["bit_mode"]) <= RTOL
    return mode


@pytest.mark.parametrize("controller", ["soft_torque", "z_torque"])
def test_topdrive_controllers_example_matches_core(controller):
    """Examples.TopDriveControllers on the 16 + 8 mesh, 40 s (the start-up, z_torque's stuck wind-up and the
    break-away) against the core's monolithic stepper with the same controller."""
    t_end = 40.0
    f1, run = core_controllers_run(controller, 16, 8, t_end)
    mode = compare_controllers_run(controllers_example(controller, 16, 8, f1, t_end), run, t_end)
    tg = run.time
    assert np.all(mode[tg >= 35.0] == 1) and np.all(run.data["bit_mode"][tg >= 35.0] == 1)   # sliding at the end
    if controller == "z_torque":   # the bit stays stuck while the quill yields and the string winds up
        assert np.all(mode[(tg > 1.0) & (tg < 15.0)] == 0)


@pytest.mark.slow
@pytest.mark.parametrize("controller", ["soft_torque", "z_torque"])
def test_topdrive_controllers_cure_fig6_like_core(controller):
    """Examples.TopDriveControllers as it is (the paper's 64 + 32 mesh, 110 s): the controller cures the stick-slip
    of the stiff PI (no stuck sample over 70-110 s), as in the core's run, which the trace follows."""
    t_end = 110.0
    f1, run = core_controllers_run(controller, 64, 32, t_end)
    r = controllers_example(controller, 64, 32, f1, t_end)
    mode = compare_controllers_run(r, run, t_end)
    steady = run.time >= 70.0
    assert np.all(mode[steady] == 1) and np.all(run.data["bit_mode"][steady] == 1)


# ----------------------------------------------------------------------------- FMU wrappers run
def test_lumped_fmu_wrapper_reproduces_example():
    body = ("  DrillStringDynamics.FMUs.DrillStringLumped fmu;\nequation\n"
            "  fmu.rotary_speed = 7.33;\n  fmu.wob = 40000;")
    r = simulate(harness(body), 110.0)
    mf = metrics(r, "fmu.bit_speed", "fmu.bit_mode")
    me = metrics(lumped_example(), "string.bit.w", "bitRock.mode")
    for key in ("bit_speed_peak", "stick_slip_period", "stuck_fraction"):
        assert rel(mf[key], me[key]) < 1e-6, key
    # surface torque = k_p (phi_r - phi_1) > 0 while drilling; twist = top - bit angle
    ref = lumped_reference()
    _, ts = uniform(r, "fmu.surface_torque", 110.0)
    assert rel(np.mean(ts[880:]), np.mean(ref.data["surface_torque"][880:])) <= RTOL


@pytest.mark.slow
def test_fe_fmu_wrapper_against_core():
    """DrillString wrapper (64 + 32, input followed with a 0.5 ms lag) against the core's FE run
    with the speed applied at once (pythonfmu DrillString with lumped_mass = true)."""
    body = ("  DrillStringDynamics.FMUs.DrillString fmu(friction_speed=1);\nequation\n"
            "  fmu.rotary_speed = 7.33;\n  fmu.wob = 40000;")
    r = simulate(harness(body), 110.0)
    mf = metrics(r, "fmu.bit_speed", "fmu.bit_mode")
    run = core_fe_run(64, 32, "slip_rate", 0.0)
    mc = bit_metrics(run.time, run.data["bit_speed"], run.data["bit_mode"])
    for key in ("bit_speed_peak", "stick_slip_period"):
        assert rel(mf[key], mc[key]) <= RTOL, (key, mf[key], mc[key])


# ----------------------------------------------------------------------------- validation models
@pytest.mark.parametrize("name,t_end", [("LumpedFig6Reference", 110.0), ("FEModes", 40.0)])
def test_validation_model_passes(name, t_end):
    r = simulate(compiled(f"DrillStringDynamics.Validation.{name}"), t_end)
    assert final(r, "passed") == 1.0


@pytest.mark.slow
def test_validation_fe_reference_passes():
    r = simulate(compiled("DrillStringDynamics.Validation.FEString733Reference"), 110.0)
    assert final(r, "passed") == 1.0
    assert final(r, "stats.stickEvents") >= 5


def test_validation_statistics_agree_with_protocol():
    """The online (event) figures of StickSlipStatistics agree with the sampled protocol."""
    r = simulate(compiled("DrillStringDynamics.Validation.LumpedFig6Reference"), 110.0)
    mm = metrics(r, "string.bit.w", "bitRock.mode")
    assert rel(final(r, "stats.peak"), mm["bit_speed_peak"]) < 1e-3
    assert rel(final(r, "stats.period"), mm["stick_slip_period"]) < 1e-2
    assert rel(final(r, "stats.stuckFraction"), mm["stuck_fraction"]) < 1e-2
    assert final(r, "stats.stickEvents") == mm["stick_events"]


def test_stored_references_are_current():
    """The reference values stored in the Validation models agree with a live run of the core."""
    script = ROOT / "scripts" / "make_reference.py"
    out = subprocess.run([sys.executable, str(script), "--check"], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stdout + out.stderr
    assert out.stdout.count(" ok") == 10


# ----------------------------------------------------------------------------- multi-section strings
sys.path.insert(0, str(ROOT / "scripts"))
import make_reference  # noqa: E402


def fe_string_modifiers(geometry) -> str:
    """FEString's section-array modifiers for a core StringGeometry (sections top to bit)."""
    secs = geometry.sections

    def arr(values):
        return "{" + ", ".join(repr(float(v)) for v in values) + "}"

    return (f"nSections={len(secs)}, L={arr(s.length for s in secs)}, D={arr(s.outer_diameter for s in secs)}, "
            f"d={arr(s.inner_diameter for s in secs)}, rho={arr(s.density for s in secs)}, "
            f"G={arr(s.shear_modulus for s in secs)}, nElements={{{', '.join(str(s.elements) for s in secs)}}}, "
            f"N={geometry.n_elements}")


def fe_string_matrices(geometry):
    """Nodal inertias and element stiffnesses of FEString with the geometry's sections and mesh."""
    n = geometry.n_elements
    body = (f"  DrillStringDynamics.DrillStrings.FEString string({fe_string_modifiers(geometry)});\n"
            "  DrillStringDynamics.Components.Fixed clamp;\n"
            f"  DrillStringDynamics.Units.Inertia J[{n + 1}] = string.J_node \"nodal inertias\";\n"
            f"  DrillStringDynamics.Units.RotationalSpringConstant k[{n}] = string.k_e \"element stiffnesses\";\n"
            "equation\n  connect(clamp.flange, string.flange_top);")
    r = simulate(harness(body, name="Sections"), 0.02, dt=0.01)
    return (np.array([final(r, f"J[{i}]") for i in range(1, n + 2)]),
            np.array([final(r, f"k[{i}]") for i in range(1, n + 1)]))


def well_4km_matrices():
    """FEString's nodal inertias and element stiffnesses for the 4 km well's sections with the scenario's own mesh
    (122 + 36 + 4 elements), and the core's lumped-mass FE system of them."""
    from drillstring.model.fe import fe_system

    case, geometry = make_reference.well_4km_case((122, 36, 4))
    assert geometry.sections == case.geometry.sections      # the scenario's own mesh
    return (*fe_string_matrices(geometry), fe_system(geometry, None, mass="lumped"))


def test_fe_string_sections_match_core_mesh():
    """The 4 km well's three sections with the scenario's mesh (122 + 36 + 4 elements): FEString's
    nodal inertias and element stiffnesses are the core's lumped-mass FE system, and so are its modes."""
    J, k, system = well_4km_matrices()
    assert np.allclose(J, system.m_diag, rtol=1e-12, atol=0) and np.allclose(k, system.k_el, rtol=1e-12, atol=0)
    w_model, w_core = modal_frequencies(J, k, system)
    assert np.max(np.abs(w_model / w_core - 1.0)) < 1e-9


@lru_cache(maxsize=None)
def well_4km_validation():
    return simulate(compiled("DrillStringDynamics.Validation.VerticalWell4kmReference"), 110.0)


def test_vertical_well_4km_matches_core():
    """Examples.VerticalWell4km (three sections, 30 + 9 + 2 elements) against the core's run of the
    same discretisation: bit-speed peak, period and stuck fraction within 2 %; its Validation model
    (stored core figures, checked live by make_reference.py) passes."""
    r = well_4km_validation()
    mm = metrics(r, "string.w_bit", "bitRock.mode")
    run = make_reference.well_4km_run()
    mc = bit_metrics(run.time, run.data["bit_speed"], run.data["bit_mode"])
    assert mm["stick_slip"] and mc["stick_slip"]
    for key in ("bit_speed_peak", "stick_slip_period", "stuck_fraction"):
        assert rel(mm[key], mc[key]) <= RTOL, (key, mm[key], mc[key])
    assert final(r, "passed") == 1.0


def test_fe_string_element_count_must_match_sections():
    """N is given with nElements (rumoca cannot size arrays from an Integer array): a mismatch is refused."""
    body = ("  DrillStringDynamics.DrillStrings.FEString s(nElements={{2, 1}}, N={n});\n"
            "  DrillStringDynamics.Components.Fixed f;\nequation\n  connect(f.flange, s.flange_top);")
    with pytest.raises(rumoca.SimulationError, match="N must equal sum\\(nElements\\)"):
        simulate(harness(body.format(n=2), name="Short"), 0.02, dt=0.01)
    with pytest.raises(rumoca.RumocaError, match="out of bounds"):
        harness(body.format(n=4), name="Long")


# ----------------------------------------------------------------------------- point inertias
# two point inertias on the paper's string (16 + 8 elements): one on node 16 (the pipe-collar joint at 2000 m), one
# between nodes 21 and 22 (2100 m); (depth [m], inertia [kg.m2]), top first
POINTS = ((2000.0, 100.0), (2100.0, 400.0))
# the run: a heavy point inertia 10 m above the bit (in the FMU's slot 2, slots 1, 3 and 4 unused)
HEAVY_POINT = ((2140.0, 400.0),)
POINT_RUN_T_END = 15.0   # [s] the top ramped to 7.33 rad/s over 2 s: the first slip, stick and break-away


def point_chain(points, n_pipe: int = 16, n_collar: int = 8):
    """The core's chain of the paper's string (lumped mass, xi = 0.03) with ``points`` (ds_chain_add_point_inertias)."""
    from drillstring.model.damping import Rayleigh
    from drillstring.model.fe import fe_system
    from drillstring.model.geometry import PointInertia, paper_string

    g = paper_string(n_pipe, n_collar)
    system = fe_system(g, Rayleigh.from_ratio(0.03), mass="lumped")
    return system.with_point_inertias([PointInertia(d, j) for d, j in points], g.length) if points else system


def point_string_matrices(points):
    """FEString's nodal inertias and damping diagonal (alpha J_i + beta (k_(i) + k_(i+1))) with ``points``."""
    n, arr = 24, lambda v: "{" + ", ".join(repr(float(x)) for x in v) + "}"  # noqa: E731
    body = (f"  DrillStringDynamics.DrillStrings.FEString string(nElements={{16, 8}}, N={n}, nPoints={len(points)},\n"
            f"    pointDepth={arr(d for d, _ in points)}, pointInertia={arr(j for _, j in points)});\n"
            "  DrillStringDynamics.Components.Fixed clamp;\n"
            f"  DrillStringDynamics.Units.Inertia J[{n + 1}] = string.J_node \"nodal inertias\";\n"
            "  DrillStringDynamics.Units.RotationalDampingConstant dTop = string.topDrag.d \"node 0 drag\";\n"
            f"  DrillStringDynamics.Units.RotationalDampingConstant dNode[{n}] = string.drag.d \"node drags\";\n"
            f"  DrillStringDynamics.Units.RotationalDampingConstant dElement[{n}] = string.element.d \"dampers\";\n"
            "equation\n  connect(clamp.flange, string.flange_top);")
    r = simulate(harness(body, name="Points"), 0.02, dt=0.01)
    get = lambda name, m: np.array([final(r, f"{name}[{i}]") for i in range(1, m + 1)])  # noqa: E731
    d_el = get("dElement", n)
    c_diag = np.array([final(r, "dTop"), *get("dNode", n)]) + np.r_[d_el, 0.0] + np.r_[0.0, d_el]
    return get("J", n + 1), c_diag


def test_fe_string_point_inertias_match_core_chain():
    """FEString's nodal inertias and damping diagonal with a point inertia on a node and one between nodes are the
    core's chain (ds_chain_add_point_inertias: weights 1 - w, w on the element's nodes, alpha J on the damping) to
    1e-12; the one on node 16 goes there whole, the other splits 2/3 : 1/3 (5.33 of the 18.75 m collar elements)."""
    J, c_diag = point_string_matrices(POINTS)
    core = point_chain(POINTS)
    assert np.allclose(J, core.m_diag, rtol=1e-12, atol=0) and np.allclose(c_diag, core.c_diag, rtol=1e-12, atol=0)
    added = J - point_chain(()).m_diag
    w = (2100.0 - 2000.0 - 5 * 150.0 / 8) / (150.0 / 8)
    assert added[16] == pytest.approx(100.0, rel=1e-12) and np.count_nonzero(np.abs(added) > 1e-9) == 3
    assert added[21] == pytest.approx((1 - w) * 400.0, rel=1e-12) and added[22] == pytest.approx(w * 400.0, rel=1e-12)


@pytest.mark.parametrize("depth,inertia,message", [
    (100.0, -1.0, r"pointInertia\[1\] = -1 must be >= 0"),
    (2150.5, 10.0, r"pointDepth\[1\] = 2150.5 must lie on the string: 0 <= depth <= 2150 m"),
    (-1.0, 10.0, r"pointDepth\[1\] = -1 must lie on the string")], ids=["negative-inertia", "below-bit", "above-top"])
def test_fe_string_refuses_impossible_point_inertia(depth, inertia, message):
    body = (f"  DrillStringDynamics.DrillStrings.FEString s(nElements={{2, 1}}, N=3, nPoints=1, "
            f"pointDepth={{{depth!r}}}, pointInertia={{{inertia!r}}});\n"
            "  DrillStringDynamics.Components.Fixed f;\nequation\n  connect(f.flange, s.flange_top);")
    with pytest.raises(rumoca.SimulationError, match=message):
        simulate(harness(body, name="BadPoint"), 0.02, dt=0.01)


def point_inertia_core_run(points, t_end: float = POINT_RUN_T_END):
    """The core's stepper on the chain with ``points``: top ramped to 7.33 rad/s over 2 s, 40 kN, slip-rate friction."""
    from drillstring.integrate.simulate import run_profile
    from drillstring.integrate.stepper import Stepper
    from drillstring.model.friction import BitRockFriction
    from drillstring.model.profiles import Ramp, constant

    return run_profile(Stepper(point_chain(points), BitRockFriction(friction_speed="slip_rate")), Ramp(7.33, 2.0),
                       constant(40000.0), t_end)


def point_inertia_model_run(points, t_end: float = POINT_RUN_T_END):
    """FMUs.DrillString (16 + 8) with ``points`` in its point-inertia slots 2.. (slot 1 unused), the core run's case."""
    slots = [(0.0, 0.0), *points, *[(0.0, 0.0)] * (3 - len(points))]
    arr = lambda v: "{" + ", ".join(repr(float(x)) for x in v) + "}"  # noqa: E731
    body = ("  DrillStringDynamics.FMUs.DrillString fmu(section(elements={16, 8}), n_nodes=25, friction_speed=1,\n"
            f"    point_inertia(depth={arr(d for d, _ in slots)}, inertia={arr(j for _, j in slots)}));\n"
            "equation\n  fmu.rotary_speed = 7.33*min(time/2, 1);\n  fmu.wob = 40000;")
    return simulate(harness(body, name="PointRun"), t_end)


POINT_RUN_SERIES = ("bit_speed", "surface_torque")   # the compared series (their scales: see run_differences)


def model_series(r, t_end: float = POINT_RUN_T_END, prefix: str = "fmu", keys=POINT_RUN_SERIES) -> dict:
    """The compared series ``keys`` of an FMUs.DrillString result (instance ``prefix``) on the 80 Hz grid of the
    core's run."""
    return {k: uniform(r, f"{prefix}.{k}", t_end)[1] for k in keys}


def run_differences(series: dict, run, keys=POINT_RUN_SERIES) -> dict:
    """Largest difference of each compared series from the core ``run``'s over its scale: the set-point 7.33 rad/s
    for the bit speed, the run's largest value for a torque."""
    scale = {k: 7.33 if k == "bit_speed" else float(np.max(np.abs(run.data[k]))) for k in keys}
    return {k: float(np.max(np.abs(series[k] - run.data[k]))) / scale[k] for k in keys}


def test_point_inertia_run_matches_core():
    """FMUs.DrillString with a heavy point inertia 10 m above the bit (400 kg.m2, in slot 2) against the core's
    stepper with the same point inertia: bit speed within 2 % of the set-point and surface torque within 2 % of its
    largest value over 15 s (first slip, stick and break-away); the core's run without it differs by more."""
    run = point_inertia_core_run(HEAVY_POINT)
    r = point_inertia_model_run(HEAVY_POINT)
    for key, diff in run_differences(model_series(r), run).items():
        assert diff <= RTOL, (key, diff)
    without = run_differences(point_inertia_core_run(()).data, run)
    assert min(without.values()) > RTOL, without
    assert np.any(run.data["bit_mode"] == 0) and np.any(uniform(r, "fmu.bit_mode", POINT_RUN_T_END, hold=True)[1] == 0)


# ----------------------------------------------------------------------------- wall contact
def johancsik(weight, inc, azi, wob):
    """Soft-string normal force per element from the bit up (independent of the Modelica function)."""
    fn, ft = np.zeros(weight.size), -wob
    for e in range(weight.size - 1, -1, -1):
        im = 0.5 * (inc[e] + inc[e + 1])
        fn[e] = math.hypot(ft * (azi[e] - azi[e + 1]) * math.sin(im), ft * (inc[e] - inc[e + 1]) + weight[e] * math.sin(im))
        ft += weight[e] * math.cos(im)
    return fn


def test_soft_string_normal_forces():
    """FEString's normal forces on a curved 3-D path (build, hold, turn) with WOB: each element's is
    Johancsik's, and the nodal shares keep the string's total force and torque limit."""
    from drillstring.model.geometry import paper_string

    n = 24
    md = np.array([0.0, *np.cumsum(paper_string(16, 8).sections[0].length / 16 * np.ones(16)),
                   *(2000.0 + np.cumsum(150.0 / 8 * np.ones(8)))])
    inc = np.clip((md - 300.0) * math.radians(3.0) / 30.0, 0.0, math.radians(50.0))
    azi = np.clip((md - 1200.0) * math.radians(2.0) / 30.0, 0.0, math.radians(40.0))
    arr = lambda v: "{" + ", ".join(repr(float(x)) for x in v) + "}"  # noqa: E731
    body = (f"  DrillStringDynamics.DrillStrings.FEString s(nElements={{16, 8}}, N={n}, enableContact=true,\n"
            f"    D_contact={{0.1683, 0.2286}}, inc={arr(inc)}, azi={arr(azi)}, wob=40000);\n"
            "  DrillStringDynamics.Components.Fixed f;\n"
            f"  DrillStringDynamics.Units.Force W[{n}] = s.W_e \"weights\";\n"
            f"  DrillStringDynamics.Units.Force Fn[{n}] = s.Fn_e \"element forces\";\n"
            f"  DrillStringDynamics.Units.Force fn[{n - 1}] = s.fn_node \"node forces\";\n"
            f"  DrillStringDynamics.Units.Torque rfn[{n - 1}] = s.rFn_node \"node r N\";\n"
            "equation\n  connect(f.flange, s.flange_top);")
    r = simulate(harness(body, name="SoftString"), 0.02, dt=0.01)
    get = lambda name, m: np.array([final(r, f"{name}[{i}]") for i in range(1, m + 1)])  # noqa: E731
    W, Fn, fn, rfn = get("W", n), get("Fn", n), get("fn", n - 1), get("rfn", n - 1)
    geo = paper_string(16, 8).sections
    for e in range(n):
        s = geo[0] if e < 16 else geo[1]
        w = s.density * 9.80665 * math.pi / 4 * (s.outer_diameter ** 2 - s.inner_diameter ** 2) \
            * s.element_length * (1 - 1200.0 / s.density)
        assert rel(W[e], w) < 1e-12
    assert np.allclose(Fn, johancsik(W, inc, azi, 40000.0), rtol=1e-12, atol=0)
    assert np.all(Fn[:2] == 0.0) and np.all(Fn[3:] > 0.0)       # vertical to 300 m
    r_e = np.where(np.arange(n) < 16, 0.1683 / 2, 0.2286 / 2)
    assert rel(fn.sum(), Fn.sum()) < 1e-12 and rel(rfn.sum(), (r_e * Fn).sum()) < 1e-12
    assert rel(fn[5], (Fn[5] + Fn[6]) / 2) < 1e-12                # an interior node: half of each element


def test_vertical_string_has_no_contact_components():
    """Without enableContact (the default) the string has no contact component: the vertical string
    of the existing examples is the same model as before, with a zero contact torque output."""
    names = compiled("DrillStringDynamics.Examples.FEString733").to_dict("flat")["variables"]
    assert "string.tau_contact" in names and "string.nStuck" in names
    assert not any(".contact[" in n or ".tau_node[" in n for n in names)


@dataclass(frozen=True)
class ContactCase:
    """A Modelica wall-contact run: Validation.InclinedHoleTorque (the paper's string, wall contact at
    every interior node, Coulomb bit mu = 0.5, stiffness-proportional damping) with these values.
    ``inc``/``azi`` (per node 0..N, rad) replace the straight hole of ``inclination_deg``."""

    inclination_deg: float = 30.0
    rotary_speed: float = 7.33
    t_end: float = 60.0
    n_pipe: int = 16
    n_collar: int = 8
    inc: tuple | None = None
    azi: tuple | None = None


@lru_cache(maxsize=None)
def modelica_contact_run(case: ContactCase) -> dict:
    """The Modelica result of a contact case: time series of the torques (surface, bit, total
    contact), the stuck-node count, the bit speed and, per contact node (rows 1..N-1), speed, mode,
    torque and break-away torque; the closed-form straight-hole contact torque ``contact_ref``."""
    n = case.n_pipe + case.n_collar
    mods = [f"inclination={math.radians(case.inclination_deg)!r}", f"rotarySpeed={case.rotary_speed!r}",
            f"nPipe={case.n_pipe}", f"nCollar={case.n_collar}"]
    over = [f"{k}={{{', '.join(repr(float(x)) for x in v)}}}" for k, v in (("inc", case.inc), ("azi", case.azi))
            if v is not None]
    if over:
        mods.append(f"string({', '.join(over)})")
    body = (f"  extends DrillStringDynamics.Validation.InclinedHoleTorque({', '.join(mods)});\n"
            "  DrillStringDynamics.Units.Torque contactRef = contactTorque_ref \"exported parameter\";")
    r = simulate(harness(body, name="Contact"), case.t_end, dt=0.05)
    col = lambda name: np.asarray(r[name], float)  # noqa: E731
    nodes = lambda v: np.array([col(f"string.contact[{i}].{v}") for i in range(1, n)])  # noqa: E731
    return {"time": col("time") if "time" in r.names else np.asarray(r.time, float),
            "surface_torque": col("string.tau_surface"), "bit_torque": col("bitRock.tau"),
            "contact_torque": col("string.tau_contact"), "n_stuck": col("string.nStuck"),
            "bit_speed": col("string.w_bit"), "bit_mode": col("bitRock.mode"),
            "node_speed": nodes("w"), "node_mode": nodes("mode"), "node_torque": nodes("tau"),
            "node_tau0": nodes("tau0"), "contact_ref": final(r, "contactRef"), "passed": final(r, "passed")}


def straight_hole_contact_torque(inclination_deg: float, mu_k: float = 0.3, rho_mud: float = 1200.0) -> float:
    """sum over the paper's sections of mu_k r w_b sin(inc) L, w_b the buoyed weight per metre."""
    from drillstring.model.geometry import paper_string

    return sum(mu_k * s.outer_diameter / 2 * s.density * 9.80665 * math.pi / 4
               * (s.outer_diameter ** 2 - s.inner_diameter ** 2) * (1 - rho_mud / s.density)
               * math.sin(math.radians(inclination_deg)) * s.length for s in paper_string().sections)


def test_inclined_hole_torque_split():
    """Straight hole at 30 deg in steady rotation: surface torque - torque on bit = sum mu_k r w_b
    sin(inc) dL to 1e-6 (the residual is the decaying transient, measured 4e-8 after 60 s); every
    contact node slides and the total contact torque equals the closed form to rounding."""
    res = modelica_contact_run(ContactCase())
    ref = straight_hole_contact_torque(30.0)
    assert rel(res["contact_ref"], ref) < 1e-12
    split = res["surface_torque"][-1] - res["bit_torque"][-1]
    assert abs(split - ref) <= 1e-6 * ref, (split, ref)
    assert rel(res["contact_torque"][-1], ref) < 1e-12
    assert res["n_stuck"][-1] == 0 and np.all(res["node_mode"][:, -1] == 1)
    assert abs(res["bit_speed"][-1] - 7.33) < 1e-6
    assert res["passed"] == 1.0


def test_contact_nodes_stick_at_low_speed():
    """Top at 0.2 rad/s: the wall holds the lower string while the upper nodes break away. Stuck
    nodes have zero speed and a holding torque inside the static cone |tau| <= mu_s r N; sliding
    nodes carry mu_k r N."""
    res = modelica_contact_run(ContactCase(rotary_speed=0.2, t_end=20.0))
    mode, w, tau, tau0 = res["node_mode"], res["node_speed"], res["node_torque"], res["node_tau0"]
    stuck = mode == 0
    assert 0 < res["n_stuck"][-1] < mode.shape[0]
    assert np.max(np.abs(w[stuck])) <= 1e-9
    assert np.all(np.abs(tau[stuck]) <= tau0[stuck] * (1 + 1e-9))
    assert np.max(np.abs(tau[stuck]) / tau0[stuck]) > 0.999          # the cone is reached before break-away
    assert np.all(mode[:3, -1] == 1)                                  # the top nodes broke away
    never_moved = np.all(stuck, axis=1)
    assert never_moved[-1] and np.all(w[never_moved] == 0.0)         # the node next to the bit, exactly 0
    assert np.all(res["bit_mode"] == 0) and np.all(res["bit_speed"] == 0.0)
    sliding = mode == 1
    assert np.all(np.abs(np.abs(tau[sliding]) - 0.3 / 0.35 * tau0[sliding]) <= 1e-9 * tau0[sliding])


@lru_cache(maxsize=None)
def deviated_well():
    """Examples.DeviatedWell's 60 s run."""
    return simulate(compiled("DrillStringDynamics.Examples.DeviatedWell"), 60.0)


@pytest.mark.slow
def test_deviated_well_example():
    """Examples.DeviatedWell (J-well to 60 deg, 32 + 8 elements, contact at 39 nodes): the bit sticks
    and slips and contact nodes stick with it (zero speed, torque inside the static cone); while
    every node slides the contact torque is sum(mu_k r N); the vertical top has no normal force."""
    r = deviated_well()
    col = lambda name: np.asarray(r[name], float)  # noqa: E731
    mode = np.array([col(f"string.contact[{i}].mode") for i in range(1, 40)])
    w = np.array([col(f"string.contact[{i}].w") for i in range(1, 40)])
    tau = np.array([col(f"string.contact[{i}].tau") for i in range(1, 40)])
    tau0 = np.array([col(f"string.contact[{i}].tau0") for i in range(1, 40)])
    assert np.all(tau0[:7] == 0.0) and np.all(tau0[7:] > 0.0)                  # nodes 1-7 above the kick-off at 500 m
    bit_mode, bit_speed = col("bitRock.mode"), col("string.w_bit")
    assert np.any((bit_mode[1:] == 0) & (bit_mode[:-1] == 1)) and bit_speed.max() > 1.5 * 7.33   # stick-slip
    restuck = [i for i in range(39) if np.any((mode[i, 1:] == 0) & (mode[i, :-1] != 0))]
    assert len(restuck) >= 5
    stuck = mode == 0
    assert np.max(np.abs(w[stuck & (tau0 > 0)])) <= 1e-9
    assert np.all(np.abs(tau[stuck]) <= tau0[stuck] * (1 + 1e-9))
    sliding = np.all(mode == 1, axis=0)
    assert sliding.any()
    kinetic = 0.3 / 0.35 * tau0.sum(axis=0)
    assert np.max(np.abs(col("string.tau_contact")[sliding] - kinetic[sliding])) <= 1e-9 * kinetic.max()


# A deviated well with a casing shoe part-way down (both friction pairs act): the paper's string (16 + 8
# elements, 6 5/8 in tool joints on the pipe) in a J-well (kick-off 500 m, 3 deg/30 m to 60 deg, azimuth
# 40 deg), shoe at 1000 m (elements 1-8 cased, 9-24 open; node 8 carries one of each), FMUs.DrillString
# against the core's stepper with the same Well.
SHOE_WELL = dict(kickoff_depth=500.0, hold_inclination=math.radians(60.0), azimuth=math.radians(40.0))
SHOE_DEPTH = 1000.0


def shoe_well_geometry():
    from dataclasses import replace

    from drillstring.model.geometry import paper_string

    g = paper_string(16, 8)
    return replace(g, sections=(replace(g.sections[0], contact_diameter=0.1683), g.sections[1]))


@lru_cache(maxsize=None)
def well_core(well, t_end: float, ramp: float = 10.0):
    """(the core's stepper after a run to t_end, its Run, its WellContact) of shoe_well_geometry() in ``well`` (a
    drillstring.model.well.Well): lumped mass, xi = 0.03, slip-rate friction, top ramped to 7.33 rad/s over ``ramp``
    seconds, 40 kN."""
    from drillstring.integrate.simulate import run_profile
    from drillstring.integrate.stepper import Stepper
    from drillstring.model.damping import Rayleigh
    from drillstring.model.fe import fe_system
    from drillstring.model.friction import BitRockFriction
    from drillstring.model.profiles import Ramp, constant

    geometry = shoe_well_geometry()
    contact = well.contact(geometry)
    system = fe_system(geometry, Rayleigh.from_ratio(0.03), mass="lumped")
    st = Stepper(system, BitRockFriction(friction_speed="slip_rate"), contact=contact)
    return st, run_profile(st, Ramp(7.33, ramp), constant(40000.0), t_end), contact


def shoe_well_core(t_end: float):
    """well_core of the shoe-well case."""
    from drillstring.model.well import Hole, Profile, Well

    return well_core(Well(Profile(**SHOE_WELL), Hole(shoe_depth=SHOE_DEPTH)), t_end)


@lru_cache(maxsize=None)
def shoe_well_model():
    well = ", ".join(f"{k}={v!r}" for k, v in SHOE_WELL.items())
    body = (f"  DrillStringDynamics.FMUs.DrillString fmu(section(elements={{16, 8}}, contact_diameter={{0.1683, 0}}),\n"
            f"    n_nodes=25, friction_speed=1, well({well}, shoe_depth={SHOE_DEPTH!r}), contact_wob=40000);\n"
            "  DrillStringDynamics.Units.Torque tau0[23] = fmu.string.tau0_node \"static torque bounds\";\n"
            "  DrillStringDynamics.Units.Torque tauK[23] = fmu.string.tauK_node \"kinetic torque bounds\";\n"
            "  DrillStringDynamics.Units.Angle inc[25] = fmu.string.inc \"inclination at the nodes\";\n"
            "  Real mu_s[24](each unit=\"1\") = fmu.string.mu_s_e \"static wall friction per element\";\n"
            "equation\n  fmu.rotary_speed = 7.33*min(time/10, 1);\n  fmu.wob = 40000;")
    return harness(body, name="ShoeWell")


def sensor_differences(r, st) -> dict:
    """The 16 virtual sensors of FMUs.DrillString at the end of ``r`` against the core stepper's ds_sensor at the
    same depths: {field: (largest difference, the core's largest magnitude)} for speed and torque."""
    from drillstring.model.parameters import parameter

    # the wrapper's default sensor depths are the FMU's (checked in test_fe_fmu_wrapper_parameters_match_schema)
    core = np.array([st.sensor(parameter(f"sensor[{k}].depth").default) for k in range(1, 17)])
    out = {}
    for j, field in enumerate(("speed", "torque")):
        mo = np.array([final(r, f"fmu.sensor[{k}].{field}") for k in range(1, 17)])
        out[field] = (float(np.max(np.abs(mo - core[:, j]))), float(np.max(np.abs(core[:, j]))))
    return out


def test_shoe_well_contact_matches_core():
    """The cased/open pair per element by its mid depth, the profile's inclinations, the contact nodes'
    static and kinetic torque bounds and the hook load are the core's to 1e-12; after 3 s of the ramp the
    16 virtual sensors (speed, torque) agree with the core's ds_sensor within 2 % of their largest value."""
    st, _, contact = shoe_well_core(3.0)
    r = simulate(shoe_well_model(), 3.0, dt=0.05)
    get = lambda name, m: np.array([final(r, f"{name}[{i}]") for i in range(1, m + 1)])  # noqa: E731
    assert np.array_equal(get("mu_s", 24), contact.mu_static)
    assert set(contact.mu_static) == {0.25, 0.35} and contact.mu_static[7] == 0.25 and contact.mu_static[8] == 0.35
    assert np.allclose(get("inc", 25), contact.inclination, rtol=0, atol=1e-12)
    ts, tk = st.contact_node_bounds()
    assert np.all(ts[1:4] == 0) and np.all(ts[5:-1] > 0)                 # vertical to the kick-off at 500 m
    assert np.allclose(get("tau0", 23), ts[1:-1], rtol=1e-12, atol=0)
    assert np.allclose(get("tauK", 23), tk[1:-1], rtol=1e-12, atol=0)
    assert rel(final(r, "fmu.hook_load"), st.hook_load) < 1e-12
    for field, (diff, scale) in sensor_differences(r, st).items():
        assert diff <= RTOL * scale, (field, diff, scale)


def test_s_profile_inclination_matches_core():
    """An S profile (kick-off 300 m, 2 deg/30 m to 50 deg, drop from 1400 m at 1.5 deg/30 m to 20 deg):
    Functions.profileInclination at the wrapper's nodes is the core's profile stations interpolated by
    minimum curvature, to 1e-12 rad."""
    from drillstring.model.well import Profile, Well

    prof = dict(kickoff_depth=300.0, build_rate=math.radians(2.0) / 30.0, hold_inclination=math.radians(50.0),
                drop_depth=1400.0, drop_rate=math.radians(1.5) / 30.0, final_inclination=math.radians(20.0))
    inc_core = Well(Profile(**prof)).contact(shoe_well_geometry()).inclination
    assert inc_core[-1] == pytest.approx(prof["final_inclination"])          # the drop ends above the bit
    assert inc_core.max() == pytest.approx(prof["hold_inclination"])
    well = ", ".join(f"{k}={v!r}" for k, v in prof.items())
    body = (f"  DrillStringDynamics.FMUs.DrillString fmu(section(elements={{16, 8}}), n_nodes=25, well({well}));\n"
            "  DrillStringDynamics.Units.Angle inc[25] = fmu.string.inc \"inclination at the nodes\";\n"
            "equation\n  fmu.rotary_speed = 0;\n  fmu.wob = 0;")
    r = simulate(harness(body, name="SProfile"), 0.02, dt=0.01)
    inc = np.array([final(r, f"inc[{i}]") for i in range(1, 26)])
    assert np.allclose(inc, inc_core, rtol=0, atol=1e-12), np.max(np.abs(inc - inc_core))


SHOE_WELL_MEANS = ("surface_torque", "contact_torque", "stuck_contact_nodes")   # means over 10-110 s


def shoe_well_run_figures():
    """110 s of the shoe-well case: the protocol figures (bit_metrics) of FMUs.DrillString and of the core's run, each
    with the means of SHOE_WELL_MEANS over 10-110 s added: (Modelica figures, core figures)."""
    _, run, _ = shoe_well_core(110.0)
    r = simulate(shoe_well_model(), 110.0)
    mm = metrics(r, "fmu.bit_speed", "fmu.bit_mode")
    mc = bit_metrics(run.time, run.data["bit_speed"], run.data["bit_mode"])
    steady = run.time >= 10.0
    for name in SHOE_WELL_MEANS:
        _, y = uniform(r, f"fmu.{name}", 110.0, hold=name == "stuck_contact_nodes")
        mm[name], mc[name] = float(np.mean(y[steady])), float(np.mean(run.data[name][steady]))
    return mm, mc


@pytest.mark.slow
def test_shoe_well_run_matches_core():
    """110 s of the shoe-well case (stick-slip with wall contact in both hole sections): bit-speed peak,
    stick-slip period and stuck fraction, and the mean surface torque, contact torque and stuck contact
    node count over 10-110 s, within 2 % of the core's run."""
    mm, mc = shoe_well_run_figures()
    assert mm["stick_slip"] and mc["stick_slip"]
    for key in ("bit_speed_peak", "stick_slip_period", "stuck_fraction", *SHOE_WELL_MEANS):
        assert rel(mm[key], mc[key]) <= RTOL, (key, mm[key], mc[key])


# ----------------------------------------------------------------------------- survey stations
# Functions.surveyInclinationAzimuth on a survey with every case of the core's interpolation (stations in degrees:
# md, inclination, azimuth): a vertical stretch whose azimuth changes (the azimuth of the nearer station), a build
# with an azimuth outside -pi .. pi (350 deg), a straight hold, a dogleg below 1e-9 rad (the linear weights), a
# build past horizontal to an azimuth of 370 deg, a turn through south
EDGE_SURVEY = ((0.0, 0.0, 0.0), (100.0, 0.0, 40.0), (400.0, 30.0, 350.0), (600.0, 30.0, 350.0),
               (800.0, 30.0 + 1e-8, 350.0), (1000.0, 95.0, 370.0), (1300.0, 90.0, 200.0), (1500.0, 60.0, 190.0))
SURVEYED_WELL = "DrillStringDynamics.Examples.SurveyedWell"
SURVEYED_STATIONS = 12           # the example's n_stations
SURVEYED_SHOE = 1000.0           # [m] the example's well.shoe_depth
SURVEY_RUN_T_END = 15.0          # [s] the top ramped to 7.33 rad/s over 2 s: the first slip, stick and break-away


def modelica_array(values) -> str:
    return "{" + ", ".join(repr(float(x)) for x in values) + "}"


def survey_function_differences() -> dict:
    """Functions.surveyInclinationAzimuth at 90 depths of EDGE_SURVEY (every 20 m from 7 m, the stations and the
    midpoints between them) against the core's minimum curvature (ds_well_min_curvature through Survey.at): the
    largest differences of the inclination and the azimuth [rad], and the number of depths on a vertical tangent
    whose azimuth is not 0 (the nearer station's)."""
    from drillstring.model.well import Survey

    md, inc, azi = (np.array(c) for c in zip(*EDGE_SURVEY))
    survey = Survey.from_degrees(md, inc, azi)
    pts = np.unique(np.r_[np.arange(7.0, md[-1], 20.0), md, (md[1:] + md[:-1]) / 2])
    n, m = pts.size, md.size
    body = (f"  parameter DrillStringDynamics.Units.Length p[{n}] = {modelica_array(pts)} \"depths\";\n"
            f"  parameter DrillStringDynamics.Units.Length smd[{m}] = {modelica_array(survey.md)} \"stations md\";\n"
            f"  parameter DrillStringDynamics.Units.Angle sinc[{m}] = {modelica_array(survey.inclination)} "
            "\"stations inclination\";\n"
            f"  parameter DrillStringDynamics.Units.Angle sazi[{m}] = {modelica_array(survey.azimuth)} \"stations azimuth\";\n"
            f"  final parameter DrillStringDynamics.Units.Angle incAzi[{n}, 2] = "
            "DrillStringDynamics.Functions.surveyInclinationAzimuth(p, smd, sinc, sazi) \"at the depths\";\n"
            f"  DrillStringDynamics.Units.Angle inc[{n}] = incAzi[:, 1] \"inclination\";\n"
            f"  DrillStringDynamics.Units.Angle azi[{n}] = incAzi[:, 2] \"azimuth\";")
    r = simulate(harness(body, name="SurveyFunction"), 0.02, dt=0.01)
    core = survey.at(pts)
    got = {k: np.array([final(r, f"{k}[{i}]") for i in range(1, n + 1)]) for k in ("inc", "azi")}
    return {"depths": n, "inclination": float(np.max(np.abs(got["inc"] - core["inclination"]))),
            "azimuth": float(np.max(np.abs(got["azi"] - core["azimuth"]))),
            "vertical with azimuth": int(np.sum((core["inclination"] == 0) & (core["azimuth"] != 0)))}


def test_survey_inclination_azimuth_matches_core():
    """Functions.surveyInclinationAzimuth at 90 depths of EDGE_SURVEY is the core's minimum curvature: inclination
    and azimuth to 1e-12 rad, the vertical stretch's azimuth (the nearer station's) included."""
    d = survey_function_differences()
    assert d["depths"] == 90 and d["vertical with azimuth"] > 0
    assert d["inclination"] <= 1e-12 and d["azimuth"] <= 1e-12, d


def surveyed_well_model(rotary_speed: str = "7.33*min(time/2, 1)"):
    """Examples.SurveyedWell with 16 + 8 elements and the top ramped over 2 s, its stations, the path and the loads at
    the nodes exported."""
    m, n = SURVEYED_STATIONS, 24
    exports = [("Length", "smd", m, "drillString.survey.md"), ("Angle", "sinc", m, "drillString.survey.inclination"),
               ("Angle", "sazi", m, "drillString.survey.azimuth"), ("Angle", "inc", n + 1, "drillString.string.inc"),
               ("Angle", "azi", n + 1, "drillString.string.azi"), ("Force", "Fn", n, "drillString.string.Fn_e"),
               ("Torque", "tau0", n - 1, "drillString.string.tau0_node"),
               ("Torque", "tauK", n - 1, "drillString.string.tauK_node")]
    body = (f"  extends {SURVEYED_WELL}(nPipe=16, nCollar=8, rampTime=2);\n"
            + "".join(f"  DrillStringDynamics.Units.{u} {v}[{k}] = {e} \"{e}\";\n" for u, v, k, e in exports))
    return harness(body, name="SurveyedWell16")


@lru_cache(maxsize=None)
def surveyed_well_run(t_end: float):
    """(the Modelica result of the surveyed well, 16 + 8, over t_end; the example's survey as a core Survey)."""
    from drillstring.model.well import Survey

    r = simulate(surveyed_well_model(), t_end, dt=0.05 if t_end < 1.0 else 1.0 / RATE)
    st = [[final(r, f"{v}[{i}]") for i in range(1, SURVEYED_STATIONS + 1)] for v in ("smd", "sinc", "sazi")]
    return r, Survey(*st)


def surveyed_well_core(survey, t_end: float):
    """well_core of the example's string (16 + 8) in its survey, the top ramped over 2 s."""
    from drillstring.model.well import Hole, Well

    return well_core(Well(survey, Hole(shoe_depth=SURVEYED_SHOE)), t_end, 2.0)


def surveyed_well_static_differences() -> dict:
    """Examples.SurveyedWell (16 + 8) against the core's ds_well_string / ds_well_forces / stepper bounds of the same
    stations at 40 kN: the largest differences of the inclination and azimuth at the nodes [rad], and the largest
    relative differences of the elements' normal forces, the contact nodes' static and kinetic torque bounds and the
    hook load; with the largest jump of the node azimuths [rad] and the largest inclination [rad]."""
    r, survey = surveyed_well_run(0.02)
    st, _, contact = surveyed_well_core(survey, SURVEY_RUN_T_END)   # the bounds at the run's constant 40 kN
    get = lambda name, m: np.array([final(r, f"{name}[{i}]") for i in range(1, m + 1)])  # noqa: E731
    relmax = lambda a, b: float(np.max(np.abs(a - b)) / np.max(np.abs(b)))  # noqa: E731
    inc, azi = get("inc", 25), get("azi", 25)
    ts, tk = st.contact_node_bounds()
    return {"inclination": float(np.max(np.abs(inc - contact.inclination))),
            "azimuth": float(np.max(np.abs(azi - contact.azimuth))),
            "normal force": relmax(get("Fn", 24), contact.forces(40000.0)[1]),
            "static torque bound": relmax(get("tau0", 23), ts[1:-1]),
            "kinetic torque bound": relmax(get("tauK", 23), tk[1:-1]),
            "hook load": rel(final(r, "drillString.hook_load"), st.hook_load),
            "azimuth jump": float(np.max(np.abs(np.diff(azi)))), "largest inclination": float(inc.max())}


def test_surveyed_well_normal_forces_match_core():
    """Examples.SurveyedWell (16 + 8): the inclination and azimuth at the nodes are the core's (ds_well_string of the
    same stations) to 1e-12 rad, the elements' normal forces at 40 kN (ds_well_forces), the contact nodes' static and
    kinetic torque bounds and the hook load to 1e-12 of their largest values; the path crosses south (the node
    azimuths jump from pi to -pi), so the change of azimuth modulo 2 pi is exercised."""
    d = surveyed_well_static_differences()
    assert d.pop("azimuth jump") > np.pi and d.pop("largest inclination") > np.radians(40.0)
    for key, diff in d.items():
        assert diff <= 1e-12, (key, diff)


def surveyed_well_run_figures(survey=None) -> dict:
    """Examples.SurveyedWell's 15 s run (16 + 8) against the core's run in the same survey (or in ``survey``): the
    largest differences of the bit speed and the surface torque over their scales (run_differences) and the relative
    difference of the mean wall contact torque over 2-15 s (after the ramp)."""
    r, stations = surveyed_well_run(SURVEY_RUN_T_END)
    _, run, _ = surveyed_well_core(stations, SURVEY_RUN_T_END)
    keys = (*POINT_RUN_SERIES, "contact_torque")
    if survey is None:
        series = model_series(r, SURVEY_RUN_T_END, "drillString", keys)
    else:
        other = surveyed_well_core(survey, SURVEY_RUN_T_END)[1].data
        series = {k: other[k] for k in keys}
    out = run_differences(series, run)
    after = run.time >= 2.0
    out["mean contact_torque"] = rel(float(np.mean(series["contact_torque"][after])),
                                     float(np.mean(run.data["contact_torque"][after])))
    return out


def test_surveyed_well_run_matches_core():
    """Examples.SurveyedWell (16 + 8, top ramped to 7.33 rad/s over 2 s, 40 kN, 15 s: the first slips, sticks and
    break-aways) against the core's stepper in the same survey: bit speed within 2 % of the set-point, surface torque
    within 2 % of its largest value, mean wall contact torque over 2-15 s within 2 %; the bit sticks in both; the
    core's run in the survey's vertical plane (the same inclinations, the first station's azimuth throughout)
    differs from it by more than that in every figure."""
    from drillstring.model.well import Survey

    for key, diff in surveyed_well_run_figures().items():
        assert diff <= RTOL, (key, diff)
    r, survey = surveyed_well_run(SURVEY_RUN_T_END)
    _, run, _ = surveyed_well_core(survey, SURVEY_RUN_T_END)
    assert np.any(run.data["bit_mode"] == 0)
    assert np.any(uniform(r, "drillString.bit_mode", SURVEY_RUN_T_END, hold=True)[1] == 0)
    planar = Survey(survey.md, survey.inclination, np.full(len(survey.md), survey.azimuth[0]))
    without = surveyed_well_run_figures(planar)
    assert min(without.values()) > RTOL, without


# rumoca 0.10.2 reports an assert inside a function as "function assertion failed", without its message
FUNCTION_ASSERT = "function assertion failed"


@pytest.mark.parametrize("stations,message", [
    ("n_stations=2, survey(md={1, 2200}, inclination={0, 0}, azimuth={0, 0})", FUNCTION_ASSERT),
    ("n_stations=2, survey(md={0, 2000}, inclination={0, 0.5}, azimuth={0, 0})",
     r"survey.md\[2\] = 2000 m: the well path is shorter than the string \(2150 m\)"),
    ("n_stations=3, survey(md={0, 1500, 1400}, inclination={0, 0.5, 0.5}, azimuth={0, 0, 0})", FUNCTION_ASSERT),
    ("n_stations=3, survey(md={0, 1000, 2200}, inclination={0, 0.5, 0.5 + 3.2}, azimuth={0, 0, 0})", FUNCTION_ASSERT),
    ("n_stations=1, survey(md={0}, inclination={0}, azimuth={0})",
     "n_stations = 1: at least two survey stations are needed")],
    ids=["first-not-at-top", "shorter-than-string", "depths-decrease", "inclination-above-pi", "one-station"])
def test_drill_string_refuses_impossible_survey(stations, message):
    """FMUs.DrillString stops at an impossible survey, as the core refuses it: the first station below the top (the
    top node lies above the survey), a path shorter than the string, depths that decrease, an inclination above pi,
    a single station; the same string with a valid survey runs."""
    body = ("  DrillStringDynamics.FMUs.DrillString fmu(section(elements={{2, 1}}), n_nodes=4, {});\n"
            "equation\n  fmu.rotary_speed = 0;\n  fmu.wob = 0;")
    with pytest.raises(rumoca.SimulationError, match=message):
        simulate(harness(body.format(stations), name="BadSurvey"), 0.02, dt=0.01)
    valid = "n_stations=3, survey(md={0, 1000, 2200}, inclination={0, 0.5, 0.5}, azimuth={0, 0, 0})"
    assert final(simulate(harness(body.format(valid), name="GoodSurvey"), 0.02, dt=0.01), "fmu.hook_load") > 0


# ----------------------------------------------------------------------------- known rumoca limitations
# The minimal reproductions of docs/modelica.md. They are expected to fail with rumoca 0.10.2; when
# one starts to compile (strict xfail turns into a failure) the workaround it names can be reverted.
LIMITATIONS = {
    "integer-array-structural-parameter (FEString uses scalar element counts)": (
        "model R1\n  parameter Integer n[2] = {2, 3};\n  parameter Integer N = n[1];\n"
        "  Real x[N](each start = 1, each fixed = true);\nequation\n"
        "  for i in 1:N loop der(x[i]) = -x[i]; end for;\nend R1;\n", "R1"),
    "scalar-times-array-modifier (FEString uses an array comprehension)": (
        "package P2\n  model D parameter Real d = 1; Real x(start=1, fixed=true); equation der(x) = -d*x; end D;\n"
        "  model R2 parameter Real b = 2; parameter Real k[3] = {1, 2, 3}; D m[3](d = b*k); end R2;\nend P2;\n",
        "P2.R2"),
}


@pytest.mark.xfail(strict=True, raises=rumoca.RumocaError, reason="rumoca 0.10.2 limitation")
@pytest.mark.parametrize("key", sorted(LIMITATIONS))
def test_rumoca_limitation_still_present(key):
    src, name = LIMITATIONS[key]
    rumoca.Session().loads(src, model=name)


def test_rumoca_limitation_workarounds_compile():
    """The equivalent forms the library uses compile and give the intended values."""
    src = ("package P3\n  model D parameter Real d = 1; Real x(start=1, fixed=true); equation der(x) = -d*x; end D;\n"
           "  model W parameter Real b = 2; parameter Real k[3] = {1, 2, 3};\n"
           "    D m[3](d = {b*k[i] for i in 1:3});\n  end W;\nend P3;\n")
    r = simulate(rumoca.Session().loads(src, model="P3.W"), 0.5, dt=0.25)
    for i, k in enumerate((1.0, 2.0, 3.0), 1):
        assert abs(final(r, f"m[{i}].x") - math.exp(-2.0 * k * 0.5)) < 1e-4


def test_flanges_connect_to_msl_style_connectors():
    """Plug compatibility: a stand-in for the MSL rotational package (its connector definitions:
    Angle phi, flow Torque tau; input/output Real signals) connects to the library's flanges and
    signal inputs, and the assembly gives the same run as Examples.LumpedFig6."""
    src = '''
package MSLStandIn "connectors as in Modelica.Mechanics.Rotational.Interfaces / Modelica.Blocks.Interfaces"
  connector Flange_b "as Modelica.Mechanics.Rotational.Interfaces.Flange_b"
    Real phi(quantity="Angle", unit="rad") "Absolute rotation angle of flange";
    flow Real tau(quantity="Torque", unit="N.m") "Cut torque in the flange";
  end Flange_b;
  connector RealOutput = output Real "as Modelica.Blocks.Interfaces.RealOutput";
  model ConstantSpeed "prescribed speed, as Modelica.Mechanics.Rotational.Sources.ConstantSpeed"
    parameter Real w_fixed(unit="rad/s") = 7.33 "Fixed speed";
    Flange_b flange "Driven flange";
    Real phi(start=0, fixed=true) "Angle";
  equation
    der(phi) = w_fixed;
    flange.phi = phi;
  end ConstantSpeed;
  block Constant "as Modelica.Blocks.Sources.Constant"
    parameter Real k = 1 "Value";
    RealOutput y "Output";
  equation
    y = k;
  end Constant;
end MSLStandIn;

model MSLDriven
  MSLStandIn.ConstantSpeed table(w_fixed=7.33);
  MSLStandIn.Constant wob(k=40000);
  DrillStringDynamics.DrillStrings.LumpedFiveDOF string;
  DrillStringDynamics.Components.BitRockFriction bitRock;
equation
  connect(table.flange, string.flange_top);
  connect(string.flange_bit, bitRock.flange);
  connect(wob.y, bitRock.wob);
end MSLDriven;
'''
    model = rumoca.Session(roots=[str(ROOT)]).loads(src, model="MSLDriven")
    assert model.structure().is_balanced
    r = simulate(model, 110.0)
    mm = metrics(r, "string.bit.w", "bitRock.mode")
    me = metrics(lumped_example(), "string.bit.w", "bitRock.mode")
    for key in ("bit_speed_peak", "stick_slip_period", "stuck_fraction"):
        assert rel(mm[key], me[key]) < 1e-6, key
