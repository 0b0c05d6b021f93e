"""The FMUs give the physics core's own numbers (same code: any difference is a wrapper bug), and
DrillStringLumped reproduces the standalone RK45 reference within the core's 1 % figures."""

import numpy as np
import pytest

from drillstring.analysis.protocol import bit_metrics
from drillstring.model.damping import Rayleigh
from drillstring.model.fe import fe_system
from drillstring.model.friction import BitRockFriction
from drillstring.model.geometry import paper_string
from drillstring.model.lumped import LumpedParameters
from drillstring.model.profiles import Ramp
from drillstring.integrate.reference import simulate_lumped_reference
from drillstring.integrate.stepper import Stepper
from drillstring.model.topdrive import TopDriveParams, topdrive_system
from test_fmu_lib import Fmu, built_fmus, run

OMEGA, W = 7.33, 40e3
OUT = ["bit_speed", "bit_torque", "surface_torque", "twist", "energy_dissipated"]


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    return built_fmus(tmp_path_factory)


def ramp_inputs(k, dt=0.01):
    """Rotary speed ramp 0 -> 7.33 rad/s over 2 s, wob 0 -> 40 kN over 1 s: inputs change every step."""
    t = (k + 1) * dt
    return {"rotary_speed": OMEGA * min(t / 2.0, 1.0), "wob": W * min(t, 1.0)}


def core_rows(stepper, n, dt_steps, depths=None):
    """Bit/surface outputs and the node speeds (or, with ``depths``, the sensors' speeds and torques)."""
    rows, speeds = [], []
    for k in range(n):
        u = ramp_inputs(k)
        stepper.advance(dt_steps, u["rotary_speed"], u["wob"])
        rows.append([stepper.bit_speed, stepper.bit_torque, stepper.surface_torque, stepper.twist,
                     stepper.energy["dissipated"]])
        if depths is None:
            speeds.append(stepper.node_speeds)
        else:
            sensors = [stepper.sensor(d) for d in depths]
            speeds.append([s[0] for s in sensors] + [s[1] for s in sensors])
    return np.array(rows), np.array(speeds)


def assert_same(a, b):
    scale = np.maximum(np.abs(b).max(axis=0), 1e-300)
    assert np.all(np.abs(a - b) <= 1e-12 * scale), np.abs(a - b).max(axis=0) / scale


def test_drillstring_fmu_equals_core_run(fmus):
    n, dt = 600, 0.01  # 6 s: stick, break-away and slip
    f = Fmu(fmus["DrillString"])
    assert f.initialize(xi=0.05) == 0
    sensors = [f"sensor[{k}].{q}" for q in ("speed", "torque") for k in range(1, 17)]
    depths = [f.get(f"sensor[{k}].depth") for k in range(1, 17)]
    got = run(f, ramp_inputs, OUT + sensors, dt, n)
    modes = f.get("bit_mode")
    f.free()
    # like with like: the FMU steps in the modal form (solver_form = auto), so does this core run
    st = Stepper(fe_system(paper_string(), Rayleigh.from_ratio(0.05)), BitRockFriction(), modal=True)
    want, speeds = core_rows(st, n, 20, depths)
    assert_same(got[:, :5], want)
    assert_same(got[:, 5:], speeds)
    assert modes == st.bit_mode
    assert np.ptp(want[:, 0]) > 1.0  # the run does move the bit


def test_lumped_fmu_equals_core_run(fmus):
    n, dt = 600, 0.01
    f = Fmu(fmus["DrillStringLumped"])
    assert f.initialize(c_hat=0.05) == 0
    got = run(f, ramp_inputs, OUT + [f"node_speed[{i}]" for i in range(1, 6)], dt, n)
    f.free()
    st = Stepper(LumpedParameters.from_geometry(paper_string(), c_hat=0.05).system(), BitRockFriction())
    want, speeds = core_rows(st, n, 20)
    assert_same(got[:, :5], want)
    assert_same(got[:, 5:], speeds)


def test_topdrive_fmu_equals_core_run(fmus):
    n, dt = 400, 0.005
    f = Fmu(fmus["TopDrive"])
    assert f.initialize(soft_mode=True, torque_limit=30e3) == 0
    load = lambda k: 5e3 * np.sin(0.05 * k)  # noqa: E731
    got = run(f, lambda k: {"speed_setpoint": 6.0, "load_torque": load(k)},
              ["rotary_speed", "motor_torque", "setpoint_error"], dt, n)
    f.free()
    p = TopDriveParams(mode="soft", torque_limit=30e3)
    st = Stepper(topdrive_system(p), None, topdrive=p)
    want = []
    for k in range(n):
        st.advance(10, speed_setpoint=6.0, load_torque=load(k))
        want.append([st.rotary_speed, st.motor_torque, st.setpoint_error])
    assert_same(got, np.array(want))


@pytest.mark.parametrize("solver_form, modal", [(0, True), (1, False)])
def test_variable_communication_steps_equal_core_run(fmus, solver_form, modal):
    """Each solver_form equals the core in that form (auto: modal; tridiagonal)."""
    f = Fmu(fmus["DrillString"])
    assert f.initialize(solver_form=solver_form) == 0
    st = Stepper(fe_system(paper_string(), Rayleigh.from_ratio(0.03)), BitRockFriction(), modal=modal)
    steps = [0.0005, 0.01, 0.0025, 0.1, 0.001, 0.05] * 20
    for k, dt in enumerate(steps):
        u = {"rotary_speed": 5.0, "wob": 30e3 + 100 * k}
        assert f.set(**u) == 0 and f.step(dt) == 0
        st.advance(round(dt / 5e-4), u["rotary_speed"], u["wob"])
        assert f.get("bit_speed") == pytest.approx(st.bit_speed, rel=1e-12, abs=1e-300)
    assert f.get("surface_torque") == pytest.approx(st.surface_torque, rel=1e-12)
    f.free()


def test_lumped_fmu_matches_the_rk45_reference(fmus):
    """The paper's Fig. 6 lumped case (7.33 rad/s applied at once, 40 kN): the FMU's bit-speed peak,
    stick-slip period and stuck fraction agree with scipy RK45 + Karnopp within 1 %."""
    dt, n = 0.0125, 8800  # 80 Hz samples, 110 s
    f = Fmu(fmus["DrillStringLumped"])
    assert f.initialize() == 0
    rows = np.zeros((n + 1, 2))
    assert f.set(rotary_speed=OMEGA, wob=W) == 0
    vb, vm = f.vr("bit_speed"), f.vr("bit_mode")
    for k in range(n):
        assert f.step(dt) == 0
        rows[k + 1] = f.slave.getReal([vb])[0], f.slave.getInteger([vm])[0]
    f.free()
    t = np.arange(n + 1) * dt
    a = bit_metrics(t, rows[:, 0], rows[:, 1].astype(int))
    ref = simulate_lumped_reference(LumpedParameters.from_geometry(paper_string()), BitRockFriction(),
                                    Ramp(OMEGA, 0.0), W, 110.0)
    b = bit_metrics(ref.time, ref.data["bit_speed"], ref.data["bit_mode"])
    assert a["stick_slip"] and b["stick_slip"]
    for key in ("bit_speed_peak", "stick_slip_period", "stuck_fraction"):
        assert a[key] == pytest.approx(b[key], rel=0.01), key


def test_mixed_gets_inputs_and_status_agree_with_single_reads(fmus):
    """Gets that mix outputs the loader serves from the shared buffer with ones it forwards
    (energy_dissipated, parameters, inputs) return the same values as single reads."""
    f = Fmu(fmus["DrillString"])
    assert f.initialize() == 0
    assert f.set(rotary_speed=4.0, wob=35e3) == 0
    for _ in range(150):
        assert f.step(0.01) == 0
    names = ["bit_speed", "energy_dissipated", "sensor[16].speed", "xi", "wob", "twist", "rotary_speed"]
    together = f.get_many(names)
    single = [f.get(n) for n in names]
    assert list(together) == single
    assert single[2] == single[0]                      # the last sensor sits at the bit
    assert single[4] == 35e3 and single[6] == 4.0 and single[3] == 0.03
    assert single[1] > 0
    assert f.slave.getRealStatus(2) == pytest.approx(1.5)  # fmi2LastSuccessfulTime
    f.free()
