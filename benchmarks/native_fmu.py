#!/usr/bin/env python
"""The native DrillString FMU (C, no Python): real-time factors, the FMI layer's cost, first-step latency, each
beside a bound measured in the same run.

    python benchmarks/native_fmu.py [--repeat 3] [--fmi 2]

Case: the paper's 110 s run: rotary speed ramp 0 -> 7.33 rad/s over 10 s then constant, wob 40 kN, xi 0.03,
64 + 32 elements (97 nodes), internal step 0.5 ms, the shipped FMU (fmu_src/drillstring/fmi/native_build.py,
portable -O2), with solver_form = modal (what auto ships at 96 elements) and = tridiagonal (what it ships above
400 elements, and the former build).
Measured:

* the core's own speed: the same case through the C core compiled the same way (-O2), one ds_stepper_advance
  call over the 110 s with the ramp as a per-step sequence, in the same form (the bound of the C host figures);
* C host (tests/c_host/native_host.c, no Python in the process): per communication step one set of the rotary
  speed, one doStep, one get of five outputs; at 10 ms and 1 ms; the FMI layer's cost per communication step =
  (C host wall - core wall) / communication steps;
* fmpy (FMU2Slave / FMU3Slave, ctypes arrays allocated once): the same per-step calls, at 10 ms; beside it
  fmpy's own cost (the same three calls with the doStep replaced by a get, no model work) and the best ratio to
  the C host that this cost allows, C host / (C host + fmpy's own cost);
* instantiate -> end of the first doStep (10 ms) in the C host, at 96 and at 2000 elements (1334 + 666);
* --fmi 2: the DrillingSystem FMU (top drive + string) with every controller (stiff, soft_speed, soft_torque,
  z_torque) in the C host at 10 ms, tridiagonal, the ramp on the set-point, beside the core with the same top drive.

Each figure is the median of --repeat runs; the forms' runs alternate.  Real-time factor = simulated seconds /
wall seconds.  The last line is one JSON object with every figure.  Nothing is asserted: the machine is shared with
other jobs (its load average is in the header of the results file), so the ratios of runs made side by side are
the figures to read.
"""

from __future__ import annotations

import argparse
import ctypes
import json
import statistics
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
T_END, OMEGA, RAMP, WOB = 110.0, 7.33, 10.0, 40e3
OUTPUTS = ("bit_speed", "bit_torque", "surface_torque", "twist", "energy_dissipated")
FORMS = {"modal": 2, "tridiagonal": 1}   # solver_form codes; as shipped (0 auto): modal at 96 elements, tridiagonal at 2000
BIG = {"section[1].elements": 1334, "section[2].elements": 666}   # FMI 3.0: the array section.elements, n_nodes


def native_build():
    from drillstring.fmi import native_build as mod

    return mod


def unzip(fmu: Path, dest: Path) -> Path:
    with zipfile.ZipFile(fmu) as z:
        z.extractall(dest)
    return dest


def meta(d: Path):
    root = ET.parse(d / "modelDescription.xml").getroot()
    token = root.get("guid") or root.get("instantiationToken")
    vr = {v.get("name"): int(v.get("valueReference")) for v in root.find("ModelVariables")}
    return token, vr


def host_run(host, fmi, d, dt, stop=T_END, form="modal", params=None, model="DrillString", speed="rotary_speed",
             integers=None):
    """(instantiate -> end of the first step, the run after it) [s] in the C host; ``params``: section elements,
    ``integers``: other Integer parameters {name: value}; ``speed``: the input the ramp drives."""
    token, vr = meta(d)
    ints = {"solver_form": FORMS[form], **(params or {}), **(integers or {})}
    structural = []
    if fmi == 3 and params:
        ints = {"solver_form": FORMS[form], "section.elements": ",".join(str(v) for v in params.values())}
        structural = [f"u:{vr['n_nodes']}={1 + sum(params.values())}"]
    lib = d / "binaries" / ("linux64" if fmi == 2 else "x86_64-linux") / f"{model}.so"
    cmd = [str(host), str(fmi), str(lib), token, repr(stop), repr(dt), f"r:{vr['wob']}=40000",
           f"ramp:{vr[speed]}={OMEGA}:{RAMP}", *structural, *[f"i:{vr[k]}={v}" for k, v in ints.items()],
           *[f"o:{vr[o]}" for o in OUTPUTS]]
    out = subprocess.run(["env", "-i", *cmd], capture_output=True, text=True, check=True).stdout
    line = [x for x in out.splitlines() if x.startswith("timing")][0]
    kv = dict(p.split("=") for p in line.split()[1:])
    first, run = float(kv["instantiate_to_first_step_s"]), float(kv["run_s"])
    return first, run - first   # the run after the first step: without the set-up


def core_run(form, controller=None):
    """Wall seconds of the C core (this process's -O2 build) for the same case in one advance call (``controller``:
    driven through the top drive with that controller, the ramp on its set-point)."""
    import numpy as np

    from drillstring.integrate.stepper import Stepper
    from drillstring.model.damping import Rayleigh
    from drillstring.model.fe import fe_system
    from drillstring.model.friction import BitRockFriction
    from drillstring.model.geometry import paper_string
    from drillstring.model.topdrive import TopDriveParams

    td = None if controller is None else TopDriveParams.for_string(paper_string(), controller=controller)
    st = Stepper(fe_system(paper_string(), Rayleigh.from_ratio(0.03)), BitRockFriction(), modal=form == "modal",
                 topdrive=td)
    n = int(round(T_END / st.h))
    t = (np.arange(n) + 1) * st.h   # the host sets the ramp's value at the start of each 10 ms step; same cost
    om = OMEGA * np.minimum(1.0, t / RAMP)
    st.reset(0.0)
    t0 = time.perf_counter()
    st._run(n, om, np.array([WOB]), np.zeros(1))
    return time.perf_counter() - t0


def fmpy_run(fmi, d, dt, solver_form=0, model_work=True):
    """fmpy's wall time for the 110 s case at ``dt``: per step set, doStep, get.  ``model_work`` False: the
    doStep replaced by a second get (the same three fmpy calls, no model work): fmpy's own cost, the floor."""
    from fmpy import read_model_description

    md = read_model_description(str(d))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    kw = dict(guid=md.guid, unzipDirectory=str(d), modelIdentifier="DrillString", instanceName="bench")
    if fmi == 2:
        from fmpy.fmi2 import FMU2Slave

        s = FMU2Slave(**kw)
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.setInteger([vr["solver_form"]], [solver_form])
        s.exitInitializationMode()
        setr, getr, step = s.fmi2SetReal, s.fmi2GetReal, s.fmi2DoStep
    else:
        from fmpy.fmi3 import FMU3Slave

        s = FMU3Slave(**kw)
        s.instantiate()
        s.enterInitializationMode(startTime=0.0)
        s.setInt32([vr["solver_form"]], [solver_form])
        s.exitInitializationMode()
        setr, getr, step3 = s.fmi3SetFloat64, s.fmi3GetFloat64, s.fmi3DoStep
    c = s.component
    in_vr = (ctypes.c_uint32 * 2)(vr["rotary_speed"], vr["wob"])
    in_val = (ctypes.c_double * 2)()
    out_vr = (ctypes.c_uint32 * len(OUTPUTS))(*[vr[o] for o in OUTPUTS])
    out_val = (ctypes.c_double * len(OUTPUTS))()
    n = int(round(T_END / dt))
    flags = [ctypes.c_bool() for _ in range(3)]
    last = ctypes.c_double()
    t0 = time.perf_counter()
    for k in range(n):
        t = k * dt
        in_val[0] = OMEGA * min(1.0, t / RAMP)
        in_val[1] = WOB
        if fmi == 2:
            setr(c, in_vr, 2, in_val)
            if model_work:
                step(c, t, dt, 1)
            else:
                getr(c, out_vr, len(OUTPUTS), out_val)
            getr(c, out_vr, len(OUTPUTS), out_val)
        else:
            setr(c, in_vr, 2, in_val, 2)
            if model_work:
                step3(c, t, dt, True, ctypes.byref(flags[0]), ctypes.byref(flags[1]), ctypes.byref(flags[2]),
                      ctypes.byref(last))
            else:
                getr(c, out_vr, len(OUTPUTS), out_val, len(OUTPUTS))
            getr(c, out_vr, len(OUTPUTS), out_val, len(OUTPUTS))
    wall = time.perf_counter() - t0
    s.terminate()
    s.freeInstance()
    return wall


def system_runs(host, nb, td: Path, repeat: int, vertical: dict) -> dict:
    """The DrillingSystem FMU (FMI 2.0, solver_form tridiagonal: what auto takes with a top drive) with every
    controller in the C host at 10 ms, the ramp on the set-point, beside the core with the same top drive and beside
    the prescribed-speed DrillString runs above (same process, same load)."""
    from drillstring.model.parameters import parameter

    spec = parameter("topdrive.controller")
    d = unzip(nb.build(td / "s", only=["DrillingSystem"], versions=(2,), quiet=True)[0], td / "us")
    samples = {c: {"core_s": [], "c_host_10ms_s": []} for c in spec.choices}
    for _ in range(repeat):
        for c, code in zip(spec.choices, spec.fmu_codes):
            samples[c]["core_s"].append(core_run("tridiagonal", c))
            samples[c]["c_host_10ms_s"].append(host_run(host, 2, d, 0.01, form="tridiagonal", model="DrillingSystem",
                                                        speed="speed_setpoint", integers={"controller": code})[1])
    print("--- DrillingSystem (top drive + string, solver_form = tridiagonal), the 110 s paper case with the ramp on "
          "the set-point, C host at 10 ms; ratios to the prescribed-speed tridiagonal DrillString above")
    out = {}
    for c in spec.choices:
        r = out[c] = {k: statistics.median(v) for k, v in samples[c].items()}
        sim = T_END - 0.01
        print(f"{c:12s} core {r['core_s'] / (T_END / 5e-4) * 1e9:.0f} ns per internal step "
              f"({r['core_s'] / vertical['core_s']:.2f}x); C host {sim / r['c_host_10ms_s']:.0f}x real time "
              f"= {(sim / r['c_host_10ms_s']) / (T_END / r['core_s']):.2f}x the core's speed "
              f"({r['c_host_10ms_s'] / vertical['c_host_10ms_s']:.2f}x the DrillString C host's time)")
    return out


def median_of(repeat, f):
    return statistics.median(f() for _ in range(repeat))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--fmi", type=int, choices=(2, 3), default=2)
    a = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from core_step import use_core_build

    use_core_build("-O2")
    nb = native_build()
    res = {"fmi": a.fmi}
    n_int = T_END / 5e-4
    with tempfile.TemporaryDirectory(prefix="native_bench_") as td:
        td = Path(td)
        host = td / "native_host"
        subprocess.run(["gcc", "-std=c99", "-O2", str(ROOT / "tests/c_host/native_host.c"), "-o", str(host), "-ldl"],
                       check=True)
        d = unzip(nb.build(td / "b", only=["DrillString"], versions=(a.fmi,), quiet=True)[0], td / "u")
        runs = {
            "core_s": lambda form: core_run(form),
            "c_host_10ms_s": lambda form: host_run(host, a.fmi, d, 0.01, form=form)[1],
            "c_host_1ms_s": lambda form: host_run(host, a.fmi, d, 0.001, form=form)[1],
            "fmpy_10ms_s": lambda form: fmpy_run(a.fmi, d, 0.01, FORMS[form]),
            "fmpy_floor_10ms_s": lambda form: fmpy_run(a.fmi, d, 0.01, FORMS[form], model_work=False),
            "first_step_96_s": lambda form: host_run(host, a.fmi, d, 0.01, 0.01, form)[0],
            "first_step_2000_s": lambda form: host_run(host, a.fmi, d, 0.01, 0.01, form, BIG)[0],
            "c_host_10ms_2000_s_for_20s": lambda form: host_run(host, a.fmi, d, 0.01, 20.0, form, BIG)[1],
        }
        samples = {(form, key): [] for form in FORMS for key in runs}
        for _ in range(a.repeat):   # the forms alternate, run by run: a changing load affects both alike
            for key, run in runs.items():
                for form in FORMS:
                    samples[form, key].append(run(form))
        for form in FORMS:
            r = res[form] = {key: statistics.median(samples[form, key]) for key in runs}
            print(f"--- solver_form = {form} ({'as shipped' if form == 'modal' else 'the tridiagonal build'} at 96 "
                  "elements), the 110 s paper case; C host times after the first step (no set-up)")
            print(f"core alone (same form, -O2, one advance call): {r['core_s']:.3f} s -> {T_END / r['core_s']:.0f}x "
                  f"real time ({r['core_s'] / n_int * 1e9:.0f} ns per internal step)")
            for key, dt in (("c_host_10ms_s", 10), ("c_host_1ms_s", 1)):
                sim = T_END - dt * 1e-3
                r[key.replace("_s", "_ratio_to_core")] = ratio = (sim / r[key]) / (T_END / r["core_s"])
                print(f"C host, {dt} ms steps: {r[key]:.3f} s for {sim:g} s -> {sim / r[key]:.0f}x real time = "
                      f"{ratio:.2f}x the core's speed" + ("  (target >= 0.8x)" if dt == 10 else ""))
            r["fmi_us_per_comm_step_1ms"] = (r["c_host_1ms_s"] - r["core_s"] * (T_END - 1e-3) / T_END) / \
                (T_END / 0.001 - 1) * 1e6
            print(f"FMI layer + host at 1 ms: {r['fmi_us_per_comm_step_1ms']:.3f} us per communication step "
                  "(C host - core) / steps: set, doStep, get of 5 outputs)")
            print(f"fmpy, 10 ms steps: {r['fmpy_10ms_s']:.3f} s -> {T_END / r['fmpy_10ms_s']:.0f}x real time = "
                  f"{r['c_host_10ms_s'] / r['fmpy_10ms_s']:.2f}x the C host  (target >= 0.7x)")
            n_comm = T_END / 0.01
            r["fmpy_us_per_comm_step"] = r["fmpy_floor_10ms_s"] / n_comm * 1e6
            r["fmpy_bound_ratio"] = r["c_host_10ms_s"] / (r["c_host_10ms_s"] + r["fmpy_floor_10ms_s"])
            print(f"fmpy's own cost (the same 3 calls per step, the doStep replaced by a get: no model work): "
                  f"{r['fmpy_us_per_comm_step']:.2f} us per communication step, beside the C host's "
                  f"{r['c_host_10ms_s'] / n_comm * 1e6:.2f} us -> fmpy can reach at most "
                  f"{r['fmpy_bound_ratio']:.2f}x the C host with this FMU")
            print(f"instantiate -> end of first doStep (10 ms): {r['first_step_96_s'] * 1e3:.2f} ms at 96 elements, "
                  f"{r['first_step_2000_s'] * 1e3:.1f} ms at 2000 elements")
            print(f"C host, 10 ms steps, 2000 elements (20 s after the first step): "
                  f"{19.99 / r['c_host_10ms_2000_s_for_20s']:.0f}x real time")
        m, t = res["modal"], res["tridiagonal"]
        print(f"--- modal (shipped at 96 elements) vs tridiagonal, 110 s paper case in the C host at 10 ms: "
              f"{t['c_host_10ms_s'] / m['c_host_10ms_s']:.2f}x faster (target >= 2x); at 1 ms "
              f"{t['c_host_1ms_s'] / m['c_host_1ms_s']:.2f}x; the cores alone {t['core_s'] / m['core_s']:.2f}x")
        if a.fmi == 2:
            res["drilling_system"] = system_runs(host, nb, td, a.repeat, res["tridiagonal"])
    try:
        res["load_average_1min"] = float(open("/proc/loadavg").read().split()[0])
    except OSError:
        pass
    print(json.dumps(res))
    return 0


if __name__ == "__main__":
    from _results import record

    with record("native_fmu*", "Native FMUs: real-time factors and first-step latency"):
        sys.exit(main())
