"""The parameter schema: every user-facing parameter declared once.

One :class:`Parameter` per physical parameter: its core field (the attribute of the core's
dataclass), its scenario key, its FMU variable name(s), unit, default, bounds and a one-line
description.  Everything else is derived from this table:

* the core dataclasses take their defaults from it (``default("friction.mu_static")``);
* scenario files are validated against its keys and defaults (``drillstring.studies.scenario``);
* the FMUs declare their parameters from it (``fmu_parameters(model)``), with unit, min, max;
* the FMU variables map back to the core fields through it (``core_fields(model, values)``);
* the parameter tables in docs/scenarios.md and docs/fmu.md are checked against it
  (``markdown_table``; tests/test_parameters_schema.py).

Bounds are what the core accepts on its own (``check(name, value)``: ``lower``/``upper`` inclusive,
``lower_open``/``upper_open`` exclusive); relations between parameters (mu_c <= mu_s, d < D,
omega_i != omega_j) are checked by the core classes, which raise :class:`ParameterError` naming the
core field; callers map that field back to their own name (FMU variable or scenario key) with
:func:`fmu_name` and :func:`scenario_key`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ParameterError

PAPER_OMEGA_I = 2.0 * math.pi * 0.19188  # [rad/s] = 1.205618: the paper prints 1.2056; Table 6 follows from 2 pi f_1
PAPER_OMEGA_J = 44.2                     # [rad/s] the paper's omega_j (about the tenth mode)

FMU_MODELS = ("DrillString", "DrillStringLumped", "TopDrive")   # the FMUs the build makes (native and pythonfmu)
STRING_MODELS = FMU_MODELS[:2]
# the drilling system as one native FMU: the top drive and the FE string in one core stepper (the monolithic
# truth).  It carries every variable of its parts except the inputs that couple them inside (models_of)
SYSTEM_MODEL = "DrillingSystem"
SYSTEM_PARTS = ("DrillString", "TopDrive")
SYSTEM_INTERNAL = ("input.rotary_speed", "input.load_torque")   # TopDrive.rotary_speed, DrillString.surface_torque
NATIVE_MODELS = FMU_MODELS + (SYSTEM_MODEL,)   # the native FMUs the build makes

# the physical ranges the FMUs accept for their inputs and step (see Parameter.fmu_range)
SPEED_MAX = 100.0   # [rad/s] abs(rotary speed) and abs(speed set-point) (955 rpm; rigs turn < 250 rpm)
WOB_MAX = 1e6       # [N] weight on bit (100 t; field values < 50 t)
TORQUE_MAX = 1e7    # [N.m] abs(load torque) and torque limit of the top drive (field values < 1e5)
H_MIN, H_MAX = 1e-6, 0.1  # [s] internal step h

# the communication grid of every FMU (docs/fmu.md, "Communication steps and the maximum step").
# The FMU's own time is always t0 + n h (n internal steps); the host's clock carries its own rounding
# (accumulated t += dt, float32 time, rounded steps), which FMI 3.0 section 4.2.1 leaves to the FMU to absorb:
# * a communication step size dt is accepted within GRID_TOLERANCE * h + STEP_RELATIVE_TOLERANCE * dt of a whole
#   multiple k >= 0 of h, and the FMU advances exactly k internal steps (k = 0: a remnant of the host's clock, such
#   as OMSimulator's last 1e-13 s step: the host's clock moves on, the FMU's time stays);
# * a communication point t is accepted when it lies within POINT_TOLERANCE * h of the FMU's time t0 + n h, or of
#   the host's own expected point (its previous accepted point plus its previous step size, i.e. the host's
#   clock); both bounds are absolute, so the rule is the same at every t.  A real jump back or forward is refused;
# * with a stop time defined at set-up, a step whose end t + dt lies beyond stopTime + POINT_TOLERANCE * h is
#   refused (FMI 3.0 section 2.3.2), so the last step of a host that rounds still lands;
# * a start time beyond START_TIME_MAX in magnitude, or whose double spacing exceeds START_SPACING_LIMIT * h, is
#   refused (the grid t0 + n h could not be represented there).
GRID_TOLERANCE = 1e-6     # relative to h: a step size this close to a multiple of h is snapped to it
STEP_RELATIVE_TOLERANCE = 2.0 ** -23   # relative to dt: a step size rounded to float32 (half its spacing is 2^-24 dt)
POINT_TOLERANCE = 0.5     # fraction of h: how far a communication point may lie from the FMU's time or the host's clock
START_SPACING_LIMIT = 0.25  # fraction of h: the largest double spacing allowed at |startTime|
START_TIME_MAX = 1e12      # [s] the largest |startTime| (31,700 years)
# internal steps one doStep may run (a longer step is refused: split it); about 10 s of wall time per call at the
# measured cost of an internal step (pythonfmu ~4.6 us, native ~0.5-1 us at 96 elements; docs/results/)
MAX_STEPS_PYTHONFMU = 2_000_000
MAX_STEPS_NATIVE = 10_000_000
ALL_MODELS = FMU_MODELS


@dataclass(frozen=True)
class Parameter:
    """One declared parameter.

    name         schema name "<group>.<field>" (the core field is the part after the dot)
    unit         SI unit ("1" for dimensionless, "" where the unit depends on another parameter)
    default      default value (float, int, bool or str)
    description  one line: what it is
    lower, upper bounds (None: none); inclusive unless lower_open / upper_open
    scenario     scenario-file key (None: not a scenario key)
    fmu          FMU variable name (None: not an FMU parameter); models: the FMUs that carry it
    choices      for enumerations: the allowed values (scenario strings); fmu_codes: their FMU integers
    fmu_range    (min, max) an FMU accepts and declares in its modelDescription: the physical range of
                 a drilling system (wider than any rig, narrow enough that no accepted value can
                 overflow the arithmetic); the core's own bounds still apply inside it
    """

    name: str
    unit: str
    default: object
    description: str
    lower: float | None = None
    upper: float | None = None
    lower_open: bool = False
    upper_open: bool = False
    scenario: str | None = None
    fmu: str | None = None
    models: tuple = ()
    choices: tuple = ()
    fmu_codes: tuple = ()
    fmu_range: tuple | None = None

    @property
    def group(self) -> str:
        return self.name.split(".")[0]

    @property
    def field(self) -> str:
        return self.name.split(".", 1)[1]

    @property
    def kind(self) -> type:
        return type(self.default)

    def bounds_text(self) -> str:
        """The bounds as a user reads them, e.g. '> 0', '0 <= x < 1', '' (none)."""
        lo = None if self.lower is None else ("<" if self.lower_open else "<=")
        hi = None if self.upper is None else ("<" if self.upper_open else "<=")
        if self.choices:
            return "one of " + ", ".join(map(str, self.choices))
        if lo and hi:
            return f"{_num(self.lower)} {lo} x {hi} {_num(self.upper)}"
        if lo:
            return ("> " if self.lower_open else ">= ") + _num(self.lower)
        if hi:
            return ("< " if self.upper_open else "<= ") + _num(self.upper)
        return ""


def _num(x) -> str:
    if isinstance(x, float):
        short = f"{x:g}"
        return short if float(short) == x else repr(x)
    return str(x)


def _p(name, unit, default, description, lower=None, upper=None, lower_open=False, upper_open=False,
       scenario=None, fmu=None, models=(), choices=(), fmu_codes=(), fmu_range=None):
    return Parameter(name, unit, default, description, lower, upper, lower_open, upper_open,
                     scenario, fmu, models, choices, fmu_codes, fmu_range)


# section geometry/material: one template, instantiated for the pipe (top) and the collars (bit) of the lumped model
SECTION_FIELDS = (
    # field, unit, default pipe, default collar, bounds (lower, open), FMU range, description
    ("length", "m", 2000.0, 150.0, (0.0, True), (1.0, 20000.0), "length of the {what}"),
    ("outer_diameter", "m", 0.1270, 0.2286, (0.0, True), (0.01, 2.0), "outer diameter D of the {what}"),
    ("inner_diameter", "m", 0.1086, 0.0762, (0.0, False), (0.0, 2.0), "inner diameter d of the {what} (0 <= d < D)"),
    ("density", "kg/m3", 7850.0, 7850.0, (0.0, True), (500.0, 30000.0), "density rho of the {what}"),
    ("shear_modulus", "Pa", 7.96e10, 7.96e10, (0.0, True), (1e8, 1e12), "shear modulus G of the {what}"),
)
SECTIONS = (("pipe", "drill pipe section (top)"), ("collar", "drill collar section (BHA, at the bit)"))

# The DrillString FMUs' string: SECTION_SLOTS section slots from the top (FMI 2.0: section[k].<field>; FMI 3.0:
# arrays section.<field> of n_sections <= SECTION_SLOTS entries), a mesh of at most MAX_NODES nodes, and SENSORS
# virtual sensors at measured depths (FMI 2.0 outputs that do not depend on the mesh).  Changing them needs no rebuild.
SECTION_SLOTS = 8
MAX_NODES = 2001      # node limit of the DrillString FMUs: 2000 elements (FMI 3.0: the size of node_speed's slot block)
# DrillString's solver_form = auto takes the modal form up to this many nodes (and no wall contact): its set-up is
# O(n^2) (bisection + inverse iteration, ~0.1 s at 400 elements, 1-2 s at 2000) and a sensor reads O(n) per step,
# while the tridiagonal form sets up in O(n); docs/results/core_step.md
MODAL_AUTO_MAX_NODES = 401
SENSORS = 16          # the top plus the 13 observation points of the paper's Tables 4, 5, 7 (analysis.protocol), with room
SLOT_FIELDS = (
    # field, unit, default slot 1, slot 2, slots 3.., bounds (lower, open), FMU range, description
    ("length", "m", 2000.0, 150.0, 0.0, (0.0, False), (0.0, 20000.0),
     "length of section {k} (0: slot unused; the used slots fill the slots from the top)"),
    ("outer_diameter", "m", 0.1270, 0.2286, 0.1270, (0.0, True), (0.01, 2.0), "outer diameter D of section {k}"),
    ("inner_diameter", "m", 0.1086, 0.0762, 0.1086, (0.0, False), (0.0, 2.0),
     "inner diameter d of section {k} (0 <= d < D)"),
    ("contact_diameter", "m", 0.0, 0.0, 0.0, (0.0, False), (0.0, 2.0),
     "contact (tool-joint) diameter of section {k}, >= D (0: equal to D)"),
    ("density", "kg/m3", 7850.0, 7850.0, 7850.0, (0.0, True), (500.0, 30000.0), "density rho of section {k}"),
    ("shear_modulus", "Pa", 7.96e10, 7.96e10, 7.96e10, (0.0, True), (1e8, 1e12), "shear modulus G of section {k}"),
    ("elements", "1", 64, 32, 10, (1, False), (1, MAX_NODES - 1), "number of finite elements of section {k}"),
)
# point-inertia slots (a lab rig's disk, a heavy BHA tool): point_inertia[k].depth and .inertia, k = 1 .. POINT_INERTIAS
# (FMI 3.0: the arrays point_inertia.depth and point_inertia.inertia of POINT_INERTIAS entries); inertia 0: slot unused
POINT_INERTIAS = 4
PAPER_STRING_LENGTH = 2150.0  # [m] slot 1 + slot 2 of the defaults (the sensors' default depths: evenly, top to bit)


def _sections():
    out = []
    for k, (prefix, what) in enumerate(SECTIONS):
        for field, unit, d_pipe, d_collar, (lo, lo_open), rng, text in SECTION_FIELDS:
            out.append(_p(f"{prefix}.{field}", unit, (d_pipe, d_collar)[k], text.format(what=what), lower=lo,
                          lower_open=lo_open, fmu=f"{prefix}_{field}", models=("DrillStringLumped",), fmu_range=rng))
    return out


def slot_name(k: int, field: str) -> str:
    """The schema and FMI 2.0 name of a field of section slot k (1-based), e.g. section[3].length."""
    return f"section[{k}].{field}"


def sensor_name(k: int, field: str) -> str:
    """The schema and FMI 2.0 name of a field of virtual sensor k (1-based), e.g. sensor[2].depth."""
    return f"sensor[{k}].{field}"


def point_inertia_name(k: int, field: str) -> str:
    """The schema and FMI 2.0 name of a field of point-inertia slot k (1-based), e.g. point_inertia[2].depth."""
    return f"point_inertia[{k}].{field}"


def _slots():
    out = []   # field by field, so that each field's slots have consecutive value references (FMI 3.0 arrays)
    for field, unit, d1, d2, d_rest, (lo, lo_open), rng, text in SLOT_FIELDS:
        for k in range(1, SECTION_SLOTS + 1):
            out.append(_p(slot_name(k, field), unit, (d1, d2, d_rest)[min(k, 3) - 1], text.format(k=k), lower=lo,
                          lower_open=lo_open, fmu=slot_name(k, field), models=("DrillString",), fmu_range=rng))
    for k in range(1, SENSORS + 1):
        out.append(_p(sensor_name(k, "depth"), "m", PAPER_STRING_LENGTH * (k - 1) / (SENSORS - 1),   # top .. bit
                      f"measured depth of virtual sensor {k} from the top (0 <= depth <= the string's length)",
                      lower=0.0, fmu=sensor_name(k, "depth"), models=("DrillString",),
                      fmu_range=(0.0, SECTION_SLOTS * 20000.0)))
    for field, unit, text, rng in (
            ("depth", "m", "measured depth of point inertia {k} from the top, 0 <= depth <= the string's length (split "
             "between the two nodes of its element by linear interpolation)", (0.0, SECTION_SLOTS * 20000.0)),
            ("inertia", "kg.m2", "polar mass moment of inertia of point inertia {k}, added to the mass matrix diagonal "
             "with its alpha share of the Rayleigh damping (0: slot unused)", (0.0, 1e6))):
        for k in range(1, POINT_INERTIAS + 1):
            out.append(_p(point_inertia_name(k, field), unit, 0.0, text.format(k=k), lower=0.0,
                          fmu=point_inertia_name(k, field), models=("DrillString",), fmu_range=rng))
    return out


# The DrillString FMUs' well (the [well] table of a scenario): the hole and the parametric profile (well.*), or survey
# stations: FMI 2.0 the String well.survey, FMI 3.0 the arrays survey.* of n_stations entries (0: the profile).
SURVEY_STATIONS = 200   # the most survey stations an FMU takes
DEPTH_MAX = SECTION_SLOTS * 20000.0   # [m] the longest string of the section slots
SURVEY_ARRAYS: tuple = (   # FMI 3.0 DrillString only (value slots: SURVEY_STATIONS each)
    _p("survey.md", "m", 0.0, "measured depth of the survey stations from the string's top: 0 first, increasing, the last "
       "at or below the string's length", lower=0.0, fmu="survey.md", models=("DrillString",), fmu_range=(0.0, DEPTH_MAX)),
    _p("survey.inclination", "rad", 0.0, "inclination of the survey stations (0 vertical)", lower=0.0, upper=math.pi,
       fmu="survey.inclination", models=("DrillString",), fmu_range=(0.0, math.pi)),
    _p("survey.azimuth", "rad", 0.0, "azimuth of the survey stations", fmu="survey.azimuth", models=("DrillString",),
       fmu_range=(-2.0 * math.pi, 2.0 * math.pi)),
)

SCHEMA: tuple = tuple(_sections()) + tuple(_slots()) + (
    # ---- sections (the scenario's [[geometry.sections]] entries; DrillString has section[k].*, DrillStringLumped
    #      pipe_* and collar_*)
    _p("section.density", "kg/m3", 7850.0, "steel density rho of a section", lower=0.0, lower_open=True,
       scenario="geometry.sections[].density"),
    _p("section.shear_modulus", "Pa", 7.96e10, "shear modulus G of a section", lower=0.0, lower_open=True,
       scenario="geometry.sections[].shear_modulus"),
    # ---- bit-rock friction (paper Eq. 1-2, 11-12)
    _p("friction.mu_static", "1", 0.8, "static friction coefficient mu_s of the bit-rock contact", lower=0.0,
       lower_open=True, scenario="friction.mu_static", fmu="mu_static", models=STRING_MODELS, fmu_range=(0.0, 10.0)),
    _p("friction.mu_kinetic", "1", 0.5, "kinetic (Coulomb) friction coefficient mu_c, 0 < mu_c <= mu_s",
       lower=0.0, lower_open=True, scenario="friction.mu_kinetic", fmu="mu_kinetic", models=STRING_MODELS, fmu_range=(0.0, 10.0)),
    _p("friction.decay", "", 0.9,
       "decay coefficient gamma of mu(v) = mu_c + (mu_s - mu_c) exp(-gamma v): s/rad when friction_speed = "
       "angular (v = bit angular speed), s/m when slip_rate (v = R_b abs(omega_b))",
       lower=0.0, scenario="friction.gamma", fmu="gamma", models=STRING_MODELS, fmu_range=(0.0, 1000.0)),
    _p("friction.bit_radius", "m", 0.1555, "bit radius R_b", lower=0.0, lower_open=True,
       scenario="friction.bit_radius", fmu="bit_radius", models=STRING_MODELS, fmu_range=(0.005, 1.0)),
    _p("friction.friction_speed", "", "angular",
       "speed the friction decay uses: angular = bit angular speed [rad/s] (paper Eq. 2), slip_rate = "
       "R_b abs(omega_b) [m/s]", scenario="friction.friction_speed", fmu="friction_speed", models=STRING_MODELS, fmu_range=(0, 1),
       choices=("angular", "slip_rate"), fmu_codes=(0, 1)),
    _p("friction.stick_velocity", "rad/s", 1e-6, "Karnopp band V_d of the RK45 reference model",
       lower=0.0, lower_open=True, scenario="friction.stick_velocity"),
    # ---- Rayleigh damping (paper Eq. 3-6) and the lumped model's damping
    _p("fmu.damping_from_ratio", "", True, "true: Rayleigh coefficients from xi, omega_i, omega_j (paper Eq. 6); "
       "false: rayleigh_alpha and rayleigh_beta are used as given", fmu="damping_from_ratio", models=("DrillString",)),
    _p("damping.xi", "1", 0.03, "damping ratio xi at omega_i and omega_j", lower=0.0, upper=1.0,
       lower_open=True, upper_open=True, scenario="damping.xi", fmu="xi", models=("DrillString",), fmu_range=(0.0, 1.0)),
    _p("damping.omega_i", "rad/s", PAPER_OMEGA_I, "first angular frequency of the Rayleigh fit (the paper's "
       "2 pi 0.19188 Hz)",
       lower=0.0, lower_open=True, scenario="damping.omega_i", fmu="omega_i", models=("DrillString",), fmu_range=(0.001, 100000.0)),
    _p("damping.omega_j", "rad/s", PAPER_OMEGA_J, "second angular frequency of the Rayleigh fit, != omega_i",
       lower=0.0, lower_open=True, scenario="damping.omega_j", fmu="omega_j", models=("DrillString",), fmu_range=(0.001, 100000.0)),
    _p("damping.alpha", "1/s", None, "mass-proportional Rayleigh coefficient alpha (default: from xi)",
       lower=0.0, scenario="damping.alpha", fmu="rayleigh_alpha", models=("DrillString",), fmu_range=(0.0, 1000.0)),
    _p("damping.beta", "s", None, "stiffness-proportional Rayleigh coefficient beta (default: from xi)",
       lower=0.0, scenario="damping.beta", fmu="rayleigh_beta", models=("DrillString",), fmu_range=(0.0, 10.0)),
    _p("fmu.lumped_mass", "", False, "false: consistent FE mass matrix (default); true: lumped (diagonal) mass "
       "matrix", fmu="lumped_mass", models=("DrillString",)),
    _p("fmu.solver_form", "", "auto", "the stepper's form (the same scheme; agreement: docs/native_fmus.md): auto = "
       f"the modal form up to {MODAL_AUTO_MAX_NODES - 1} elements in a vertical well with the top speed prescribed, "
       "else the tridiagonal LDL' form; tridiagonal; modal (friction at the bit only: refused in a deviated well or "
       "with a top drive)", fmu="solver_form", models=("DrillString",),
       choices=("auto", "tridiagonal", "modal"), fmu_codes=(0, 1, 2), fmu_range=(0, 2)),
    _p("damping.c_hat", "N.m.s/rad/m", 0.0378,
       "viscous damping per unit pipe length of the lumped model (c_p = c_hat L_p/4, c_b = c_hat L_p/8)",
       lower=0.0, scenario="damping.c_hat", fmu="c_hat", models=("DrillStringLumped",), fmu_range=(0.0, 10000.0)),
    # ---- top drive
    _p("topdrive.inertia", "kg.m2", 2900.0, "top-drive inertia at the quill", lower=0.0, lower_open=True,
       scenario="topdrive.inertia", fmu="inertia", models=("TopDrive",), fmu_range=(0.001, 1000000.0)),
    _p("topdrive.motor_inertia", "kg.m2", 0.0,
       "motor rotor inertia (reflected to the quill as gear_ratio^2 * motor_inertia)", lower=0.0,
       scenario="topdrive.motor_inertia", fmu="motor_inertia", models=("TopDrive",), fmu_range=(0.0, 10000.0)),
    _p("topdrive.gear_ratio", "1", 1.0, "motor speed / quill speed", lower=0.0, lower_open=True,
       scenario="topdrive.gear_ratio", fmu="gear_ratio", models=("TopDrive",), fmu_range=(0.01, 100.0)),
    _p("topdrive.mode", "", "stiff",
       "controller tuning: stiff = high-gain PI (kp = J w_c, ki = kp w_c / 5); soft = SoftSpeed/SoftTorque "
       "(kp = pipe_impedance, ki = (2 pi f_s)^2 J)", scenario="topdrive.mode", fmu="soft_mode",
       models=("TopDrive",), choices=("stiff", "soft"), fmu_codes=(False, True)),
    _p("fmu.gains_from_mode", "", True, "true: kp, ki and torque_feedback from the controller; false: the kp, "
       "ki and torque_feedback parameters are used", fmu="gains_from_mode", models=("TopDrive",)),
    _p("topdrive.kp", "N.m.s/rad", None, "proportional gain (default: from mode)", lower=0.0,
       scenario="topdrive.kp", fmu="kp", models=("TopDrive",), fmu_range=(0.0, 1000000000.0)),
    _p("topdrive.ki", "N.m/rad", None, "integral gain (default: from mode)", lower=0.0,
       scenario="topdrive.ki", fmu="ki", models=("TopDrive",), fmu_range=(0.0, 10000000000.0)),
    _p("topdrive.torque_limit", "N.m", 60000.0, "maximum abs(motor torque) at the quill", lower=0.0,
       lower_open=True, scenario="topdrive.torque_limit", fmu="torque_limit", models=("TopDrive",), fmu_range=(0.001, TORQUE_MAX)),
    _p("topdrive.lag", "s", 0.01, "drive-torque time constant (0: none)", lower=0.0,
       scenario="topdrive.lag", fmu="lag", models=("TopDrive",), fmu_range=(0.0, 100.0)),
    _p("topdrive.pipe_impedance", "N.m.s/rad", None,
       "characteristic impedance zeta = I_p sqrt(G rho) of the drill pipe, the soft mode's kp "
       "(default: from the string's top section)", lower=0.0, lower_open=True, fmu="pipe_impedance",
       models=("TopDrive",), fmu_range=(0.001, 10000000.0)),
    _p("topdrive.stick_slip_frequency", "Hz", 0.178, "stick-slip frequency f_s the soft tuning damps",
       lower=0.0, lower_open=True, scenario="topdrive.stick_slip_frequency", fmu="stick_slip_frequency",
       models=("TopDrive",), fmu_range=(0.001, 100.0)),
    _p("topdrive.stiff_bandwidth", "rad/s", 20.0, "speed-loop bandwidth w_c of the stiff tuning", lower=0.0,
       lower_open=True, scenario="topdrive.stiff_bandwidth", fmu="stiff_bandwidth", models=("TopDrive",), fmu_range=(0.001, 10000.0)),
    _p("topdrive.bearing_damping", "N.m.s/rad", 0.0, "viscous loss of the top drive to ground", lower=0.0,
       scenario="topdrive.bearing_damping", fmu="bearing_damping", models=("TopDrive",), fmu_range=(0.0, 10000000.0)),
    _p("topdrive.controller", "", "stiff",
       "speed controller e = w_set - w_meas - Z BP(s) tau_meas, T_c = kp e + ki int e dt (docs/topdrive.md): stiff "
       "(kp = J w_c, ki = kp w_c / 5), soft_speed (= mode soft: kp = zeta, ki = (2 pi f_s)^2 J), soft_torque "
       "(kp = 4 zeta, ki = (2 pi f_s)^2 J), z_torque (kp = 100 zeta, ki = 5 J, Z = 1/zeta); stiff with mode soft is "
       "soft_speed", scenario="topdrive.controller", fmu="controller", models=("TopDrive",), fmu_range=(0, 3),
       choices=("stiff", "soft_speed", "soft_torque", "z_torque"), fmu_codes=(0, 1, 2, 3)),
    _p("topdrive.encoder_lag", "s", 0.0, "time constant t_enc of the speed encoder's first-order filter (0: none)",
       lower=0.0, scenario="topdrive.encoder_lag", fmu="encoder_lag", models=("TopDrive",), fmu_range=(0.0, 100.0)),
    _p("topdrive.torque_feedback", "rad/(N.m.s)", None, "torque feedback Z on the band-passed measured string "
       "torque (default: 1/pipe_impedance for z_torque, 0 otherwise)", lower=0.0,
       scenario="topdrive.torque_feedback", fmu="torque_feedback", models=("TopDrive",), fmu_range=(0.0, 10.0)),
    _p("topdrive.highpass_time", "s", 10.0, "time constant t_hp of the band-pass's high-pass (with Z > 0)",
       lower=0.0, lower_open=True, scenario="topdrive.highpass_time", fmu="highpass_time", models=("TopDrive",),
       fmu_range=(0.001, 10000.0)),
    _p("topdrive.lowpass_time", "s", 0.001, "time constant t_lp of the band-pass's low-pass (with Z > 0)",
       lower=0.0, lower_open=True, scenario="topdrive.lowpass_time", fmu="lowpass_time", models=("TopDrive",),
       fmu_range=(1e-06, 100.0)),
    # ---- point inertias at given depths (a lab rig's disk, a heavy BHA tool): [[geometry.point_inertias]], core engine
    _p("point_inertia.depth", "m", None, "measured depth of a point inertia from the top, 0 <= depth <= the string's "
       "length; split between the two nodes of its element by linear interpolation (on a node: all of it there)",
       lower=0.0, scenario="geometry.point_inertias[].depth"),
    _p("point_inertia.inertia", "kg.m2", None, "polar mass moment of inertia of a point inertia, added to the mass "
       "matrix diagonal", lower=0.0, lower_open=True, scenario="geometry.point_inertias[].inertia"),
    # ---- the equivalent string of a calibration (drillstring calibrate): factors the calibrated scenario writes into
    #      every section's shear modulus and density
    _p("calibration.stiffness_scale", "1", 1.0, "factor on the shear modulus G of every section (torsional stiffness)",
       lower=0.0, lower_open=True),
    _p("calibration.inertia_scale", "1", 1.0, "factor on the density of every section (distributed inertia)",
       lower=0.0, lower_open=True),
    # ---- the well: path (parametric profile; survey stations in model/well.py), hole, wall contact
    _p("section.contact_diameter", "m", None, "contact diameter of a section with the borehole wall (tool-joint "
       "OD; default: the outer diameter), >= outer diameter", lower=0.0, lower_open=True,
       scenario="geometry.sections[].contact_diameter"),
    _p("well.mud_density", "kg/m3", 1200.0, "mud density rho_mud (buoyancy factor 1 - rho_mud / rho of the string)",
       lower=0.0, scenario="well.mud_density",
       fmu="well.mud_density", models=("DrillString",), fmu_range=(0.0, 5000.0)),
    _p("well.shoe_depth", "m", 0.0, "measured depth of the casing shoe: cased hole above, open hole below",
       lower=0.0, scenario="well.shoe_depth",
       fmu="well.shoe_depth", models=("DrillString",), fmu_range=(0.0, DEPTH_MAX)),
    _p("well.mu_static_cased", "1", 0.25, "static wall friction coefficient in the cased hole", lower=0.0,
       scenario="well.mu_static_cased",
       fmu="well.mu_static_cased", models=("DrillString",), fmu_range=(0.0, 10.0)),
    _p("well.mu_kinetic_cased", "1", 0.2, "kinetic wall friction coefficient in the cased hole, <= static",
       lower=0.0, scenario="well.mu_kinetic_cased",
       fmu="well.mu_kinetic_cased", models=("DrillString",), fmu_range=(0.0, 10.0)),
    _p("well.mu_static_open", "1", 0.35, "static wall friction coefficient in the open hole", lower=0.0,
       scenario="well.mu_static_open",
       fmu="well.mu_static_open", models=("DrillString",), fmu_range=(0.0, 10.0)),
    _p("well.mu_kinetic_open", "1", 0.3, "kinetic wall friction coefficient in the open hole, <= static",
       lower=0.0, scenario="well.mu_kinetic_open",
       fmu="well.mu_kinetic_open", models=("DrillString",), fmu_range=(0.0, 10.0)),
    _p("well.kickoff_depth", "m", 0.0, "profile: measured depth where the build starts", lower=0.0,
       scenario="well.kickoff_depth",
       fmu="well.kickoff_depth", models=("DrillString",), fmu_range=(0.0, DEPTH_MAX)),
    _p("well.build_rate", "rad/m", 3.0 * math.pi / 180.0 / 30.0, "profile: build rate (3 deg/30 m)", lower=0.0,
       lower_open=True, scenario="well.build_rate",
       fmu="well.build_rate", models=("DrillString",), fmu_range=(1e-06, 1.0)),
    _p("well.hold_inclination", "rad", 0.0, "profile: inclination of the hold section (0: vertical well)",
       lower=0.0, upper=math.pi, scenario="well.hold_inclination",
       fmu="well.hold_inclination", models=("DrillString",), fmu_range=(0.0, math.pi)),
    _p("well.azimuth", "rad", 0.0, "profile: azimuth of the well's vertical plane", scenario="well.azimuth",
       fmu="well.azimuth", models=("DrillString",), fmu_range=(-2.0 * math.pi, 2.0 * math.pi)),
    _p("well.drop_depth", "m", 0.0, "profile: measured depth where the drop starts (with drop_rate > 0), at or "
       "below the end of the build", lower=0.0, scenario="well.drop_depth",
       fmu="well.drop_depth", models=("DrillString",), fmu_range=(0.0, DEPTH_MAX)),
    _p("well.drop_rate", "rad/m", 0.0, "profile: drop rate (0: no drop, a J profile; > 0: an S profile)",
       lower=0.0, scenario="well.drop_rate",
       fmu="well.drop_rate", models=("DrillString",), fmu_range=(0.0, 1.0)),
    _p("well.final_inclination", "rad", 0.0, "profile: inclination at the end of the drop, < hold_inclination",
       lower=0.0, upper=math.pi, scenario="well.final_inclination",
       fmu="well.final_inclination", models=("DrillString",), fmu_range=(0.0, math.pi)),
    _p("well.survey", "", "", f"survey stations, one per line \"md inclination azimuth\" in m, deg, deg (a first line "
       f"\"units m rad rad\": in rad), md from 0 increasing to at least the string's length, at most {SURVEY_STATIONS} "
       "stations; empty: the profile well.kickoff_depth ... (FMI 2.0; FMI 3.0 has the arrays survey.*)",
       fmu="well.survey", models=("DrillString",)),
    # ---- the fixed-step scheme
    _p("stepper.h", "s", 5e-4, "internal time step; communication steps must be whole multiples of it",
       lower=0.0, lower_open=True, scenario="internal_step", fmu="h", models=ALL_MODELS, fmu_range=(H_MIN, H_MAX)),
    # ---- the paper's analysis protocol (section 4), for the paper's 110 s runs
    _p("analysis.statistics_window", "s", (10.0, 110.0), "[start, end] of mean, std, spectrum, stuck fraction",
       scenario="analysis.statistics_window"),
    _p("analysis.p2p_window", "s", (70.0, 90.0), "[start, end] of the peak-to-peak amplitude",
       scenario="analysis.p2p_window"),
    _p("analysis.steady_window", "s", (70.0, 110.0), "[start, end] of the stick-slip verdict, SSI, peak, period",
       scenario="analysis.steady_window"),
)

# calibration (drillstring.calibrate): the range the optimiser is confined to and its starts are spread over, within the
# declared bounds above (tests/test_calibrate.py checks that); the optimiser works in the logarithm of each parameter
FIT_RANGES = {
    "friction.mu_static": (0.1, 2.0),
    "friction.mu_kinetic": (0.05, 2.0),    # and <= mu_static: fitted together, as mu_static and the ratio mu_k / mu_s
    "friction.decay": (0.05, 20.0),        # s/rad (angular) or s/m (slip_rate)
    "damping.xi": (0.003, 0.3),
    "calibration.stiffness_scale": (0.5, 2.0),
    "calibration.inertia_scale": (0.5, 2.0),
}
FIT_RELATIVE_RANGES = {"point_inertia.inertia": (0.2, 5.0)}   # factors on the scenario's own value
FIT_RATIO_RANGE = (0.1, 1.0)               # mu_kinetic / mu_static when both are fitted


# calculated FMU parameters: FMU variable -> (unit, description, the schema parameters it depends on)
_GAIN_INPUTS = ("topdrive.inertia", "topdrive.motor_inertia", "topdrive.gear_ratio", "topdrive.mode",
                "topdrive.controller",
                "fmu.gains_from_mode", "topdrive.pipe_impedance", "topdrive.stick_slip_frequency",
                "topdrive.stiff_bandwidth")
CALCULATED = {
    "kp_used": ("N.m.s/rad", "proportional gain in use", _GAIN_INPUTS + ("topdrive.kp",)),
    "ki_used": ("N.m/rad", "integral gain in use", _GAIN_INPUTS + ("topdrive.ki",)),
}

# the FMU inputs (start 0; the FMUs refuse a step with a value outside fmu_range)
INPUTS: tuple = (
    _p("input.rotary_speed", "rad/s", 0.0, "rotary table (top) angular speed, prescribed", fmu="rotary_speed",
       models=STRING_MODELS, fmu_range=(-SPEED_MAX, SPEED_MAX)),
    _p("input.wob", "N", 0.0, "weight on bit", fmu="wob", models=STRING_MODELS, fmu_range=(0.0, WOB_MAX)),
    _p("input.speed_setpoint", "rad/s", 0.0, "quill speed set-point of the speed controller",
       fmu="speed_setpoint", models=("TopDrive",), fmu_range=(-SPEED_MAX, SPEED_MAX)),
    _p("input.load_torque", "N.m", 0.0, "torque the string loads the quill with; connect to "
       "DrillString.surface_torque", fmu="load_torque", models=("TopDrive",), fmu_range=(-TORQUE_MAX, TORQUE_MAX)),
)

# FMI 3.0 DrillString: the structural parameters (causality structuralParameter, variability fixed, UInt64) that
# size its arrays: section.<field> has n_sections entries, node_speed and node_contact_torque n_nodes.  FMI 3.0 gives a dimension as one
# variable's value, not a sum, so n_nodes is its own parameter, checked at exitInitializationMode against
# 1 + the sum of section.elements (the refusal names both values).
STRUCTURAL: tuple = (
    _p("structure.n_sections", "1", 2, f"number of sections (the size of the section arrays, 1 .. {SECTION_SLOTS})",
       lower=1, upper=SECTION_SLOTS, fmu="n_sections", models=("DrillString",), fmu_range=(1, SECTION_SLOTS)),
    _p("structure.n_nodes", "1", 97, f"number of FE nodes = 1 + the sum of section.elements (the size of "
       f"node_speed, 2 .. {MAX_NODES})", lower=2, upper=MAX_NODES, fmu="n_nodes", models=("DrillString",),
       fmu_range=(2, MAX_NODES)),
    _p("structure.n_stations", "1", 0, f"number of survey stations (the size of the survey arrays, 0 .. "
       f"{SURVEY_STATIONS}; 0: no survey, the well is the profile well.kickoff_depth ...)", lower=0,
       upper=SURVEY_STATIONS, fmu="n_stations", models=("DrillString",), fmu_range=(0, SURVEY_STATIONS)),
)
ARRAY_DIMENSIONS = {"section": "n_sections", "node_speed": "n_nodes", "survey": "n_stations",
                    "node_contact_torque": "n_nodes"}   # FMI 3.0 array (prefix) -> its size

BY_NAME = {p.name: p for p in SCHEMA + INPUTS + STRUCTURAL + SURVEY_ARRAYS}


def parameter(name: str) -> Parameter:
    try:
        return BY_NAME[name]
    except KeyError:
        raise KeyError(f"no parameter {name!r} in the schema") from None


def default(name: str):
    """The declared default of a parameter."""
    return parameter(name).default


def check(name: str, value, label: str | None = None):
    """``value`` as a float if it is finite and within the declared bounds, else ParameterError naming
    ``label`` (default: the core field)."""
    p = parameter(name)
    label = label or p.field
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(label, value, "must be a number") from None
    if not math.isfinite(x):
        raise ParameterError(label, value, "must be finite")
    if p.lower is not None and (x < p.lower or (p.lower_open and x == p.lower)):
        raise ParameterError(label, value, f"must be {p.bounds_text()}")
    if p.upper is not None and (x > p.upper or (p.upper_open and x == p.upper)):
        raise ParameterError(label, value, f"must be {p.bounds_text()}")
    return x


def parts(model: str) -> tuple:
    """The FMUs a model is made of: DrillingSystem's parts, else the model itself."""
    return SYSTEM_PARTS if model == SYSTEM_MODEL else (model,)


def models_of(p: Parameter) -> tuple:
    """The FMUs that carry a parameter or input: its declared models, and DrillingSystem when one of its parts
    carries it, except the coupling inputs that become internal (SYSTEM_INTERNAL)."""
    if p.name not in SYSTEM_INTERNAL and any(m in p.models for m in SYSTEM_PARTS):
        return p.models + (SYSTEM_MODEL,)
    return p.models


def solver_modal(solver_form: int, n_nodes: int, deviated: bool = False, top_driven: bool = False) -> bool:
    """DrillString's (and DrillingSystem's) stepper form from its solver_form code (0 auto, 1 tridiagonal, 2 modal),
    its node count, whether its well is deviated (wall contact along the string) and whether a top drive drives it:
    the modal form carries friction at the bit only with a prescribed top speed, so auto takes it up to
    MODAL_AUTO_MAX_NODES nodes in a vertical well without a top drive, and modal is refused (ParameterError naming
    solver_form) where it cannot apply.  The native FMUs' fe_string.h (string_modal) decides the same way."""
    if solver_form == 2 and (deviated or top_driven):
        raise ParameterError("solver_form", 2, "modal: the modal form needs " + (
            "a prescribed top speed (use auto or tridiagonal with a top drive)" if top_driven else
            "a vertical well (use auto or tridiagonal in a deviated well)"))
    if deviated or top_driven:
        return False
    return solver_form == 2 or (solver_form == 0 and n_nodes <= MODAL_AUTO_MAX_NODES)


def fmu_parameters(model: str) -> list:
    """The schema parameters an FMU declares, in declaration order (the FMU's value-reference order).
    Names "fmu.*" are FMU-only switches that choose between other parameters (no scenario key)."""
    return [p for p in SCHEMA if model in models_of(p) and p.fmu]


def _code(p: Parameter, value):
    """A choice as the FMU encodes it (friction_speed 0/1, soft_mode false/true)."""
    return p.fmu_codes[p.choices.index(value)] if p.choices and value in p.choices else value


def _choice(p: Parameter, value):
    """The inverse of _code; an unknown code is handed on as is, for the core to refuse by name."""
    for code, choice in zip(p.fmu_codes, p.choices):
        try:
            if type(code)(value) == code and (not isinstance(value, float) or value == int(value)):
                return choice
        except (TypeError, ValueError, OverflowError):
            return value
    return value


def sensor_depths(points_above_bit, length: float) -> list:
    """DrillString's sensor depths for observation points given as distances above the bit: sensor 1 at the top
    (depth 0: the rotary speed), sensors 2.. at the points, the rest at the bit; ParameterError beyond SENSORS - 1
    points."""
    points = list(points_above_bit)
    if len(points) > SENSORS - 1:
        raise ParameterError("observation_points", points, f"at most {SENSORS - 1} points (the FMU's {SENSORS} "
                             "virtual sensors, one at the top)")
    return [0.0] + [length - x for x in points] + [length] * (SENSORS - 1 - len(points))


def fmu_values(model: str, *, sections=(), friction=None, damping=None, lumped_mass: bool | None = None,
               c_hat: float | None = None, topdrive=None, h: float | None = None, sensors=None, well=None,
               point_inertias=None) -> dict:
    """{FMU variable: value} of an FMU's parameters for core objects (a StringGeometry's sections, a
    BitRockFriction, a Rayleigh, a TopDriveParams, ...): the parameter mapping from the core to the FMUs.
    Rayleigh damping is passed as alpha and beta (damping_from_ratio = false); a top drive's gains in use
    as kp and ki with gains_from_mode telling whether they were given; ``sensors``: DrillString's sensor
    depths (sensor 1 first, see sensor_depths); ``well``: DrillString's well (a model.well.Well: its hole, and its
    profile or its survey as the text well.survey, see _well_value); ``point_inertias``: DrillString's point
    inertias (model.geometry.PointInertia, into the slots point_inertia[k].*; the unused slots inertia 0)."""
    out = {}
    for p in fmu_parameters(model):
        g, f = p.group, p.field
        if g in ("pipe", "collar") and sections:
            out[p.fmu] = getattr(sections[0 if g == "pipe" else -1], f)
        elif g.startswith("section[") and sections:
            out[p.fmu] = _slot_value(sections, p)
        elif g.startswith("sensor[") and sensors is not None:
            out[p.fmu] = float(sensors[int(g[len("sensor["):-1]) - 1])
        elif g.startswith("point_inertia[") and point_inertias is not None:
            out[p.fmu] = _point_inertia_value(point_inertias, p)
        elif g == "friction" and friction is not None:
            out[p.fmu] = _code(p, getattr(friction, f))
        elif g == "damping" and f in ("alpha", "beta") and damping is not None:
            out[p.fmu] = getattr(damping, f)
        elif p.name == "fmu.damping_from_ratio" and damping is not None:
            out[p.fmu] = False
        elif p.name == "fmu.lumped_mass" and lumped_mass is not None:
            out[p.fmu] = bool(lumped_mass)
        elif p.name == "damping.c_hat" and c_hat is not None:
            out[p.fmu] = c_hat
        elif g == "topdrive" and topdrive is not None:
            out[p.fmu] = topdrive.gains()[f] if f in ("kp", "ki", "torque_feedback") else _code(p, getattr(topdrive, f))
        elif p.name == "fmu.gains_from_mode" and topdrive is not None:
            out[p.fmu] = topdrive.kp is None and topdrive.ki is None and topdrive.torque_feedback is None
        elif p.name == "stepper.h" and h is not None:
            out[p.fmu] = h
        elif g == "well" and well is not None:
            out[p.fmu] = _well_value(well, f)
    return out


def _well_value(well, field: str):
    """The FMU value of a well field: the hole's, the profile's (a survey: the profile's defaults), the survey as its
    exact text (a profile: "", no survey); ParameterError beyond SURVEY_STATIONS stations."""
    survey = hasattr(well.path, "md")   # a model.well.Survey (stations), else a Profile
    if field == "survey":
        if survey and len(well.path.md) > SURVEY_STATIONS:
            raise ParameterError("survey_md", len(well.path.md), f"at most {SURVEY_STATIONS} stations (the "
                                 "DrillString FMUs' limit)")
        return well.path.text() if survey else ""
    if hasattr(well.hole, field):
        return getattr(well.hole, field)
    return default(f"well.{field}") if survey else getattr(well.path, field)


def _point_inertia_value(points, p: Parameter) -> float:
    """The value of a point-inertia slot parameter for a list of PointInertia: unused slots 0; ParameterError beyond
    POINT_INERTIAS points."""
    if len(points) > POINT_INERTIAS:
        raise ParameterError("point_inertias", len(points), f"at most {POINT_INERTIAS} point inertias (the point-"
                             "inertia slots point_inertia[k].* of the DrillString FMUs)")
    k = int(p.group[len("point_inertia["):-1]) - 1
    return float(getattr(points[k], p.field)) if k < len(points) else 0.0


def slot_index(p: Parameter) -> int:
    """The 0-based section slot of a DrillString section parameter (section[3].length -> 2), -1 for others."""
    return int(p.group[len("section["):-1]) - 1 if p.group.startswith("section[") else -1


def _slot_value(sections, p: Parameter):
    """The value of a slot parameter for a list of sections (top first): unused slots have length 0; a
    section's contact diameter None (the outer diameter) is the slot's 0."""
    if len(sections) > SECTION_SLOTS:
        raise ParameterError("sections", len(sections), f"at most {SECTION_SLOTS} sections (the section slots of "
                             "the DrillString FMUs)")
    k = slot_index(p)
    if k >= len(sections):
        return 0.0 if p.field == "length" else p.default
    value = getattr(sections[k], p.field)
    return 0.0 if value is None else value


def slot_values(values: dict) -> list:
    """[{field: value}] of the section slots in the FMU values {FMU variable: value}, slot 1 first (all slots,
    used or not; the core's ds_section_slots tells which are used)."""
    slots = [{} for _ in range(SECTION_SLOTS)]
    for p in fmu_parameters("DrillString"):
        k = slot_index(p)
        if k >= 0 and p.fmu in values:
            slots[k][p.field] = values[p.fmu]
    return slots


def core_values(model: str, group: str, values: dict) -> dict:
    """{core field: value} of one group ("pipe", "collar", "friction", "damping", "topdrive", "stepper",
    "fmu") from an FMU's parameter values {FMU variable: value}: the mapping from the FMUs to the core."""
    return {p.field: _choice(p, values[p.fmu]) if p.choices else values[p.fmu]
            for p in fmu_parameters(model) if p.group == group and p.fmu in values}


def fmu_inputs(model: str) -> list:
    """The inputs an FMU declares, in declaration order."""
    return [p for p in INPUTS if model in models_of(p)]


def fmu_kind(p: Parameter) -> type:
    """The FMI type of a parameter: bool (Boolean), int (Integer) or float (Real)."""
    if p.fmu_codes:
        return type(p.fmu_codes[0])
    return type(p.default) if isinstance(p.default, (bool, int, str)) else float


def fmu_description(p: Parameter) -> str:
    """The FMU variable's description: the schema's, with the FMU's codes of an enumeration."""
    if p.choices and p.fmu_codes and not isinstance(p.fmu_codes[0], bool):
        return p.description + " (FMU codes: " + ", ".join(f"{c} = {v}" for c, v in zip(p.fmu_codes, p.choices)) + ")"
    return p.description


def fmu_start(p: Parameter):
    """The declared default as the FMU encodes it (None where the FMU must derive it)."""
    return _code(p, p.default) if p.choices else p.default


def calculated_dependencies(model: str) -> dict:
    """{calculated FMU variable: [FMU variables it depends on]} (the ModelStructure's dependencies)."""
    if "TopDrive" not in parts(model):
        return {}
    return {name: [parameter(d).fmu for d in deps] for name, (_, _, deps) in CALCULATED.items()}


def fmu_name(model: str, group: str, field: str) -> str | None:
    """The FMU variable of a core field (e.g. ('DrillString', 'friction', 'decay') -> 'gamma')."""
    for p in SCHEMA:
        if model in models_of(p) and p.group == group and p.field == field:
            return p.fmu
    return None


def scenario_key(group: str, field: str) -> str | None:
    """The scenario key of a core field (e.g. ('friction', 'decay') -> 'friction.gamma')."""
    p = BY_NAME.get(f"{group}.{field}")
    return p.scenario if p else None


def _default_text(p: Parameter) -> str:
    if p.default is None:
        return "derived"
    if isinstance(p.default, tuple):
        return "[" + ", ".join(map(_num, p.default)) + "]"
    if isinstance(p.default, str):
        return f'"{p.default}"'
    if isinstance(p.default, bool):
        return "true" if p.default else "false"
    return repr(p.default) if isinstance(p.default, float) else str(p.default)


def markdown_table(params, name_of=lambda p: p.fmu) -> str:
    """| name | unit | default | bounds | meaning | rows of the given parameters."""
    rows = ["| key | unit | default | bounds | meaning |", "|---|---|---|---|---|"]
    for p in params:
        rows.append(f"| `{name_of(p)}` | {p.unit or '-'} | {_default_text(p)} | {p.bounds_text()} | {p.description} |")
    return "\n".join(rows)


def scenario_table(group: str) -> str:
    """The docs/scenarios.md table of one scenario table ([damping], [friction], [topdrive], [analysis])."""
    return markdown_table([p for p in SCHEMA if p.scenario and p.scenario.startswith(group + ".")],
                          name_of=lambda p: p.scenario)


def fmu_table(model: str) -> str:
    """The docs/fmu.md table of one FMU's inputs and parameters: name, unit, start, range, meaning."""
    rows = ["| name | causality | unit | start | range (FMU min .. max) | meaning |", "|---|---|---|---|---|---|"]
    for p in fmu_inputs(model) + fmu_parameters(model):
        start = fmu_start(p)
        s = "derived" if start is None else ("true" if start is True else "false" if start is False else
                                             '""' if start == "" else _num(start))
        r = "" if p.fmu_range is None else f"{_num(p.fmu_range[0])} .. {_num(p.fmu_range[1])}"
        causality = "input" if p.group == "input" else "parameter"
        unit = (p.unit or "-") if fmu_kind(p) is float else "-"   # Integer and Boolean variables carry no unit
        rows.append(f"| `{p.fmu}` | {causality} | {unit} | {s} | {r} | {fmu_description(p)} |")
    return "\n".join(rows)


def sync_docs(path, write: bool = False) -> list:
    """Compare (or rewrite, ``write=True``) the generated tables in a markdown file: each table sits between
    ``<!-- schema: scenario GROUP -->`` or ``<!-- schema: fmu MODEL -->`` and ``<!-- /schema -->``.
    Returns the markers whose table differs from the schema (before rewriting)."""
    import re
    from pathlib import Path

    path = Path(path)
    text = path.read_text()
    stale = []

    def repl(m):
        kind, arg = m.group(1), m.group(2)
        table = scenario_table(arg) if kind == "scenario" else fmu_table(arg)
        if m.group(3).strip() != table:
            stale.append(f"{kind} {arg}")
        return f"<!-- schema: {kind} {arg} -->\n{table}\n<!-- /schema -->"

    new = re.sub(r"<!-- schema: (scenario|fmu) (\w+) -->\n(.*?)<!-- /schema -->", repl, text, flags=re.S)
    if write and new != text:
        path.write_text(new)
    return stale


if __name__ == "__main__":  # python -m drillstring.model.parameters docs/scenarios.md docs/fmu.md
    import sys

    for f in sys.argv[1:]:
        print(f, "updated:" if sync_docs(f, write=True) else "up to date", file=sys.stderr)
