"""Torsional finite elements (2-node, linear shape functions).

Element e of length L_e, polar moment I, density rho, shear modulus G:
  stiffness  k_e = G I / L_e                  K_e = k_e [[1, -1], [-1, 1]]
  mass       m_e = rho I L_e                  consistent: m_e/6 [[2, 1], [1, 2]];  lumped: m_e/2 I_2;
                                              mixed: the mean of the two, m_e/12 [[5, 1], [1, 5]], whose
                                              frequency error is O((k L_e)^4) instead of O((k L_e)^2)
  damping    C = alpha M + beta K             (Rayleigh, paper Eq. 3)
"""

from __future__ import annotations

import ctypes

import numpy as np

from .chain import ChainSystem
from ..errors import ParameterError
from .geometry import StringGeometry

MASS_KINDS = ("consistent", "lumped", "mixed")


def section_structs(geometry: StringGeometry):
    """The geometry's sections as a C array of the core's ds_section."""
    from .. import core

    arr = (core.ds_section * len(geometry.sections))()
    for i, s in enumerate(geometry.sections):
        arr[i] = core.ds_section(s.length, s.outer_diameter, s.inner_diameter, s.density, s.shear_modulus,
                                 int(s.elements))
    return arr



def fe_mesh(geometry: StringGeometry):
    """Per-element arrays (k_e, m_e, L_e) and node distances above the bit (the core's ds_fe_mesh)."""
    from .. import core

    secs = section_structs(geometry)
    n = int(core.lib.ds_fe_n_nodes(secs, len(secs)))
    k, m, le, positions = np.zeros(n - 1), np.zeros(n - 1), np.zeros(n - 1), np.zeros(n)
    core.call(core.lib.ds_fe_mesh, secs, len(secs), core.ptr(k), core.ptr(m), core.ptr(le), core.ptr(positions))
    return k, m, le, positions


def fe_system(geometry: StringGeometry, damping=None, mass: str = "consistent") -> ChainSystem:
    """Assemble the FE chain (all nodes, top node included) with the core's ds_fe_assemble."""
    from .. import core

    if mass not in MASS_KINDS:
        raise ParameterError("mass", mass, f"must be one of {MASS_KINDS}")
    alpha, beta = (0.0, 0.0) if damping is None else (damping.alpha, damping.beta)  # damping: a Rayleigh
    secs = section_structs(geometry)
    n = int(core.lib.ds_fe_n_nodes(secs, len(secs)))
    ch, arrs = core.chain_struct(n)
    core.call(core.lib.ds_fe_assemble, secs, len(secs), core.MASS[mass], alpha, beta, ctypes.byref(ch))
    return ChainSystem(arrs["m_diag"], arrs["m_off"], arrs["c_diag"], arrs["c_off"], arrs["k_el"], arrs["positions"],
                       name=f"FE {n - 1} elements ({mass} mass)",
                       meta={"kind": "fe", "mass": mass, "alpha": alpha, "beta": beta,
                             "elements": [int(s.elements) for s in geometry.sections]})
