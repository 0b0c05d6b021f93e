"""Regression tests of issue 11 (the fuzzing campaign's findings 1-16): every bad call or value gives
fmi2Error (never fmi2Fatal, never a crash) with a message naming the variable and the value, a refused
call leaves the instance as it was, and accepted calls never yield non-finite outputs."""

import ctypes
import gc
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from drillstring import core as K
from test_fmu_lib import ERROR, FATAL, OK, Fmu, built_fmus

# the plumbing modules import each other by top-level names (the build renames them per FMU)
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fmu_src" / "drillstring" / "fmi"))
import plumbing_state  # noqa: E402  (the state codec: pure, no core import)
from plumbing_grid import MAX_STEPS  # noqa: E402

H = 5e-4
TAIL = K.N_SCALARS + K.N_CONTACT   # the scalars at the end of a DrillString core state (it always carries its well)
OMS_STEP = 0.0009999999863197218  # OMSimulator's last step of a 30 s run at 1 ms
MODELS = ("DrillString", "DrillStringLumped", "TopDrive")
INPUTS = {"DrillString": dict(rotary_speed=5.0, wob=40e3), "DrillStringLumped": dict(rotary_speed=5.0, wob=40e3),
          "TopDrive": dict(speed_setpoint=5.0, load_torque=10e3)}
OUT = {"DrillString": "bit_speed", "DrillStringLumped": "bit_speed", "TopDrive": "rotary_speed"}


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    return built_fmus(tmp_path_factory)


def started(path, model, steps=20, **params):
    f = Fmu(path)
    assert f.initialize(**params) == OK
    assert f.set(**INPUTS[model]) == OK
    for _ in range(steps):
        assert f.step(0.01) == OK, f.errors()
    return f


def new_errors(f, k):
    return [m for s, _, m in f.logs[k:] if s >= ERROR]


def assert_named(messages, *texts):
    assert messages, "no message logged"
    joined = " | ".join(messages)
    for t in texts:
        assert t in joined, joined
    assert "np.float64" not in joined and "internal error" not in joined, joined


def serialized(f):
    st = f.slave.getFMUstate()
    blob = f.slave.serializeFMUstate(st)
    f.slave.freeFMUstate(st)
    return blob


def restore_blob(f, blob):
    """deSerialize + setFMUstate; the worst status."""
    k = len(f.logs)
    s = f.status(f.slave.deSerializeFMUstate, blob)
    if s != OK:
        return s, new_errors(f, k)
    state = f.slave.deSerializeFMUstate(blob)
    s = f.status(f.slave.setFMUstate, state)
    f.slave.freeFMUstate(state)
    return s, new_errors(f, k)


def assert_unchanged(f, model, reference_blob):
    """The instance continues exactly as from reference_blob (a state taken before the refused call)."""
    other = Fmu(f.path, "control")
    assert other.initialize() == OK
    assert restore_blob(other, reference_blob)[0] == OK
    for g in (f, other):
        assert g.set(**INPUTS[model]) == OK
    for _ in range(3):
        assert f.status(f.slave.doStep, f.time, 0.01) == OK, f.errors()
        assert other.status(other.slave.doStep, f.time, 0.01) == OK
        f.time += 0.01
        assert f.get(OUT[model]) == other.get(OUT[model])
    other.free()


def crafted(blob, edit):
    state = plumbing_state.from_bytes(blob)
    assert "error" not in state
    edit(state)
    return plumbing_state.to_bytes(state)


# ---- 1, 13: instantiate ----------------------------------------------------------------------------

@pytest.mark.parametrize("case", ["missing resources", "wrong guid", "model exchange"])
def test_instantiate_refusals_return_null_with_a_reason(fmus, case):
    f = Fmu(fmus["TopDrive"])
    uri = (Path(f.dir) / "resources").as_uri().encode()
    guid, kind = f.md.guid.encode(), 1
    if case == "missing resources":
        uri = b"file:///nonexistent/x"
    elif case == "wrong guid":
        guid = b"{00000000-0000-0000-0000-000000000000}"
    else:
        kind = 0
    k = len(f.logs)
    c = f.slave.fmi2Instantiate(b"second", kind, guid, uri, ctypes.byref(f._cb), 0, 0)
    assert not c
    text = {"missing resources": "fmuResourceLocation = '/nonexistent/x'", "wrong guid": "fmuGUID = '{0000",
            "model exchange": "fmuType = 0 (fmi2ModelExchange)"}[case]
    assert_named(new_errors(f, k), text)
    f.free()


# ---- 2: log text is data ---------------------------------------------------------------------------

def test_printf_conversions_in_a_message_reach_the_host_as_data(fmus):
    f = started(fmus["TopDrive"], "TopDrive")
    blob = crafted(serialized(f), lambda s: s["u"].update({"%s%s%n": 1.0}))
    s, errors = restore_blob(f, blob)
    assert s == ERROR
    # FMI loggers take a printf format: every '%' arrives doubled, so a formatting host prints the text
    assert any("%%s%%s%%n" in m for m in errors), errors
    f.free()


# ---- 3, 10: bad states are errors and atomic ------------------------------------------------------

BAD_STATES = {
    "flipped key": lambda s: s["u"].update({"rOtary_speed": s["u"].pop("rotary_speed")}),
    "unknown input": lambda s: s["u"].update({"nope": 1.0}),
    "u list": lambda s: s.update(u=[]),
    "p null": lambda s: s.update(p=None),
    "nan body": lambda s: s["core"].__setitem__(slice(None), np.nan),
    "missing parameter": lambda s: s["p"].pop("h"),
    "h negative": lambda s: s["p"].update(h=-1.0),
    "mode nan": lambda s: s["core"].__setitem__(K.I_MODE - TAIL, np.nan),
}


@pytest.mark.parametrize("case", BAD_STATES)
def test_bad_state_is_an_error_and_leaves_the_instance_as_it_was(fmus, case):
    f = started(fmus["DrillString"], "DrillString")
    before = serialized(f)
    s, errors = restore_blob(f, crafted(before, BAD_STATES[case]))
    assert s == ERROR
    assert_named(errors, "FMU state rejected")
    gc.collect()
    assert_unchanged(f, "DrillString", before)
    f.free()


def _scalars(state, **values):
    """Set core scalars by their index name (K.I_<NAME>)."""
    for name, v in values.items():
        state["core"][getattr(K, f"I_{name.upper()}") - TAIL] = v


def _angles(state, top, bit):
    nf = (state["core"].size - TAIL) // 2
    state["core"][0], state["core"][nf - 1] = top, bit


# issue 16, item 3: states with a valid checksum and bad contents (edit, the text the refusal names)
CRAFTED_STATES = {
    "angles +-1.7e308": (lambda s: _angles(s, 1.7e308, -1.7e308), "core[0] = 1.7e+308"),
    "angle just beyond the bound": (lambda s: _angles(s, 0.0, -2e154), "= -2e+154: beyond"),
    "energies 1.7e308": (lambda s: _scalars(s, ddamp=1.7e308, dfric=1.7e308), "= 1.7e+308: beyond"),
    "bit mode 7": (lambda s: _scalars(s, mode=7.0), "bit_mode = 7.0"),
    "step count 2.5": (lambda s: _scalars(s, n=2.5), "step_count = 2.5"),
    "t0 1e300": (lambda s: s.update(t0=1e300), "startTime = 1e+300 s"),
    "t0 beyond the spacing limit of h": (lambda s: s.update(t0=2e12), "startTime = 2000000000000.0 s"),
    "another mesh than its core's": (lambda s: s["p"].update({"section[1].elements": 5}), "core state"),
    "element count as a float": (lambda s: s["p"].update({"section[1].elements": 64.0}), "section[1].elements = 64.0"),
    "a constant the build has not": (lambda s: s["constants"].update(pipe_elements=64), "a state of another build"),
    "core of another length": (lambda s: s.update(core=s["core"][:-10]), "core state"),
    "another model": (lambda s: s.update(model="TopDrive"), "a state of another model"),
    "stop time before t0": (lambda s: s.update(t_stop=-1.0), "t_stop = -1.0"),
    "host_next null": (lambda s: s.update(host_next=None), "host_next = None"),
    "phase unknown": (lambda s: s.update(phase="running"), "phase = 'running': must be one of"),
    "phase instantiated with a core state": (lambda s: s.update(phase="instantiated"),
                                             "a state in phase 'instantiated' carries no core state"),
    "phase terminated without a core state": (lambda s: s.update(phase="terminated", core=None),
                                              "a state in phase 'terminated' must carry a core state"),
}


@pytest.mark.parametrize("case", CRAFTED_STATES)
def test_crafted_state_contents_are_refused_by_name(fmus, case):
    edit, text = CRAFTED_STATES[case]
    f = started(fmus["DrillString"], "DrillString")
    before = serialized(f)
    outputs = f.get_many(["bit_speed", "twist", "energy_dissipated"]).tolist()
    s, errors = restore_blob(f, crafted(before, edit))
    assert s == ERROR
    assert_named(errors, "FMU state rejected (the instance is unchanged)", text)
    assert f.get_many(["bit_speed", "twist", "energy_dissipated"]).tolist() == outputs
    assert f.get("section[1].elements", "bit_mode") == [64, f.get("bit_mode")]
    assert_unchanged(f, "DrillString", before)
    f.free()


def test_a_state_of_another_model_is_refused(fmus):
    donor = started(fmus["TopDrive"], "TopDrive")
    blob = serialized(donor)
    donor.free()
    f = started(fmus["DrillStringLumped"], "DrillStringLumped")
    before = serialized(f)
    s, errors = restore_blob(f, blob)
    assert s == ERROR
    assert_named(errors, "model = 'TopDrive': a state of another model, not of DrillStringLumped")
    assert_unchanged(f, "DrillStringLumped", before)
    f.free()


@pytest.mark.parametrize("how", ["bit flip", "truncated", "garbage"])
def test_corrupted_bytes_are_refused(fmus, how):
    f = started(fmus["DrillStringLumped"], "DrillStringLumped")
    before = serialized(f)
    b = bytearray(before)
    if how == "bit flip":
        b[40] ^= 0x20
    elif how == "truncated":
        b = b[:-9]
    else:
        b = bytearray(b"\x07" * len(b))
    s, errors = restore_blob(f, bytes(b))
    assert s == ERROR and errors
    assert_unchanged(f, "DrillStringLumped", before)
    f.free()


def test_null_and_wrong_type_calls_are_errors(fmus):
    f = started(fmus["DrillString"], "DrillString")
    s = f.slave
    c, real = s.component, f.vr("bit_speed")
    n = ctypes.c_size_t()
    b = (ctypes.c_int * 1)()
    strings = (ctypes.c_char_p * 1)(b"x")
    vr = (ctypes.c_uint * 1)(real)
    calls = {
        "setFMUstate(NULL)": lambda: s.fmi2SetFMUstate(c, None),
        "SerializedFMUstateSize(NULL)": lambda: s.fmi2SerializedFMUstateSize(c, None, ctypes.byref(n)),
        "getBoolean(Real)": lambda: s.fmi2GetBoolean(c, vr, 1, b),
        "getBoolean(99999)": lambda: s.fmi2GetBoolean(c, (ctypes.c_uint * 1)(99999), 1, b),
        "getString(Real)": lambda: s.fmi2GetString(c, vr, 1, strings),
        "setString(Real)": lambda: s.fmi2SetString(c, vr, 1, strings),
        "freed state": lambda: s.fmi2SetFMUstate(c, ctypes.c_void_p(12345)),
    }
    before = serialized(f)
    for name, call in calls.items():
        k = len(f.logs)
        assert f.status(call) == ERROR, name
        assert new_errors(f, k), name
    assert_unchanged(f, "DrillString", before)
    f.free()


# ---- 4, 5, 6, 7, 15: doStep ------------------------------------------------------------------------

@pytest.mark.parametrize("t,h,text", [
    (math.nan, 0.01, "currentCommunicationPoint = nan"),
    (math.inf, 0.01, "currentCommunicationPoint = inf"),
    (-math.inf, 0.01, "currentCommunicationPoint = -inf"),
    (None, math.nan, "communication step size = nan s"),
    (None, math.inf, "communication step size = inf s"),
    (None, -math.inf, "communication step size = -inf s"),
    (None, 1e300, "communication step size = 1e+300 s"),
    (None, 1e6, f"maximum of {MAX_STEPS}"),
])
@pytest.mark.parametrize("model", MODELS)
def test_bad_step_is_refused_with_the_values(fmus, model, t, h, text):
    f = started(fmus[model], model, steps=3)
    before = serialized(f)
    k = len(f.logs)
    assert f.status(f.slave.doStep, f.time if t is None else t, h) == ERROR
    assert_named(new_errors(f, k), text, "h = 0.0005" if t is None else "")
    assert_unchanged(f, model, before)
    f.free()


def test_start_time_is_the_first_communication_point(fmus):
    f = Fmu(fmus["TopDrive"])
    assert f.status(f.slave.setupExperiment, None, 5.0) == OK
    f.slave.enterInitializationMode()
    f.slave.exitInitializationMode()
    k = len(f.logs)
    assert f.status(f.slave.doStep, 0.0, 0.01) == ERROR
    assert_named(new_errors(f, k), "currentCommunicationPoint = 0.0 s", "FMU time 5.0 s")
    assert f.status(f.slave.doStep, 5.0, 0.01) == OK
    assert f.slave.getRealStatus(2) == 5.0 + 20 * H  # fmi2LastSuccessfulTime = t0 + n h
    f.free()


def test_do_step_after_terminate_is_refused(fmus):
    f = started(fmus["DrillString"], "DrillString", steps=2)
    f.slave.terminate()
    k = len(f.logs)
    assert f.status(f.slave.doStep, f.time, 0.01) == ERROR
    assert_named(new_errors(f, k), "after fmi2Terminate")
    f.slave.freeInstance()


@pytest.mark.parametrize("model", ["DrillString", "TopDrive"])
def test_noisy_host_steps_are_snapped_to_the_grid(fmus, model):
    """A fixed-step host accumulating time at 1 ms for 30 s (OMSimulator): all accepted, time = n h."""
    f = Fmu(fmus[model])
    assert f.initialize() == OK and f.set(**INPUTS[model]) == OK
    t, n, noise = 0.0, 30000, 0.0
    for i in range(n):
        h = OMS_STEP if i == n - 1 else 0.001
        noise = max(noise, abs(t - i * 0.001))
        assert f.status(f.slave.doStep, t, h) == OK, (i, t, f.errors()[-1:])
        t += h
    assert noise > 0.0                              # the host's points carry rounding noise
    assert f.slave.getRealStatus(2) == 2 * n * H  # exactly t0 + n h, not the host's noisy sum
    for bad in (0.001 * (1 + 1e-5), 0.001 + 0.5 * H):  # beyond the tolerance: refused
        assert f.status(f.slave.doStep, t, bad) == ERROR
    f.free()


# ---- 8, 9: ranges ----------------------------------------------------------------------------------

def test_every_input_has_a_range_and_values_outside_are_refused(fmus):
    for model in MODELS:
        f = started(fmus[model], model, steps=2)
        for name in INPUTS[model]:
            v = f.vars[name]
            assert v.min is not None and v.max is not None, (model, name)
            before = serialized(f)
            assert f.set(**{name: 1e154}) == OK   # finite: taken, the step refuses it
            k = len(f.logs)
            assert f.step(0.01) == ERROR
            assert_named(new_errors(f, k), f"{name} = 1e+154")
            assert_unchanged(f, model, before)
            assert f.set(**INPUTS[model]) == OK
        f.free()


@pytest.mark.parametrize("model", MODELS)
def test_inputs_at_their_bounds_give_finite_outputs(fmus, model):
    f = Fmu(fmus[model])
    assert f.initialize() == OK
    names = [v.name for v in f.md.modelVariables if v.causality == "output" and v.type == "Real"]
    accepted = 0
    for k in range(40):
        values = {n: float(f.vars[n].max if k % 2 else f.vars[n].min) for n in INPUTS[model]}
        assert f.set(**values) == OK
        n_logs = len(f.logs)
        s = f.step(0.05)
        if s == ERROR:  # a named refusal (e.g. the step condition of the friction law at the largest wob)
            assert_named(new_errors(f, n_logs), " = ")
            continue
        assert s == OK
        accepted += 1
        assert np.all(np.isfinite(f.get_many(names)))
    assert accepted >= 20
    f.free()


@pytest.mark.parametrize("model,params,text", [
    ("DrillString", dict(h=1e300), "h = 1e+300"),
    ("DrillStringLumped", dict(h=1e300), "h = 1e+300"),
    ("DrillString", dict(h=5e-324), "h = 5e-324"),
    ("DrillString", {"section[2].outer_diameter": 1e300}, "section[2].outer_diameter = 1e+300"),
    ("DrillString", {"section[2].length": 5e-324}, "section[2].length = 5e-324"),
    ("TopDrive", dict(inertia=5e-324), "inertia = 5e-324"),
    ("TopDrive", dict(lag=1.7e308), "lag = 1.7e+308"),
    ("TopDrive", dict(h=5e-324), "h = 5e-324"),
    ("TopDrive", dict(gear_ratio=1e300), "gear_ratio = 1e+300"),
])
def test_hostile_parameters_are_refused_by_name(fmus, model, params, text):
    f = Fmu(fmus[model])
    assert f.initialize(**params) == ERROR
    assert_named(f.errors(), text)
    assert f.step(0.01) == ERROR
    f.free()


# ---- 11, 12: serialization buffer, lastSuccessfulTime ---------------------------------------------

def test_serialize_into_a_larger_buffer(fmus):
    f = started(fmus["DrillString"], "DrillString")
    s, c = f.slave, f.slave.component
    st = s.getFMUstate()
    n = ctypes.c_size_t()
    s.fmi2SerializedFMUstateSize(c, st, ctypes.byref(n))
    buf = ctypes.create_string_buffer(b"\xff" * (n.value + 100), n.value + 100)
    assert f.status(s.fmi2SerializeFMUstate, c, st, buf, n.value + 100) == OK
    assert buf.raw[n.value:] == bytes(100)           # zero-filled beyond the state
    assert restore_blob(f, buf.raw)[0] == OK         # the padded blob restores
    small = ctypes.create_string_buffer(n.value - 1)
    assert f.status(s.fmi2SerializeFMUstate, c, st, small, n.value - 1) == ERROR
    s.freeFMUstate(st)
    f.free()


def test_last_successful_time_after_set_state_and_reset(fmus):
    f = started(fmus["TopDrive"], "TopDrive", steps=10)
    st = f.slave.getFMUstate()
    assert f.slave.getRealStatus(2) == 200 * H
    for _ in range(5):
        f.step(0.01)
    assert f.slave.getRealStatus(2) == 300 * H
    f.slave.setFMUstate(st)
    assert f.slave.getRealStatus(2) == 200 * H
    f.slave.freeFMUstate(st)
    f.slave.reset()
    assert f.slave.getRealStatus(2) == 0.0
    f.free()


# ---- 14: memory ------------------------------------------------------------------------------------

def rss():
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * 4096


def test_get_fmu_state_reuse_does_not_leak(fmus):
    f = started(fmus["DrillString"], "DrillString", steps=2)
    s = f.slave
    st = ctypes.c_void_p()
    for _ in range(3000):
        s.fmi2GetFMUstate(s.component, ctypes.byref(st))
    r0 = rss()
    for _ in range(5000):
        s.fmi2GetFMUstate(s.component, ctypes.byref(st))
    assert (rss() - r0) / 5000 <= 1024
    s.freeFMUstate(st)
    f.free()


def test_instantiate_free_cycles_are_flat(fmus):
    """fmi2Instantiate ... fmi2FreeInstance cycles keep the host's memory flat (<= 1 kB per cycle after
    warm-up).  One host object (library loaded once, fmpy's slave object and callbacks kept), as a
    simulation tool does, so that the figure is the FMU's own growth and not fmpy's or ctypes'.  (pythonfmu
    0.7's binary re-runs the entry module's file at every instantiate: see fmi_plumbing.entry_module.)"""
    f = Fmu(fmus["TopDrive"])
    f.slave.fmi2FreeInstance(f.slave.component)

    def cycle():
        f.slave.instantiate(callbacks=f._cb, loggingOn=False)
        assert f.initialize() == OK, f.errors()
        f.slave.terminate()
        f.slave.fmi2FreeInstance(f.slave.component)

    for _ in range(300):
        cycle()
    r0 = rss()
    for _ in range(300):
        cycle()
    per_cycle = (rss() - r0) / 300
    f.slave.freeLibrary()
    assert per_cycle <= 1024, f"{per_cycle:.0f} B per cycle"


def test_fatal_never_reported(fmus):
    """No call of the tests above needs fmi2Fatal: a fresh instance sees none after hostile calls."""
    f = started(fmus["DrillString"], "DrillString", steps=1)
    for t, h in ((math.nan, math.nan), (0.0, -1.0), (1e308, 1e308)):
        f.status(f.slave.doStep, t, h)
    assert FATAL not in [s for s, _, _ in f.logs]
    f.free()
