#!/usr/bin/env python
"""DrillString.fmu under fmpy versus the physics core alone, for the paper's 110 s case.

    python benchmarks/fmu_overhead.py [--fmu build/fmus/DrillString.fmu]

Case: rotary speed ramp 0 -> 7.33 rad/s over 10 s then constant, wob 40 kN, xi 0.03, 110 s, 64 + 32
elements, internal step 0.5 ms, both in the modal form (the FMU's solver_form = auto).  The FMU is driven the way an importer drives it: per communication
step one fmi2SetReal of the two inputs, one fmi2DoStep and one fmi2GetReal of five outputs, through
fmpy's FMU2Slave function wrappers with ctypes arrays allocated once (the list-based convenience
methods are measured too and reported as overhead_ratio_list_api).  The core run makes the same
Stepper.advance calls and reads the same five outputs.  Each figure is the best of a few runs.

Prints the measurements, then, as the last line, one JSON object with realtime_factor_1ms,
realtime_factor_10ms (simulated seconds per wall second, FMU) and overhead_ratio (FMU wall / core
wall, same run at 10 ms), plus the first-step latency of a freshly extracted FMU.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
T_END, OMEGA, RAMP, WOB, XI = 110.0, 7.33, 10.0, 40e3, 0.03
OUTPUTS = ["bit_speed", "bit_torque", "surface_torque", "twist", "sensor[8].speed"]


def omega(t: float) -> float:
    return OMEGA * min(t / RAMP, 1.0)


def run_fmu(path: Path, dt: float, api: str = "low"):
    """One 110 s run of the FMU under fmpy.

    api "low": fmpy's FMU2Slave function wrappers (fmu.fmi2SetReal, fmi2DoStep, fmi2GetReal) with
    ctypes arrays allocated once, as a compiled importer calls the FMU; "high": the convenience
    methods (fmu.setReal(list), doStep, getReal(list)), which convert Python lists on every call.
    """
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave, fmi2Real, fmi2True, fmi2ValueReference

    md = read_model_description(str(path), validate=False)
    unzip = extract(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier="DrillString", instanceName="bench")
    fmu.instantiate()
    fmu.setReal([vr["xi"]], [XI])
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    n = int(round(T_END / dt))
    vin = [vr["rotary_speed"], vr["wob"]]
    vout = [vr[name] for name in OUTPUTS]
    start, cpu = time.perf_counter(), time.process_time()
    t = 0.0
    if api == "low":
        c = fmu.component
        in_vr = (fmi2ValueReference * 2)(*vin)
        in_val = (fmi2Real * 2)(0.0, WOB)
        out_vr = (fmi2ValueReference * len(vout))(*vout)
        out_val = (fmi2Real * len(vout))()
        set_real, do_step, get_real = fmu.fmi2SetReal, fmu.fmi2DoStep, fmu.fmi2GetReal
        n_out = len(vout)
        for k in range(n):
            t_next = (k + 1) * dt
            in_val[0] = omega(t_next)
            set_real(c, in_vr, 2, in_val)
            do_step(c, t, dt, fmi2True)
            get_real(c, out_vr, n_out, out_val)
            t = t_next
        out = list(out_val)
    else:
        set_real, do_step, get_real = fmu.setReal, fmu.doStep, fmu.getReal
        for k in range(n):
            t_next = (k + 1) * dt
            set_real(vin, [omega(t_next), WOB])
            do_step(t, dt)
            out = get_real(vout)
            t = t_next
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    fmu.terminate()
    fmu.freeInstance()
    return wall, out, cpu


def first_step_latency(path: Path) -> float:
    """Wall time from fmi2Instantiate to the end of the first fmi2DoStep in a fresh interpreter (loading
    the embedded package and its compiled C core included)."""
    import subprocess

    r = subprocess.run([sys.executable, __file__, "--first-step", str(path)], capture_output=True, text=True,
                       check=True)
    return float(r.stdout.strip().splitlines()[-1])


def _first_step_child(path: Path) -> None:
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(path), validate=False)
    unzip = extract(str(path))
    t0 = time.perf_counter()
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier="DrillString", instanceName="first")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.setReal([v.valueReference for v in md.modelVariables if v.name in ("rotary_speed", "wob")], [1.0, WOB])
    fmu.doStep(0.0, 0.01)
    print(time.perf_counter() - t0)
    fmu.terminate()
    fmu.freeInstance()


def run_core(dt: float):
    from drillstring.model.damping import Rayleigh
    from drillstring.model.fe import fe_system
    from drillstring.model.friction import BitRockFriction
    from drillstring.model.geometry import paper_string
    from drillstring.integrate.stepper import Stepper

    # the FMU's form (solver_form = auto: modal), so that the outputs compare like with like
    st = Stepper(fe_system(paper_string(), Rayleigh.from_ratio(XI)), BitRockFriction(), modal=True)
    steps = int(round(dt / st.h))
    st.advance(steps, 0.0, WOB)  # compile / warm the kernel outside the timing
    st.reset()
    n = int(round(T_END / dt))
    advance = st.advance
    from drillstring.model.parameters import default

    depth = default("sensor[8].depth")   # the FMU's sensor 8 (its default depth)
    start, cpu = time.perf_counter(), time.process_time()
    for k in range(n):
        advance(steps, omega((k + 1) * dt), WOB)
        out = [st.bit_speed, st.bit_torque, st.surface_torque, st.twist, st.sensor(depth)[0]]
    return time.perf_counter() - start, out, time.process_time() - cpu


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fmu", help="DrillString.fmu to measure (default: build one now)")
    ap.add_argument("--first-step", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.first_step:
        _first_step_child(Path(a.first_step))
        return 0
    if a.fmu:
        path = Path(a.fmu)
        tmp = None
    else:
        sys.path.insert(0, str(ROOT))
        from drillstring.fmi import build as build_fmu

        tmp = tempfile.TemporaryDirectory(prefix="fmu_bench_")
        path = build_fmu.build(Path(tmp.name), only=["DrillString"])[0]
        for k in [k for k in sys.modules if k == "drillstring" or k.startswith("drillstring.")]:
            del sys.modules[k]  # let the FMU load its embedded core first

    # FMU and core runs interleaved, best of several each: other processes on the machine slow both
    # alike; CPU times (process_time) are reported too, as they are insensitive to that load
    fmu_runs, core_runs = [], []
    for _ in range(6):
        fmu_runs.append(run_fmu(path, 0.01))
        core_runs.append(run_core(0.01))
    fmu_10ms, out_fmu, fmu_cpu = min(fmu_runs, key=lambda r: r[0])
    core_10ms, out_core, core_cpu = min(core_runs, key=lambda r: r[0])
    fmu_cpu, core_cpu = min(r[2] for r in fmu_runs), min(r[2] for r in core_runs)
    fmu_1ms = min(run_fmu(path, 0.001)[0] for _ in range(2))
    fmu_10ms_high = min(run_fmu(path, 0.01, api="high")[0] for _ in range(3))
    same = all(abs(x - y) <= 1e-12 * max(1.0, abs(y)) for x, y in zip(out_fmu, out_core))
    steps = T_END / 0.01
    latency = first_step_latency(path)

    print(f"DrillString.fmu (fmpy) 110 s at  1 ms: {fmu_1ms:7.3f} s wall, realtime factor {T_END / fmu_1ms:7.1f}")
    print(f"DrillString.fmu (fmpy) 110 s at 10 ms: {fmu_10ms:7.3f} s wall, realtime factor {T_END / fmu_10ms:7.1f}")
    print(f"  same with fmpy's list-based setReal/getReal: {fmu_10ms_high:7.3f} s wall, "
          f"realtime factor {T_END / fmu_10ms_high:7.1f}, ratio {fmu_10ms_high / core_10ms:.3f}")
    print(f"core Stepper alone     110 s at 10 ms: {core_10ms:7.3f} s wall, realtime factor {T_END / core_10ms:7.1f}")
    print(f"overhead ratio (FMU / core, 10 ms): {fmu_10ms / core_10ms:.3f} wall, {fmu_cpu / core_cpu:.3f} CPU time; "
          f"per communication step: core {core_cpu / steps * 1e6:.1f} us, FMU machinery "
          f"{(fmu_cpu - core_cpu) / steps * 1e6:.1f} us (CPU)")
    print(f"final outputs FMU == core: {same}; bit speed at 110 s {out_fmu[0]:.6f} rad/s")
    print(f"fresh interpreter, fmi2Instantiate -> end of the first fmi2DoStep: {latency:.3f} s")
    result = {
        "realtime_factor_1ms": round(T_END / fmu_1ms, 1),
        "realtime_factor_10ms": round(T_END / fmu_10ms, 1),
        "overhead_ratio": round(fmu_10ms / core_10ms, 3),
        "overhead_ratio_cpu": round(fmu_cpu / core_cpu, 3),
        "overhead_ratio_list_api": round(fmu_10ms_high / core_10ms, 3),
        "fmu_wall_10ms_s": round(fmu_10ms, 4),
        "core_wall_10ms_s": round(core_10ms, 4),
        "first_step_latency_s": round(latency, 3),
        "outputs_equal_core": same,
    }
    if tmp is not None:
        tmp.cleanup()
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    if "--first-step" in sys.argv:   # the child process of first_step_latency: no record
        sys.exit(main())
    from _results import record

    with record("fmu_overhead", "pythonfmu FMU overhead against the core"):
        sys.exit(main())
