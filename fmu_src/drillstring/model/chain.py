"""A torsional chain: the common linear structure of every model in the package.

Nodes 0..N from the top (node 0: rotary table / quill) to the bit (node N).  The mass and damping
matrices are tridiagonal (consistent-mass FE, lumped FE, 5-DOF lumped model) and the stiffness
matrix is a chain of springs k_e between node e and e+1, so K annihilates rigid rotation.
"""

from __future__ import annotations

import ctypes as C
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError


@dataclass
class ChainSystem:
    """Full-node matrices (N+1 nodes).

    m_diag, m_off   mass matrix diagonal (N+1) and off-diagonal (N) [kg.m2]
    c_diag, c_off   damping matrix diagonal and off-diagonal [N.m.s/rad]
    k_el            element spring stiffnesses (N) [N.m/rad]
    positions       distance of each node above the bit (N+1) [m]
    name            label
    meta            free-form description of how the system was built
    """

    m_diag: np.ndarray
    m_off: np.ndarray
    c_diag: np.ndarray
    c_off: np.ndarray
    k_el: np.ndarray
    positions: np.ndarray
    name: str = "chain"
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        for name in ("m_diag", "m_off", "c_diag", "c_off", "k_el", "positions"):
            arr = np.ascontiguousarray(getattr(self, name), dtype=float)
            if not np.all(np.isfinite(arr)):
                raise ParameterError(name, arr, "must be finite")
            setattr(self, name, arr)
        n = self.m_diag.size
        if self.m_off.size != n - 1 or self.c_diag.size != n or self.c_off.size != n - 1 \
                or self.k_el.size != n - 1 or self.positions.size != n:
            raise ParameterError("ChainSystem", n, "inconsistent array sizes")

    @property
    def n_nodes(self) -> int:
        return self.m_diag.size

    @property
    def k_diag(self) -> np.ndarray:
        d = np.zeros(self.n_nodes)
        d[:-1] += self.k_el
        d[1:] += self.k_el
        return d

    @property
    def k_off(self) -> np.ndarray:
        return -self.k_el

    @staticmethod
    def dense(diag, off) -> np.ndarray:
        return np.diag(diag) + np.diag(off, 1) + np.diag(off, -1)

    def matrices(self):
        """Dense (M, C, K) of the full system (for tests and modal analysis of small systems)."""
        return (self.dense(self.m_diag, self.m_off), self.dense(self.c_diag, self.c_off),
                self.dense(self.k_diag, self.k_off))

    def with_top_inertia(self, inertia: float) -> "ChainSystem":
        """Copy with ``inertia`` [kg.m2] added at node 0 (a top drive rigidly on the quill)."""
        m = self.m_diag.copy()
        m[0] += inertia
        return ChainSystem(m, self.m_off.copy(), self.c_diag.copy(), self.c_off.copy(),
                           self.k_el.copy(), self.positions.copy(), self.name + "+topdrive",
                           dict(self.meta, top_inertia=inertia))

    def with_point_inertias(self, points, length: float) -> "ChainSystem":
        """Copy with each PointInertia (``depth`` from the top of a string ``length`` [m] long) added to the mass
        matrix diagonal by the core (ds_chain_add_point_inertias), split between the two nodes of its element by
        linear interpolation (the FE shape functions): the total inertia and its centre are kept; on a node all of it
        goes there.
        Rayleigh damping stays alpha M + beta K: the added inertia gets its alpha share (``meta['alpha']``)."""
        from .. import core

        for i, p in enumerate(points):
            p.validate(length, f"point_inertias[{i}].")
        arrays = {"m_diag": self.m_diag.copy(), "m_off": self.m_off, "c_diag": self.c_diag.copy(), "c_off": self.c_off,
                  "k_el": self.k_el, "positions": self.positions}
        ch, arrays = core.chain_struct(self.n_nodes, arrays)
        depth = np.array([float(p.depth) for p in points] or [0.0])
        inertia = np.array([float(p.inertia) for p in points] or [1.0])
        core.call(core.lib.ds_chain_add_point_inertias, C.byref(ch), len(points), core.ptr(depth), core.ptr(inertia),
                  float(self.meta.get("alpha", 0.0)))
        return ChainSystem(arrays["m_diag"], self.m_off.copy(), arrays["c_diag"], self.c_off.copy(), self.k_el.copy(),
                           self.positions.copy(), self.name + f"+{len(points)} point inertias",
                           dict(self.meta, point_inertias=[(p.depth, p.inertia) for p in points]))

    def observation_weights(self, distances) -> np.ndarray:
        """Linear-interpolation matrix W (len(distances) x n_nodes): speeds at the given
        distances above the bit = W @ node_speeds (FE shape functions are linear)."""
        distances = np.atleast_1d(np.asarray(distances, dtype=float))
        pos = self.positions  # decreasing from top to bit
        W = np.zeros((distances.size, self.n_nodes))
        for r, x in enumerate(distances):
            if x > pos[0] + 1e-9 or x < pos[-1] - 1e-9:
                raise ParameterError("distance_above_bit_m", x,
                                     f"outside the string [{pos[-1]}, {pos[0]}] m")
            j = int(np.searchsorted(-pos, -x, side="left"))
            j = min(max(j, 0), self.n_nodes - 1)
            if abs(pos[j] - x) < 1e-9:
                W[r, j] = 1.0
            else:
                i = j - 1  # pos[i] > x > pos[j]
                w = (pos[i] - x) / (pos[i] - pos[j])
                W[r, i] = 1.0 - w
                W[r, j] = w
        return W
