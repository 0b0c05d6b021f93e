"""The native FMUs (FMI 2.0 and 3.0) give the Python stepper's trajectories to 1e-12 (relative to each
output's peak over the run), on the Fig. 6 case, a WOB profile that changes while the bit slips, the damping and
friction variants, the lumped model, the top drive and the drilling system (top drive and string in one stepper).

The reference is the pythonfmu slave's own path (``make_stepper`` on the same parameter dict, then
``advance``), i.e. the Python FMU's behaviour without pythonfmu around it."""

from __future__ import annotations

import json
import math
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

from native_helpers import ROOT, SLAVES  # noqa: F401

TOL = 1e-12
STRING_OUT = ("bit_speed", "bit_torque", "surface_torque", "twist", "energy_dissipated")


def python_reference(model, params, options=None):
    """(stepper, advance) of the pythonfmu slave with these parameter values."""
    sys.path[:0] = [str(SLAVES), str(SLAVES / "models" / model)]
    import importlib

    cls = getattr(importlib.import_module(model), model)
    with tempfile.TemporaryDirectory() as td:
        (Path(td) / "build_options.json").write_text(json.dumps(options or {}))
        slave = cls(instance_name="ref", resources=td)
    p = dict(slave.p)
    p.update(params)
    st = slave.make_stepper(p)
    slave.p = p
    advance = lambda n, u: slave.advance(st, n, u)  # noqa: E731
    advance.slave = slave
    return st, advance


def run_pair(f, st, advance, schedule, outputs, h=5e-4):
    """Step the FMU and the stepper through schedule = [(dt, {input: value})], collect outputs (with the node
    speeds where the FMU has node_speed, the virtual sensors where it has them)."""
    a, b = {k: [] for k in outputs}, {k: [] for k in outputs}
    nodes_a, nodes_b, sens_a, sens_b = [], [], [], []
    depths = f.sensor_depths()
    for dt, u in schedule:
        f.set(**u)
        f.step(dt)
        advance(int(round(dt / h)), u)
        for k in outputs:
            a[k].append(f.get(k))
            b[k].append(getattr(st, {"energy_dissipated": "dissipated", "quill_speed": "rotary_speed"}.get(k, k)))
        if "bit_speed" in outputs and f.has_node_speeds():
            nodes_a.append(f.node_speeds())
            nodes_b.append(st.node_speeds)
        if depths:
            sens_a.append(f.sensors())
            sens_b.append([st.sensor(d) for d in depths])
    if nodes_a:
        a["node_speed"], b["node_speed"] = np.array(nodes_a), np.array(nodes_b)
    if sens_a:
        for i, q in enumerate(("sensor_speed", "sensor_torque")):
            a[q], b[q] = np.array(sens_a)[:, :, i], np.array(sens_b)[:, :, i]
    return a, b


def assert_same(a, b, tol=TOL):
    for k in a:
        x, y = np.asarray(a[k], float), np.asarray(b[k], float)
        assert x.shape == y.shape, k
        scale = max(np.abs(y).max(), 1e-300)
        err = np.abs(x - y).max() / scale
        assert err <= tol, f"{k}: max difference {err:.3g} of the peak {scale:.6g}"


def constant(t_end, dt, **u):
    return [(dt, u)] * int(round(t_end / dt))


def wob_while_slipping():
    """5 rad/s; the weight on bit steps up and down every 0.25 s while the bit sticks and slips, with
    communication steps of 5, 10 and 20 ms."""
    sched, t = [], 0.0
    dts = (0.01, 0.005, 0.02)
    k = 0
    while t < 30.0:
        dt = dts[k % 3]
        wob = 30e3 + 15e3 * math.sin(2 * math.pi * 0.8 * t) + (5e3 if int(t / 0.25) % 2 else 0.0)
        sched.append((dt, {"rotary_speed": 5.0, "wob": wob}))
        t += dt
        k += 1
    return sched


STRING_CASES = {
    "fig6_fe": ("DrillString", {}, constant(110.0, 0.01, rotary_speed=7.33, wob=40e3)),
    "wob_profile_slipping": ("DrillString", {}, wob_while_slipping()),
    "lumped_mass": ("DrillString", {"lumped_mass": True}, constant(20.0, 0.01, rotary_speed=7.33, wob=40e3)),
    "rayleigh_given": ("DrillString", {"damping_from_ratio": False, "rayleigh_alpha": 0.05, "rayleigh_beta": 2e-4},
                       constant(20.0, 0.01, rotary_speed=6.0, wob=45e3)),
    "slip_rate_friction": ("DrillString", {"friction_speed": 1, "gamma": 5.0},
                           constant(20.0, 0.01, rotary_speed=7.33, wob=40e3)),
    "fig6_lumped": ("DrillStringLumped", {}, constant(110.0, 0.0125, rotary_speed=7.33, wob=40e3)),
    "lumped_slip_rate": ("DrillStringLumped", {"friction_speed": 1, "gamma": 5.0, "c_hat": 40.0},
                         constant(20.0, 0.01, rotary_speed=6.0, wob=45e3)),
}


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("case", list(STRING_CASES))
def test_native_string_equals_python_stepper(open_fmu, fmi, case):
    model, params, schedule = STRING_CASES[case]
    st, advance = python_reference(model, params)
    f = open_fmu(model, fmi).init(**params)
    a, b = run_pair(f, st, advance, schedule, STRING_OUT + ("bit_mode",))
    assert f.log == []
    assert_same(a, b)
    modes = np.array(a["bit_mode"])
    assert (modes == 0).any() and (modes == 1).any(), "the case must include stick and slip"


TOPDRIVE_CASES = {
    "stiff": ({}, 5.0),
    "soft": ({"soft_mode": True}, 5.0),
    "given_gains_lag": ({"gains_from_mode": False, "kp": 3000.0, "ki": 20000.0, "lag": 0.05}, 8.0),
}


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("case", list(TOPDRIVE_CASES))
def test_native_topdrive_equals_python_stepper(open_fmu, fmi, case):
    params, setpoint = TOPDRIVE_CASES[case]
    st, advance = python_reference("TopDrive", params)
    f = open_fmu("TopDrive", fmi).init(**params)
    sched = [(0.01, {"speed_setpoint": setpoint, "load_torque": 8e3 + 6e3 * math.sin(2 * math.pi * 0.3 * k * 0.01)
                                                                 + (25e3 if 600 <= k < 700 else 0.0)})
             for k in range(2000)]
    a, b = run_pair(f, st, advance, sched, ("rotary_speed", "motor_torque", "setpoint_error"))
    assert f.log == []
    assert_same(a, b)
    # the calculated gains equal the Python FMU's
    gains = advance.slave.vars
    kp, ki = (next(v.getter() for v in gains.values() if v.name == name) for name in ("kp_used", "ki_used"))
    assert f.get("kp_used") == kp and f.get("ki_used") == ki and kp > 0 and ki > 0


@pytest.mark.parametrize("fmi", (2, 3))
def test_native_drilling_system_equals_python_stepper(open_fmu, fmi):
    """The top drive and the string in one stepper (the slave's make_stepper: the Stepper run_monolithic uses), a
    set-point ramp and a WOB that changes while the bit slips, slip-rate friction, communication steps of 5 to 20 ms."""
    params = {"friction_speed": 1, "lag": 0.02}
    st, advance = python_reference("DrillingSystem", params)
    f = open_fmu("DrillingSystem", fmi).init(**params)
    sched = [(dt, {"speed_setpoint": min(1.0, k / 500) * 7.33, "wob": u["wob"] + 10e3})
             for k, (dt, u) in enumerate(wob_while_slipping())]
    a, b = run_pair(f, st, advance, sched, STRING_OUT + ("bit_mode", "quill_speed", "motor_torque", "setpoint_error"))
    assert f.log == []
    assert_same(a, b)
    modes = np.array(a["bit_mode"])
    assert (modes == 0).any() and (modes == 1).any(), "the case must include stick and slip"


def test_native_tridiagonal_form_equals_the_modal_form(open_fmu):
    """The shipped DrillString steps in the modal form (solver_form = auto); solver_form = tridiagonal gives the
    tridiagonal form of the same scheme.  The Fig. 6 run (40 s, through the first stick-slip cycles): the two agree
    to the accuracy docs/native_fmus.md states, 1e-9 of each output's peak (bit speed, torques, twist, energy
    dissipated, the 16 sensors), with the same stick/slip sequence."""
    m = open_fmu("DrillString", 2).init(rotary_speed=7.33, wob=40e3)
    f = open_fmu("DrillString", 2).init(rotary_speed=7.33, wob=40e3, solver_form=1)
    a, b = {k: [] for k in STRING_OUT + ("bit_mode",)}, {k: [] for k in STRING_OUT + ("bit_mode",)}
    sa, sb = [], []
    for _ in range(4000):
        m.step(0.01)
        f.step(0.01)
        for k in a:
            a[k].append(m.get(k))
            b[k].append(f.get(k))
        sa.append(m.sensors())
        sb.append(f.sensors())
    assert m.log == [] and f.log == []
    assert a.pop("bit_mode") == b.pop("bit_mode")
    a["sensors"], b["sensors"] = np.array(sa), np.array(sb)
    assert_same(a, b, tol=1e-9)
    with pytest.raises(AssertionError):   # and they are two forms, not one
        assert_same(a, b)


@pytest.mark.parametrize("elements, form", [(400, 2), (401, 1)])
def test_native_auto_form_switches_above_400_elements(open_fmu, elements, form):
    """solver_form = auto is the modal form up to 400 elements (MODAL_AUTO_MAX_NODES) and the tridiagonal form
    above: bit for bit the run with that form forced; the other form differs."""
    from drillstring.model.parameters import MODAL_AUTO_MAX_NODES

    assert MODAL_AUTO_MAX_NODES == 401
    mesh = {"section[1].elements": elements - 133, "section[2].elements": 133, "rotary_speed": 7.33, "wob": 40e3}
    runs = []
    for code in (0, form, 3 - form):
        f = open_fmu("DrillString", 2).init(solver_form=code, **mesh)
        out = []
        for _ in range(300):
            f.step(0.01)
            out.append((f.get("bit_speed"), f.get("surface_torque")))
        assert f.log == []
        runs.append(out)
    assert runs[0] == runs[1] and runs[0] != runs[2]
