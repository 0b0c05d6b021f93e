"""The well a string turns in: its path and its hole, and the soft-string forces on the string.

* :class:`Survey`: stations (measured depth [m], inclination [rad], azimuth [rad]), interpolated to any depth
  by minimum curvature; :meth:`Survey.from_degrees` for survey listings in degrees.
* :class:`Profile`: the parametric J/S profile (kick-off depth, build rate, hold inclination, optional drop),
  turned into the stations of its arcs.
* :class:`Hole`: mud density, casing-shoe depth, static/kinetic wall friction in the cased and the open hole.
* :class:`Well` (path + hole): :meth:`Well.contact` gives the arrays the stepper's wall contact needs for a
  string (``Stepper(..., contact=...)``); :meth:`Well.forces` the tension and normal forces (Johancsik et al.
  1984) at a weight on bit; :meth:`Well.hook_load` the static hook load.

The equations live in the C core (``core/ds_well.c``, described in ``core/ds_well.h``); this module holds the
values, validates them (one refusal naming the parameter and the value) and calls the core.
"""

from __future__ import annotations

import ctypes as C
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError
from .geometry import StringGeometry
from .parameters import check, default



def _floats(name, values) -> tuple:
    a = np.atleast_1d(np.asarray(values, dtype=float))
    if a.ndim != 1:
        raise ParameterError(name, values, "must be a list of numbers")
    return tuple(float(x) for x in a)


@dataclass(frozen=True)
class Survey:
    """Survey stations, top to bottom: measured depth md [m] (increasing, the first at the string's top,
    md 0), inclination [rad] (0 <= inc <= pi), azimuth [rad]."""

    md: tuple
    inclination: tuple
    azimuth: tuple

    def __post_init__(self):
        for name in ("md", "inclination", "azimuth"):
            object.__setattr__(self, name, _floats(f"survey.{name}", getattr(self, name)))
        n = len(self.md)
        if len(self.inclination) != n or len(self.azimuth) != n:
            raise ParameterError("survey", (n, len(self.inclination), len(self.azimuth)),
                                 "md, inclination and azimuth need one value per station")
        self.at([])   # the core's validation of the stations

    @classmethod
    def from_degrees(cls, md, inclination_deg, azimuth_deg) -> "Survey":
        return cls(md, np.radians(inclination_deg), np.radians(azimuth_deg))

    @classmethod
    def from_text(cls, text: str) -> "Survey":
        """A survey listing: one station per line, "md inclination azimuth" in m, deg, deg (blanks, tabs, commas
        or semicolons between; '#' comments), read by the core (ds_well_parse_survey, as the FMUs read it)."""
        from .. import core

        raw = text.encode()
        cap = raw.count(b"\n") + 1
        md, inc, azi = (np.zeros(cap) for _ in range(3))
        n = C.c_int(0)
        core.call(core.lib.ds_well_parse_survey, raw, cap, core.ptr(md), core.ptr(inc), core.ptr(azi), C.byref(n))
        k = n.value
        return cls(md[:k], inc[:k], azi[:k])

    @classmethod
    def from_file(cls, path) -> "Survey":
        """A survey file in the format of :meth:`from_text`."""
        from pathlib import Path

        return cls.from_text(Path(path).read_text())

    def text(self) -> str:
        """The stations as a survey text (:meth:`from_text`, the FMUs' well.survey) that reads back exactly: a units
        line "units m rad rad", then md, inclination, azimuth per line in the shortest round-trip decimal form."""
        return "units m rad rad\n" + "".join(f"{m!r} {i!r} {a!r}\n"
                                               for m, i, a in zip(self.md, self.inclination, self.azimuth))

    @property
    def length(self) -> float:
        """Measured depth of the last station [m]."""
        return self.md[-1]

    def at(self, md) -> dict:
        """Minimum-curvature interpolation at the measured depths ``md``: inclination, azimuth [rad], tvd,
        north, east [m] (positions relative to the first station, tvd from md[0])."""
        from .. import core

        pts = np.ascontiguousarray(np.atleast_1d(np.asarray(md, dtype=float)))
        out = {k: np.zeros(max(pts.size, 1)) for k in ("inclination", "azimuth", "tvd", "north", "east")}
        st = [np.ascontiguousarray(getattr(self, k)) for k in ("md", "inclination", "azimuth")]
        core.call(core.lib.ds_well_min_curvature, len(self.md), *map(core.ptr, st), pts.size,
                  core.ptr(pts if pts.size else np.zeros(1)), *(core.ptr(out[k]) for k in out))
        return {k: v[:pts.size] for k, v in out.items()}


@dataclass(frozen=True)
class Profile:
    """A well in one vertical plane: vertical to ``kickoff_depth`` [m], a build at ``build_rate`` [rad/m] to
    ``hold_inclination`` [rad], then straight; with ``drop_rate`` > 0 a drop from ``drop_depth`` [m] at
    ``drop_rate`` [rad/m] to ``final_inclination`` [rad] (an S profile).  ``azimuth`` [rad] of the plane."""

    kickoff_depth: float = default("well.kickoff_depth")
    build_rate: float = default("well.build_rate")
    hold_inclination: float = default("well.hold_inclination")
    azimuth: float = default("well.azimuth")
    drop_depth: float = default("well.drop_depth")
    drop_rate: float = default("well.drop_rate")
    final_inclination: float = default("well.final_inclination")

    def __post_init__(self):
        for f in ("kickoff_depth", "build_rate", "hold_inclination", "azimuth", "drop_depth", "drop_rate",
                  "final_inclination"):
            object.__setattr__(self, f, check(f"well.{f}", getattr(self, f)))
        self.survey(self.kickoff_depth + 1.0)   # the core's checks of the combination

    def survey(self, md_end: float) -> Survey:
        """The profile's stations down to ``md_end`` [m] (further if its arcs end deeper)."""
        from .. import core

        p = core.ds_well_profile(self.kickoff_depth, self.build_rate, self.hold_inclination, self.azimuth,
                                 self.drop_depth, self.drop_rate, self.final_inclination)
        md, inc, azi = (np.zeros(core.PROFILE_STATIONS) for _ in range(3))
        n = C.c_int(0)
        core.call(core.lib.ds_well_profile_stations, C.byref(p), float(md_end), core.ptr(md), core.ptr(inc),
                  core.ptr(azi), C.byref(n))
        k = n.value
        return Survey(md[:k], inc[:k], azi[:k])


@dataclass(frozen=True)
class Hole:
    """Mud density [kg/m3], casing-shoe measured depth [m] and the wall friction coefficients (static and
    kinetic) of the cased hole (above the shoe) and of the open hole (below)."""

    mud_density: float = default("well.mud_density")
    shoe_depth: float = default("well.shoe_depth")
    mu_static_cased: float = default("well.mu_static_cased")
    mu_kinetic_cased: float = default("well.mu_kinetic_cased")
    mu_static_open: float = default("well.mu_static_open")
    mu_kinetic_open: float = default("well.mu_kinetic_open")

    def __post_init__(self):
        for f in ("mud_density", "shoe_depth", "mu_static_cased", "mu_kinetic_cased", "mu_static_open",
                  "mu_kinetic_open"):
            object.__setattr__(self, f, check(f"well.{f}", getattr(self, f)))
        for where in ("cased", "open"):
            s, k = getattr(self, f"mu_static_{where}"), getattr(self, f"mu_kinetic_{where}")
            if k > s:
                raise ParameterError(f"mu_kinetic_{where}", k, f"must not exceed mu_static_{where} = {s!r}")

    def struct(self):
        from .. import core

        return core.ds_hole(self.mud_density, self.shoe_depth, self.mu_static_cased, self.mu_kinetic_cased,
                            self.mu_static_open, self.mu_kinetic_open)


@dataclass(frozen=True)
class WellContact:
    """What the stepper's wall contact needs, per node (inclination, azimuth [rad], top -> bit) and per element
    (buoyed weight [N], contact radius [m], static and kinetic wall friction), for one string's mesh."""

    inclination: np.ndarray
    azimuth: np.ndarray
    weight: np.ndarray
    radius: np.ndarray
    mu_static: np.ndarray
    mu_kinetic: np.ndarray

    @property
    def n_nodes(self) -> int:
        return self.inclination.size

    def struct(self):
        """(ds_well, arrays to keep alive while the struct is used)"""
        from .. import core

        arrs = [np.ascontiguousarray(getattr(self, k), dtype=float) for k in
                ("inclination", "azimuth", "weight", "radius", "mu_static", "mu_kinetic")]
        return core.ds_well(*map(core.ptr, arrs)), arrs

    def forces(self, wob: float):
        """(tension at the nodes [N], top -> bit; normal force of each element [N]) at ``wob`` [N]."""
        from .. import core

        w, _keep = self.struct()
        tension, normal = np.zeros(self.n_nodes), np.zeros(self.n_nodes - 1)
        core.call(core.lib.ds_well_forces, C.byref(w), self.n_nodes, float(wob), core.ptr(tension), core.ptr(normal))
        return tension, normal


VERTICAL = Profile()


@dataclass(frozen=True)
class Well:
    """A well: its path (a Survey or a Profile; default vertical) and its Hole."""

    path: Survey | Profile = field(default=VERTICAL)
    hole: Hole = field(default_factory=Hole)

    def __post_init__(self):
        if not isinstance(self.path, (Survey, Profile)):
            raise ParameterError("well.path", self.path, "must be a Survey or a Profile")
        if not isinstance(self.hole, Hole):
            raise ParameterError("well.hole", self.hole, "must be a Hole")

    def survey(self, length: float) -> Survey:
        """The path's stations (a profile's reach at least ``length`` [m] of measured depth)."""
        return self.path.survey(length) if isinstance(self.path, Profile) else self.path

    def contact(self, geometry: StringGeometry) -> WellContact:
        """The per-node and per-element arrays of ``geometry``'s mesh in this well (the core's ds_well_string:
        refused if the survey does not start at md 0 or is shorter than the string)."""
        from .. import core
        from .fe import section_structs

        secs = section_structs(geometry)
        n = int(core.lib.ds_fe_n_nodes(secs, len(secs)))
        nodes = {k: np.zeros(n) for k in ("inclination", "azimuth")}
        elements = {k: np.zeros(n - 1) for k in ("weight", "radius", "mu_static", "mu_kinetic")}
        cdia = np.array([0.0 if s.contact_diameter is None else float(s.contact_diameter) for s in geometry.sections])
        survey = self.survey(geometry.length)
        st = [np.ascontiguousarray(getattr(survey, k)) for k in ("md", "inclination", "azimuth")]
        hole = self.hole.struct()
        core.call(core.lib.ds_well_string, secs, len(secs), core.ptr(cdia), C.byref(hole), len(survey.md),
                  *map(core.ptr, st), *(core.ptr(a) for a in (*nodes.values(), *elements.values())))
        return WellContact(**nodes, **elements)

    def forces(self, geometry: StringGeometry, wob: float):
        """(tension at the nodes, normal force per element) [N] of ``geometry`` at ``wob`` [N]."""
        return self.contact(geometry).forces(wob)

    def hook_load(self, geometry: StringGeometry, wob: float) -> float:
        """Static hook load [N] (rotating string, no axial friction): the tension at the top."""
        return float(self.forces(geometry, wob)[0][0])
