"""The native FMUs against the robustness table of issue 11 (items 1-16, in their FMI 2.0 / 3.0 form) and the
argument guards of every FMI function: each bad call gives fmi2Error / fmi3Error (never Fatal, never a crash)
with a logged message naming the variable or argument and its value, and leaves the instance as it was."""

from __future__ import annotations

import ctypes
import math
import struct

import numpy as np
import pytest

from native_helpers import MODELS, N_FREE, Native, drive_inputs

ERROR = 3  # fmi2Error == fmi3Error
FNV0, FNVP = 14695981039346656037, 1099511628211


def fnv1a(data: bytes) -> int:
    h = FNV0
    for b in data:
        h = ((h ^ b) * FNVP) & 0xFFFFFFFFFFFFFFFF
    return h


def started(open_fmu, model, fmi, **params):
    f = open_fmu(model, fmi).init(**params)
    f.set(**drive_inputs(model))
    return f


def outputs(f):
    names = [v.name for v in f.md.modelVariables if v.causality == "output"]
    return {n: f.get(n) for n in names}


HOST_NEXT = slice(64, 72)   # serialized state: the host's clock (previous point + step size)


def without_clock(data: bytes) -> bytes:
    """A serialized state without the host's clock and the checksum: the FMU's own state."""
    return data[:HOST_NEXT.start] + data[HOST_NEXT.stop:-8]


def snapshot(f):
    """The serialized complete state (every variable value, time, core state) of an instance."""
    s = f.slave.getFMUState()
    data = bytes(f.slave.serializeFMUState(s))
    f.slave.freeFMUState(s)
    return data


# ------------------------------------------------------------------------------ 1, 13: instantiate

@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("model", MODELS)
def test_native_instantiate_refuses_wrong_token_and_model_exchange(unzipped, fmi, model):
    f = Native(unzipped[(model, fmi)], fmi, instantiate=False)
    f.slave.guid = "{00000000-0000-0000-0000-%s%s%n%n0000}"
    with pytest.raises(Exception):
        f.instantiate()
    assert "does not match this FMU" in f.last_error() and "%s%s%n" in f.last_error()  # text passed as data
    # model exchange (FMI 2.0: fmuType; FMI 3.0: fmi3InstantiateModelExchange)
    f.log.clear()
    if fmi == 2:
        c = f.slave.dll.fmi2Instantiate(b"me", 0, f.md.guid.encode(), b"file:///nonexistent/x",
                                        ctypes.byref(f.callbacks), 0, 0)
    else:
        from fmpy.fmi3 import fmi3LogMessageCallback

        cb = fmi3LogMessageCallback(f._log3)
        fn = f.slave.dll.fmi3InstantiateModelExchange
        fn.restype = ctypes.c_void_p
        c = fn(b"me", f.md.guid.encode(), b"/nonexistent/", 0, 0, None, cb)
    assert not c
    assert "co-simulation FMU only" in f.last_error()


@pytest.mark.parametrize("fmi", (2, 3))
def test_native_needs_no_resources(unzipped, fmi):
    """Item 1: a resource location that does not exist is harmless (the native FMUs read no resources)."""
    f = Native(unzipped[("DrillString", fmi)], fmi, instantiate=False)
    if fmi == 2:
        c = f.slave.dll.fmi2Instantiate(b"x", 1, f.md.guid.encode(), b"file:///nonexistent/x",
                                        ctypes.byref(f.callbacks), 0, 0)
        assert c
        f.slave.component = c
    else:
        f.slave.unzipDirectory = "/nonexistent/x"
        f.instantiate()
    f.init(rotary_speed=5.0, wob=30e3)
    f.step(0.01)
    assert math.isfinite(f.get("bit_speed"))
    f.free()


# ------------------------------------------------------------------------------ NULL instance / pointers

FMI2_INSTANCE_FUNCS = ["fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset",
                       "fmi2CancelStep"]
FMI3_INSTANCE_FUNCS = ["fmi3EnterEventMode", "fmi3ExitInitializationMode", "fmi3Terminate", "fmi3Reset",
                       "fmi3EnterConfigurationMode", "fmi3EvaluateDiscreteStates"]


@pytest.mark.parametrize("fmi", (2, 3))
def test_native_null_instance_and_null_pointers(open_fmu, fmi):
    f = started(open_fmu, "DrillString", fmi)
    dll = f.slave.dll
    for name in (FMI2_INSTANCE_FUNCS if fmi == 2 else FMI3_INSTANCE_FUNCS):
        fn = getattr(dll, name)
        fn.argtypes = [ctypes.c_void_p]
        fn.restype = ctypes.c_int
        assert fn(None) == ERROR, name
    p = f"fmi{fmi}"
    vr = (ctypes.c_uint * 1)(f.vr["bit_speed"])
    get = getattr(dll, p + ("GetReal" if fmi == 2 else "GetFloat64"))
    get.restype = ctypes.c_int
    if fmi == 2:
        get.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p]
        assert get(None, vr, 1, None) == ERROR
        assert get(f.slave.component, vr, 1, None) == ERROR
        assert get(f.slave.component, None, 1, None) == ERROR
    else:
        get.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p, ctypes.c_size_t]
        assert get(None, vr, 1, None, 1) == ERROR
        assert get(f.slave.component, vr, 1, None, 1) == ERROR
        out = (ctypes.c_double * 2)()
        assert get(f.slave.component, vr, 1, out, 2) == ERROR   # nValues must match
        assert "nValues = 2" in f.last_error()
    assert "is NULL" in f.log[-2][1] or "is NULL" in f.log[-3][1]
    # state functions with NULL
    st = getattr(dll, p + ("SetFMUstate" if fmi == 2 else "SetFMUState"))
    st.argtypes, st.restype = [ctypes.c_void_p, ctypes.c_void_p], ctypes.c_int
    assert st(f.slave.component, None) == ERROR and "FMUstate is NULL" in f.last_error()
    size = getattr(dll, p + ("SerializedFMUstateSize" if fmi == 2 else "SerializedFMUStateSize"))
    size.argtypes, size.restype = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p], ctypes.c_int
    n = ctypes.c_size_t(0)
    assert size(f.slave.component, None, ctypes.byref(n)) == ERROR
    s = f.slave.getFMUState()
    assert size(f.slave.component, s, None) == ERROR and "size pointer is NULL" in f.last_error()
    f.slave.freeFMUState(s)
    # the instance still works
    f.step(0.01)
    assert math.isfinite(f.get("bit_speed"))


# ------------------------------------------------------------------------------ 3: types, unknown refs

@pytest.mark.parametrize("fmi", (2, 3))
def test_native_wrong_type_and_unknown_value_reference(open_fmu, fmi):
    f = started(open_fmu, "DrillString", fmi)
    s = f.slave
    vb = f.vr["bit_speed"]
    checks = [
        (s.getBoolean, [vb], "is a Real variable" if fmi == 2 else "is a Float64 variable"),
        (s.getBoolean, [99999], "value reference 99999 is not a variable"),
        ((s.getInteger if fmi == 2 else s.getInt32), [vb], "not Integer" if fmi == 2 else "not Int32"),
        ((s.getReal if fmi == 2 else s.getFloat64), [99999], "value reference 99999"),
    ]
    for fn, vrs, text in checks:
        assert f.call(fn, vrs) == ERROR
        assert text in f.last_error(), (text, f.last_error())
    if fmi == 2:
        assert f.call(s.getString, [vb]) == ERROR and "is a Real variable, not String" in f.last_error()
        assert f.call(s.setString, [vb], ["x"]) == ERROR and "is a Real variable, not String" in f.last_error()
        assert f.call(s.getReal, [f.vr["well.survey"]]) == ERROR and "is a String variable" in f.last_error()
    else:
        assert f.call(s.getString, [vb]) == ERROR and "no variables of this type" in f.last_error()
        assert f.call(s.getFloat64, [f.vr["node_speed"] + 1]) == ERROR
        assert "one array variable" in f.last_error()
    f.step(0.01)
    assert f.log[-1][1] == f.last_error()


# ------------------------------------------------------------------------------ wrong state, parameters, inputs

@pytest.mark.parametrize("fmi", (2, 3))
def test_native_phase_rules(open_fmu, fmi):
    f = open_fmu("DrillString", fmi)
    assert f.call(f.step, 0.01) == ERROR and "not allowed when the FMU is instantiated" in f.last_error()
    f.init()
    assert f.call(f.set, xi=0.05) == ERROR and "xi = 0.05: a fixed parameter can only be set before" in f.last_error()
    f.set(rotary_speed=5.0, wob=20e3)
    f.step(0.01)
    f.slave.terminate()
    # 6: doStep after terminate
    assert f.call(f.step, 0.01) == ERROR and "doStep after terminate" in f.last_error()
    assert f.call(f.set, rotary_speed=1.0) == ERROR
    assert math.isfinite(f.get("bit_speed"))  # gets stay allowed
    f.slave.reset()
    f.init(rotary_speed=5.0, wob=20e3)
    f.step(0.01)


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("model", MODELS)
def test_native_inputs_have_ranges_and_refuse_outside(open_fmu, fmi, model):
    """Item 8: every input has min/max in modelDescription; values outside (and NaN/inf) are refused, naming
    the input and the value; the range limits themselves give finite outputs."""
    f = started(open_fmu, model, fmi)
    inputs = [v for v in f.md.modelVariables if v.causality == "input"]
    assert inputs
    for v in inputs:
        lo, hi = float(v.min), float(v.max)
        assert math.isfinite(lo) and math.isfinite(hi)
        before = snapshot(f)
        for bad in (hi * 1.0001 + 1.0, lo - abs(lo) * 1e-4 - 1.0, 1e154, 1e308, -1e308, math.nan, math.inf):
            if lo <= bad <= hi:
                continue
            assert f.call(f.set, **{v.name: bad}) == ERROR
            msg = f.last_error()
            assert v.name in msg and ("outside its range" in msg or "must be finite" in msg), msg
        assert snapshot(f) == before   # nothing changed
    # the extremes are accepted and the outputs stay finite
    for corner in (0, 1):
        g = started(open_fmu, model, fmi, h=1e-4)
        vals = {v.name: float(v.max if corner else v.min) for v in inputs}
        g.set(**vals)
        for _ in range(50):
            if g.call(g.step, 0.01) != 0:
                # refused: named (e.g. the step condition at the largest wob), state kept
                assert "h = " in g.last_error() or "=" in g.last_error()
                break
        assert all(np.all(np.isfinite(x)) for x in outputs(g).values())


HOSTILE_PARAMS = {
    "DrillString": [("h", 1e300), ("h", 5e-324), ("section[2].outer_diameter", 1e300), ("section[2].length", 5e-324),
                    ("section[1].density", 1e308), ("xi", 0.0), ("mu_kinetic", 0.9), ("omega_i", 0.0),
                    ("section[1].inner_diameter", 1.0), ("friction_speed", 2)],
    "DrillStringLumped": [("h", 1e300), ("collar_outer_diameter", 1e300), ("collar_length", 5e-324),
                          ("collar_density", 7000.0), ("c_hat", 1e308)],
    "TopDrive": [("inertia", 5e-324), ("lag", 1.7e308), ("h", 5e-324), ("gear_ratio", 1e300), ("h", 1e300),
                 ("torque_limit", 0.0), ("inertia", 0.0)],
    "DrillingSystem": [("h", 1e300), ("h", 5e-324), ("section[2].outer_diameter", 1e300), ("section[1].density", 1e308),
                       ("xi", 0.0), ("mu_kinetic", 0.9), ("friction_speed", 2), ("inertia", 5e-324), ("lag", 1.7e308),
                       ("gear_ratio", 1e300), ("torque_limit", 0.0), ("pipe_impedance", 0.0)],
}


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("model", MODELS)
def test_native_hostile_parameters(open_fmu, fmi, model):
    """Item 9: a parameter value is refused naming the variable and value (at set or at
    exitInitializationMode), or accepted; accepted values never give a non-finite output: the step is then
    refused with the output named and the state kept."""
    for name, value in HOSTILE_PARAMS[model]:
        f = open_fmu(model, fmi)
        if fmi == 2:
            f.slave.setupExperiment(startTime=0.0)
            f.slave.enterInitializationMode()
        else:
            f.slave.enterInitializationMode(startTime=0.0)
        if f.call(f.set, **{name: value}) == ERROR:
            assert (name if fmi == 2 else f.name3(name)) in f.last_error(), f.last_error()
            continue
        if f.call(f.slave.exitInitializationMode) == ERROR:
            msg = f.last_error()
            assert f"= {value!r}"[:8] in msg or (name if fmi == 2 else f.name3(name)) in msg, (name, msg)
            assert any(v.name in msg for v in f.md.modelVariables if v.causality == "parameter"), msg
            continue
        f.set(**drive_inputs(model))
        for _ in range(20):
            before = snapshot(f)
            dt = 0.01 if name != "h" or value < 1 else value
            if f.call(f.step, dt) == ERROR:
                assert snapshot(f) == before, (name, value)
                assert "=" in f.last_error()
                break
            assert all(np.all(np.isfinite(x)) for x in outputs(f).values()), (name, value)
        f.free()


# ------------------------------------------------------------------------------ 4, 5, 7, 15, 16: doStep

@pytest.mark.parametrize("fmi", (2, 3))
def test_native_step_arguments(open_fmu, fmi):
    f = started(open_fmu, "DrillString", fmi)
    f.step(0.01)
    before = snapshot(f)
    t = f.t
    bad = [(math.nan, 0.01, "currentCommunicationPoint = nan"), (math.inf, 0.01, "currentCommunicationPoint = inf"),
           (-math.inf, 0.01, "currentCommunicationPoint = -inf"), (t, math.nan, "communicationStepSize = nan"),
           (t, math.inf, "communicationStepSize = inf"), (t, -0.01, "communicationStepSize = -0.01"),
           (t, 0.0, "communicationStepSize = 0"), (t, 1e300, "communicationStepSize = 1e+300 s needs 2e+303 internal steps"),
           (t, 1e6, "more than the 10000000 allowed"), (t, 0.0102, "must be a multiple of the internal step"),
           (t, 2e-4, "must be a multiple"), (t + 0.01, 0.01, "does not match the FMU time")]
    for tt, dt, text in bad:
        assert f.call(f.step, dt, tt) == ERROR, (tt, dt)
        assert text in f.last_error(), (text, f.last_error())
        assert "np.float64" not in f.last_error()
        assert snapshot(f) == before
    assert "h = 0.0005 s" in f.log[4][1]
    f.step(0.01, t)


@pytest.mark.parametrize("fmi", (2, 3))
def test_native_start_time_is_used(open_fmu, fmi):
    """Item 5: the start time of setupExperiment / enterInitializationMode is the FMU's time."""
    f = open_fmu("DrillString", fmi).init(start=5.0, rotary_speed=5.0, wob=30e3)
    assert f.call(f.step, 0.01, 0.0) == ERROR and "does not match the FMU time 5 s" in f.last_error()
    f.step(0.01, 5.0)
    g = open_fmu("DrillString", fmi).init(start=0.0, rotary_speed=5.0, wob=30e3)
    g.step(0.01, 0.0)
    assert f.get("bit_speed") == g.get("bit_speed")
    if fmi == 2:
        assert f.slave.getRealStatus(2) == 5.01  # fmi2LastSuccessfulTime
    else:
        r = f.slave.doStep(currentCommunicationPoint=5.01, communicationStepSize=0.01)
        assert r[3] == 5.0 + 0.02


@pytest.mark.parametrize("fmi", (2, 3))
def test_native_noisy_host_steps_snap_to_the_grid(open_fmu, fmi):
    """Item 16: a fixed-step host accumulating t += 1 ms (and OMSimulator's final 0.0009999999863197218 s)
    runs exactly like clean steps: time = t0 + n h (10^6-step float64/float32 clocks: test_native_hosts.py)."""
    f = open_fmu("TopDrive", fmi).init()
    g = open_fmu("TopDrive", fmi).init()
    for x in (f, g):
        x.set(speed_setpoint=5.0, load_torque=8e3)
    t = 0.0
    for k in range(3000):
        dt = 0.0009999999863197218 if k == 2999 else 0.001 + (1e-17 if k % 3 else -2e-17)
        f.slave.doStep(currentCommunicationPoint=t, communicationStepSize=dt)
        t += dt
    for k in range(3000):
        g.slave.doStep(currentCommunicationPoint=k * 5e-4 * 2, communicationStepSize=2 * 5e-4)
    assert f.log == [] and g.log == []
    assert t != 3.0 and abs(t - 3.0) < 1e-9   # the host's time carries noise ...
    assert without_clock(snapshot(f)) == without_clock(snapshot(g))   # ... the FMU's does not: t0 + n h
    if fmi == 2:
        assert f.slave.getRealStatus(2) == 0.0005 * 6000
    else:
        assert f.get("time") == 0.0005 * 6000
    # beyond the tolerance: refused
    assert f.call(f.slave.doStep, currentCommunicationPoint=3.0, communicationStepSize=0.001 + 1e-9) == ERROR
    assert "tolerance 1e-06 h" in f.last_error()


# ------------------------------------------------------------------------------ 3, 10, 11, 12: states

def state_api(f):
    s = f.slave
    return s.getFMUState, s.setFMUState, s.freeFMUState, s.serializeFMUState, s.deserializeFMUState


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("model", MODELS)
def test_native_rejected_states_are_atomic(open_fmu, fmi, model):
    f = started(open_fmu, model, fmi)
    get, set_, free, ser, deser = state_api(f)
    for _ in range(30):
        f.step(0.01)
    s = get()
    good = bytes(ser(s))
    free(s)
    before = snapshot(f)
    nv = struct.unpack_from("<I", good, 16)[0]

    def resum(b: bytearray) -> bytes:
        b[-8:] = struct.pack("<Q", fnv1a(bytes(b[:-8])))
        return bytes(b)

    corrupt = []
    b = bytearray(good)
    b[60] ^= 0x10
    corrupt.append(("bit flip", bytes(b), "checksum mismatch"))
    corrupt.append(("truncated", good[:-9], "truncated"))
    corrupt.append(("empty", b"", "not a serialized"))
    corrupt.append(("magic", b"XX" + good[2:], "not a serialized"))
    b = bytearray(good)
    b[8] = 7
    corrupt.append(("version", resum(b), "version 7"))
    # a parameter out of range, NaN in the core state, a bad step count, a bad bit mode, with a valid checksum
    val0 = 8 + 4 * 4 + 8 + 8 + 4 * 2 + 8 + 8 + 8
    h_vr = f.vr["h"]
    b = bytearray(good)
    struct.pack_into("<d", b, val0 + 8 * h_vr, -1.0)
    corrupt.append(("h = -1", resum(b), "h = -1"))
    core0 = val0 + 8 * nv + 8
    b = bytearray(good)
    struct.pack_into("<d", b, core0, math.nan)
    corrupt.append(("NaN body", resum(b), "must be finite"))
    n_free = N_FREE[model]
    b = bytearray(good)
    struct.pack_into("<d", b, core0 + 8 * (2 * n_free + 4), 0.5)   # state [u, v, scalars]: bit_mode = 0.5
    corrupt.append(("bit_mode", resum(b), "bit_mode" if model != "TopDrive" else "bit_mode"))
    for what, data, text in corrupt:
        f.log.clear()
        try:
            st = deser(data)
        except Exception:
            assert text in f.last_error(), (what, f.last_error())
            assert snapshot(f) == before, what
            continue
        assert f.call(set_, st) == ERROR, what
        assert text in f.last_error(), (what, text, f.last_error())
        free(st)
        assert snapshot(f) == before, what
    # the instance steps on as if nothing happened
    g = started(open_fmu, model, fmi)
    for _ in range(30):
        g.step(0.01)
    f.step(0.01)
    g.step(0.01)
    assert snapshot(f) == snapshot(g)


@pytest.mark.parametrize("fmi", (2, 3))
def test_native_serialize_into_a_larger_buffer(open_fmu, fmi):
    """Item 11: a larger buffer than needed gets exactly the state; it deserializes with either size."""
    f = started(open_fmu, "DrillString", fmi)
    f.step(0.05)
    s = f.slave.getFMUState()
    good = bytes(f.slave.serializeFMUState(s))
    p = f"fmi{fmi}"
    fn = getattr(f.slave.dll, p + ("SerializeFMUstate" if fmi == 2 else "SerializeFMUState"))
    fn.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t]
    fn.restype = ctypes.c_int
    buf = ctypes.create_string_buffer(b"\xab" * (len(good) + 100), len(good) + 100)
    assert fn(f.slave.component, s, buf, len(good) + 100) == 0
    assert buf.raw[:len(good)] == good and buf.raw[len(good):] == b"\xab" * 100
    st = f.slave.deserializeFMUState(buf.raw)  # the padded blob is accepted
    f.step(0.01)
    f.slave.setFMUState(st)
    assert snapshot(f) == good
    small = ctypes.create_string_buffer(len(good) - 1)
    assert fn(f.slave.component, s, small, len(good) - 1) == ERROR and "the state needs" in f.last_error()
    f.slave.freeFMUState(s)
    f.slave.freeFMUState(st)


@pytest.mark.parametrize("fmi", (2, 3))
def test_native_last_successful_time_after_set_state_and_reset(open_fmu, fmi):
    """Item 12."""
    f = started(open_fmu, "DrillString", fmi)
    f.step(0.01)
    s = f.slave.getFMUState()
    for _ in range(5):
        f.step(0.01)

    def last():
        if fmi == 2:
            return f.slave.getRealStatus(2)
        return f.slave.doStep(currentCommunicationPoint=f.t, communicationStepSize=0.01)[3] - 0.01

    assert last() == pytest.approx(0.06, abs=1e-15)
    f.slave.setFMUState(s)
    f.t = 0.01
    assert last() == pytest.approx(0.01, abs=1e-15)
    f.slave.freeFMUState(s)
    f.slave.reset()
    if fmi == 2:   # the status is there once initialized (FMI 2.0 state machine), at the start time
        assert f.call(f.slave.getRealStatus, 2) == ERROR and "not allowed when the FMU is instantiated" in f.last_error()
        f.init(start=0.25)
        assert f.slave.getRealStatus(2) == 0.25


# ------------------------------------------------------------------------------ 2: format strings

@pytest.mark.parametrize("fmi", (2, 3))
def test_native_log_text_is_data(unzipped, fmi):
    """Item 2: text from the host ('%s%s%n' in the instance name and the token) reaches the logger
    verbatim: the native FMUs pass every message as data."""
    f = Native(unzipped[("TopDrive", fmi)], fmi, name="%s%s%n%n", instantiate=False)
    f.slave.guid = "%s%s%n%n%x"
    with pytest.raises(Exception):
        f.instantiate()
    assert "'%s%s%n%n%x' does not match" in f.last_error()


# ------------------------------------------------------------------------------ 14: memory

def rss_kb() -> float:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * 4096 / 1024


@pytest.mark.parametrize("fmi", (2, 3))
def test_native_memory_is_flat(unzipped, fmi):
    """Item 14: instantiate/free cycles and FMUstate reuse do not grow the process (<= 1 kB per cycle)."""
    f = Native(unzipped[("DrillString", fmi)], fmi)
    f.init(rotary_speed=5.0, wob=30e3)
    dll, c = f.slave.dll, f.slave.component
    p = f"fmi{fmi}"
    getst = getattr(dll, p + ("GetFMUstate" if fmi == 2 else "GetFMUState"))
    getst.argtypes, getst.restype = [ctypes.c_void_p, ctypes.c_void_p], ctypes.c_int
    state = ctypes.c_void_p()
    for _ in range(2000):
        getst(c, ctypes.byref(state))
    r0 = rss_kb()
    for _ in range(20000):
        assert getst(c, ctypes.byref(state)) == 0
    per_get = (rss_kb() - r0) / 20000
    f.slave.freeFMUState(state)
    if fmi == 2:
        inst = dll.fmi2Instantiate
        args = lambda: (b"m", 1, f.md.guid.encode(), b"", ctypes.byref(f.callbacks), 0, 0)  # noqa: E731
        free = dll.fmi2FreeInstance
    else:
        from fmpy.fmi3 import fmi3IntermediateUpdateCallback, fmi3LogMessageCallback

        cb = fmi3LogMessageCallback(f._log3)
        iu = fmi3IntermediateUpdateCallback()
        inst = dll.fmi3InstantiateCoSimulation
        args = lambda: (b"m", f.md.guid.encode(), b"", 0, 0, 0, 0, None, 0, None, cb, iu)  # noqa: E731
        free = dll.fmi3FreeInstance
    inst.restype = ctypes.c_void_p
    free.argtypes = [ctypes.c_void_p]
    for _ in range(300):
        free(inst(*args()))
    r0 = rss_kb()
    for _ in range(2000):
        c = inst(*args())
        assert c
        free(c)
    per_cycle = (rss_kb() - r0) / 2000
    f.free()   # last: fmpy's freeInstance also unloads the library
    print(f"FMI {fmi}: RSS growth {per_cycle:.4f} kB per instantiate/free cycle, {per_get:.5f} kB per reused state get")
    assert per_cycle <= 1.0 and per_get <= 1.0, (per_cycle, per_get)
