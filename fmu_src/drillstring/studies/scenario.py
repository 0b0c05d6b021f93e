"""Scenario files: one study (a list of cases) per TOML file, validated before any run.

A scenario file holds the case parameters at its top level (shared by every case), an optional
``[sweep]`` table whose leaves are lists (the cases are the Cartesian product of the lists) and an
optional array ``[[case]]`` of per-case overrides (each with a ``name``).  The cases of the study are
every ``[[case]]`` (or the top level alone if there is none) times every point of the sweep; a key may
not be both swept and overridden in a case.  ``friction.friction_speed = "both"`` splits every case
into an ``angular`` and a ``slip_rate`` case.  Tables merge key by key (a case overriding
``rotary_speed.value`` keeps the file's ``rotary_speed.ramp_time``); ``geometry.sections`` and lists
are replaced whole.

Every mistake is reported before anything runs, as a ``ScenarioError`` (a ``ParameterError``)
whose message names the file, the key path and the value, e.g.
``scenarios/x.toml: case[1] (soft).topdrive.mode = 'sofft': must be one of ('stiff', 'soft')``.
``ScenarioError.kind`` classifies it: ``file`` (missing/unreadable), ``syntax`` (not TOML),
``unknown_key``, ``type``, ``value`` (impossible value), ``missing`` (required key absent),
``conflict`` (keys that cannot go together).

Keys (SI units; defaults in brackets; docs/scenarios.md has the tables, the physical parameters' generated from
the parameter schema ``drillstring.model.parameters``, which gives this module its defaults)
-------------------------------------------------------------------------------------------------------------
[scenario]
  name                 study name [file stem]; results go to results/<name>/ (letters, digits, _ . -)
  description          free text, copied into the report [""]
  engine               "fmu" (the FMUs through the fmpy master, the product default) or "core" (the
                       same physics in-process) ["fmu"]
  paper                which part of the paper the study reproduces, for the report: "table4",
                       "table5", "table7", "fig6", "field" or "none" ["none"]

Case keys (top level, in [[case]] tables, or as lists under [sweep])
  name                 case name (only in [[case]]) [case<i>]; sweep values are appended to it
  model                "fe" (finite elements), "lumped" (the paper's 5-DOF model, Eq. 7-10) or
                       "reference" (the standalone RK45 5-DOF reference with Karnopp's switch,
                       always in-process) ["fe"]
  drive                "direct" (rotary speed prescribed at the top, the paper's protocol) or
                       "topdrive" (top-drive inertia + PI speed controller driven by a set-point) ["direct"]
  mass                 FE mass matrix: "consistent" or "lumped" ["consistent"] (fe model only)
  t_end                simulated time [s] > 0, a whole multiple of 1/sample_rate [110.0]
  communication_step   communication step of the FMU master [s] > 0, a whole multiple of internal_step
                       dividing 1/sample_rate [0.0125]; the core engine follows the profiles at every
                       internal step and does not use it
  internal_step        fixed internal step h of the core stepper (inside the FMUs too) [s] [0.0005]
  sample_rate          recording rate [Hz] > 0; 1/sample_rate must be a whole multiple of internal_step [80.0]
  observation_points   distances above the bit [m] where speeds are recorded and analysed; speeds between
                       nodes are interpolated linearly [fe: the paper's 13 points of Tables 4/5/7 that lie
                       on the string; lumped/reference: the 5 nodes of the lumped model]
  coupling_scheme      topdrive drive, fmu engine: "gauss-seidel" (top drive first) or "jacobi" ["gauss-seidel"]
  extrapolate_inputs   topdrive drive, fmu engine: linear extrapolation of the coupled inputs [false]
  system_fmu           topdrive drive, fe model, no [ssp]: the fmu engine runs the native DrillingSystem FMU (the
                       top drive and the string in one FMU, no coupling error; built into build/fmi2/ when
                       missing) instead of TopDrive + DrillString co-simulated [false]

  [ssp]                run the drilling system SSP (docs/ssp.md) with our master instead of wiring the FMUs:
                       components, connections, parameter set and communication step come from the file;
                       drive is "topdrive", the geometry, damping, friction, topdrive, internal_step and
                       communication_step keys are the parameter set's and may not be given; rotary_speed
                       and wob are the profiles of the system inputs speed_setpoint and wob; coupling_scheme
                       defaults to "jacobi" (the exchange of fmpy's SSP master); 1/sample_rate must be a
                       whole multiple of the SSP's step; the core engine runs the parameter set in-process
    file               the .ssp, relative to the scenario file's folder [build/DrillingSystem.ssp of the
                       checkout, built with the FMUs when missing]
    parameter_set      parameter set in the file: "fig6_stiff", "fig6_soft" or "field_test" [the SSD's binding]

  [geometry]           the string from the top to the bit [the paper's Table 1 string]
    pipe_elements      elements in the drill pipe [-] >= 1 (only without sections) [64]
    collar_elements    elements in the drill collars [-] >= 1 (only without sections) [32]
    [[geometry.sections]]  any number of sections, top first (the fmu engine and the lumped/reference
                       models need exactly two: pipe, then collars); each with
      name             label [section<i>]
      length           section length [m] > 0 (required)
      outer_diameter   outer diameter D [m] > 0 (required)
      inner_diameter   inner diameter d [m], 0 <= d < D (required)
      density          steel density [kg/m3] > 0 [7850.0]
      shear_modulus    shear modulus G [Pa] > 0 [7.96e10]
      elements         finite elements in the section [-] >= 1 (required)
      contact_diameter diameter touching the borehole wall [m] >= outer_diameter (with [well]) [D]
    [[geometry.point_inertias]]  rigid inertias at given depths (a lab rig's disk, a heavy BHA tool; fe
                       model; engine "fmu": at most 4, the FMUs' slots point_inertia[k].*), each split
                       between the two nodes of its element by linear interpolation and added to the mass
                       matrix diagonal (with its share alpha J of the Rayleigh damping); each with
      name             label [point<i>]
      depth            measured depth from the top [m], 0 <= depth <= the string's length (required)
      inertia          polar mass moment of inertia [kg.m2] > 0 (required)

  [damping]            fe model: Rayleigh C = alpha M + beta K (paper Eq. 3-6)
    xi                 damping ratio [-], 0 < xi < 1, at omega_i and omega_j [0.03]; with alpha and beta
                       given it is the label reported (and must agree with them within 0.5 %)
    omega_i            first frequency of the Rayleigh fit [rad/s] > 0 [2 pi 0.19188 = 1.205618]
    omega_j            second frequency of the Rayleigh fit [rad/s] > 0, != omega_i [44.2]
    alpha              mass-proportional coefficient [1/s] >= 0 (given together with beta)
    beta               stiffness-proportional coefficient [s] >= 0 (given together with alpha)
    c_hat              lumped/reference models: viscous damping per unit pipe length [N.m.s/rad per m]
                       >= 0 (c_p = c_hat L_p/4, c_b = c_hat L_p/8) [0.0378]

  [friction]           bit-rock friction (paper Eq. 1-2, 11-12)
    mu_static          static coefficient mu_s [-] > 0 [0.8]
    mu_kinetic         kinetic coefficient mu_c [-], 0 < mu_c <= mu_s [0.5]
    gamma              decay coefficient [s/rad (angular) or s/m (slip_rate)] >= 0 [0.9]
    bit_radius         bit radius R_b [m] > 0 [0.1555]
    friction_speed     speed of the decay: "angular" (|omega_b|, Eq. 2 as printed), "slip_rate"
                       (R_b |omega_b|, ABAQUS) or "both" (one case each) ["angular"]
    stick_velocity     Karnopp band V_d [rad/s] > 0, reference model only [1e-6]

  [rotary_speed]       rotary speed at the top [rad/s] (direct drive) or the top drive's speed
                       set-point (topdrive drive); either a ramp (value, ramp_time, start, initial) or a
                       table (times, values) (required)
    value              final value [rad/s] >= 0
    ramp_time          duration of the linear rise from initial to value [s] >= 0 (0: a step) [0.0]
    start              time the rise begins [s] >= 0 [0.0]
    initial            value before start [rad/s] >= 0 [0.0]
    times              table times [s], >= 0, strictly increasing (linear in between, held outside)
    values             table values [rad/s] >= 0, as many as times

  [wob]                weight on bit [N], a ramp or a table like rotary_speed (required)
    value, ramp_time, start, initial, times, values    as for rotary_speed, in N (>= 0) and s

  [topdrive]           topdrive drive only (ignored by direct drive)
    mode               controller tuning: "stiff" (high-gain PI) or "soft" (SoftSpeed) ["stiff"]
    inertia            top-drive inertia at the quill [kg.m2] > 0 [2900.0]
    motor_inertia      motor rotor inertia [kg.m2] >= 0 [0.0]
    gear_ratio         motor speed / quill speed [-] > 0 [1.0]
    kp                 proportional gain [N.m.s/rad] >= 0 [from mode]
    ki                 integral gain [N.m/rad] >= 0 [from mode]
    torque_limit       maximum motor torque [N.m] > 0 [60000.0]
    lag                drive-torque time constant [s] >= 0 [0.01]
    stick_slip_frequency   frequency the soft tuning aims at [Hz] > 0 [0.178]
    stiff_bandwidth    speed-loop bandwidth of the stiff tuning [rad/s] > 0 [20.0]
    bearing_damping    viscous loss of the top drive to ground [N.m.s/rad] >= 0 [0.0]
    controller         "stiff", "soft_speed", "soft_torque" or "z_torque" (docs/topdrive.md) ["stiff"; "stiff"
                       with mode "soft" is soft_speed]
    encoder_lag        speed encoder's filter time constant [s] >= 0 (0: none) [0.0]
    torque_feedback    Z on the band-passed measured torque [rad/(N.m.s)] >= 0 [1/zeta for z_torque, else 0]
    highpass_time, lowpass_time   band-pass time constants t_hp, t_lp [s] > 0 [10.0, 0.001]

  [well]               the well the string turns in (model "fe") [none]: wall
                       contact at every interior node (core/README.md); the path is a profile or a survey
    mud_density        mud density [kg/m3] >= 0 (buoyancy 1 - rho_mud / rho) [1200.0]
    shoe_depth         measured depth of the casing shoe [m] >= 0 [0.0]
    mu_static_cased, mu_kinetic_cased, mu_static_open, mu_kinetic_open
                       wall friction coefficients [-] >= 0, kinetic <= static [0.25, 0.2, 0.35, 0.3]
    kickoff_depth      profile: where the build starts [m] >= 0 [0.0]
    build_rate         profile: build rate [rad/m] > 0 [3 deg/30 m]
    hold_inclination   profile: hold inclination [rad], 0 .. pi [0.0: vertical]
    azimuth            profile: azimuth of the well's plane [rad] [0.0]
    drop_depth, drop_rate, final_inclination
                       profile: a drop from drop_depth [m] at drop_rate [rad/m] > 0 to final_inclination [rad]
                       (an S profile) [no drop]
    survey_md, survey_inclination, survey_azimuth
                       survey stations instead of the profile [m, rad, rad]: md increasing from 0 to at
                       least the string's length, 0 <= inclination <= pi

  [analysis]           the paper's protocol (section 4); window defaults: the paper's for t_end >= 110 s,
                       otherwise derived from t_end (drillstring.analysis.protocol.default_windows)
    statistics_window  [start, end] of mean, std, spectrum and stuck fraction [s] [[10, 110]]
    p2p_window         [start, end] of the peak-to-peak amplitude [s] [[70, 90]]
    steady_window      [start, end] of the stick-slip verdict, SSI, peak, period [s] [[70, 110]]
    pipe_point         observation point shown as "pipe" in the plots [m above bit], one of the
                       observation_points [the second observation point from the top]
"""

from __future__ import annotations

import copy
import difflib
import itertools
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..analysis.protocol import OBSERVATION_POINTS, Protocol, default_windows
from ..model.damping import Rayleigh, rayleigh_coefficients
from ..errors import ParameterError
from ..model.friction import BitRockFriction
from ..model.geometry import PointInertia, Section, StringGeometry, paper_string
from ..model.lumped import LumpedParameters, lumped_node_positions
from ..model.parameters import (MAX_NODES, POINT_INERTIAS, SCHEMA, SECTION_SLOTS, SENSORS, SURVEY_STATIONS,
                                SYSTEM_MODEL, check, default, fmu_values, parts, scenario_key, sensor_depths)
from ..model.profiles import Ramp, Table
from ..model.topdrive import TopDriveParams
from ..model.well import Hole, Profile, Survey, Well
from ..model.fe import MASS_KINDS
from ..model.friction import FRICTION_SPEEDS as CORE_FRICTION_SPEEDS
from ..cosim.master import SCHEMES

ENGINES = ("fmu", "core")
MODELS = ("fe", "lumped", "reference")
DRIVES = ("direct", "topdrive")
MASSES = MASS_KINDS[:2]       # the FMUs offer consistent and lumped (DrillString.lumped_mass)
PAPER_PARTS = ("table4", "table5", "table7", "fig6", "field", "none")
FRICTION_SPEEDS = CORE_FRICTION_SPEEDS + ("both",)   # "both": one case with each reading


class ScenarioError(ParameterError):
    """A scenario file is wrong.  ``path`` (file), ``key`` (key path), ``value``, ``reason`` and
    ``kind`` (file, syntax, unknown_key, type, value, missing, conflict)."""

    def __init__(self, path, key: str, value, reason: str, kind: str = "value"):
        self.path = str(path)
        self.key = key
        self.kind = kind
        super().__init__(key, value, reason)
        shown = "" if value is _NOVALUE else f" = {value!r}"
        self.args = (f"{self.path}: {key}{shown}: {reason}",)

    def __str__(self):
        return self.args[0]


class _NoValue:
    def __repr__(self):
        return "<none>"


_NOVALUE = _NoValue()


# ------------------------------------------------------------------------------------------ schema
@dataclass(frozen=True)
class Key:
    type: str            # float, int, str, bool, floats (list), pair (2 floats), sections
    choices: tuple = ()


def _ramp_keys():
    return {"value": Key("float"), "ramp_time": Key("float"), "start": Key("float"), "initial": Key("float"),
            "times": Key("floats"), "values": Key("floats")}


def _schema_keys(group: str, **override) -> dict:
    """The keys of one scenario table, from the parameter schema (type from the default, choices from the
    declaration)."""
    out = {}
    for p in SCHEMA:
        if p.scenario and p.scenario.startswith(group + "."):
            kind = "pair" if isinstance(p.default, tuple) else "str" if p.choices else "float"
            out[p.scenario.split(".", 1)[1]] = Key(kind, tuple(p.choices))
    out.update(override)
    return out


SECTION_KEYS = {"name": Key("str"), "length": Key("float"), "outer_diameter": Key("float"),
                "inner_diameter": Key("float"), "density": Key("float"), "shear_modulus": Key("float"),
                "elements": Key("int"), "contact_diameter": Key("float")}
POINT_INERTIA_KEYS = {"name": Key("str"), "depth": Key("float"), "inertia": Key("float")}
SURVEY_KEYS = ("survey_md", "survey_inclination", "survey_azimuth")   # [well]: stations instead of the profile
HOLE_KEYS = ("mud_density", "shoe_depth", "mu_static_cased", "mu_kinetic_cased", "mu_static_open", "mu_kinetic_open")
PROFILE_KEYS = ("kickoff_depth", "build_rate", "hold_inclination", "azimuth", "drop_depth", "drop_rate",
                "final_inclination")

CASE_SCHEMA = {
    "model": Key("str", MODELS),
    "drive": Key("str", DRIVES),
    "mass": Key("str", MASSES),
    "t_end": Key("float"),
    "communication_step": Key("float"),
    "internal_step": Key("float"),
    "sample_rate": Key("float"),
    "observation_points": Key("floats"),
    "coupling_scheme": Key("str", SCHEMES),
    "ssp": {"file": Key("str"), "parameter_set": Key("str")},
    "extrapolate_inputs": Key("bool"),
    "system_fmu": Key("bool"),
    "geometry": {"pipe_elements": Key("int"), "collar_elements": Key("int"), "sections": Key("sections"),
                 "point_inertias": Key("point_inertias")},
    "damping": _schema_keys("damping"),
    "friction": _schema_keys("friction", friction_speed=Key("str", FRICTION_SPEEDS)),
    "rotary_speed": _ramp_keys(),
    "wob": _ramp_keys(),
    "topdrive": _schema_keys("topdrive"),
    "analysis": dict(_schema_keys("analysis"), pipe_point=Key("float")),
    "well": _schema_keys("well", **{k: Key("floats") for k in SURVEY_KEYS}),
}
SCENARIO_SCHEMA = {"name": Key("str"), "description": Key("str"), "engine": Key("str", ENGINES),
                   "paper": Key("str", PAPER_PARTS)}


def schema_keys() -> list[str]:
    """Every documented key path (for the documentation check)."""
    out = [f"scenario.{k}" for k in SCENARIO_SCHEMA]
    out.append("name")

    def walk(tab, prefix):
        for k, v in tab.items():
            if isinstance(v, dict):
                walk(v, prefix + k + ".")
            else:
                out.append(prefix + k)
    walk(CASE_SCHEMA, "")
    out += [f"geometry.sections.{k}" for k in SECTION_KEYS]
    out += [f"geometry.point_inertias.{k}" for k in POINT_INERTIA_KEYS]
    return out


# ------------------------------------------------------------------------------------------ case
@dataclass
class Case:
    """One fully resolved and validated case (core objects built)."""

    name: str
    index: int
    model: str
    drive: str
    engine: str
    mass: str
    geometry: StringGeometry
    damping: Rayleigh | None          # fe model
    c_hat: float                      # lumped / reference
    xi: float | None                  # damping-ratio label
    friction: BitRockFriction
    rotary_speed: Ramp | Table
    wob: Ramp | Table
    topdrive: TopDriveParams | None
    t_end: float
    communication_step: float
    internal_step: float
    sample_rate: float
    observation_points: tuple
    protocol: Protocol
    pipe_point: float
    coupling_scheme: str = "gauss-seidel"
    extrapolate_inputs: bool = False
    system_fmu: bool = False                      # the DrillingSystem FMU instead of TopDrive + DrillString
    ssp: str | None = None                        # the SSP file the case runs ([ssp] key)
    ssp_parameter_set: str | None = None
    sweep: dict = field(default_factory=dict)     # swept key path -> value
    raw: dict = field(default_factory=dict)       # the merged case table
    well: Well | None = None                      # [well]: the string turns in this well
    point_inertias: tuple = ()                    # [[geometry.point_inertias]]: PointInertia, top first

    @property
    def rotary_speed_value(self) -> float:
        p = self.rotary_speed
        return float(p.value) if isinstance(p, Ramp) else float(p.values[-1])

    @property
    def wob_value(self) -> float:
        p = self.wob
        return float(p.value) if isinstance(p, Ramp) else float(p.values[-1])

    @property
    def friction_speed(self) -> str:
        return self.friction.friction_speed

    @property
    def wob_constant(self) -> float | None:
        p = self.wob
        if isinstance(p, Ramp) and p.start == 0.0 and (p.ramp_time == 0.0 or p.initial == p.value):
            return float(p.value)
        return None

    def fmu_parameters(self, model: str) -> dict:
        """The case's FMU parameter values for DrillString, DrillStringLumped, TopDrive or DrillingSystem (its
        parts' values; schema mapping)."""
        if model == SYSTEM_MODEL:
            return {k: v for part in parts(model) for k, v in self.fmu_parameters(part).items()}
        if model == "TopDrive":
            return fmu_values(model, topdrive=self.topdrive, h=self.internal_step)
        fe = self.model == "fe"
        return fmu_values(model, sections=self.geometry.sections, friction=self.friction,
                          damping=self.damping if fe else None, lumped_mass=(self.mass == "lumped") if fe else None,
                          c_hat=None if fe else self.c_hat, h=self.internal_step,
                          sensors=sensor_depths(self.observation_points, self.geometry.length) if fe else None,
                          well=self.well if fe else None, point_inertias=self.point_inertias if fe else None)

    def lumped_parameters(self) -> LumpedParameters:
        return LumpedParameters.from_geometry(self.geometry, c_hat=self.c_hat)

    def system(self):
        """The core ChainSystem of the case (fe or lumped; the reference shares the lumped one)."""
        from ..model.fe import fe_system

        if self.model == "fe":
            system = fe_system(self.geometry, self.damping, mass=self.mass)
            return system.with_point_inertias(self.point_inertias, self.geometry.length) if self.point_inertias \
                else system
        return self.lumped_parameters().system()

    def contact(self):
        """The stepper's wall contact of the case's string in its well (``Stepper(..., contact=...)``), or None."""
        return None if self.well is None else self.well.contact(self.geometry)


@dataclass
class Scenario:
    name: str
    path: str
    description: str
    engine: str
    paper: str
    cases: list

    def case(self, name: str) -> Case:
        for c in self.cases:
            if c.name == name:
                return c
        raise ParameterError("case", name, f"no such case in {self.path}")


# ------------------------------------------------------------------------------------------ loading
def load_scenario(path, engine: str | None = None) -> Scenario:
    """Read, check and resolve a scenario file.  ``engine`` overrides [scenario].engine."""
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise ScenarioError(path, "file", str(path), "no such file", "file") from None
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError(path, "file", str(path), f"cannot be read ({e})", "file") from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(path, "toml", _NOVALUE, f"not valid TOML: {e}", "syntax") from None
    return scenario_from_dict(doc, path, engine=engine)


def scenario_from_dict(doc: dict, path="<scenario>", engine: str | None = None) -> Scenario:
    v = _Validator(path)
    doc = copy.deepcopy(doc)
    head = doc.pop("scenario", {})
    v.table(head, SCENARIO_SCHEMA, "scenario")
    sweep = doc.pop("sweep", {})
    if not isinstance(sweep, dict):
        v.fail("sweep", sweep, "must be a table of lists", "type")
    cases = doc.pop("case", None)
    base = doc
    v.table(base, CASE_SCHEMA, "")
    flat_sweep = v.sweep(sweep)
    if cases is None:
        cases = [{}]
        case_paths = [""]
    else:
        if not isinstance(cases, list) or not all(isinstance(c, dict) for c in cases):
            v.fail("case", cases, "must be an array of tables ([[case]])", "type")
        if not cases:
            v.fail("case", cases, "at least one [[case]] is needed when the array is given", "value")
        case_paths = []
        for i, c in enumerate(cases):
            nm = c.get("name")
            p = f"case[{i}]" + (f" ({nm})" if isinstance(nm, str) else "")
            case_paths.append(p + ".")
            schema = dict(CASE_SCHEMA, name=Key("str"))
            v.table(c, schema, p)
    name = head.get("name", Path(str(path)).stem)
    if not re.fullmatch(r"[A-Za-z0-9_.-]+", name):
        v.fail("scenario.name", name, "use letters, digits, '_', '.', '-' only")
    eng = engine or head.get("engine", "fmu")
    if eng not in ENGINES:
        raise ScenarioError(path, "engine", eng, f"must be one of {ENGINES}", "value")
    resolved = []
    names = set()
    axes = list(flat_sweep.items())
    combos = list(itertools.product(*[vals for _, vals in axes])) if axes else [()]
    for ci, (over, cpath) in enumerate(zip(cases, case_paths)):
        over = dict(over)
        cname = over.pop("name", None)
        for key, _ in axes:
            if _has(over, key):
                v.fail(f"{cpath}{key}", _get(over, key), f"is also swept in sweep.{key}", "conflict")
        merged = _merge(base, over)
        origins = _origins(base, "", over, cpath)
        for combo in combos:
            case = copy.deepcopy(merged)
            corig = dict(origins)
            sw = {}
            for (key, vals), val in zip(axes, combo):
                _set(case, key, val)
                corig[key] = f"sweep.{key}[{vals.index(val)}]"
                sw[key] = val
            fs_list = [None]
            if _get(case, "friction.friction_speed") == "both":
                fs_list = ["angular", "slip_rate"]
            for fs in fs_list:
                c2 = copy.deepcopy(case)
                sw2 = dict(sw)
                if fs is not None:
                    _set(c2, "friction.friction_speed", fs)
                    sw2["friction.friction_speed"] = fs
                label = cname if cname is not None else (f"case{ci}" if len(cases) > 1 or not sw2 else "")
                parts = [label] if label else []
                parts += [_label(k, x) for k, x in sw2.items()]
                full = "-".join(parts) or name
                if not re.fullmatch(r"[A-Za-z0-9_.=+-]+", full):
                    v.fail(f"{cpath}name", full, "case names use letters, digits, '_', '.', '-', '=', '+' only")
                if full in names:
                    v.fail(f"{cpath}name", full, "two cases have the same name", "conflict")
                names.add(full)
                resolved.append(_Resolver(v, corig, full, len(resolved), eng, c2, sw2).case())
    if not resolved:
        v.fail("sweep", sweep, "the study has no cases", "value")
    return Scenario(name, str(path), head.get("description", ""), eng, head.get("paper", "none"), resolved)


def _label(key: str, value) -> str:
    if isinstance(value, str):
        return value
    short = {"rotary_speed.value": "omega", "wob.value": "wob", "damping.xi": "xi", "topdrive.mode": "td",
             "geometry.pipe_elements": "np", "geometry.collar_elements": "nc"}.get(key, key.split(".")[-1])
    if isinstance(value, float) and value.is_integer() and abs(value) >= 1000:
        value = int(value)
    return f"{short}{value}"


_MISSING = object()


def _walk(d, key):
    """The value at dotted ``key`` in nested dicts, or _MISSING."""
    cur = d
    for part in key.split("."):
        if not isinstance(cur, dict) or part not in cur:
            return _MISSING
        cur = cur[part]
    return cur


def _has(d, key):
    return _walk(d, key) is not _MISSING


def _get(d, key, default=None):
    v = _walk(d, key)
    return default if v is _MISSING else v


def _set(d, key, value):
    parts = key.split(".")
    cur = d
    for part in parts[:-1]:
        cur = cur.setdefault(part, {})
    cur[parts[-1]] = value


def _merge(base, over):
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _leaves(d, prefix=""):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from _leaves(v, prefix + k + ".")
        else:
            yield prefix + k, v


def _origins(base, bprefix, over, oprefix):
    o = {k: bprefix + k for k, _ in _leaves(base)}
    for k, _ in _leaves(over):
        o[k] = oprefix + k
        # a replaced whole table (sections) hides the base's sub-keys
    return o


# ------------------------------------------------------------------------------------------ checks
class _Validator:
    def __init__(self, path):
        self.path = str(path)

    def fail(self, key, value, reason, kind="value"):
        raise ScenarioError(self.path, key, value, reason, kind)

    def table(self, tab, schema, prefix):
        if not isinstance(tab, dict):
            self.fail(prefix or "<top level>", tab, "must be a table", "type")
        for k, val in tab.items():
            kp = f"{prefix}.{k}" if prefix else k
            if k not in schema:
                close = difflib.get_close_matches(k, list(schema), n=1)
                hint = f"; did you mean '{close[0]}'?" if close else f"; known keys: {', '.join(sorted(schema))}"
                if k in ("map", "hysteresis") and not prefix:
                    hint = f"; [{k}] belongs to sweep files: run them with 'drillstring sweep FILE'"
                elif k in ("sweep", "case", "scenario") and prefix:
                    hint = f"; [{k}] is a top-level table"
                elif prefix == "scenario" and k in CASE_SCHEMA:
                    hint = (f"; '{k}' is a case key: write it above the first [table] header (TOML puts a key "
                            f"in the table whose header precedes it)")
                self.fail(kp, val, "unknown key" + hint, "unknown_key")
            spec = schema[k]
            if isinstance(spec, dict):
                if not isinstance(val, dict):
                    self.fail(kp, val, "must be a table", "type")
                self.table(val, spec, kp)
            else:
                self.value(kp, val, spec)

    def value(self, kp, val, spec: Key):
        t = spec.type
        if t == "float":
            if isinstance(val, bool) or not isinstance(val, (int, float)):
                self.fail(kp, val, "must be a number", "type")
            if not math.isfinite(val):
                self.fail(kp, val, "must be finite")
        elif t == "int":
            if isinstance(val, bool) or not isinstance(val, int):
                self.fail(kp, val, "must be a whole number", "type")
        elif t == "str":
            if not isinstance(val, str):
                self.fail(kp, val, "must be a string", "type")
            if spec.choices and val not in spec.choices:
                self.fail(kp, val, f"must be one of {spec.choices}")
        elif t == "bool":
            if not isinstance(val, bool):
                self.fail(kp, val, "must be true or false", "type")
        elif t in ("floats", "pair"):
            if not isinstance(val, list) or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                    for x in val):
                self.fail(kp, val, "must be a list of numbers", "type")
            if not all(math.isfinite(x) for x in val):
                self.fail(kp, val, "must be finite")
            if t == "pair" and len(val) != 2:
                self.fail(kp, val, "must be [start, end]", "type")
            if t == "floats" and not val:
                self.fail(kp, val, "must not be empty")
        elif t == "point_inertias":
            if not isinstance(val, list) or not all(isinstance(s, dict) for s in val):
                self.fail(kp, val, "must be an array of tables ([[geometry.point_inertias]])", "type")
            for i, s in enumerate(val):
                self.table(s, POINT_INERTIA_KEYS, f"{kp}[{i}]")
                for req in ("depth", "inertia"):
                    if req not in s:
                        self.fail(f"{kp}[{i}].{req}", _NOVALUE, "required key missing", "missing")
        elif t == "sections":
            if not isinstance(val, list) or not all(isinstance(s, dict) for s in val):
                self.fail(kp, val, "must be an array of tables ([[geometry.sections]])", "type")
            if not val:
                self.fail(kp, val, "at least one section is needed")
            for i, s in enumerate(val):
                self.table(s, SECTION_KEYS, f"{kp}[{i}]")
                for req in ("length", "outer_diameter", "inner_diameter", "elements"):
                    if req not in s:
                        self.fail(f"{kp}[{i}].{req}", _NOVALUE, "required key missing", "missing")

    def sweep(self, sweep):
        flat = {}
        for key, vals in _leaves(sweep):
            kp = f"sweep.{key}"
            spec = _lookup(CASE_SCHEMA, key)
            if spec is None:
                close = difflib.get_close_matches(key, schema_keys(), n=1)
                hint = f"; did you mean '{close[0]}'?" if close else ""
                self.fail(kp, vals, "unknown key" + hint, "unknown_key")
            if spec.type in ("sections", "point_inertias"):
                self.fail(kp, vals, f"{key} cannot be swept; use [[case]] tables", "conflict")
            if not isinstance(vals, list) or not vals:
                self.fail(kp, vals, "a swept key takes a non-empty list of values", "type")
            for i, x in enumerate(vals):
                self.value(f"{kp}[{i}]", x, spec)
                if key == "friction.friction_speed" and x == "both":
                    self.fail(f"{kp}[{i}]", x, "list the readings ('angular', 'slip_rate') instead of 'both'")
            if len(set(map(repr, vals))) != len(vals):
                self.fail(kp, vals, "values repeat", "value")
            flat[key] = vals
        return flat


def _lookup(schema, key):
    cur = _walk(schema, key)
    return cur if isinstance(cur, Key) else None


class _Resolver:
    """Turns one merged case table into a Case, checking values; errors name the key where the
    value was written (top level, [[case]] or [sweep])."""

    def __init__(self, v: _Validator, origins: dict, name: str, index: int, engine: str, raw: dict, sweep: dict):
        self.v, self.o, self.name, self.index, self.engine, self.raw, self.sw = v, origins, name, index, engine, raw, sweep

    def where(self, key):
        return self.o.get(key, key)

    def fail(self, key, value, reason, kind="value"):
        src = self.where(key)
        suffix = f" (case '{self.name}')" if not src.startswith("case[") else ""
        self.v.fail(src, value, reason + suffix, kind)

    def get(self, key, default=None):
        return _get(self.raw, key, default)

    def pos(self, key, default, allow_zero=False):
        x = float(self.get(key, default))
        if x < 0 or (x == 0 and not allow_zero):
            self.fail(key, self.get(key, default), "must be >= 0" if allow_zero else "must be > 0")
        return x

    def core(self, key, fn, *a, **kw):
        """Call a core constructor; its ParameterError is re-raised naming the scenario key (the core's
        field mapped through the schema under ``key``; ``key=None``: the core's field name as given)."""
        try:
            return fn(*a, **kw)
        except ParameterError as e:
            if key is None:
                self.fail(e.field, e.value, e.reason)
            field_ = e.field.split(".")[-1].split(" ")[0]
            k = scenario_key(key, field_) or (f"{key}.{field_}" if key else field_)
            self.fail(k, e.value, e.reason)

    def ssp_keys(self):
        """[ssp]: check the file and the parameter set, and take the set's case keys (ssp_sets.PARAMETER_SETS)."""
        from ..cosim import ssp as _ssp
        from ..fmi.build import default_fmu_dir
        from .ssp_sets import PARAMETER_SETS

        t = self.get("ssp")
        for k in ("geometry", "damping", "friction", "topdrive", "internal_step", "communication_step"):
            if self.get(k) is not None:
                self.fail(k, self.get(k), "is defined by the SSP's parameter set ([ssp]); remove it", "conflict")
        if self.get("system_fmu"):
            self.fail("system_fmu", True, "an [ssp] case runs the SSP's TopDrive + DrillString; remove it", "conflict")
        if self.get("drive", "topdrive") != "topdrive" or self.get("model", "fe") != "fe":
            key = "drive" if self.get("drive", "topdrive") != "topdrive" else "model"
            self.fail(key, self.get(key), "an [ssp] case is the fe string driven through the top drive", "conflict")
        default = default_fmu_dir().parent / f"{_ssp.SSP_NAME}.ssp"
        path = default
        if "file" in t:
            path = Path(t["file"])
            if not path.is_absolute():
                path = Path(self.v.path).parent / path
            if path.suffix != ".ssp":
                self.fail("ssp.file", t["file"], "must be an .ssp file")
        step = _ssp.STEP
        names = list(PARAMETER_SETS)
        pset = t.get("parameter_set")
        if path.is_file():
            try:
                system = _ssp.read_ssp(path)
            except (ParameterError, OSError, KeyError) as e:
                self.fail("ssp.file", str(path), f"not a readable SSP: {e}")
            step = system.step or step
            names = [n for n in system.parameter_sets if n in PARAMETER_SETS]
            if pset is None and system.binding:
                pset = system.binding[len("resources/"):-len(".ssv")]
        elif path != default:
            self.fail("ssp.file", t["file"], f"no such file ({path})", "file")
        pset = pset or _ssp.DEFAULT_SET
        if pset not in names:
            self.fail("ssp.parameter_set", pset, f"must be one of {tuple(names)}")
        base = PARAMETER_SETS[pset][1]()
        for k in ("rotary_speed", "wob", "t_end", "sample_rate", "observation_points", "analysis", "coupling_scheme",
                  "extrapolate_inputs", "mass"):
            if k in self.raw:
                base[k] = self.raw[k]
        base.setdefault("coupling_scheme", "jacobi")
        base["communication_step"] = step
        if not _multiple(1.0 / float(self.get("sample_rate", 80.0)), step):
            self.fail("sample_rate", self.get("sample_rate", 80.0),
                      f"1/sample_rate must be a whole multiple of the SSP's step {step!r} s (e.g. 100 Hz)")
        self.raw = base
        if self.engine == "core":  # the same parameter set in-process, no FMUs
            return None, pset
        return str(path), pset

    def system_fmu(self, model, drive) -> bool:
        """system_fmu: only for the fe string through the top drive (the core engine runs the same top drive and
        string in one stepper anyway; [ssp] refuses it, ssp_keys)."""
        on = bool(self.get("system_fmu", False))
        if on and (model != "fe" or drive != "topdrive"):
            self.fail("system_fmu", True, "the DrillingSystem FMU is the fe string through the top drive", "conflict")
        return on

    def case(self) -> Case:
        ssp_file = ssp_set = None
        if self.get("ssp") is not None:
            ssp_file, ssp_set = self.ssp_keys()
        g = self.get
        model = g("model", "fe")
        drive = g("drive", "direct")
        mass = g("mass", "consistent")
        geometry = self.geometry()
        if self.engine == "fmu" and len(geometry.sections) > SECTION_SLOTS and model == "fe":
            self.fail("geometry.sections", len(geometry.sections),
                      f"the fmu engine takes at most {SECTION_SLOTS} sections (the DrillString FMU's section slots); "
                      "use engine = 'core' for more", "conflict")
        nodes = 1 + sum(sec.elements for sec in geometry.sections)
        if self.engine == "fmu" and nodes > MAX_NODES and model == "fe":
            self.fail("geometry.sections", f"{nodes} nodes", f"the fmu engine takes a mesh of at most {MAX_NODES} nodes "
                      "(the DrillString FMU's node limit); use fewer elements or engine = 'core'", "conflict")
        if model in ("lumped", "reference"):
            if len(geometry.sections) != 2:
                self.fail("geometry.sections", len(geometry.sections),
                          f"the {model} model needs exactly two sections (pipe, collars)", "conflict")
            if geometry.sections[0].density != geometry.sections[1].density:
                self.fail("geometry.sections", [s.density for s in geometry.sections],
                          "the lumped model assumes one density for pipe and collars", "conflict")
        damping, c_hat, xi = self.damping(model)
        friction = self.friction()
        well = self.well(geometry, model)
        points = self.point_inertias(geometry, model)
        rot = self.profile("rotary_speed", "rad/s")
        wob = self.profile("wob", "N")
        td = self.topdrive(geometry) if drive == "topdrive" else None
        if model == "reference":
            if drive != "direct":
                self.fail("drive", drive, "the reference model has no top drive (drive = 'direct')", "conflict")
            if not isinstance(rot, Ramp):
                self.fail("rotary_speed.times", g("rotary_speed.times"), "the reference model takes a ramp, not a table",
                          "conflict")
        h = self.pos("internal_step", 5e-4)
        sr = self.pos("sample_rate", 80.0)
        t_end = self.pos("t_end", 110.0)
        H = self.pos("communication_step", 0.0125)
        dt = 1.0 / sr
        if not _multiple(dt, h):
            self.fail("sample_rate", g("sample_rate", 80.0),
                      f"the sample interval 1/sample_rate = {dt!r} s must be a whole multiple of internal_step = {h!r} s")
        if not _multiple(t_end, dt):
            self.fail("t_end", g("t_end", 110.0), f"must be a whole multiple of the sample interval {dt!r} s")
        if self.engine == "fmu" and model != "reference":
            if not _multiple(H, h):
                self.fail("communication_step", g("communication_step", 0.0125),
                          f"must be a whole multiple of internal_step = {h!r} s")
            if not _multiple(dt, H):
                self.fail("communication_step", g("communication_step", 0.0125),
                          f"must divide the sample interval 1/sample_rate = {dt!r} s")
        L = geometry.length
        if model == "fe":
            default_pts = [p for p in OBSERVATION_POINTS if p <= L + 1e-9]
            if default_pts and default_pts[0] < L - 1e-9:
                default_pts = [L] + default_pts
        else:
            default_pts = list(lumped_node_positions(geometry.sections[0].length, geometry.sections[-1].length))
        pts = [float(x) for x in g("observation_points", default_pts)]
        for i, x in enumerate(pts):
            if x < -1e-9 or x > L + 1e-9:
                self.fail("observation_points", pts, f"point {x!r} m is outside the string [0, {L!r}] m")
        if len(set(pts)) != len(pts):
            self.fail("observation_points", pts, "points repeat")
        if 0.0 not in pts:
            self.fail("observation_points", pts, "must include the bit (0.0)")
        if self.engine == "fmu" and model == "fe" and len(pts) > SENSORS - 1:
            self.fail("observation_points", pts, f"at most {SENSORS - 1} points with the fmu engine (the DrillString "
                      f"FMU's {SENSORS} virtual sensors, one at the top)")
        protocol, pipe_point = self.analysis(t_end, sr, pts)
        case = Case(name=self.name, index=self.index, model=model, drive=drive, engine=self.engine, mass=mass,
                    geometry=geometry, damping=damping, c_hat=c_hat, xi=xi, friction=friction, rotary_speed=rot,
                    wob=wob, topdrive=td, t_end=t_end, communication_step=H, internal_step=h, sample_rate=sr,
                    observation_points=tuple(pts), protocol=protocol, pipe_point=pipe_point,
                    coupling_scheme=g("coupling_scheme", "gauss-seidel"),
                    extrapolate_inputs=bool(g("extrapolate_inputs", False)),
                    system_fmu=self.system_fmu(model, drive), ssp=ssp_file,
                    ssp_parameter_set=ssp_set, sweep=self.sw, raw=self.raw, well=well, point_inertias=points)
        if model == "reference":
            if case.wob_constant is None:
                self.fail("wob", g("wob"), "the reference model takes a constant weight on bit", "conflict")
        else:
            self.step_condition(case)
        return case

    def step_condition(self, case: Case):
        from ..integrate.stepper import Stepper

        wmax = float(max(case.wob.values)) if isinstance(case.wob, Table) else max(case.wob.value, case.wob.initial)
        try:
            st = Stepper(case.system(), case.friction, h=case.internal_step, topdrive=case.topdrive)
            st.check_step_condition(wmax)
        except ParameterError as e:
            key = "internal_step" if e.field == "h" else e.field
            self.fail(key, e.value, e.reason)

    def geometry(self) -> StringGeometry:
        secs = self.get("geometry.sections")
        if secs is None:
            npipe = self.get("geometry.pipe_elements", 64)
            ncol = self.get("geometry.collar_elements", 32)
            for k, n in (("geometry.pipe_elements", npipe), ("geometry.collar_elements", ncol)):
                if n < 1:
                    self.fail(k, n, "must be >= 1")
            return paper_string(npipe, ncol)
        for k in ("geometry.pipe_elements", "geometry.collar_elements"):
            if self.get(k) is not None:
                self.fail(k, self.get(k), "give the element counts in geometry.sections when sections are given",
                          "conflict")
        out = []
        base = self.where("geometry.sections")
        for i, s in enumerate(secs):
            sec = Section(s.get("name", f"section{i}"), float(s["length"]), float(s["outer_diameter"]),
                          float(s["inner_diameter"]), float(s.get("density", default("section.density"))),
                          float(s.get("shear_modulus", default("section.shear_modulus"))), int(s["elements"]),
                          contact_diameter=s.get("contact_diameter"))
            self.core(None, sec.validate, prefix=f"{base}[{i}].")   # the core checks, named by the scenario key
            out.append(sec)
        return StringGeometry(tuple(out))

    def point_inertias(self, geometry, model) -> tuple:
        """[[geometry.point_inertias]]: checked against the string (fe model; engine fmu: at most POINT_INERTIAS)."""
        pts = self.get("geometry.point_inertias")
        if not pts:
            return ()
        base = self.where("geometry.point_inertias")
        for bad, why in ((self.engine == "fmu" and len(pts) > POINT_INERTIAS, f"engine = 'fmu': at most "
                          f"{POINT_INERTIAS} point inertias (the DrillString FMU's slots point_inertia[k].*); use "
                          "engine = 'core'"), (model != "fe", f"model = {model!r}: point inertias need the fe model")):
            if bad:
                self.fail("geometry.point_inertias", len(pts), why, "conflict")
        out = []
        for i, p in enumerate(pts):
            pi = PointInertia(float(p["depth"]), float(p["inertia"]), p.get("name", f"point{i}"))
            self.core(None, pi.validate, geometry.length, prefix=f"{base}[{i}].")
            out.append(pi)
        return tuple(out)

    def damping(self, model):
        g = self.get
        xi = g("damping.xi")
        a, b = g("damping.alpha"), g("damping.beta")
        wi = g("damping.omega_i", default("damping.omega_i"))
        wj = g("damping.omega_j", default("damping.omega_j"))
        c_hat = self.core(None, check, "damping.c_hat", g("damping.c_hat", default("damping.c_hat")), "damping.c_hat")
        ea, eb = self.core("damping", rayleigh_coefficients, default("damping.xi") if xi is None else xi, wi, wj)
        if (a is None) != (b is None):
            k = "damping.beta" if b is None else "damping.alpha"
            self.fail(k, _NOVALUE, "alpha and beta go together", "missing")
        if a is not None:
            damping = self.core("damping", Rayleigh, float(a), float(b))
            if xi is not None:
                for k, x, e in (("damping.alpha", a, ea), ("damping.beta", b, eb)):
                    if abs(x - e) > 5e-3 * e:
                        self.fail(k, x, f"disagrees with xi = {xi!r} (Eq. 6 gives {e:.6g} with omega_i = {wi:.6g}, "
                                        f"omega_j = {wj:.6g}); fix one of them or drop xi")
        else:
            xi = default("damping.xi") if xi is None else xi
            damping = Rayleigh(ea, eb)
        if model != "fe":
            damping = None
        return damping, c_hat, (None if xi is None else float(xi))

    def well(self, geometry, model) -> Well | None:
        """[well]: a profile (its keys) or a survey (survey_md, survey_inclination, survey_azimuth), and the hole."""
        t = self.get("well")
        if t is None:
            return None
        if model != "fe":
            self.fail("well", sorted(t), f"model = {model!r}: a well needs the fe model", "conflict")
        hole = self.core("well", Hole, **{k: float(t[k]) for k in HOLE_KEYS if k in t})
        survey = [k for k in SURVEY_KEYS if k in t]
        if survey:
            profile = [k for k in t if k not in SURVEY_KEYS and k not in HOLE_KEYS]
            if profile:
                self.fail(f"well.{profile[0]}", t[profile[0]], "give a profile or a survey, not both", "conflict")
            if len(survey) != 3:
                miss = [k for k in SURVEY_KEYS if k not in t][0]
                self.fail(f"well.{miss}", _NOVALUE, "the survey needs md, inclination and azimuth", "missing")
            try:
                path = Survey(t["survey_md"], t["survey_inclination"], t["survey_azimuth"])
            except ParameterError as e:   # survey.<array>[k] -> well.survey_<array>
                self.fail("well.survey_" + e.field.split(".")[-1].split("[")[0], e.value, e.reason)
            if self.engine == "fmu" and len(path.md) > SURVEY_STATIONS:
                self.fail("well.survey_md", f"{len(path.md)} stations", f"engine = 'fmu': the DrillString FMUs take "
                          f"at most {SURVEY_STATIONS} survey stations", "conflict")
        else:
            path = self.core("well", Profile, **{k: float(t[k]) for k in PROFILE_KEYS if k in t})
        well = Well(path, hole)
        try:
            well.contact(geometry)
        except ParameterError as e:
            key = "well.survey_md" if e.field.startswith("survey.") else self.where("geometry.sections")
            self.fail(key, e.value, e.reason)
        return well

    def friction(self) -> BitRockFriction:
        given = {p.field: self.get(p.scenario) for p in SCHEMA
                 if p.group == "friction" and self.get(p.scenario) is not None}
        kw = {k: (v if isinstance(v, str) else float(v)) for k, v in given.items()}
        return self.core("friction", BitRockFriction, **kw)   # the core's defaults and checks

    def profile(self, key, unit):
        p = self.get(key)
        if p is None:
            self.fail(key, _NOVALUE, f"required: a ramp (value [{unit}], ramp_time [s]) or a table (times, values)",
                      "missing")
        ramp = [k for k in ("value", "ramp_time", "start", "initial") if k in p]
        table = [k for k in ("times", "values") if k in p]
        if ramp and table:
            self.fail(f"{key}.{table[0]}", p[table[0]], f"a profile is a ramp or a table, not both "
                      f"(also given: {key}.{ramp[0]})", "conflict")
        if table:
            if len(table) != 2:
                miss = "values" if "times" in p else "times"
                self.fail(f"{key}.{miss}", _NOVALUE, "times and values go together", "missing")
            t, y = p["times"], p["values"]
            if len(t) != len(y):
                self.fail(f"{key}.values", y, f"needs as many entries as times ({len(t)})")
            if any(x < 0 for x in t):
                self.fail(f"{key}.times", t, "must be >= 0")
            if any(b <= a for a, b in zip(t, t[1:])):
                self.fail(f"{key}.times", t, "must be strictly increasing")
            if any(x < 0 for x in y):
                self.fail(f"{key}.values", y, "must be >= 0")
            return Table(tuple(float(x) for x in t), tuple(float(x) for x in y))
        if "value" not in p:
            self.fail(f"{key}.value", _NOVALUE, "required (or give times and values)", "missing")
        for k in ("value", "ramp_time", "start", "initial"):
            if k in p and p[k] < 0:
                self.fail(f"{key}.{k}", p[k], "must be >= 0")
        return Ramp(float(p["value"]), float(p.get("ramp_time", 0.0)), float(p.get("start", 0.0)),
                    float(p.get("initial", 0.0)))

    def topdrive(self, geometry) -> TopDriveParams:
        t = dict(self.get("topdrive", {}) or {})
        kw = {k: (float(x) if not isinstance(x, str) else x) for k, x in t.items()}
        return self.core("topdrive", TopDriveParams.for_string, geometry, **kw)

    def analysis(self, t_end, sr, pts):
        g = self.get
        out = {}
        defaults = default_windows(t_end)
        for k, d in defaults.items():
            w = g(f"analysis.{k}")
            w = tuple(float(x) for x in (w if w is not None else d))
            if not 0 <= w[0] < w[1]:
                self.fail(f"analysis.{k}", list(w), "must be [start, end] with 0 <= start < end")
            if k != "steady_window" and w[1] > t_end + 1e-9:
                self.fail(f"analysis.{k}", list(w), f"ends after t_end = {t_end!r} s (set the window or t_end)")
            if k == "steady_window" and w[0] >= t_end:
                self.fail(f"analysis.{k}", list(w), f"starts at or after t_end = {t_end!r} s")
            out[k] = w
        pp = g("analysis.pipe_point")
        if pp is None:
            pp = pts[1] if len(pts) > 1 else pts[0]
        elif float(pp) not in pts:
            self.fail("analysis.pipe_point", pp, f"must be one of the observation points {pts}")
        return Protocol(out["statistics_window"], out["p2p_window"], out["steady_window"], sr), float(pp)


def _multiple(a, b) -> bool:
    n = a / b
    return round(n) >= 1 and abs(n - round(n)) < 1e-6
