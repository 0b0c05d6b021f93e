"""The top drive's controllers (stiff, soft_speed, soft_torque, z_torque; docs/topdrive.md): presets, the former
tunings bit for bit, refusals, the reflection coefficient analytic against simulated, and the TopDrive FMUs
(native FMI 2.0 / 3.0 and pythonfmu) with z_torque against the core."""

from __future__ import annotations

import ctypes
import json
import math
import sys
import zipfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from drillstring import core
from drillstring.cosim.master import run_coupled, run_monolithic
from drillstring.errors import ParameterError
from drillstring.integrate.stepper import Stepper
from drillstring.model.damping import Rayleigh
from drillstring.model.fe import fe_system
from drillstring.model.friction import BitRockFriction
from drillstring.model.geometry import paper_string
from drillstring.model.parameters import slot_name
from drillstring.model.profiles import Ramp, constant
from drillstring.studies.reflection import measured_reflection, pipe
from drillstring.model.topdrive import CONTROLLERS, TopDriveParams, topdrive_system

sys.path.insert(0, str(Path(__file__).resolve().parent / "native"))
from native_helpers import Native  # noqa: E402
from test_fmu_lib import OK, Fmu, built_fmus  # noqa: E402
from shared_build import native_fmu  # noqa: E402

PIPE = pipe()                                  # 2000 m of the paper's drill pipe, 2 m elements
ZETA = PIPE.impedance
F_C = 0.19188                                  # the paper string's first mode [Hz]
BAND = np.geomspace(0.05, 2.0, 12)            # [Hz]


def td(**kw):
    return TopDriveParams(pipe_impedance=ZETA, **kw)


# ---------------------------------------------------------------------------------------------- presets
def test_presets_are_the_documented_tunings():
    J, ws = 2900.0, 2 * math.pi * 0.178
    g = {c: td(controller=c).gains() for c in CONTROLLERS}
    assert (g["stiff"]["kp"], g["stiff"]["ki"]) == (J * 20.0, J * 20.0 * 20.0 / 5.0)
    assert g["soft_speed"]["kp"] == ZETA and g["soft_speed"]["ki"] == pytest.approx(ws ** 2 * J, rel=1e-15)
    assert g["soft_torque"]["kp"] == 4 * ZETA and g["soft_torque"]["ki"] == g["soft_speed"]["ki"]
    assert (g["z_torque"]["kp"], g["z_torque"]["ki"]) == (100 * ZETA, 5 * J)
    assert g["z_torque"]["torque_feedback"] == 1 / ZETA
    assert [g[c]["torque_feedback"] for c in ("stiff", "soft_speed", "soft_torque")] == [0.0] * 3
    # given values override the controller's
    given = td(controller="z_torque", kp=1.0, torque_feedback=2e-3).gains()
    assert (given["kp"], given["ki"], given["torque_feedback"]) == (1.0, 5 * J, 2e-3)


def _run(params, n=4000, wob=30e3):
    """Fig. 6 string (32 + 16 elements) under the top drive: (bit speed, rotary speed, motor torque) per step."""
    g = paper_string(32, 16)
    st = Stepper(fe_system(g, Rayleigh.from_ratio(0.03)), BitRockFriction(), h=5e-4, topdrive=params)
    out = np.empty((n, 3))
    for k in range(n):
        st.advance(1, speed_setpoint=min(k * 5e-4, 1.0) * 7.33, wob=wob)
        out[k] = st.bit_speed, st.rotary_speed, st.motor_torque
    return out


def test_former_modes_are_stiff_and_soft_speed_bit_for_bit():
    assert np.array_equal(_run(td(mode="soft")), _run(td(controller="soft_speed")))
    stiff = _run(td())
    assert np.array_equal(stiff, _run(td(controller="stiff", encoder_lag=0.0, torque_feedback=0.0)))
    # z_torque without its feedback is the PI with its gains, exactly
    g = td(controller="z_torque").gains()
    assert np.array_equal(_run(td(controller="z_torque", torque_feedback=0.0)),
                          _run(td(kp=g["kp"], ki=g["ki"])))
    assert not np.array_equal(stiff, _run(td(encoder_lag=1e-3)))   # the encoder filter acts


# ---------------------------------------------------------------------------------------------- refusals
@pytest.mark.parametrize("kw, name", [
    ({"controller": "zz_torque"}, "controller"), ({"kp": -1.0}, "kp"), ({"ki": -1.0}, "ki"),
    ({"torque_feedback": -1e-3}, "torque_feedback"), ({"encoder_lag": -0.01}, "encoder_lag"),
    ({"highpass_time": 0.0}, "highpass_time"), ({"lowpass_time": -1e-3}, "lowpass_time"), ({"lag": -1.0}, "lag")])
def test_bad_parameters_are_refused_by_name(kw, name):
    with pytest.raises(ParameterError) as e:
        td(**kw)
    assert e.value.args and name in str(e.value) and "\n" not in str(e.value)


def _core_check(**fields):
    s = td(controller="z_torque").core_struct()
    for k, v in fields.items():
        setattr(s, k, v)
    err = core.ds_error()
    rc = core.lib.ds_topdrive_check(ctypes.byref(s), ctypes.byref(err))
    return rc, err.variable.decode(), err.value


def test_the_core_refuses_a_filter_time_constant_only_where_the_filter_is_on():
    assert _core_check(highpass_time=0.0) == (1, "highpass_time", 0.0)
    assert _core_check(lowpass_time=-1.0) == (1, "lowpass_time", -1.0)
    assert _core_check(soft=7) == (1, "controller", 7.0)
    assert _core_check(torque_feedback=-1.0, torque_feedback_given=1) == (1, "torque_feedback", -1.0)
    assert _core_check(soft=0, highpass_time=0.0)[0] == 0          # no torque feedback: the band-pass is off
    assert _core_check(torque_feedback=0.0, torque_feedback_given=1, lowpass_time=0.0)[0] == 0


SCENARIO = {"model": "fe", "drive": "topdrive", "t_end": 1.0, "rotary_speed": {"value": 7.33},
            "wob": {"value": 40e3}, "analysis": {k: [0.1, 1.0] for k in ("statistics_window", "p2p_window",
                                                                         "steady_window")}}


@pytest.mark.parametrize("topdrive, key", [({"controller": "z-torque"}, "topdrive.controller"),
                                           ({"kp": -2.0}, "topdrive.kp"),
                                           ({"torque_feedback": -1.0}, "topdrive.torque_feedback"),
                                           ({"encoder_lag": -1.0}, "topdrive.encoder_lag"),
                                           ({"highpass_time": 0.0}, "topdrive.highpass_time")])
def test_scenario_refuses_bad_controller_settings_in_one_line(topdrive, key):
    from drillstring.studies.scenario import ScenarioError, scenario_from_dict

    with pytest.raises(ScenarioError) as e:
        scenario_from_dict(dict(SCENARIO, topdrive=topdrive), path="z.toml")
    assert str(e.value).startswith(f"z.toml: {key} = ") and "\n" not in str(e.value)


def test_scenario_takes_the_controller():
    from drillstring.studies.scenario import scenario_from_dict

    for name in CONTROLLERS:
        case = scenario_from_dict(dict(SCENARIO, topdrive={"controller": name}), path="z.toml").cases[0]
        assert case.topdrive.controller_in_use == name
        assert case.fmu_parameters("TopDrive")["controller"] == CONTROLLERS.index(name)


# ---------------------------------------------------------------------------------------------- reflection
def test_reflection_numbers_of_the_issue():
    soft = td(controller="soft_torque", lag=0.0, stick_slip_frequency=F_C)
    assert soft.reflection(F_C)[0] == pytest.approx(0.6, abs=1e-12)
    matched = replace(soft, kp=ZETA)
    assert matched.reflection(F_C)[0] < 1e-12
    assert soft.impedance(2 * math.pi * F_C)[0] == pytest.approx(4 * ZETA, rel=1e-12)


CASES = {c: td(controller=c, stick_slip_frequency=F_C) for c in CONTROLLERS}
CASES["soft_torque_no_lag"] = td(controller="soft_torque", lag=0.0, stick_slip_frequency=F_C)
CASES["matched"] = td(controller="soft_torque", lag=0.0, stick_slip_frequency=F_C, kp=ZETA)


@pytest.mark.parametrize("case", list(CASES))
def test_measured_reflection_agrees_with_the_impedance(case):
    """A pulse up 2000 m of pipe to the top drive: |R_sim - R| <= 2 % of R (1e-3 absolute where R < 0.05)."""
    params = CASES[case]
    f = np.append(BAND, F_C)
    analytic, measured = params.reflection(f), measured_reflection(params, f, PIPE)
    assert np.all(np.abs(measured - analytic) <= np.maximum(0.02 * analytic, 1e-3)), (analytic, measured)
    if case == "soft_torque_no_lag":
        assert measured[-1] == pytest.approx(0.6, rel=0.02)


# ---------------------------------------------------------------------------------------------- FMUs
Z_PARAMS = {"controller": 3, "encoder_lag": 0.004, "lag": 0.01}


def _load(k):
    return 8e3 + 6e3 * math.sin(2 * math.pi * 0.3 * k * 0.01) + (25e3 if 60 <= k < 70 else 0.0)


def _core_topdrive(n):
    params = TopDriveParams(controller="z_torque", encoder_lag=0.004, lag=0.01)
    st = Stepper(topdrive_system(params), None, h=5e-4, topdrive=params)
    out = []
    for k in range(n):
        st.advance(20, speed_setpoint=5.0, load_torque=_load(k))
        out.append((st.rotary_speed, st.motor_torque, st.setpoint_error))
    return np.array(out)


@pytest.fixture(scope="module")
def native_topdrive(tmp_path_factory):
    """{fmi: unzipped native TopDrive FMU} of the session's build."""
    out = tmp_path_factory.mktemp("td_native")
    dirs = {}
    for fmi in (2, 3):
        path = native_fmu(tmp_path_factory, "TopDrive", fmi)
        dirs[fmi] = out / f"unzipped{fmi}"
        with zipfile.ZipFile(path) as z:
            z.extractall(dirs[fmi])
    return dirs


@pytest.mark.parametrize("fmi", (2, 3))
def test_native_topdrive_z_torque_equals_the_core(native_topdrive, fmi):
    n = 300
    f = Native(native_topdrive[fmi], fmi).init(**Z_PARAMS)
    rows = []
    for k in range(n):
        f.set(speed_setpoint=5.0, load_torque=_load(k))
        f.step(0.01)
        rows.append((f.get("rotary_speed"), f.get("motor_torque"), f.get("setpoint_error")))
    assert f.log == []
    assert np.array_equal(np.array(rows), _core_topdrive(n))
    f.free()


def test_native_topdrive_refuses_an_unknown_controller_code(native_topdrive):
    f = Native(native_topdrive[2], 2)
    f.slave.setupExperiment(startTime=0.0)
    f.slave.enterInitializationMode()
    assert f.call(f.slave.setInteger, [f.vr["controller"]], [5]) == 3      # fmi2Error
    assert "controller" in f.last_error() and "5" in f.last_error()
    assert f.call(f.slave.exitInitializationMode) == 0                     # the refused value left nothing behind
    assert f.get("kp_used") == td().gains()["kp"]
    f.free()


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    return built_fmus(tmp_path_factory)


def test_pythonfmu_topdrive_z_torque_equals_the_core(fmus):
    n = 300
    f = Fmu(fmus["TopDrive"])
    assert f.initialize(**Z_PARAMS) == OK
    rows = []
    for k in range(n):
        assert f.set(speed_setpoint=5.0, load_torque=_load(k)) == OK
        assert f.step(0.01) == OK
        rows.append(f.get("rotary_speed", "motor_torque", "setpoint_error"))
    f.free()
    assert np.array_equal(np.array(rows), _core_topdrive(n))


def test_z_torque_coupled_through_the_master_follows_the_monolithic_run(fmus):
    """TopDrive (z_torque) + DrillString through our master at 1 ms against the core's monolithic stepper: within
    the co-simulation error README states for 1 ms (0.006 rad/s RMS on the bit speed)."""
    g = paper_string(32, 16)
    sp, wb, t_end = Ramp(7.33, 5.0), constant(40e3), 25.0   # the quill yields to the torque: break-away ~18 s
    tdp = TopDriveParams.for_string(g, controller="z_torque")
    truth = run_monolithic(fe_system(g, Rayleigh.from_ratio(0.03)), BitRockFriction(), tdp, sp, wb, t_end,
                           sample_rate=100.0)
    run = run_coupled(fmus["DrillString"], fmus["TopDrive"],
                      {slot_name(1, "elements"): 32, slot_name(2, "elements"): 16}, {"controller": 3}, sp, wb, t_end,
                      step=1e-3, sample_rate=100.0)
    assert np.ptp(truth.data["bit_speed"]) > 5.0       # the bit breaks away and slips
    err = run.data["bit_speed"] - truth.data["bit_speed"]
    assert np.sqrt(np.mean(err ** 2)) < 0.006


# ---------------------------------------------------------------------------------------------- tune
def test_tune_prints_the_gains_and_r_at_the_first_modes(tmp_path, capsys):
    from drillstring.cli import main
    from drillstring.model.modal import fe_frequencies

    assert main(["tune", "--json", "--out", str(tmp_path), "--ssp-set", str(tmp_path / "z.ssv"),
                 "--controller", "z_torque"]) == 0
    res = json.loads(capsys.readouterr().out)
    g = paper_string()
    modes = fe_frequencies(fe_system(g), 3) / (2 * math.pi)
    assert res["modes_hz"] == pytest.approx(modes, rel=1e-12) and res["pipe_impedance"] == g.sections[0].impedance
    rows = {r["controller"]: r for r in res["controllers"]}
    assert set(rows) == set(CONTROLLERS)
    soft = TopDriveParams.for_string(g, controller="soft_torque", stick_slip_frequency=modes[0])
    assert rows["soft_torque"]["ki"] == soft.gains()["ki"]
    assert rows["soft_torque"]["reflection_at_modes"] == list(soft.reflection(modes))
    assert (tmp_path / "reflection.png").stat().st_size > 0 and (tmp_path / "tune.json").is_file()
    # the parameter set gives the TopDrive FMU exactly these gains
    from xml.etree import ElementTree as ET

    from drillstring.model.parameters import core_values

    values = {}
    for par in ET.parse(tmp_path / "z.ssv").getroot().findall(".//{*}Parameter"):
        (typed,) = list(par)
        values[par.get("name").split(".", 1)[1]] = (int if typed.tag.endswith("Integer") else float)(typed.get("value"))
    assert values["controller"] == 3 and values["stick_slip_frequency"] == modes[0]
    fmu_gains = TopDriveParams(**core_values("TopDrive", "topdrive", values)).gains()
    assert (fmu_gains["kp"], fmu_gains["ki"], fmu_gains["torque_feedback"]) == (
        rows["z_torque"]["kp"], rows["z_torque"]["ki"], rows["z_torque"]["torque_feedback"])


def test_tune_says_when_the_first_mode_cannot_be_found(monkeypatch):
    from drillstring.studies import tune

    monkeypatch.setattr(tune, "fe_frequencies", lambda system, n: np.array([0.0]))
    with pytest.raises(ParameterError) as e:
        tune.first_modes(paper_string())
    assert "the first torsional mode cannot be found" in str(e.value)


# ---------------------------------------------------------------------------------------------- studies
def test_controller_map_scenario_and_its_summary_against_the_stiff_pi():
    from drillstring.sweeps.plots import _controllers_section
    from drillstring.sweeps.runner import load_sweep

    sw = load_sweep(Path(__file__).resolve().parents[1] / "scenarios" / "map_topdrive_controllers.toml")
    assert {r.case.topdrive.label for r in sw.runs} == set(CONTROLLERS) and len(sw.runs) == 11 * 16 * 4
    # the summary's counts, on rows whose verdicts are known: two cells, stiff sticks in both
    def row(ctrl, omega, stick):
        return {"kind": "map", "status": "ok", "drive": "topdrive", "topdrive_mode": ctrl, "friction_speed": "slip_rate",
                "stick_slip": stick, "surface_torque_max": 1e3 * (2 if stick else 1),
                "sweep_json": json.dumps({"rotary_speed.value": omega, "topdrive.controller": ctrl})}
    rows = [row("stiff", 1.0, True), row("stiff", 2.0, True), row("z_torque", 1.0, False), row("z_torque", 2.0, True),
            row("soft_speed", 1.0, True), row("soft_speed", 2.0, True)]
    table = [line for line in _controllers_section(rows) if line.startswith("| slip_rate")]
    assert table == ["| slip_rate | soft_speed | 2 | 2 | 2 | 0 | 0 | 2.00 / 2.00 |",
                     "| slip_rate | z_torque | 2 | 2 | 1 | 1 | 0 | 2.00 / 1.50 |"]
    assert _controllers_section([r for r in rows if r["topdrive_mode"] == "stiff"]) == []


# ---------------------------------------------------------------------------------------------- core state
def _fig6_stepper(params, contact=None):
    g = paper_string(32, 16)
    return Stepper(fe_system(g, Rayleigh.from_ratio(0.03)), BitRockFriction(), h=5e-4, topdrive=params,
                   contact=contact(g) if contact else None)


def test_filter_states_round_trip_and_the_energy_balance_holds():
    z = td(controller="z_torque", encoder_lag=0.004)
    st = _fig6_stepper(z)
    assert st.get_state().size == 2 * st.n_free + core.N_SCALARS + 3
    assert _fig6_stepper(td()).get_state().size == 2 * st.n_free + core.N_SCALARS   # filters off: the former size
    sp = np.minimum((np.arange(8000) + 1) * 5e-4 / 5.0, 1.0) * 7.33
    st.advance_sequence(sp[:4000], 40e3)
    state, blob = st.get_state(), st.serialize()
    st.advance_sequence(sp[4000:], 40e3)
    first = st.get_state()
    st.set_state(state)
    st.advance_sequence(sp[4000:], 40e3)
    assert np.array_equal(st.get_state(), first)
    st.deserialize(blob)
    st.advance_sequence(sp[4000:], 40e3)
    assert np.array_equal(st.get_state(), first)
    e = st.energy
    assert abs(e["balance_residual"]) <= 1e-9 * e["input_work"]
    other = _fig6_stepper(replace(z, torque_feedback=2e-3))
    with pytest.raises(ParameterError, match="fingerprint"):
        other.deserialize(blob)


def test_z_torque_turns_the_string_in_a_well():
    from drillstring.model.well import Hole, Profile, Well

    z = td(controller="z_torque")
    well = Well(Profile(kickoff_depth=500.0, hold_inclination=math.radians(60.0)), Hole(shoe_depth=800.0))
    st = _fig6_stepper(z, well.contact)
    sp = np.minimum((np.arange(6000) + 1) * 5e-4 / 2.0, 1.0) * 7.33
    st.advance_sequence(sp, 40e3)
    e = st.energy
    assert e["contact_dissipated"] > 0 and abs(e["balance_residual"]) <= 1e-9 * e["input_work"]
    ref, vert = _fig6_stepper(z), _fig6_stepper(z, Well().contact)
    for s_ in (ref, vert):
        s_.advance_sequence(sp, 40e3)
    a, b = ref.get_state(), vert.get_state()
    n = a.size - 3   # [u, v, scalars] + the filters' 3; the vertical well's 3 contact scalars sit in between
    assert np.array_equal(a[:n], b[:n]) and np.array_equal(a[n:], b[-3:])
