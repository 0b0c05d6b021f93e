"""The DrillingSystem FMU (native, FMI 2.0 and 3.0): the top drive and the finite-element string in one core stepper.

It is the monolithic truth of the TopDrive + DrillString co-simulation: on the Fig. 6 case (the SSP's parameter sets
fig6_stiff and fig6_soft, 110 s) its outputs equal ``run_monolithic`` to 1e-12 of each output's peak through fmpy,
through the C host (tests/c_host/native_host.c, no Python in the process) and through libcosim; a set-point ramp
with a WOB profile equals the same core stepper step for step, also as a scenario (system_fmu = true) against the
core engine; bad values are refused naming the variable; an FMU state round-trips; its variables are DrillString's
and TopDrive's from the parameter schema, without the coupling inputs, and are documented in docs/fmu.md.
The native test suite (tests/native/) runs it with the other native FMUs (contract, FMI rules, robustness, states,
hosts, the win64 DLLs under wine), and the fuzzer (tests/fuzz/) finds it in the build."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "native"))
from native_helpers import Native  # noqa: E402
from shared_build import copy_native  # noqa: E402

from drillstring.cosim.master import run_monolithic  # noqa: E402
from drillstring.model import parameters as P  # noqa: E402
from drillstring.model.profiles import Ramp, constant  # noqa: E402
from drillstring.studies import system  # noqa: E402

MODEL = "DrillingSystem"
TOL = 1e-12   # relative to each output's peak over the run
ERROR = 3
T_END = 110.0
DT = 0.01     # communication step; the sets' internal step h is 0.5 ms
# the FMU's outputs and the monolithic run's channels (the SSP's system outputs, cosim/ssp.py)
OUTPUTS = {"bit_speed": "bit_speed", "bit_torque": "bit_torque", "surface_torque": "surface_torque",
           "quill_speed": "rotary_speed", "motor_torque": "motor_torque"}
BIN = {2: "linux64", 3: "x86_64-linux"}


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    """{fmi: unzipped DrillingSystem FMU} (the FMUs themselves, copies of the session's build, in the folders fmi2/
    and fmi3/ beside them)."""
    out = tmp_path_factory.mktemp("drilling_system")
    paths = copy_native(tmp_path_factory, MODEL, out)
    dirs = {}
    for p in paths:
        fmi = int(p.parent.name[-1])
        dirs[fmi] = out / f"unzipped{fmi}"
        with zipfile.ZipFile(p) as z:
            z.extractall(dirs[fmi])
    return dirs


def fig6(set_name, fmi=2):
    """(case, {FMU variable: value}) of an SSP parameter set: its TopDrive and DrillString values and system inputs,
    for one FMU (FMI 3.0: the section arrays have n_sections = 2 entries, the unused slots are not there)."""
    case = system.case_of(set_name)
    values = {k.split(".", 1)[-1]: v for k, v in system.parameter_values(case).items()}
    if fmi == 3:
        values = {k: v for k, v in values.items() if not k.startswith("section[") or int(k[8]) <= 2}
    return case, values


def truth_of(case, speed=None, wob=None, t_end=T_END):
    speed = constant(case.rotary_speed_value) if speed is None else speed
    wob = constant(case.wob_value) if wob is None else wob
    return run_monolithic(case.system(), case.friction, case.topdrive, speed, wob, t_end, h=case.internal_step,
                          sample_rate=1.0 / DT).data


def assert_same(got: dict, truth, tol=TOL):
    for name, channel in OUTPUTS.items():
        x, y = np.asarray(got[name]), truth[channel]
        assert x.shape == y.shape, name
        peak = np.abs(y).max()
        err = np.abs(x - y).max() / peak
        print(f"{name}: max difference {err:.3g} of the peak {peak:.6g}")
        assert err <= tol, (name, err)


def run(f, steps, inputs_at=None):
    """The outputs at t0 and after each of ``steps`` steps of DT; ``inputs_at(k)``: the inputs of step k."""
    rows = {name: [f.get(name)] for name in OUTPUTS}
    for k in range(steps):
        if inputs_at:
            f.set(**inputs_at(k))
        f.step(DT)
        for name in OUTPUTS:
            rows[name].append(f.get(name))
    return rows


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("set_name", ("fig6_stiff", "fig6_soft"))
def test_fig6_equals_run_monolithic_in_fmpy(fmus, fmi, set_name):
    case, values = fig6(set_name, fmi)
    truth = truth_of(case)
    f = Native(fmus[fmi], fmi).init(**values)
    got = run(f, int(round(T_END / DT)))
    assert f.log == []
    assert_same(got, truth)
    assert np.ptp(truth["bit_speed"]) > 1.0   # the bit moves: a real comparison
    if set_name == "fig6_stiff":   # the stiff top drive sticks and slips on this case
        assert (truth["bit_mode"] == 0).any() and (truth["bit_mode"] == 1).any()
    f.free()


@pytest.mark.parametrize("fmi", (2, 3))
def test_point_inertia_equals_run_monolithic(fmus, fmi):
    """A heavy BHA tool (40 kg.m2, 10 m above the bit, inside an element) as the parameters point_inertia[1].*: the
    FMU equals the monolithic run of the core's string with the same point inertia (with_point_inertias) over 20 s."""
    from drillstring.model.geometry import PointInertia

    case, values = fig6("fig6_stiff", fmi)
    tool = PointInertia(case.geometry.length - 10.0, 40.0)
    values.update({"point_inertia[1].depth": tool.depth, "point_inertia[1].inertia": tool.inertia})
    system = case.system().with_point_inertias([tool], case.geometry.length)
    truth = run_monolithic(system, case.friction, case.topdrive, constant(case.rotary_speed_value),
                           constant(case.wob_value), 20.0, h=case.internal_step, sample_rate=1.0 / DT).data
    f = Native(fmus[fmi], fmi).init(**values)
    got = run(f, int(round(20.0 / DT)))
    assert f.log == []
    assert_same(got, truth)
    plain = truth_of(case, t_end=20.0)   # the tool acts: without it the bit turns otherwise
    assert np.abs(plain["bit_speed"] - truth["bit_speed"]).max() > 1e-3 * np.abs(truth["bit_speed"]).max()
    f.free()


def test_setpoint_ramp_and_wob_profile_equal_the_core_stepper_step_by_step(fmus):
    """Inputs that change every internal step (the communication step h): the FMU holds each over its step as the
    monolithic run's profile gives it at the step's end."""
    case, values = fig6("fig6_stiff")
    h = case.internal_step
    speed = Ramp(case.rotary_speed_value, 5.0)
    wob = lambda t: 40e3 + 15e3 * np.sin(2 * np.pi * 0.8 * t)  # noqa: E731
    t_end = 20.0
    truth = run_monolithic(case.system(), case.friction, case.topdrive, speed, wob, t_end, h=h,
                           sample_rate=1.0 / h).data
    f = Native(fmus[2], 2).init(**values)
    got = {name: [f.get(name)] for name in OUTPUTS}
    for k in range(int(round(t_end / h))):
        t = (k + 1) * h
        f.set(speed_setpoint=speed(t), wob=wob(t))
        f.step(h)
        for name in OUTPUTS:
            got[name].append(f.get(name))
    assert_same(got, truth)


def start(f, name):
    """A variable's start value as a float (FMI 2.0 slot names in both versions)."""
    n = name if name in f.var else f.name3(name)
    if n not in f.var:   # an FMI 3.0 array element
        array, k = n[:-1].split("[")
        return float(str(f.var[array].start).split()[int(k) - 1])
    text = str(f.var[n].start).lower()
    return float(text == "true") if text in ("true", "false") else float(text)


def c_host(tmp_path):
    exe = tmp_path / "native_host"
    subprocess.run(["gcc", "-std=c99", "-O2", "-Wall", str(ROOT / "tests" / "c_host" / "native_host.c"), "-o",
                    str(exe), "-ldl"], check=True)
    return exe


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("set_name", ("fig6_stiff", "fig6_soft"))
def test_fig6_equals_run_monolithic_in_the_c_host(fmus, tmp_path, fmi, set_name):
    case, values = fig6(set_name, fmi)
    d = fmus[fmi]
    f = Native(d, fmi, instantiate=False)
    kind = {"Real": "r", "Float64": "r", "Integer": "i", "Int32": "i", "Boolean": "b"}
    # the set's values that differ from the FMU's defaults, but the sensors' depths (no output of this test)
    changed = {n: v for n, v in values.items() if not n.startswith("sensor[") and float(v) != start(f, n)}
    assert set(changed) == {"speed_setpoint", "wob", "friction_speed"} | ({"soft_mode"} if "soft" in set_name else set())
    sets = [f"{kind[f.var[n].type]}:{f.vr[n]}={float(v)!r}" for n, v in changed.items()]
    outs = [f"o:{f.vr[name]}" for name in OUTPUTS]
    token = f.md.guid
    lib = d / "binaries" / BIN[fmi] / f"{MODEL}.so"
    r = subprocess.run(["env", "-i", str(c_host(tmp_path)), str(fmi), str(lib), token, repr(T_END), repr(DT),
                        *sets, *outs, "--series"], capture_output=True, text=True, timeout=600, env={})
    assert r.returncode == 0, (r.stdout[-2000:], r.stderr[-2000:])
    rows = np.array([list(map(float, line.split())) for line in r.stdout.splitlines() if line[:1].isdigit()])
    truth = truth_of(case)
    assert rows.shape == (int(round(T_END / DT)), 1 + len(OUTPUTS))
    got = {name: rows[:, 1 + i] for i, name in enumerate(OUTPUTS)}
    assert_same(got, truth[1:])


def test_the_documented_fmpy_one_liner_runs_the_fig6_case(fmus):
    """docs/native_fmus.md: simulate_fmu with the set-point, the WOB and friction_speed = 1 (slip_rate) is the
    Fig. 6 case with the stiff top drive (every other parameter at its default)."""
    text = (ROOT / "docs" / "native_fmus.md").read_text()
    line = next(ln for ln in text.splitlines() if "simulate_fmu('build/fmi2/DrillingSystem.fmu'" in ln)
    code = line.strip().removeprefix('python -c "').split('"')[0]
    namespace = {}
    exec(code.replace("build/fmi2/DrillingSystem.fmu", str(fmus[2].parent / "fmi2" / f"{MODEL}.fmu")), namespace)
    r = namespace["r"]
    truth = truth_of(fig6("fig6_stiff")[0])
    assert_same({name: r[name] for name in OUTPUTS}, truth)


def test_variables_are_drillstring_and_topdrive_without_the_coupling_inputs(fmus):
    f = Native(fmus[2], 2, instantiate=False)
    by = {c: {v.name for v in f.md.modelVariables if v.causality == c} for c in ("input", "parameter", "output")}
    assert by["input"] == {"speed_setpoint", "wob"}
    parts = {p.fmu for m in ("DrillString", "TopDrive") for p in P.fmu_parameters(m)}
    assert by["parameter"] == parts and {"section[8].elements", "soft_mode", "kp", "h"} <= by["parameter"]
    assert set(OUTPUTS) | {"setpoint_error", "sensor[16].torque"} <= by["output"]
    assert "rotary_speed" not in by["output"] | by["input"] and "load_torque" not in by["input"]
    units = {v.name: v.unit for v in f.md.modelVariables}
    assert [units[n] for n in OUTPUTS] == ["rad/s", "N.m", "N.m", "rad/s", "N.m"]


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("name,value,text", [
    ("inertia", 0.0, "inertia = 0"), ("torque_limit", -1.0, "torque_limit = -1"), ("xi", 1.5, "xi = 1.5"),
    ("section[2].outer_diameter", 0.05, "section[2].inner_diameter = 0.0762: must be smaller than outer_diameter"),
    ("mu_kinetic", 0.9, "mu_kinetic = 0.9: must not exceed mu_static"), ("speed_setpoint", 101.0, "speed_setpoint = 101"),
    ("wob", -1.0, "wob = -1"), ("h", 0.5, "h = 0.5")])
def test_bad_values_are_refused_naming_the_variable(fmus, fmi, name, value, text):
    """At the set (outside the declared range) or at exitInitializationMode (the core's checks: d < D, mu_c <=
    mu_s), with the variable (FMI 3.0: the array element) and the value."""
    f = Native(fmus[fmi], fmi)
    if fmi == 2:
        f.slave.setupExperiment(startTime=0.0)
        f.slave.enterInitializationMode()
    else:
        f.slave.enterInitializationMode(startTime=0.0)
    if f.call(f.set, **{name: value}) != ERROR:
        assert f.call(f.slave.exitInitializationMode) == ERROR
    msg = f.last_error()
    label = text.split(" = ")[0]
    assert text.replace(label, label if fmi == 2 else f.name3(label)) in msg, msg
    f.free()


@pytest.mark.parametrize("fmi", (2, 3))
def test_state_round_trip_restores_the_run_bit_for_bit(fmus, fmi):
    case, values = fig6("fig6_stiff", fmi)
    f = Native(fmus[fmi], fmi).init(**values)
    run(f, 500)
    s = f.slave.getFMUState()
    blob = bytes(f.slave.serializeFMUState(s))
    t = f.t
    later = run(f, 300, lambda k: {"wob": 40e3 + 100.0 * k})
    f.slave.setFMUState(s)
    f.t = t
    assert run(f, 300, lambda k: {"wob": 40e3 + 100.0 * k}) == later
    g = Native(fmus[fmi], fmi, name="fresh").init(**values)
    g.slave.setFMUState(g.slave.deserializeFMUState(blob))
    g.t = t
    assert run(g, 300, lambda k: {"wob": 40e3 + 100.0 * k}) == later
    f.slave.freeFMUState(s)
    f.free()
    g.free()


def test_every_variable_is_documented_with_its_unit(fmus):
    """docs/fmu.md, "DrillingSystem.fmu": a row per variable (per array of sensors) with the FMU's unit."""
    section = (ROOT / "docs" / "fmu.md").read_text().split("### DrillingSystem.fmu", 1)[1]
    rows = {line.split("|")[1].strip().strip("`"): line.split("|")[3].strip()
            for line in section.splitlines() if line.startswith("| `")}
    f = Native(fmus[2], 2, instantiate=False)
    for v in f.md.modelVariables:
        name = v.name.split("[")[0] + "[1]" + v.name.split("]")[1] if v.name.startswith("sensor[") and \
            not v.name.endswith(".depth") else v.name
        key = next((k for k in rows if k == name or k.startswith(name + "`")), None)
        assert key, f"{v.name} missing from docs/fmu.md"
        assert rows[key] == (v.unit or "-"), v.name


LIBCOSIM_RUN = """
import sys, numpy as np
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave
path, out, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
log_output_level(CosimLogLevel.WARNING)
ex = CosimExecution.from_step_size(step_size=int(1e7))   # 10 ms, in ns
i = ex.add_local_slave(CosimLocalSlave(fmu_path=path, instance_name="system"))
ref = {v.name.decode(): v.reference for v in ex.slave_variables(i)}
ex.real_initial_value(i, ref["speed_setpoint"], 7.33)
ex.real_initial_value(i, ref["wob"], 40e3)
ex.integer_initial_value(i, ref["friction_speed"], 1)
obs = CosimObserver.create_last_value()
ex.add_observer(obs)
names = sys.argv[4:]
rows = np.empty((n, len(names)))
for k in range(n):
    assert ex.step(1)
    rows[k] = obs.last_real_values(i, [ref[name] for name in names])
np.save(out, rows)
"""


def test_libcosim_runs_it_as_one_fmu(fmus, tmp_path):
    """libcosim (libcosimpy) with the FMU alone, 10 ms steps, the Fig. 6 stiff case set as initial values: the
    monolithic truth to 1e-12 (in a process of its own: libcosim aborts its process on a failed FMU call)."""
    pytest.importorskip("libcosimpy")
    path = fmus[2].parent / "fmi2" / f"{MODEL}.fmu"   # the FMU as built
    n = int(round(20.0 / DT))
    r = subprocess.run([sys.executable, "-c", LIBCOSIM_RUN, str(path), str(tmp_path / "rows.npy"), str(n), *OUTPUTS],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "warning" not in (r.stdout + r.stderr).lower() and "error" not in (r.stdout + r.stderr).lower()
    rows = np.load(tmp_path / "rows.npy")
    truth = truth_of(fig6("fig6_stiff")[0], t_end=20.0)[1:]
    assert_same({name: rows[:, k] for k, name in enumerate(OUTPUTS)}, truth)


def test_the_scenario_runs_it_and_equals_the_core_engine(fmus):
    """scenarios/drilling_system_fmu.toml (system_fmu = true) through the study runner with the fmu engine: the
    DrillingSystem FMU under our master; at a communication step of h (the inputs then follow the set-point ramp
    step by step, as the core engine's do) it equals the core engine's run of the same case to 1e-12."""
    import tomllib

    from drillstring.studies.scenario import scenario_from_dict
    from drillstring.studies.study import simulate_case

    doc = tomllib.loads((ROOT / "scenarios" / "drilling_system_fmu.toml").read_text())
    doc.update(t_end=20.0, communication_step=5e-4)
    runs = {}
    for engine in ("fmu", "core"):
        case = scenario_from_dict(doc, "drilling_system_fmu", engine=engine).cases[0]
        assert case.system_fmu
        runs[engine] = simulate_case(case, fmu_root=fmus[2].parent)   # the FMU built by the fixture, not rebuilt
    fmu, core = runs["fmu"], runs["core"]
    assert fmu.meta["fmu"].endswith("fmi2/DrillingSystem.fmu")
    for name in ("bit_speed", "bit_torque", "surface_torque", "rotary_speed", "motor_torque"):
        peak = np.abs(core.data[name]).max()
        assert np.abs(fmu.data[name] - core.data[name]).max() <= TOL * peak, name
    assert np.abs(fmu.speeds - core.speeds).max() <= TOL * np.abs(core.speeds).max()
    assert np.ptp(core.data["bit_speed"]) > 1.0


@pytest.mark.parametrize("keys", ({"drive": "direct"}, {"drive": "topdrive", "model": "lumped"}, {"ssp": {}}))
def test_system_fmu_is_refused_outside_the_fe_top_drive_case(keys):
    from drillstring.studies.scenario import ScenarioError, scenario_from_dict

    doc = {"system_fmu": True, "rotary_speed": {"value": 7.33}, "wob": {"value": 40e3}, **keys}
    with pytest.raises(ScenarioError, match="system_fmu = True: .*(top drive|ssp)"):
        scenario_from_dict(doc, "case")


ECOS_RUN = """
import sys, numpy as np
from ecospy import EcosLib, EcosSimulation, EcosSimulationStructure
path, out, n, controller = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
names = sys.argv[5:]
EcosLib.set_log_level("warn")
values = {"system::speed_setpoint": 7.33, "system::wob": 40e3, "system::friction_speed": 1,
          "system::controller": controller}
rows = np.empty((n, len(names)))
with EcosSimulationStructure() as ss:
    ss.add_model("system", path)
    ss.add_parameter_set("fig6", values)
    with EcosSimulation(structure=ss, step_size=0.01) as sim:
        sim.init(parameter_set="fig6")
        for k in range(n):
            sim.step()
            rows[k] = [sim.get_real(f"system::{name}") for name in names]
        sim.terminate()
np.save(out, rows)
"""


def fmpy_rows(path, t_end, controller: int) -> dict:
    """fmpy.simulate_fmu of the Fig. 6 case (the FMU's defaults with the set-point, WOB and slip-rate reading set),
    10 ms steps: the outputs at t_1 .. t_n."""
    import fmpy

    res = fmpy.simulate_fmu(str(path), stop_time=t_end, step_size=DT, output_interval=DT, output=list(OUTPUTS),
                            start_values={"speed_setpoint": 7.33, "wob": 40e3, "friction_speed": 1,
                                          "controller": controller})
    return {name: res[name][1:] for name in OUTPUTS}


@pytest.mark.parametrize("controller", (0, 3))   # stiff, z_torque
def test_ecos_runs_it_as_one_fmu_as_fmpy_does(fmus, tmp_path, controller):
    """Ecos (ecospy) with the FMU alone in a simulation structure, its values as a parameter set, 10 ms steps: the
    outputs equal fmpy's run of the same FMU bit for bit (in a process of its own, like libcosim's)."""
    pytest.importorskip("ecospy")
    path = fmus[2].parent / "fmi2" / f"{MODEL}.fmu"
    n = int(round(20.0 / DT))
    r = subprocess.run([sys.executable, "-c", ECOS_RUN, str(path), str(tmp_path / "rows.npy"), str(n), str(controller),
                        *OUTPUTS], capture_output=True, text=True, timeout=600)
    log = (r.stdout + r.stderr).lower()
    assert r.returncode == 0 and "warn" not in log and "error" not in log, log[-3000:]
    rows = np.load(tmp_path / "rows.npy")
    ref = fmpy_rows(path, 20.0, controller)
    for k, name in enumerate(OUTPUTS):
        assert np.array_equal(rows[:, k], ref[name]), (name, np.abs(rows[:, k] - ref[name]).max())
    assert np.ptp(ref["bit_speed"]) > 1.0
