"""fmusim (Reference-FMUs, vendored in tests/hosts/fmusim) runs of every native FMU, recorded in
docs/results/fmusim.md.

    python build_fmu.py && python benchmarks/fmusim_runs.py

For each case of tests/native/test_native_fmusim.py (FMI 2.0 and 3.0, 20 s at 0.01 s): the fmusim command line,
its exit status and log, and its result file against fmpy's run of the same FMU (build/fmi2, build/fmi3) with the
same start values: (a) the inputs given at every communication point (both hosts apply the same values: the test's
set-up), as printed (fmusim's 16 digits) and as the largest difference relative to the output's peak; (b) the
constant inputs given at 0 and 20 s only, which fmpy interpolates as w0 v0 + w1 v1 (a constant moves by an ulp).
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _load(path: Path, name: str):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def largest_difference(got: dict, ref) -> tuple[float, str, int]:
    """(the largest |fmusim - fmpy| relative to the output's peak, that output, the number of outputs whose
    printed values differ)."""
    worst, where, differing = 0.0, "-", 0
    for name, cells in got.items():
        a = np.concatenate(cells)
        b = np.ravel(ref[name])
        printed = np.array([float(f"{x:.16g}") for x in b])
        differing += not np.array_equal(a, printed)
        rel = np.abs(a - b).max() / max(np.abs(b).max(), np.finfo(float).tiny)
        if rel > worst:
            worst, where = rel, name
    return worst, where, differing


def run_case(tests, exe: Path, case: str, fmi: int, work: Path) -> None:
    from fmpy import simulate_fmu

    model, inputs, start, _ = tests.CASES[case]
    fmu = ROOT / "build" / f"fmi{fmi}" / f"{model}.fmu"
    table = tests.input_table(inputs)
    done, got = tests.run_fmusim(exe, fmu, table, start, work)
    print(f"## {case}, {model} FMI {fmi}.0\n")
    args = [Path(a).name if a.startswith(str(work)) else a for a in done.args[1:-1]]   # input.csv, result.csv
    print("  " + " ".join(["fmusim", *args, fmu.relative_to(ROOT).as_posix()]))
    log = (done.stdout + done.stderr).strip()
    print(f"    exit status {done.returncode}; log at warning level: {log or 'empty'}")
    ref = simulate_fmu(str(fmu), stop_time=tests.STOP, output_interval=tests.INTERVAL, input=table,
                       start_values=start)
    worst, where, differing = largest_difference(got, ref)
    print(f"    (a) inputs at every point: {len(got['time'])} rows x {len(got) - 1} outputs; outputs whose printed "
          f"values differ from fmpy's: {differing}; largest difference {worst:.1e} of the peak ({where})")
    if not any(callable(v) for v in inputs.values()):
        two = table[[0, -1]]
        done2, got2 = tests.run_fmusim(exe, fmu, two, start, work)
        ref2 = simulate_fmu(str(fmu), stop_time=tests.STOP, output_interval=tests.INTERVAL, input=two,
                            start_values=start)
        worst2, where2, differing2 = largest_difference(got2, ref2)
        print(f"    (b) inputs at 0 and {tests.STOP:g} s, fmpy interpolating: outputs differing {differing2}; "
              f"largest difference {worst2:.1e} of the peak ({where2})")
    print()


def main() -> None:
    missing = [p for p in (ROOT / "build" / "fmi2", ROOT / "build" / "fmi3") if not p.is_dir()]
    if missing:
        sys.exit(f"{missing[0]} not found: run python build_fmu.py first")
    sys.path.insert(0, str(ROOT / "tests" / "native"))
    tests = _load(ROOT / "tests" / "native" / "test_native_fmusim.py", "test_native_fmusim")
    host = _load(tests.HOST, "fmusim_build")
    with tempfile.TemporaryDirectory(prefix="fmusim_runs_") as td:
        exe = host.build(td)
        version = subprocess.run([str(exe), "--version"], capture_output=True, text=True).stdout.strip()
        print(f"{version}, built from tests/hosts/fmusim (Reference-FMUs {host.UPSTREAM_COMMIT})\n")
        for case in tests.CASES:
            for fmi in (2, 3):
                run_case(tests, exe, case, fmi, Path(td))


if __name__ == "__main__":
    from _results import record

    with record("fmusim", "fmusim: every native FMU against fmpy"):
        main()
