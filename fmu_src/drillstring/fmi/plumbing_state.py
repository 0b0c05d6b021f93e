"""FMU states: what a state holds, how it is checked before it is applied, and its serialized form.

A state is a dict
    model        the FMU's model name
    p            parameter values by name (exactly the FMU's parameters, each of its declared type)
    u            input values by name (exactly the FMU's inputs, finite)
    phase        the phase of the FMI 2.0 co-simulation state machine it was taken in (one of PHASES)
    t0           start time [s] (finite)
    t_stop       stop time of fmi2SetupExperiment [s] (finite, >= t0), or None (none defined)
    host_next    the host's expected next communication point [s] (finite; see plumbing_grid)
    constants    the FMU's constants by name (structural: element counts), equal to the instance's
    core         None (no model yet) or the core's complete hidden state (float64 vector, finite, every
                 value below STATE_MAGNITUDE_MAX in magnitude)
:func:`state_error` says why a state cannot be applied (None: it can); the slave applies a state only
after it passed this check, the checks that need the model (parameter ranges, start time, the core's own
check, finite outputs) and the core accepted it, so a refused state leaves the instance as it was.

Serialized form (little endian): b"DSFMUST4", u32 length of the JSON header, the header (the state
without "core", plus "n": the core length or -1), the core as n float64, and a CRC-32 of all bytes
before it.  Zero bytes after the CRC are ignored (FMI lets a host serialize into a larger buffer).
"""

from __future__ import annotations

import json
import math
import struct
import sys
import zlib

import numpy as np

from plumbing_vars import num

STATE_MAGIC = b"DSFMUST4"
KEYS = ("model", "p", "u", "phase", "t0", "t_stop", "host_next", "constants", "core")
# the phases of the FMI 2.0 co-simulation state machine (FMI 2.0.4, section 4.2.4) an instance can be in (the
# native FMUs' PH_* of fmu_src/drillstring/fmi/native/ds_cosim.c): after fmi2Instantiate (and fmi2Reset), after
# fmi2EnterInitializationMode, after a successful fmi2ExitInitializationMode, after fmi2Terminate
PHASES = INSTANTIATED, INIT, STEP, TERMINATED = ("instantiated", "initialization mode", "step mode", "terminated")
# no sum or product of two state values overflows below this, so every output (a sum, difference or product of
# state values) is finite; a run's angles, speeds, torques and energies
# stay many orders of magnitude below it (|angle| <= 100 rad/s * 1e14 s)
STATE_MAGNITUDE_MAX = math.sqrt(sys.float_info.max)


def _kind_error(name, value, kind):
    if kind is str:
        return None if isinstance(value, str) else f"parameter {name} = {num(value)}: must be a string"
    if kind is bool:
        return None if isinstance(value, bool) else f"parameter {name} = {num(value)}: must be a boolean"
    if kind is int:
        ok = isinstance(value, int) and not isinstance(value, bool)
        return None if ok else f"parameter {name} = {num(value)}: must be an integer"
    return None if _is_number(value) else f"parameter {name} = {num(value)}: must be a finite number"


def _is_number(v):
    """A finite int or float (not a bool)."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def state_error(state, model, kinds, inputs, constants):
    """Why ``state`` is not a valid state of this FMU (None if it is).

    kinds: {parameter name: float/int/bool}; inputs: the input names; constants: {name: value} of the
    instance."""
    if not isinstance(state, dict):
        return f"not an FMU state of {model}"
    if state.get("error"):
        return str(state["error"])
    if state.get("model") != model:
        return f"model = {num(state.get('model'))}: a state of another model, not of {model}"
    keys = set(state)
    if keys != set(KEYS):
        extra, missing = sorted(keys - set(KEYS), key=str), sorted(set(KEYS) - keys)
        return f"state keys: unknown {extra}, missing {missing}"
    p, u = state["p"], state["u"]
    if not isinstance(p, dict):
        return f"p = {num(p)}: must be a dict of the parameters"
    if set(p) != set(kinds):
        return (f"p: unknown parameter(s) {sorted(set(p) - set(kinds), key=str)}, missing "
                f"{sorted(set(kinds) - set(p))}")
    for name, kind in kinds.items():
        e = _kind_error(name, p[name], kind)
        if e:
            return e
    if not isinstance(u, dict):
        return f"u = {num(u)}: must be a dict of the inputs"
    if set(u) != set(inputs):
        return f"u: unknown input(s) {sorted(set(u) - set(inputs), key=str)}, missing {sorted(set(inputs) - set(u))}"
    for name in inputs:
        if not _is_number(u[name]):
            return f"input {name} = {num(u[name])}: must be a finite number"
    if state["phase"] not in PHASES:
        return f"phase = {num(state['phase'])}: must be one of {', '.join(map(repr, PHASES))}"
    return _time_error(state) or _constants_error(state["constants"], constants) or _core_error(state)


def _time_error(state):
    t0, t_stop, host_next = state["t0"], state["t_stop"], state["host_next"]
    if not _is_number(t0):
        return f"t0 = {num(t0)}: must be a finite number"
    if t_stop is not None and not (_is_number(t_stop) and t_stop >= t0):
        return f"t_stop = {num(t_stop)}: must be null or a finite number >= t0 = {num(t0)}"
    if not _is_number(host_next):
        return f"host_next = {num(host_next)}: must be a finite number"
    return None


def _constants_error(got, constants):
    if isinstance(got, dict) and got == constants and all(type(got[k]) is type(v) for k, v in constants.items()):
        return None
    return f"constants = {num(got)}: a state of another build of the model (this instance has {num(constants)})"


def _core_error(state):
    core = state["core"]
    if core is not None:
        if not isinstance(core, np.ndarray) or core.dtype != np.float64 or core.ndim != 1:
            return "core: must be a float64 vector"
        if not np.all(np.isfinite(core)):
            i = int(np.flatnonzero(~np.isfinite(core))[0])
            return f"core[{i}] = {num(core[i])}: the core state must be finite"
        if core.size and np.max(np.abs(core)) > STATE_MAGNITUDE_MAX:
            i = int(np.argmax(np.abs(core)))
            return f"core[{i}] = {num(core[i])}: beyond {num(STATE_MAGNITUDE_MAX)} in magnitude (not a state of a run)"
    if (core is not None) != has_model(state["phase"]):
        return (f"core = {'a vector' if core is not None else 'null'}: a state in phase {state['phase']!r} "
                f"{'must carry a' if has_model(state['phase']) else 'carries no'} core state")
    return None


def has_model(phase) -> bool:
    """Does an instance in this phase have its model (built at fmi2ExitInitializationMode)?"""
    return phase in (STEP, TERMINATED)


def to_bytes(state) -> bytes:
    core = state["core"]
    meta = {k: v for k, v in state.items() if k != "core"}
    meta["n"] = -1 if core is None else int(core.size)
    head = json.dumps(meta, allow_nan=False).encode()
    body = b"" if core is None else np.ascontiguousarray(core, dtype="<f8").tobytes()
    data = STATE_MAGIC + struct.pack("<I", len(head)) + head + body
    return data + struct.pack("<I", zlib.crc32(data))


def from_bytes(data) -> dict:
    """The state in ``data``, or {"error": reason} (handed to the slave's setFMUstate, which logs it)."""
    try:
        data = bytes(data)
        if data[:8] != STATE_MAGIC:
            raise ValueError("not a serialized drillstring FMU state (bad magic)")
        if len(data) < 16:
            raise ValueError(f"truncated FMU state ({len(data)} bytes)")
        (n_head,) = struct.unpack("<I", data[8:12])
        if 12 + n_head + 4 > len(data):
            raise ValueError(f"truncated FMU state (header of {n_head} bytes in {len(data)} bytes)")
        meta = json.loads(data[12:12 + n_head].decode())
        if not isinstance(meta, dict) or not isinstance(meta.get("n"), int) or isinstance(meta.get("n"), bool):
            raise ValueError("header without a core length 'n'")
        n = meta.pop("n")
        end = 12 + n_head + 8 * max(n, 0)
        if end + 4 > len(data):
            raise ValueError(f"truncated FMU state ({len(data)} bytes, needs {end + 4})")
        (crc,) = struct.unpack("<I", data[end:end + 4])
        if crc != zlib.crc32(data[:end]):
            raise ValueError("checksum mismatch (corrupted FMU state)")
        if any(data[end + 4:]):
            raise ValueError("non-zero bytes after the end of the FMU state")
        meta["core"] = None if n < 0 else np.frombuffer(data[12 + n_head:end], dtype="<f8").astype(np.float64)
        return meta
    except Exception as e:
        return {"error": f"cannot deserialize FMU state: {e}"}
