"""Drivers: run a Stepper along input profiles and record samples (time = t0 + n h, no drift)."""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field

import numpy as np

from .. import core as K
from ..errors import ParameterError, check_positive
from .stepper import Stepper

CHANNELS = ("rotary_speed", "bit_speed", "bit_torque", "surface_torque", "twist", "bit_mode")
WELL_CHANNELS = ("contact_torque", "stuck_contact_nodes", "hook_load")   # recorded with a well (contact=...)


@dataclass
class Run:
    """Samples of one run.

    data       structured array, ``time`` first, then CHANNELS (and motor channels in top-drive mode,
               WELL_CHANNELS in a well)
    distances  observation distances above the bit [m]
    speeds     angular speed at each observation distance, shape (samples, len(distances)) [rad/s]
    energy     the stepper's energy bookkeeping at the end [J]
    meta       parameters of the run
    contact_torques  in a well: the contact torque at each node per sample, shape (samples, nodes) [N.m]
    """

    data: np.ndarray
    distances: np.ndarray
    speeds: np.ndarray
    energy: dict = field(default_factory=dict)
    meta: dict = field(default_factory=dict)
    contact_torques: np.ndarray | None = None

    @property
    def time(self) -> np.ndarray:
        return self.data["time"]

    def speed_at(self, distance: float) -> np.ndarray:
        i = int(np.argmin(np.abs(self.distances - distance)))
        if abs(self.distances[i] - distance) > 1e-6:
            raise ParameterError("distance_above_bit_m", distance, "not an observation point of this run")
        return self.speeds[:, i]


def steps_per(interval: float, h: float, name: str) -> int:
    n = interval / h
    k = int(round(n))
    if k < 1 or abs(n - k) > 1e-9 * max(1.0, n):
        raise ParameterError(name, interval, f"must be a whole multiple of the internal step h = {h!r} s")
    return k


def run_profile(stepper: Stepper, speed, wob, t_end: float, sample_rate: float = 80.0,
                distances=None, load_torque=None) -> Run:
    """Advance ``stepper`` from its current time to ``t_end`` [s].

    speed  callable t -> rotary speed [rad/s] (prescribed mode) or speed set-point (top-drive mode),
           evaluated at the end of every internal step (inputs follow the profile step by step)
    wob    callable t -> weight on bit [N]
    sample_rate  recording rate [Hz]; 1/sample_rate must be a multiple of h
    distances    observation points [m above bit] (default: every node)
    """
    k, n_samples, om_all, wb_all, ld_all = _inputs(stepper, speed, wob, load_torque, t_end, sample_rate)
    system = stepper.system
    if distances is None:
        distances = system.positions.copy()
    distances = np.asarray(distances, dtype=float)
    W = system.observation_weights(distances)
    names = ["time", *CHANNELS]
    if stepper.motor:
        names += ["motor_torque", "setpoint_error", "speed_setpoint"]
    well = stepper.contact is not None
    if well:
        names += list(WELL_CHANNELS)
    data = np.zeros(n_samples, dtype=[(n, "f8") for n in names])
    speeds = np.zeros((n_samples, distances.size))
    node_torques = np.zeros((n_samples, system.n_nodes)) if well else None

    def record(i):
        row = data[i]
        row["time"] = stepper.time
        row["rotary_speed"] = stepper.rotary_speed
        row["bit_speed"] = stepper.bit_speed
        row["bit_torque"] = stepper.bit_torque
        row["surface_torque"] = stepper.surface_torque
        row["twist"] = stepper.twist
        row["bit_mode"] = stepper.bit_mode
        if stepper.motor:
            row["motor_torque"] = stepper.motor_torque
            row["setpoint_error"] = stepper.setpoint_error
            row["speed_setpoint"] = speed(stepper.time)
        if well:
            for name in WELL_CHANNELS:
                row[name] = getattr(stepper, name)
            node_torques[i] = stepper.contact_node_torques
        speeds[i] = W @ stepper.node_speeds

    record(0)
    for i in range(1, n_samples):
        a, b = (i - 1) * k, i * k
        stepper._run(k, om_all[a:b], wb_all[a:b], ld_all[a:b])
        record(i)
    return Run(data, distances, speeds, stepper.energy, {"h": stepper.h, "sample_rate": sample_rate}, node_torques)


SAMPLED_CHANNELS = ("rotary_speed", "bit_speed", "bit_torque", "surface_torque", "bit_mode")


def run_sampled(stepper: Stepper, speed, wob, t_end: float, sample_rate: float = 80.0, distances=(),
                load_torque=None) -> Run:
    """``run_profile`` for long runs that need only a few outputs (the stability maps): the same steps
    and samples, but only ``time``, ``SAMPLED_CHANNELS`` and the speeds at ``distances`` [m above bit].

    Per sample there is one core call and one copy of the core's live free speeds and scalars into a
    block; the channels are derived from the whole block afterwards with the core's own linear map
    from free speeds to node speeds (``node_map``), the bit at rest while it is stuck (the
    set-valued stick).  Equal to ``run_profile`` to rounding (bit for bit in the tridiagonal form at
    observation points on nodes); in the modal form this spares the O(n^2) node reconstruction per
    sample.
    """
    k, n_samples, om, wb, ld = _inputs(stepper, speed, wob, load_torque, t_end, sample_rate)
    nf = stepper.n_free
    block = _record_block(stepper, k, n_samples, om, wb, ld)
    sc = block[:, nf:]
    system = stepper.system
    W = system.observation_weights(np.asarray(distances, dtype=float)) if len(distances) else \
        np.zeros((0, system.n_nodes))
    top, bit = 0, system.n_nodes - 1
    nodes = sorted({top, bit, *np.flatnonzero(np.any(W != 0.0, axis=0)).tolist()})
    P, q = node_map(stepper)
    rows = np.zeros((len(nodes), block.shape[1]))   # the node speeds as rows over the block's columns
    rows[:, :nf] = P[nodes]
    rows[:, nf + K.I_OMEGA0] = q[nodes]
    ns = block @ rows.T
    if stepper.has_bit:
        ns[sc[:, K.I_MODE] == 0.0, nodes.index(bit)] = 0.0
    data = np.zeros(n_samples, dtype=[(n, "f8") for n in ("time", *SAMPLED_CHANNELS)])
    data["time"] = stepper.t0 + sc[:, K.I_N] * stepper.h
    data["rotary_speed"] = ns[:, nodes.index(top)]
    data["bit_speed"] = ns[:, nodes.index(bit)]
    data["bit_torque"] = sc[:, K.I_TBIT]
    data["surface_torque"] = sc[:, K.I_TSURF]
    data["bit_mode"] = sc[:, K.I_MODE]
    speeds = ns @ W[:, nodes].T
    return Run(data, np.asarray(distances, dtype=float), speeds, stepper.energy,
               {"h": stepper.h, "sample_rate": sample_rate})


_BLOCKS: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()   # stepper -> its last block (reused)
_BLOCK_KEEP_BYTES = 64 << 20   # larger blocks (fine meshes, long runs) are not kept


def _record_block(stepper: Stepper, k: int, n_samples: int, om, wb, ld) -> np.ndarray:
    """The core's live [free speeds, scalars] at the start and after every ``k`` steps, shape
    (n_samples, n_free + scalars): one ``ds_stepper_advance_sampled`` call (the per-sample loop of core calls
    and copies runs in C).  Up to 64 MB the array is the stepper's scratch block, overwritten by its next call
    (a fresh one costs a page fault per 4 kB)."""
    width = stepper._state.size - stepper.n_free
    block = _BLOCKS.get(stepper)
    if block is None or block.shape != (n_samples, width):
        block = np.empty((n_samples, width))
        _BLOCKS.pop(stepper, None)
        if block.nbytes <= _BLOCK_KEEP_BYTES:
            _BLOCKS[stepper] = block
    m = (n_samples - 1) * k
    om, wb, ld = (np.ascontiguousarray(a[:m], dtype=float) if m else np.zeros(1) for a in (om, wb, ld))
    if K.lib.ds_stepper_advance_sampled(stepper._p, n_samples, k, K.ptr(om), K.ptr(wb), K.ptr(ld), K.ptr(block),
                                        stepper._perr):
        K.raise_error(stepper._err)
    return block


_NODE_MAPS: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def node_map(stepper: Stepper):
    """(P, q): the core's node speeds (``Stepper.node_speeds``, top -> bit) as the linear function
    ``P @ v + q * omega0`` of the free speeds ``v`` (``Stepper.v``) and the prescribed top speed
    ``omega0``, with the bit slipping.  Read from the core itself, one unit state per column (the
    stepper's state is restored); cached per stepper."""
    got = _NODE_MAPS.get(stepper)
    if got is not None:
        return got
    saved = stepper.get_state()
    nf = stepper.n_free
    probe = saved.copy()
    probe[:2 * nf] = 0.0
    probe[2 * nf + K.I_MODE] = 1.0
    cols = []
    try:
        for j in range(nf + 1):
            probe[nf:2 * nf] = 0.0
            probe[2 * nf + K.I_OMEGA0] = 1.0 if j == nf else 0.0
            if j < nf:
                probe[nf + j] = 1.0
            stepper.set_state(probe)
            cols.append(stepper.node_speeds)
    finally:
        stepper.set_state(saved)
    m = np.column_stack(cols)
    got = _NODE_MAPS[stepper] = (m[:, :nf], m[:, nf].copy())
    return got


def _inputs(stepper: Stepper, speed, wob, load_torque, t_end: float, sample_rate: float):
    """(steps per sample, samples, per-step speed, wob and load torque arrays) from the current time to
    ``t_end``, checked (whole steps per sample, finite profiles, wob >= 0, the step condition)."""
    h = stepper.h
    check_positive("sample_rate", sample_rate)
    k = steps_per(1.0 / sample_rate, h, "sample_rate")
    n_total = int(round((t_end - stepper.time) / h))
    if n_total < 0:
        raise ParameterError("t_end", t_end, f"before the current time {stepper.time!r}")
    n0 = stepper.step_count
    t_steps = stepper.t0 + (n0 + np.arange(1, n_total + 1)) * h
    om_all = _sequence(speed, t_steps, "speed")
    wb_all = _sequence(wob, t_steps, "wob")
    ld_all = _sequence(load_torque or (lambda t: 0.0), t_steps, "load_torque")
    if np.any(wb_all < 0):
        raise ParameterError("wob", float(wb_all[wb_all < 0][0]), "must be >= 0")
    stepper.check_step_condition(float(wb_all.max()) if wb_all.size else 0.0)
    return k, n_total // k + 1, om_all, wb_all, ld_all


def _sequence(profile, t, name):
    y = np.ascontiguousarray(np.broadcast_to(np.asarray(profile(t), dtype=float), t.shape))
    if not np.all(np.isfinite(y)):
        bad = y[~np.isfinite(y)][0]
        raise ParameterError(name, float(bad), "profile must give finite values")
    return y
