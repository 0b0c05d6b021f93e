"""Drill-string geometry: sections from the top (rotary table) to the bit."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..errors import ParameterError, check_count, check_nonnegative, check_positive
from .parameters import default


@dataclass(frozen=True)
class Section:
    """One uniform tubular section of the string.

    name            label (e.g. "drill pipe", "drill collars")
    length          section length [m]
    outer_diameter  D [m]
    inner_diameter  d [m], 0 <= d < D
    density         steel density rho [kg/m3]
    shear_modulus   G [Pa]
    elements        number of finite elements in the section [-], >= 1; required (no default: a
                    silent single element would be a very coarse model)
    contact_diameter  diameter touching the borehole wall [m] (tool-joint OD), >= D; None: D
    """

    name: str
    length: float
    outer_diameter: float
    inner_diameter: float
    density: float = default("section.density")
    shear_modulus: float = default("section.shear_modulus")
    elements: int | None = None
    contact_diameter: float | None = default("section.contact_diameter")

    def validate(self, prefix: str = "") -> None:
        p = prefix or f"section[{self.name}]."
        if self.elements is None:
            raise ParameterError(p + "elements", None, "required: the number of finite elements in the section")
        check_positive(p + "length", self.length)
        D = check_positive(p + "outer_diameter", self.outer_diameter)
        d = check_nonnegative(p + "inner_diameter", self.inner_diameter)
        if d >= D:
            raise ParameterError(p + "inner_diameter", self.inner_diameter,
                                 f"must be smaller than outer_diameter = {D!r}")
        check_positive(p + "density", self.density)
        check_positive(p + "shear_modulus", self.shear_modulus)
        check_count(p + "elements", self.elements, 1)
        if self.contact_diameter is not None:
            c = check_positive(p + "contact_diameter", self.contact_diameter)
            if c < D:
                raise ParameterError(p + "contact_diameter", self.contact_diameter,
                                     f"must be >= outer_diameter = {D!r} (the tool joints touch the wall)")

    @property
    def polar_moment(self) -> float:
        """Polar second moment of area I = pi/32 (D^4 - d^4) [m^4]."""
        import ctypes

        from .. import core

        sec = core.ds_section(self.length, self.outer_diameter, self.inner_diameter, self.density,
                              self.shear_modulus, int(self.elements))
        return float(core.lib.ds_section_polar_moment(ctypes.byref(sec)))

    @property
    def element_length(self) -> float:
        return self.length / int(self.elements)

    @property
    def wave_speed(self) -> float:
        """Torsional wave speed sqrt(G/rho) [m/s]."""
        return math.sqrt(self.shear_modulus / self.density)

    @property
    def impedance(self) -> float:
        """Torsional characteristic impedance zeta = I sqrt(G rho) [N.m.s/rad]."""
        return self.polar_moment * math.sqrt(self.shear_modulus * self.density)


@dataclass(frozen=True)
class StringGeometry:
    """The whole string, sections ordered from the top to the bit."""

    sections: tuple = field(default_factory=tuple)

    def __post_init__(self):
        object.__setattr__(self, "sections", tuple(self.sections))
        self.validate()

    def validate(self) -> None:
        if len(self.sections) == 0:
            raise ParameterError("sections", [], "at least one section is needed")
        for i, s in enumerate(self.sections):
            if not isinstance(s, Section):
                raise ParameterError(f"sections[{i}]", s, "must be a Section")
            s.validate(prefix=f"sections[{i}] ({s.name}).")

    @property
    def length(self) -> float:
        return sum(s.length for s in self.sections)

    @property
    def n_elements(self) -> int:
        return sum(int(s.elements) for s in self.sections)


@dataclass(frozen=True)
class PointInertia:
    """A rigid inertia on the string (a lab rig's disk, a heavy BHA tool).

    depth    measured depth from the top [m], 0 <= depth <= the string's length
    inertia  polar mass moment of inertia [kg.m2] > 0
    """

    depth: float
    inertia: float
    name: str = ""

    def validate(self, length: float, prefix: str = "point_inertia.") -> None:
        from .parameters import check

        check("point_inertia.inertia", self.inertia, prefix + "inertia")
        d = check("point_inertia.depth", self.depth, prefix + "depth")
        if d > length * (1.0 + 1e-12):
            raise ParameterError(prefix + "depth", self.depth, f"below the bit: the string is {length!r} m long")


def paper_string(pipe_elements: int = 64, collar_elements: int = 32,
                 pipe_length: float = 2000.0, collar_length: float = 150.0) -> StringGeometry:
    """The paper's Table 1 string: 2000 m of 5" drill pipe and 150 m of 9" collars."""
    return StringGeometry((
        Section("drill pipe", pipe_length, default("pipe.outer_diameter"), default("pipe.inner_diameter"),
                default("pipe.density"), default("pipe.shear_modulus"), pipe_elements),
        Section("drill collars", collar_length, default("collar.outer_diameter"), default("collar.inner_diameter"),
                default("collar.density"), default("collar.shear_modulus"), collar_elements),
    ))


def same_string(g: StringGeometry, h: StringGeometry, rel: float = 1e-9) -> bool:
    """Same sections (length, diameters, density, shear modulus), whatever the names and element counts."""
    if len(g.sections) != len(h.sections):
        return False
    keys = ("length", "outer_diameter", "inner_diameter", "density", "shear_modulus")
    return all(abs(getattr(a, k) - getattr(b, k)) <= rel * abs(getattr(b, k))
               for a, b in zip(g.sections, h.sections) for k in keys)


SLOT_KEYS = ("length", "outer_diameter", "inner_diameter", "density", "shear_modulus", "elements")


def slot_string(slots, max_nodes: int) -> StringGeometry:
    """The string of fixed section slots [{field: value}] (the DrillString FMUs' section[k].*, slot 1 at the top),
    checked by the core (ds_section_slots): used slots (length not 0) fill the slots from the top, each contact
    diameter is 0 or >= the outer diameter, the mesh has at most ``max_nodes`` nodes.  ParameterError names
    sections[i].<field> (slot i + 1)."""
    import ctypes

    import numpy as np

    from .. import core

    arr = (core.ds_section * len(slots))(*(core.ds_section(*(float(s[k]) for k in SLOT_KEYS[:-1]),
                                                           int(s["elements"])) for s in slots))
    contact = np.array([float(s["contact_diameter"]) for s in slots])
    e = core.ds_error()
    n = core.lib.ds_section_slots(arr, core.ptr(contact), len(slots), max_nodes, ctypes.byref(e))
    if n < 0:
        core.raise_error(e)
    return StringGeometry(tuple(Section(f"section {i + 1}", **{k: slots[i][k] for k in SLOT_KEYS},
                                        contact_diameter=float(contact[i]) or None) for i in range(n)))
