"""The model a calibration evaluates: the scenario's case with some parameters replaced, run on the C core with the
measured top speed and WOB as inputs.

Fittable parameters, by their schema names (``drillstring.model.parameters``) or the part after the dot:
``friction.mu_static``, ``friction.mu_kinetic``, ``friction.decay``, ``damping.xi``,
``calibration.stiffness_scale`` (every section's G), ``calibration.inertia_scale`` (every section's density) and
``point_inertias[k].inertia`` (k from 1: the scenario's k-th ``[[geometry.point_inertias]]``).  Each is confined to
its ``FIT_RANGES`` (within the declared bounds; a range given with ``name=lo:hi`` outside the bounds is refused naming
the parameter); the optimiser works in the logarithm, and with both friction coefficients in mu_static and the
ratio mu_kinetic / mu_static (so mu_kinetic <= mu_static holds everywhere in the box).
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np

from .. import core as K
from ..errors import ParameterError
from ..integrate.simulate import run_sampled
from ..integrate.stepper import Stepper
from ..model.damping import Rayleigh, rayleigh_coefficients
from ..model.geometry import PointInertia, StringGeometry
from ..model.parameters import FIT_RANGES, FIT_RATIO_RANGE, FIT_RELATIVE_RANGES, check, default, parameter
from .records import Grid, input_steps, smooth

_POINT = re.compile(r"point_inertias\[(\d+)\]\.inertia$")
SHORT = {n.split(".", 1)[1]: n for n in FIT_RANGES}   # mu_static -> friction.mu_static, ...
RATIO = "friction.mu_kinetic/mu_static"


@dataclasses.dataclass(frozen=True)
class FitParameter:
    """One fitted parameter: schema name (``point_inertias[k].inertia`` for a point inertia), range, the
    scenario's value and the schema entry that declares its unit and bounds."""

    name: str
    lower: float
    upper: float
    base: float
    schema: str

    @property
    def unit(self) -> str:
        return parameter(self.schema).unit


def base_value(case, name: str) -> float:
    """The case's value of a fittable parameter."""
    m = _POINT.match(name)
    if m:
        return float(case.point_inertias[int(m.group(1)) - 1].inertia)
    if name.startswith("friction."):
        return float(getattr(case.friction, name.split(".")[1]))
    if name == "damping.xi":
        return float(case.xi if case.xi is not None else default("damping.xi"))
    return 1.0   # the scale factors


def resolve(case, spec: str) -> list:
    """[FitParameter] of a ``--fit`` list "mu_static,mu_kinetic,decay,xi[=lo:hi],..." for ``case``."""
    out = []
    for item in [s.strip() for s in spec.split(",") if s.strip()]:
        name, _, rng = item.partition("=")
        name = SHORT.get(name, name)
        m = _POINT.match(name)
        if m:
            k = int(m.group(1))
            if not 1 <= k <= len(case.point_inertias):
                raise ParameterError("--fit", item, f"the scenario has {len(case.point_inertias)} point inertias "
                                     "([[geometry.point_inertias]], numbered from 1)")
            schema = "point_inertia.inertia"
            lo, hi = (f * base_value(case, name) for f in FIT_RELATIVE_RANGES[schema])
        elif name in FIT_RANGES:
            schema = name
            lo, hi = FIT_RANGES[name]
        else:
            raise ParameterError("--fit", item, "not a fittable parameter; use "
                                 + ", ".join([*SHORT, "point_inertias[k].inertia"]))
        if rng:
            try:
                lo, hi = (float(x) for x in rng.split(":"))
            except ValueError:
                raise ParameterError(name, rng, "a range is lo:hi") from None
            for x in (lo, hi):
                check(schema, x, name)   # refused naming the parameter when outside its declared bounds
            if not 0.0 < lo < hi:
                raise ParameterError(name, rng, "needs 0 < lo < hi")
        if name == "damping.xi" and case.model != "fe":
            raise ParameterError(name, case.model, "the lumped models are damped by c_hat, not by xi")
        if any(p.name == name for p in out):
            raise ParameterError("--fit", item, "given twice")
        out.append(FitParameter(name, lo, hi, base_value(case, name), schema))
    if not out:
        raise ParameterError("--fit", spec, "names no parameter")
    return out


def apply(case, values: dict):
    """A copy of ``case`` with ``values`` {fit name: value} in place (friction, damping from xi, the sections' G and
    density scaled, point inertias)."""
    fr = {k.split(".")[1]: v for k, v in values.items() if k.startswith("friction.")}
    changes = {}
    if fr:
        changes["friction"] = dataclasses.replace(case.friction, **fr)
    if "damping.xi" in values:
        d = case.raw.get("damping", {})
        wi, wj = d.get("omega_i", default("damping.omega_i")), d.get("omega_j", default("damping.omega_j"))
        changes["damping"] = Rayleigh(*rayleigh_coefficients(values["damping.xi"], wi, wj))
        changes["xi"] = values["damping.xi"]
    ks, js = values.get("calibration.stiffness_scale", 1.0), values.get("calibration.inertia_scale", 1.0)
    if ks != 1.0 or js != 1.0:
        changes["geometry"] = StringGeometry(tuple(dataclasses.replace(s, shear_modulus=s.shear_modulus * ks,
                                                                       density=s.density * js)
                                                   for s in case.geometry.sections))
    pts = list(case.point_inertias)
    for k, v in values.items():
        m = _POINT.match(k)
        if m:
            i = int(m.group(1)) - 1
            pts[i] = PointInertia(pts[i].depth, v, pts[i].name)
    changes["point_inertias"] = tuple(pts)
    return dataclasses.replace(case, **changes)


class Coordinates:
    """The optimiser's coordinates x of the fitted parameters: the logarithm of each (mu_kinetic as the ratio
    mu_kinetic / mu_static when mu_static is fitted too)."""

    def __init__(self, params: list):
        self.params = params
        names = [p.name for p in params]
        self.ratio = "friction.mu_static" in names and "friction.mu_kinetic" in names
        self.lower = np.log([self._box(p)[0] for p in params])
        self.upper = np.log([self._box(p)[1] for p in params])

    def _box(self, p):
        return FIT_RATIO_RANGE if self.ratio and p.name == "friction.mu_kinetic" else (p.lower, p.upper)

    def values(self, x) -> dict:
        """{fit name: value} at coordinates x."""
        v = {p.name: float(math.exp(xi)) for p, xi in zip(self.params, x)}
        if self.ratio:
            v["friction.mu_kinetic"] *= v["friction.mu_static"]
        return v

    def coordinates(self, values: dict) -> np.ndarray:
        v = dict(values)
        if self.ratio:
            v["friction.mu_kinetic"] /= v["friction.mu_static"]
        return np.log([v[p.name] for p in self.params])

    def jacobian(self, x) -> np.ndarray:
        """d values / d x (rows: parameters in order), for propagating the covariance to the parameters."""
        v = self.values(x)
        J = np.diag([v[p.name] for p in self.params])
        if self.ratio:
            i = [p.name for p in self.params].index("friction.mu_kinetic")
            j = [p.name for p in self.params].index("friction.mu_static")
            J[i, j] = v["friction.mu_kinetic"]
        return J


SIM_CHANNELS = ("rotary_speed", "bit_speed", "bit_torque", "surface_torque")


def simulate(case, grid: Grid, t_end: float, modal: bool | None = None) -> dict:
    """{channel: samples on grid.time[:n + 1]} of the case driven by the grid's top speed and WOB from 0 to
    ``t_end`` (the record's start), passed through the record's filter (``smooth``), plus ``bit_mode``.  The string
    starts in rigid rotation at the first top speed (at rest when it is 0), untwisted, the bit slipping.  The modal
    form (faster) where it applies: Rayleigh damping, prescribed top, a bit."""
    h, dt = case.internal_step, grid.dt
    n = int(round(t_end / dt))
    k = int(round(dt / h))
    if abs(k * h - dt) > 1e-9 * dt:
        raise ParameterError("sample_rate", 1.0 / dt, f"1/sample_rate must be a whole multiple of internal_step {h!r}")
    om = input_steps(grid, h, n * k, "rotary_speed")
    wb = np.maximum(input_steps(grid, h, n * k, "wob"), 0.0)
    modal = case.model == "fe" and case.well is None if modal is None else modal
    st = Stepper(case.system(), case.friction, h=h, modal=modal,
                 contact=case.contact())
    _start(st, float(grid.channels["rotary_speed"][0]))
    run = run_sampled(st, lambda t: om, lambda t: wb, n * dt, sample_rate=1.0 / dt)   # the steps' inputs
    t = run.time
    out = {ch: smooth(t, run.data[ch], dt, n) for ch in SIM_CHANNELS}
    out["bit_mode"] = run.data["bit_mode"]
    return out


def _start(st: Stepper, omega0: float) -> None:
    """Rigid rotation at ``omega0``: every node at omega0, no twist, the bit slipping.  The free speeds are the node
    speeds in the tridiagonal form and the modal speeds relative to the top (all 0 here) in the modal form."""
    st.reset(omega0)
    if omega0 == 0.0:
        return
    state = st.get_state()
    nf = st.n_free
    state[nf:2 * nf] = 0.0 if st.modal else omega0
    state[2 * nf + K.I_MODE] = 1.0
    st.set_state(state)
