"""OMSimulator runs of the drilling-system SSP, of the DrillingSystem FMU and of the FMI 3.0 FMUs, recorded in
docs/results/omsimulator.md.

    python benchmarks/omsimulator_runs.py --omsimulator PATH [--fmi3 PATH] [--t-end 110] [--fmu-t-end 10]

OMSimulator is not installable from the package registries: build it from source (docs/ssp.md); the
paths may also come from the environment (OMSIMULATOR, OMSIMULATOR_FMI3).

1. ``OMSimulator --stopTime=T --resultFile=result.csv`` on build/DrillingSystem.ssp and on
   build/DrillingSystem_osp.ssp (release v3.0.0): warnings, errors, and the bit speed against our
   master's Jacobi run of the same file and against the monolithic truth (fig6_stiff, set-point and WOB
   held from t0).
2. ``--fmi3``: a binary that imports FMI 3.0 (master snapshot acb56d9d): 1. again, then each FMU of build/fmi3 alone in
   a Lua script, once recording every signal and once with node_speed left out of the recorded signals
   (``oms_removeSignalsFromResults``); warnings, errors, rows in the result file, and the outputs against
   the same script with the FMI 2.0 FMU in the ``--omsimulator`` binary.
3. The DrillingSystem FMU (FMI 2.0, built afresh) alone in ``--omsimulator`` with every controller (the Fig. 6
   case, 110 s, 10 ms steps; set-point, WOB, slip-rate reading and ``controller`` set by oms_setReal /
   oms_setInteger after instantiation): warnings, errors, and each output against fmpy's run of the same FMU.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from drillstring.cosim import ssp, ssp_hosts
from drillstring.fmi.build import CHECKOUT
from drillstring.studies import system

BUILD = CHECKOUT / "build"
TEST_WINDOW = 20.0   # s, the run tests/test_ssp_hosts.py makes
FMU_CASES = {"DrillString": ({"rotary_speed": 7.33, "wob": 40e3}, "bit_speed"),
             "DrillStringLumped": ({"rotary_speed": 7.33, "wob": 40e3}, "bit_speed"),
             "TopDrive": ({"speed_setpoint": 7.33, "load_torque": 10e3}, "rotary_speed")}


def ssp_runs(binary, t_end: float) -> None:
    path = BUILD / "DrillingSystem.ssp"
    refs = system.host_references(path, t_end=t_end)
    print(f"## The SSP ({binary_version(binary)}), fig6_stiff, {t_end} s, step {refs['step']} s\n")
    for p in (path, ssp.osp_path(path)):
        r = ssp_hosts.run_omsimulator(binary, p, t_end)
        print(f"  {r.command}\n    {r.warnings} warnings, {r.errors} errors")
        print_errors(r.log)
        for k in ("master", "truth"):
            d = r.bit_speed - refs[k]
            what = "our master (Jacobi, same file)" if k == "master" else "the monolithic truth"
            n = int(round(TEST_WINDOW / refs["step"]))
            print(f"    bit speed vs {what:31s} max {np.max(np.abs(d)):.3g}  RMS {np.sqrt(np.mean(d ** 2)):.3g} rad/s"
                  f"  (first {TEST_WINDOW:g} s: RMS {np.sqrt(np.mean(d[:n] ** 2)):.3g})")
        print(f"    bit speed peak to peak {np.ptp(r.bit_speed):.3g} rad/s")
    print()


def binary_version(binary) -> str:
    out = subprocess.run([str(binary), "--version"], capture_output=True, text=True)
    return (out.stdout or out.stderr).strip().splitlines()[0] if (out.stdout or out.stderr) else "?"


def fmu_run(binary, fmu: Path, t_end: float, inputs: dict, leave_out: str = ""):
    """(warnings, errors, result columns {name: array} or None, log, exit status) of one FMU alone, 1 ms steps."""
    r = ssp_hosts.run_omsimulator_fmu(binary, fmu, t_end, inputs, leave_out=leave_out)
    return r.warnings, r.errors, r.data, r.log, r.returncode


def print_errors(log: str, most: int = 3) -> None:
    """The distinct error messages of a log (temporary paths cut), with how often each came."""
    seen: dict = {}
    for x in log.splitlines():
        if x.startswith("error:"):
            key = re.sub(r"/tmp/\S+", "<tmp>", x[len("error:"):].strip())
            seen[key] = seen.get(key, 0) + 1
    for msg, n in list(seen.items())[:most]:
        print(f"    {n} x error: {msg[:300]}")


def fmi3_runs(binary, fmi2_binary, t_end: float) -> None:
    print(f"## The FMI 3.0 FMUs alone ({binary_version(binary)}), {t_end} s, step 1 ms\n")
    w, e, _, log, rc = fmu_run(fmi2_binary, BUILD / "fmi3" / "TopDrive.fmu", t_end, FMU_CASES["TopDrive"][0])
    print(f"  TopDrive (FMI 3.0) in {binary_version(fmi2_binary)}: {w} warnings, {e} errors, exit status {rc}")
    for x in log.splitlines():
        if x.startswith("warning:"):
            print(f"    {x[:200]}")
    for model, (inputs, output) in FMU_CASES.items():
        w, e, ref, log, rc = fmu_run(fmi2_binary, BUILD / "fmi2" / f"{model}.fmu", t_end, inputs)
        print(f"  {model} (FMI 2.0) in {binary_version(fmi2_binary)}, every signal recorded: {w} warnings, {e} errors, "
              f"exit status {rc}")
        print_errors(log)
        for leave_out in ("", ".*node_speed.*"):
            w, e, data, log, rc = fmu_run(binary, BUILD / "fmi3" / f"{model}.fmu", t_end, inputs, leave_out)
            how = f"oms_removeSignalsFromResults(model, \"{leave_out}\")" if leave_out else "every signal recorded"
            rows = "no result file" if data is None else f"{len(data['time'])} rows, {len(data) - 1} signals"
            line = f"  {model} (FMI 3.0), {how}: {w} warnings, {e} errors, exit status {rc}, {rows}"
            col = f"m.root.fmu.{output}"
            if data is not None and len(data["time"]) and ref is not None and col in data:
                n = min(len(ref["time"]), len(data["time"]))
                line += f"; {output} vs the FMI 2.0 FMU in {binary_version(fmi2_binary)}: max " \
                        f"{np.max(np.abs(data[col][:n] - ref[col][:n])):.3g} over {n} rows"
            print(line)
            print_errors(log)
    print()


def drilling_system_runs(binary, t_end: float) -> None:
    from drillstring.fmi import native_build
    from drillstring.model.parameters import parameter

    spec = parameter("topdrive.controller")
    print(f"## The DrillingSystem FMU alone (FMI 2.0, {binary_version(binary)}), Fig. 6 case, {t_end:g} s, "
          "step 10 ms\n")
    with tempfile.TemporaryDirectory(prefix="oms_ds_") as tmp:
        (fmu,) = [p for p in native_build.build(Path(tmp), only=["DrillingSystem"], quiet=True)
                  if p.parent.name == "fmi2"]
        for name, code in zip(spec.choices, spec.fmu_codes):
            values = {"speed_setpoint": 7.33, "wob": 40e3, "friction_speed": 1, "controller": code}
            run, diff, ref = ssp_hosts.omsimulator_against_fmpy(binary, fmu, values, t_end, 0.01)
            print(f"  controller = {code} ({name}): {run.warnings} warnings, {run.errors} errors, exit status "
                  f"{run.returncode}; bit speed peak to peak {np.ptp(ref['bit_speed']):.3g} rad/s")
            print_errors(run.log)
            print("    vs fmpy, max |difference| / peak: " + ", ".join(f"{k} {v:.2g}" for k, v in diff.items()))
    print()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--omsimulator", default=os.environ.get("OMSIMULATOR"), help="OMSimulator v3.0.0 (env OMSIMULATOR)")
    ap.add_argument("--fmi3", default=os.environ.get("OMSIMULATOR_FMI3"),
                    help="an OMSimulator that imports FMI 3.0, e.g. master acb56d9d (env OMSIMULATOR_FMI3)")
    ap.add_argument("--t-end", type=float, default=ssp.STOP_TIME)
    ap.add_argument("--fmu-t-end", type=float, default=10.0)
    a = ap.parse_args()
    if not a.omsimulator:
        ap.error("give --omsimulator PATH (or set OMSIMULATOR): OMSimulator is not installable from the registries")
    system.ensure_ssp()
    ssp_runs(a.omsimulator, a.t_end)
    drilling_system_runs(a.omsimulator, a.t_end)
    if a.fmi3:
        ssp_runs(a.fmi3, a.t_end)
        fmi3_runs(a.fmi3, a.omsimulator, a.fmu_t_end)


if __name__ == "__main__":
    from _results import record

    with record("omsimulator", "OMSimulator: the drilling-system SSP, the DrillingSystem FMU and the FMI 3.0 FMUs"):
        main()
