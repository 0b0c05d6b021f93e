"""The native FMUs outside Python: a C host (tests/c_host/native_host.c) runs every linux64 FMU in a bare
environment with no libpython in the process; the win64 DLLs run under wine in a mingw-built host and match
linux64 to 1e-9 on the Fig. 6 case; an FMU compiled from its sources/ alone with gcc works."""

from __future__ import annotations

import os
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from drillstring.core import C_SOURCES
from native_helpers import FE_MODELS, MODELS, ROOT, drive_inputs

HOST_C = ROOT / "tests" / "c_host" / "native_host.c"
MINGW = "x86_64-w64-mingw32-gcc"
BIN = {2: ("linux64", "win64"), 3: ("x86_64-linux", "x86_64-windows")}


@pytest.fixture(scope="session")
def c_host(tmp_path_factory):
    exe = tmp_path_factory.mktemp("host") / "native_host"
    subprocess.run(["gcc", "-std=c99", "-O2", "-Wall", str(HOST_C), "-o", str(exe), "-ldl"], check=True)
    return exe


def token(d: Path) -> str:
    root = ET.parse(d / "modelDescription.xml").getroot()
    return root.get("guid") or root.get("instantiationToken")


def vrs(d: Path, fmi: int) -> dict:
    root = ET.parse(d / "modelDescription.xml").getroot()
    mv = root.find("ModelVariables")
    if fmi == 2:
        return {sv.get("name"): int(sv.get("valueReference")) for sv in mv}
    return {v.get("name"): int(v.get("valueReference")) for v in mv}


def case_args(model: str, v: dict, fmi: int, n_nodes=97):
    """(stop, step, set args, output args) of the Fig. 6 case (TopDrive: a loaded speed step)."""
    sets = [f"r:{v[name]}={value!r}" for name, value in drive_inputs(model).items()]
    if model == "TopDrive":
        outs = [f"o:{v['rotary_speed']}", f"o:{v['motor_torque']}", f"o:{v['setpoint_error']}"]
        return 20.0, 0.01, sets, outs
    n = n_nodes if model in FE_MODELS else 5
    if model in FE_MODELS and fmi == 2:   # no node speeds in FMI 2.0: the 16 virtual sensors' speeds
        n, node = 16, v["sensor[1].speed"]
    else:
        node = v["node_speed"] if fmi == 3 else v["node_speed[1]"]
    outs = [f"o:{v[k]}" for k in ("bit_speed", "bit_torque", "surface_torque", "twist", "energy_dissipated")]
    if model == "DrillingSystem":
        outs += [f"o:{v['quill_speed']}", f"o:{v['motor_torque']}"]
    outs.append(f"o:{node}:{n}" if fmi == 3 else f"o:{node}:{n}")
    return 110.0, (0.01 if model in FE_MODELS else 0.0125), sets, outs


def run_host(cmd, env=None, timeout=600):
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=timeout)
    assert r.returncode == 0, (cmd, r.returncode, r.stdout[-2000:], r.stderr[-2000:])
    return r.stdout


def parse_series(out: str) -> np.ndarray:
    rows = [list(map(float, line.split())) for line in out.splitlines()
            if line and line[0].isdigit()]
    return np.array(rows)


def finals(out: str) -> dict:
    return {int(l.split()[1]): float(l.split()[3]) for l in out.splitlines() if l.startswith("out ")}


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("model", MODELS)
def test_native_runs_in_a_c_host_without_python(unzipped, c_host, fmi, model, open_fmu):
    d = unzipped[(model, fmi)]
    v = vrs(d, fmi)
    stop, step, sets, outs = case_args(model, v, fmi)
    stop = 20.0
    lib = d / "binaries" / BIN[fmi][0] / f"{model}.so"
    out = run_host(["env", "-i", str(c_host), str(fmi), str(lib), token(d), str(stop), str(step), *sets, *outs,
                    "--maps"], env={})
    assert "maps_python_count 0" in out and "maps_python:" not in out
    got = finals(out)
    # the same FMU through fmpy in this (Python) process gives the same numbers
    f = open_fmu(model, fmi).init()
    f.set(**drive_inputs(model))
    for _ in range(int(round(stop / step))):
        f.step(step)
    name_of = {vr: n for n, vr in v.items()}
    for vr, x in got.items():
        name = name_of.get(vr)
        if name is None or name.startswith(("node_speed", "sensor")):
            continue
        assert x == f.get(name), name
    assert len(got) >= 3


@pytest.fixture(scope="session")
def wine_host(tmp_path_factory):
    if not (shutil.which(MINGW) and shutil.which("wine")):
        print(f"SKIPPED: {MINGW} or wine missing: the win64 DLLs are not exercised (CI installs both)")
        pytest.skip(f"{MINGW} or wine not installed")
    d = tmp_path_factory.mktemp("wine")
    exe = d / "native_host.exe"
    subprocess.run([MINGW, "-std=c99", "-O2", str(HOST_C), "-o", str(exe), "-static-libgcc"], check=True)
    prefix = Path(os.environ.get("WINEPREFIX", d / "prefix"))
    env = dict(os.environ, WINEDEBUG="-all", WINEPREFIX=str(prefix), WINEDLLOVERRIDES="mscoree,mshtml=")
    return exe, env


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("model", MODELS)
def test_native_win64_under_wine_matches_linux64(unzipped, c_host, wine_host, fmi, model):
    exe, env = wine_host
    d = unzipped[(model, fmi)]
    v = vrs(d, fmi)
    stop, step, sets, outs = case_args(model, v, fmi)
    if model != "DrillString":
        stop = 20.0   # the Fig. 6 (110 s) comparison runs on DrillString; the others a shorter run
    dll = d / "binaries" / BIN[fmi][1] / f"{model}.dll"
    lib = d / "binaries" / BIN[fmi][0] / f"{model}.so"
    args = [str(fmi), None, token(d), str(stop), str(step), *sets, *outs, "--series"]
    win = parse_series(run_host(["wine", str(exe), *[str(dll) if a is None else a for a in args]], env=env))
    lin = parse_series(run_host([str(c_host), *[str(lib) if a is None else a for a in args]]))
    assert win.shape == lin.shape and win.shape[0] == int(round(stop / step))
    assert np.array_equal(win[:, 0], lin[:, 0])   # time: t0 + n h on both
    scale = np.maximum(np.abs(lin[:, 1:]).max(axis=0), 1e-300)
    err = (np.abs(win[:, 1:] - lin[:, 1:]) / scale).max()
    print(f"{model} FMI {fmi}: win64 (wine) vs linux64, max difference {err:.3g} of the peak")
    assert err <= 1e-9


def sources_list(d: Path, fmi: int) -> list[str]:
    if fmi == 3:
        root = ET.parse(d / "sources" / "buildDescription.xml").getroot()
        return [e.get("name") for e in root.iter("SourceFile")]
    root = ET.parse(d / "modelDescription.xml").getroot()
    return [e.get("name") for e in root.find("CoSimulation").iter("File")]


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("model", MODELS)
def test_native_compiles_from_its_sources_alone(unzipped, c_host, tmp_path, fmi, model):
    """gcc on the files the FMU lists (buildDescription.xml / SourceFiles), nothing else from the project."""
    src = tmp_path / "sources"
    shutil.copytree(unzipped[(model, fmi)] / "sources", src)
    files = sources_list(unzipped[(model, fmi)], fmi)
    assert {"model.c", *C_SOURCES, "ds_cosim.c", f"fmi{fmi}Functions.c"} == set(files)
    lib = tmp_path / f"{model}.so"
    subprocess.run(["gcc", "-shared", "-fPIC", "-O2", *[str(src / f) for f in files], "-o", str(lib), "-lm"],
                   check=True, cwd=tmp_path, env={"PATH": os.environ["PATH"]})
    d = unzipped[(model, fmi)]
    v = vrs(d, fmi)
    stop, step, sets, outs = case_args(model, v, fmi)
    stop = 10.0
    args = [str(fmi), None, token(d), str(stop), str(step), *sets, *outs]
    mine = finals(run_host([str(c_host), *[str(lib) if a is None else a for a in args]]))
    shipped = finals(run_host([str(c_host), *[str(d / "binaries" / BIN[fmi][0] / f"{model}.so") if a is None else a
                                               for a in args]]))
    assert mine.keys() == shipped.keys()
    for k in mine:
        assert mine[k] == pytest.approx(shipped[k], rel=1e-12, abs=1e-12)


# ------------------------------------------------------------------------------ hosts that keep their own clock

CLOCK_C = ROOT / "tests" / "c_host" / "clock_host.c"
STATE_C = ROOT / "tests" / "c_host" / "state_host.c"
H = 5e-4   # TopDrive's default internal step


@pytest.fixture(scope="session")
def clock_host(tmp_path_factory):
    exe = tmp_path_factory.mktemp("clock") / "clock_host"
    subprocess.run(["gcc", "-std=c99", "-O2", "-Wall", str(CLOCK_C), "-o", str(exe), "-ldl", "-lm"], check=True)
    return exe


def clock_args(unzipped, fmi, clock, dt, steps, start, probes, windows=False):
    d = unzipped[("TopDrive", fmi)]
    lib = d / "binaries" / BIN[fmi][1 if windows else 0] / f"TopDrive.{'dll' if windows else 'so'}"
    time_vr = vrs(d, fmi)["time"] if fmi == 3 else 0
    return [str(fmi), str(lib), token(d), str(time_vr), clock, repr(dt), str(steps), repr(start), repr(H),
            *[f"probe:{p!r}" for p in probes]]


def clock_report(cmd, env=None):
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, (r.returncode, r.stdout[-2000:], r.stderr[-2000:])
    rep = {}
    for line in r.stdout.splitlines():
        parts = line.split()
        if parts[0] == "probe":
            rep[("probe", float(parts[1]))] = int(parts[3])
        else:
            rep[parts[0]] = float(parts[1])
    return rep, r.stderr


def check_clock_run(rep, err, steps, start, per_step):
    assert rep["accepted"] == steps and rep["time_checks"] == steps and rep["time_mismatches"] == 0
    assert rep["fmu_time"] == rep["expected_time"] == start + steps * per_step * H   # t0 + n h, exactly
    # a real jump back by 2 h or forward by h from the host's clock stays refused; the clock itself goes on
    assert rep[("probe", -2 * H)] == 3 and rep[("probe", H)] == 3 and rep[("probe", 0.0)] == 0
    assert "currentCommunicationPoint = " in err and "does not match the FMU time" in err
    assert "nor the host's expected point" in err


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("clock", ("f64", "f32"))
@pytest.mark.parametrize("dt", (0.001, 0.0009999999863197218))
def test_native_accumulating_host_runs_on_the_fmu_grid(unzipped, clock_host, fmi, clock, dt):
    """10^6 steps of a host that keeps t += dt in float64, or in float32 with dt a float32: every step accepted,
    the FMU's time t0 + n h after every one (FMI 3.0 `time`, FMI 2.0 lastSuccessfulTime)."""
    steps = 10**6
    rep, err = clock_report([str(clock_host), *clock_args(unzipped, fmi, clock, dt, steps, 0.0, (-2 * H, H, 0.0))])
    check_clock_run(rep, err, steps, 0.0, 2)
    print(f"FMI {fmi}, {clock} clock, dt = {dt!r}: {steps} steps accepted, host clock {rep['host_clock']!r} s at FMU "
          f"time {rep['fmu_time']!r} s, largest offset {rep['max_clock_offset_h']:.3g} h")
    if clock == "f32":
        assert rep["max_clock_offset_h"] > 1.0   # the host's clock left the grid by far: followed, not refused


def test_native_large_start_time_refuses_a_point_off_by_a_quarter_second(unzipped, clock_host):
    for fmi in (2, 3):
        rep, err = clock_report([str(clock_host), *clock_args(unzipped, fmi, "f64", 0.001, 1000, 1e12,
                                                                 (0.25, -0.25, -2 * H, H, 0.0))])
        check_clock_run(rep, err, 1000, 1e12, 2)
        assert rep[("probe", 0.25)] == 3 and rep[("probe", -0.25)] == 3


def test_native_accumulating_host_under_wine(unzipped, wine_host, tmp_path):
    """The win64 DLLs follow the same rule: a float32 clock, 10^6 steps."""
    _, env = wine_host
    exe = tmp_path / "clock_host.exe"
    subprocess.run([MINGW, "-std=c99", "-O2", str(CLOCK_C), "-o", str(exe), "-static-libgcc"], check=True)
    for fmi in (2, 3):
        rep, err = clock_report(["wine", str(exe), *clock_args(unzipped, fmi, "f32", 0.001, 10**6, 0.0,
                                                              (-2 * H, H, 0.0), windows=True)], env=env)
        check_clock_run(rep, err, 10**6, 0.0, 2)


# ------------------------------------------------------------------------------ foreign states under ASan

def test_native_foreign_states_under_address_sanitizer(unzipped, tmp_path):
    """States of another model, FMI version or instance, garbage, and an overwritten state: every state function
    returns Error, nothing is read out of bounds (AddressSanitizer), and the states the host never freed are
    freed with their instances (LeakSanitizer)."""
    libs = {}
    for model, fmi in (("DrillString", 3), ("TopDrive", 3), ("DrillString", 2)):
        d = unzipped[(model, fmi)]
        lib = tmp_path / f"{model}{fmi}.so"
        subprocess.run(["gcc", "-std=c99", "-g", "-O1", "-fsanitize=address", "-fno-omit-frame-pointer", "-shared",
                        "-fPIC", *sorted(str(p) for p in (d / "sources").glob("*.c")), "-o", str(lib), "-lm"],
                       check=True)
        libs[(model, fmi)] = (str(lib), token(d))
    exe = tmp_path / "state_host"
    subprocess.run(["gcc", "-std=c99", "-g", "-O1", "-fsanitize=address", str(STATE_C), "-o", str(exe), "-ldl"],
                   check=True)
    args = [x for key in (("DrillString", 3), ("TopDrive", 3), ("DrillString", 2)) for x in libs[key]]
    r = subprocess.run([str(exe), *args], capture_output=True, text=True, timeout=300,
                       env=dict(os.environ, ASAN_OPTIONS="detect_leaks=1:halt_on_error=1"))
    assert "Sanitizer" not in r.stderr, r.stderr[-3000:]
    assert r.returncode == 0 and "refused 31 of 31" in r.stdout and "instances step on yes" in r.stdout, \
        (r.stdout, r.stderr[-3000:])


def test_native_foreign_states_in_the_win64_dlls_under_wine(unzipped, wine_host, tmp_path):
    """The same state cases on the win64 DLLs (mingw-built host under wine)."""
    _, env = wine_host
    exe = tmp_path / "state_host.exe"
    subprocess.run([MINGW, "-std=c99", "-O2", str(STATE_C), "-o", str(exe), "-static-libgcc"], check=True)
    args = []
    for model, fmi in (("DrillString", 3), ("TopDrive", 3), ("DrillString", 2)):
        d = unzipped[(model, fmi)]
        args += [str(d / "binaries" / BIN[fmi][1] / f"{model}.dll"), token(d)]
    r = subprocess.run(["wine", str(exe), *args], capture_output=True, text=True, timeout=300, env=env)
    assert r.returncode == 0 and "refused 31 of 31" in r.stdout and "instances step on yes" in r.stdout, \
        (r.stdout, r.stderr[-3000:])
