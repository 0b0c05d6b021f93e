"""FMU states of the native FMUs (FMI 2.0 and 3.0): get/set and serialize/deserialize restore the complete
state bit for bit (also into a fresh instance, and across parameter sets), and reset starts over."""

from __future__ import annotations

import numpy as np
import pytest

from native_helpers import MODELS


def drive(f, model, k):
    if model == "TopDrive":
        f.set(speed_setpoint=5.0, load_torque=8e3 + 3e3 * np.sin(0.05 * k))
    elif model == "DrillingSystem":
        f.set(speed_setpoint=6.0, wob=35e3 + 8e3 * np.sin(0.05 * k))
    else:
        f.set(rotary_speed=6.0, wob=35e3 + 8e3 * np.sin(0.05 * k))


def record(f, model, k0, n):
    outs = [v.name for v in f.md.modelVariables if v.causality == "output"]
    rows = []
    for k in range(k0, k0 + n):
        drive(f, model, k)
        f.step(0.01)
        rows.append(np.concatenate([np.atleast_1d(np.asarray(f.get(o), dtype=float)) for o in outs]))
    return np.array(rows)


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("model", MODELS)
def test_native_state_round_trips(open_fmu, fmi, model):
    f = open_fmu(model, fmi).init()
    record(f, model, 0, 150)
    s = f.slave.getFMUState()
    blob = bytes(f.slave.serializeFMUState(s))
    t_saved = f.t
    first = record(f, model, 150, 120)
    # get/set
    f.slave.setFMUState(s)
    f.t = t_saved
    again = record(f, model, 150, 120)
    assert np.array_equal(first, again)
    # reuse of the state object (FMI): overwritten in place
    s2 = f.slave.getFMUState()
    # serialize -> deserialize in a fresh instance that was never initialised
    g = open_fmu(model, fmi, name="fresh")
    st = g.slave.deserializeFMUState(blob)
    g.slave.setFMUState(st)
    g.t = t_saved
    third = record(g, model, 150, 120)
    assert np.array_equal(first, third)
    # the serialized state of both instances is the same, byte for byte
    a, b = f.slave.getFMUState(), g.slave.getFMUState()
    assert bytes(f.slave.serializeFMUState(a)) == bytes(g.slave.serializeFMUState(b))
    for x, y in ((f, s), (f, s2), (f, a), (g, b), (g, st)):
        x.slave.freeFMUState(y)


@pytest.mark.parametrize("fmi", (2, 3))
def test_native_state_with_other_parameters(open_fmu, fmi):
    """A state saved with other parameter values brings them back (the model is rebuilt)."""
    f = open_fmu("DrillString", fmi).init(xi=0.05, lumped_mass=True)
    record(f, "DrillString", 0, 100)
    blob = bytes(f.slave.serializeFMUState(f.slave.getFMUState()))
    t = f.t
    ref = record(f, "DrillString", 100, 60)
    g = open_fmu("DrillString", fmi).init()   # defaults
    record(g, "DrillString", 0, 20)
    g.slave.setFMUState(g.slave.deserializeFMUState(blob))
    g.t = t
    assert g.get("xi") == 0.05 and g.get("lumped_mass") is True or g.get("lumped_mass") == 1
    assert np.array_equal(record(g, "DrillString", 100, 60), ref)


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("model", MODELS)
def test_native_reset_starts_over(open_fmu, fmi, model):
    f = open_fmu(model, fmi).init(h=1e-3)
    ref = record(f, model, 0, 80)
    f.slave.reset()
    if fmi == 2:   # FMI 2.0: values can be read from initialization mode on
        f.slave.setupExperiment(startTime=0.0)
        f.slave.enterInitializationMode()
    assert f.get("h") == 5e-4   # parameters back at their defaults
    if fmi == 2:
        f.set(h=1e-3)
        f.slave.exitInitializationMode()
    else:
        f.init(h=1e-3)
    f.t = 0.0
    assert np.array_equal(record(f, model, 0, 80), ref)
