"""The FMI rules of issue 16 for the native FMUs (FMI 2.0 and 3.0): declared log categories that
fmi2SetDebugLogging / fmi3SetDebugLogging switch (errors always logged); the stop time of the set-up; the
calls the state machines do not allow; the start time; FMU states that belong to another model, FMI version or
instance (refused; the C host under AddressSanitizer is in test_native_hosts.py), freed with the instance when
the host does not free them; crafted serialized states with a valid checksum, checked as strictly as set
calls; integer outputs within their declared range."""

from __future__ import annotations

import ctypes
import math
import struct
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from native_helpers import FE_MODELS, MODELS, N_FREE, Native, drive_inputs

ERROR = 3
H = 5e-4   # the default internal step
FNV0, FNVP = 14695981039346656037, 1099511628211
# serialized state (ds_cosim.c): header fields, the value table and the core state [u, v, scalars]
T0, N, HOST_NEXT, ZERO, VAL = 48, 56, 64, 44, 72
I_N, I_MODE, I_DDAMP, I_DFRIC = 0, 4, 7, 8   # scalar indices of the core (dscore.h)


def fnv1a(data: bytes) -> int:
    h = FNV0
    for b in data:
        h = ((h ^ b) * FNVP) & 0xFFFFFFFFFFFFFFFF
    return h


def resum(b: bytearray) -> bytes:
    b[-8:] = struct.pack("<Q", fnv1a(bytes(b[:-8])))
    return bytes(b)


def started(open_fmu, model, fmi, **kw):
    f = open_fmu(model, fmi).init(**kw)
    f.set(**drive_inputs(model))
    return f


def snapshot(f):
    s = f.slave.getFMUState()
    data = bytes(f.slave.serializeFMUState(s))
    f.slave.freeFMUState(s)
    return data


def outputs(f):
    return {v.name: f.get(v.name) for v in f.md.modelVariables if v.causality == "output"}


# ------------------------------------------------------------------------------ log categories

@pytest.mark.parametrize("fmi", (2, 3))
def test_native_log_categories_are_declared_and_switched(unzipped, open_fmu, fmi):
    root = ET.parse(unzipped[("TopDrive", fmi)] / "modelDescription.xml").getroot()
    assert [c.get("name") for c in root.find("LogCategories")] == ["logStatusError", "logEvents"]
    f = started(open_fmu, "TopDrive", fmi)   # instantiated with loggingOn = false
    off = 0.3 * H   # a host clock 0.3 h off the grid: accepted, logged as an event when logEvents is on
    f.step(0.001, 0.0 + off)
    assert f.log == []
    f.slave.setDebugLogging(True, ["logEvents"])
    f.step(0.001, 0.001 + off)
    assert f.categories == ["logEvents"] and f.log[-1][0] == 0
    assert "currentCommunicationPoint = 0.00115 s taken as the FMU time 0.001 s" in f.log[-1][1]
    f.slave.setDebugLogging(False, [])   # every category off: events are not logged, errors are
    f.step(0.001, 0.002 + off)
    assert len(f.log) == 1
    assert f.call(f.step, 0.001, 1.0) == ERROR
    assert f.categories[-1] == "logStatusError" and "currentCommunicationPoint = 1 s" in f.last_error()
    f.slave.setDebugLogging(False, ["logStatusError"])
    assert f.call(f.step, 0.001, 1.0) == ERROR and len(f.log) == 3
    assert f.call(f.slave.setDebugLogging, True, ["logEvents", "%s%n"]) == ERROR
    assert "categories[1] = '%s%n' is not a log category of TopDrive" in f.last_error()
    assert set(f.categories) <= {"logStatusError", "logEvents"}


# ------------------------------------------------------------------------------ stop time

@pytest.mark.parametrize("fmi", (2, 3))
def test_native_stop_time_is_enforced_with_half_a_step(open_fmu, fmi):
    f = started(open_fmu, "TopDrive", fmi, stop=0.05)
    t = 0.0
    for _ in range(5):   # an accumulating host ends a little after 0.05: accepted
        f.slave.doStep(currentCommunicationPoint=t, communicationStepSize=0.01)
        t += 0.01
    before = snapshot(f)
    assert f.call(f.step, H, t) == ERROR
    assert "currentCommunicationPoint + communicationStepSize = 0.050" in f.last_error()
    assert "is past stopTime = 0.05 s" in f.last_error()
    assert snapshot(f) == before
    g = started(open_fmu, "TopDrive", fmi, stop=0.05 + 0.4 * H)   # within half a step: the end lands
    for k in range(5):
        g.step(0.01)
    assert g.call(g.step, H) == ERROR and "past stopTime" in g.last_error()
    if fmi == 2:
        assert f.call(f.slave.setupExperiment, startTime=0.0, stopTime=-1.0) == ERROR


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("stop", (0.3, 0.2995))
def test_native_fmpy_last_step_lands_on_the_stop_time(native_fmus, fmi, stop):
    from fmpy import simulate_fmu

    r = simulate_fmu(str(native_fmus[("TopDrive", fmi)]), stop_time=stop, output_interval=0.001,
                     start_values={"speed_setpoint": 5.0}, set_stop_time=True)
    assert r["time"][-1] == pytest.approx(stop, abs=1e-12) and len(r) == int(math.ceil(stop / 0.001)) + 1
    assert np.all(np.isfinite(r["rotary_speed"]))


# ------------------------------------------------------------------------------ state machine, start time

@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("model", MODELS)
def test_native_calls_the_state_machine_does_not_allow(open_fmu, fmi, model):
    f = open_fmu(model, fmi)
    if fmi == 2:   # FMI 2.0: no get before initialization mode; FMI 3.0 gives the start values
        assert f.call(f.get, "h") == ERROR and "fmi2GetReal: not allowed when the FMU is instantiated" in f.last_error()
        f.slave.setupExperiment(startTime=0.0)
        f.slave.enterInitializationMode()
    else:
        assert f.get("h") == H
        f.slave.enterInitializationMode(startTime=0.0)
    assert f.call(f.slave.terminate) == ERROR
    assert "Terminate: not allowed when the FMU is in initialization mode" in f.last_error()
    f.slave.exitInitializationMode()
    if fmi == 3:
        assert f.call(f.slave.enterStepMode) == ERROR and "hasEventMode = false" in f.last_error()
    f.step(0.01)
    f.slave.terminate()
    assert f.call(f.slave.terminate) == ERROR and "not allowed when the FMU is terminated" in f.last_error()
    assert all(np.all(np.isfinite(x)) for x in outputs(f).values())


@pytest.mark.parametrize("fmi", (2, 3))
def test_native_start_time_limits(open_fmu, fmi):
    f = started(open_fmu, "TopDrive", fmi, start=1e12)   # doubles 1.2e-4 s apart there: 0.24 h
    f.step(0.01, 1e12)
    assert f.call(f.step, 0.01, 1e12 + 0.01 + 0.25) == ERROR and "does not match the FMU time" in f.last_error()
    g = open_fmu("TopDrive", fmi)
    with pytest.raises(Exception):
        g.init(start=1e12, h=1e-4)   # 1.2 h apart: refused, naming the start time and the spacing
    assert "startTime = 1000000000000 s: doubles there are 0.000122 s apart, more than 0.25 h" in g.last_error()
    k = open_fmu("TopDrive", fmi)
    with pytest.raises(Exception):
        k.init(start=2e12)
    assert "startTime = 2000000000000 s: must be finite with magnitude <= 1e+12 s" in k.last_error()


@pytest.mark.parametrize("fmi", (2, 3))
def test_native_rounding_remnant_step_is_taken_without_stepping(open_fmu, fmi):
    """OMSimulator ends a 10 s run of one FMU with a doStep of 1.03e-13 s (its clock's remnant): accepted as
    zero internal steps, the FMU's time and outputs stay; the host's clock moves on. A step of 0.3 h is no
    remnant: refused."""
    a, b = started(open_fmu, "TopDrive", fmi), started(open_fmu, "TopDrive", fmi)
    for f in (a, b):
        f.step(0.01)
    assert a.call(a.step, 1.03e-13) == 0
    a.step(0.01)
    b.step(0.01)
    assert outputs(a) == outputs(b)
    assert a.call(a.step, 0.3 * 0.0005) == ERROR and "must be a multiple of the internal step" in a.last_error()


# ------------------------------------------------------------------------------ foreign and unfreed states

@pytest.mark.parametrize("fmi", (2, 3))
def test_native_foreign_states_are_refused(open_fmu, fmi):
    a = started(open_fmu, "DrillString", fmi)
    a2 = open_fmu("DrillString", fmi, name="second").init(rotary_speed=7.33, wob=40e3)
    b = started(open_fmu, "TopDrive", fmi)
    other = started(open_fmu, "DrillString", 5 - fmi)
    for x in (a, a2, b, other):
        x.step(0.01)
    junk = ctypes.create_string_buffer(b"\xab" * 64)
    foreign = {"another model": b.slave.getFMUState(), "another FMI version": other.slave.getFMUState(),
               "another instance": a2.slave.getFMUState(), "garbage": ctypes.c_void_p(ctypes.addressof(junk))}
    before = snapshot(a)
    for what, s in foreign.items():
        for call in (lambda: a.slave.setFMUState(s), lambda: a.slave.freeFMUState(s),
                     lambda: a.slave.serializeFMUState(s)):
            a.log.clear()
            assert a.call(call) == ERROR, what
            assert "was not made by this instance of DrillString" in a.last_error(), (what, a.last_error())
        reuse = ctypes.c_void_p(s.value)
        fn = getattr(a.slave.dll, "fmi2GetFMUstate" if fmi == 2 else "fmi3GetFMUState")
        fn.argtypes, fn.restype = [ctypes.c_void_p, ctypes.c_void_p], ctypes.c_int
        assert fn(a.slave.component, ctypes.byref(reuse)) == ERROR and reuse.value == s.value
    assert snapshot(a) == before
    own = a.slave.getFMUState()   # the host overwrites its own state: the tag tells
    saved = ctypes.string_at(own.value, 16)
    ctypes.memset(own.value, 0, 16)
    assert a.call(a.slave.setFMUState, own) == ERROR and "is corrupted" in a.last_error()
    ctypes.memmove(own.value, saved, 16)
    a.slave.setFMUState(own)
    a.step(0.01)


def rss_kb() -> float:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * 4096 / 1024


@pytest.mark.parametrize("fmi", (2, 3))
def test_native_states_the_host_never_frees_go_with_the_instance(unzipped, fmi):
    f = Native(unzipped[("DrillString", fmi)], fmi)
    dll = f.slave.dll
    p = f"fmi{fmi}"
    getst = getattr(dll, p + ("GetFMUstate" if fmi == 2 else "GetFMUState"))
    getst.argtypes, getst.restype = [ctypes.c_void_p, ctypes.c_void_p], ctypes.c_int
    if fmi == 2:
        inst = dll.fmi2Instantiate
        args = (b"m", 1, f.md.guid.encode(), b"", ctypes.byref(f.callbacks), 0, 0)
        setup = dll.fmi2SetupExperiment
        setup.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_double, ctypes.c_int,
                          ctypes.c_double]
        enter = lambda c: setup(c, 0, 0.0, 0.0, 0, 0.0) or dll.fmi2EnterInitializationMode(c)  # noqa: E731
    else:
        from fmpy.fmi3 import fmi3IntermediateUpdateCallback, fmi3LogMessageCallback

        cb = fmi3LogMessageCallback(f._log3)
        inst = dll.fmi3InstantiateCoSimulation
        args = (b"m", f.md.guid.encode(), b"", 0, 0, 0, 0, None, 0, None, cb, fmi3IntermediateUpdateCallback())
        ent = dll.fmi3EnterInitializationMode
        ent.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_double, ctypes.c_int,
                        ctypes.c_double]
        enter = lambda c: ent(c, 0, 0.0, 0.0, 0, 0.0)  # noqa: E731
    exit_ = getattr(dll, p + "ExitInitializationMode")
    free = getattr(dll, p + "FreeInstance")
    inst.restype = ctypes.c_void_p
    for fn in (exit_, free) + ((dll.fmi2EnterInitializationMode,) if fmi == 2 else ()):
        fn.argtypes = [ctypes.c_void_p]

    def cycle():
        c = inst(*args)
        assert c and enter(c) == 0 and exit_(c) == 0
        for _ in range(5):
            s = ctypes.c_void_p()
            assert getst(c, ctypes.byref(s)) == 0
        free(c)

    for _ in range(200):
        cycle()
    r0 = rss_kb()
    n = 2000
    for _ in range(n):
        cycle()
    per_state = (rss_kb() - r0) * 1024 / (5 * n)
    f.free()
    print(f"FMI {fmi}: RSS growth {per_state:.1f} B per state never freed by the host (a state is ~2.8 kB)")
    assert per_state <= 100.0, per_state


# ------------------------------------------------------------------------------ crafted states

def crafted(f, model, good: bytes):
    """(what, serialized state with a valid checksum, expected text in the refusal)"""
    nv = struct.unpack_from("<I", good, 16)[0]
    core = VAL + 8 * nv + 8
    nf = N_FREE[model]
    sc = core + 8 * 2 * nf
    vr = f.vr

    def patch(offset, fmt, value):
        b = bytearray(good)
        struct.pack_into(fmt, b, offset, value)
        return resum(b)

    angle = "a modal angle coordinate" if model == "DrillString" else "an angle"   # DrillString ships the modal form
    cases = [("angle +1.7e308", patch(core, "<d", 1.7e308), f"{angle}: must lie within +-1e100"),
             ("angle -1.7e308", patch(core + 8 * (nf - 1), "<d", -1.7e308), f"{angle}: must lie within +-1e100"),
             ("damping energy 1.7e308", patch(sc + 8 * I_DDAMP, "<d", 1.7e308), "the damping dissipated energy"),
             ("friction energy 1.7e308", patch(sc + 8 * I_DFRIC, "<d", 1.7e308), "the friction dissipated energy"),
             ("core bit_mode 7", patch(sc + 8 * I_MODE, "<d", 7.0), "state.bit_mode"),
             ("t0 1e300", patch(T0, "<d", 1e300), "t0 = 1e+300 s: must be finite with magnitude <= 1e+12 s"),
             ("n off the core's count", patch(N, "<q", struct.unpack_from("<q", good, N)[0] + 1),
              "differs from the core's step count"),
             ("host clock nan", patch(HOST_NEXT, "<d", math.nan), "host_next = nan"),
             ("header padding", patch(ZERO, "<i", 1), "inconsistent"),
             ("h outside its range", patch(VAL + 8 * vr["h"], "<d", 1.0), "h = 1: outside its range")]
    if model != "TopDrive":
        cases += [("bit_mode 7", patch(VAL + 8 * vr["bit_mode"], "<d", 7.0), "bit_mode = 7: outside its range [-1, 1]"),
                  ("friction_speed 0.5", patch(VAL + 8 * vr["friction_speed"], "<d", 0.5),
                   "friction_speed = 0.5: an Integer must be a whole number")]
    if "soft_mode" in vr:   # TopDrive and DrillingSystem
        cases += [("soft_mode 2", patch(VAL + 8 * vr["soft_mode"], "<d", 2.0), "soft_mode = 2: a Boolean")]
    if model in FE_MODELS:   # the mesh: an element count beyond its range, a section count past the slots
        el = "section[2].elements" if f.fmi == 2 else "section.elements"
        label = "section[2].elements" if f.fmi == 2 else "section.elements[2]"
        cases.append(("elements 2001", patch(VAL + 8 * (vr[el] + 1 - (f.fmi == 2)), "<d", 2001.0),
                      f"{label} = 2001: outside its range [1, 2000]"))
        if f.fmi == 3:
            cases.append(("n_sections 9", patch(VAL + 8 * vr["n_sections"], "<d", 9.0),
                          "n_sections = 9: outside its range [1, 8]"))
            cases.append(("n_nodes of another mesh", patch(VAL + 8 * vr["n_nodes"], "<d", 98.0),
                          "n_nodes = 98: must equal 1 + the sum of section.elements = 97"))
    return cases


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("model", MODELS)
def test_native_crafted_states_are_refused(open_fmu, fmi, model):
    f = started(open_fmu, model, fmi)
    for _ in range(30):
        f.step(0.01)
    good = snapshot(f)
    before_out = outputs(f)
    for what, data, text in crafted(f, model, good):
        f.log.clear()
        try:
            st = f.slave.deserializeFMUState(data)
        except Exception:
            st = None
        else:
            assert f.call(f.slave.setFMUState, st) == ERROR, what
            f.slave.freeFMUState(st)
        assert "FMU state rejected" in f.last_error() or "inconsistent" in f.last_error(), (what, f.last_error())
        assert text in f.last_error(), (what, text, f.last_error())
        assert snapshot(f) == good, what
    after = outputs(f)
    assert all(np.array_equal(after[k], before_out[k]) for k in after)
    f.step(0.01)
    assert all(np.all(np.isfinite(x)) for x in outputs(f).values())


@pytest.mark.parametrize("fmi", (2, 3))
def test_native_state_before_initialization_keeps_its_outputs_at_start(open_fmu, fmi):
    f = open_fmu("DrillString", fmi)
    f.init()
    g = open_fmu("DrillString", fmi)
    if fmi == 2:
        g.slave.setupExperiment(startTime=0.0)
        g.slave.enterInitializationMode()
    else:
        g.slave.enterInitializationMode(startTime=0.0)
    good = snapshot(g)
    b = bytearray(good)
    struct.pack_into("<d", b, VAL + 8 * g.vr["bit_speed"], 3.0)
    assert g.call(g.slave.deserializeFMUState, resum(b)) == ERROR
    assert "bit_speed = 3: before exitInitializationMode an output is its start value 0" in g.last_error()
    st = g.slave.deserializeFMUState(good)   # the untouched state is taken
    g.slave.setFMUState(st)
    g.slave.exitInitializationMode()
    g.set(rotary_speed=5.0, wob=30e3)
    f.set(rotary_speed=5.0, wob=30e3)
    f.step(0.01)
    g.step(0.01)
    assert g.get("bit_speed") == f.get("bit_speed")


# ------------------------------------------------------------------------------ integer outputs

@pytest.mark.parametrize("fmi", (2, 3))
def test_native_integer_outputs_stay_in_their_declared_range(open_fmu, fmi):
    """The integer outputs with a range, bit_mode (min -1, max 1) and stuck_contact_nodes (min 0), stay in it in every
    phase and over a stick-slip run (stuck 0, slipping forward 1; a backward spin -1 with a reversed table)."""
    f = open_fmu("DrillString", fmi)
    ints = [v for v in f.md.modelVariables if v.causality == "output" and v.type in ("Integer", "Int32")]
    assert [v.name for v in ints] == ["bit_mode", "stuck_contact_nodes"]
    assert ints[1].min == "0" and ints[1].max is None
    lo, hi = int(ints[0].min), int(ints[0].max)
    seen, stuck = set(), set()
    if fmi == 3:
        seen.add(f.get("bit_mode"))
        stuck.add(f.get("stuck_contact_nodes"))
    f.init()
    seen.add(f.get("bit_mode"))
    for k in range(1000):
        f.set(rotary_speed=7.33 if k < 400 else -7.33, wob=40e3)
        f.step(0.01)
        seen.add(f.get("bit_mode"))
        stuck.add(f.get("stuck_contact_nodes"))
    f.slave.terminate()
    seen.add(f.get("bit_mode"))
    assert stuck == {0}   # the default vertical well: no contact
    assert seen == {-1, 0, 1} and all(lo <= m <= hi for m in seen)
