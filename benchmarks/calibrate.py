"""Benchmark: identifiability and wall time of ``drillstring calibrate`` on synthetic records.

For the paper's string (omega 5.24 rad/s, slip-rate reading; 60 s record) and the lab rig (scenarios/lab_rig.toml,
the disk as a point inertia; 20 s record): a record made with the model itself at known parameters (mu_s 0.62,
mu_k 0.41, decay 1.4, xi 0.05; the scenarios say 0.8, 0.5, 0.9, 0.03), 1 kHz, Gaussian noise of 2 % of each
channel's range, 5 encoder spikes; fitted on its first part from the scenario's values and Sobol starts spread over
the ranges, the rest held out; and the same without the torque-on-bit channel (what field surface data and a
downhole RPM sensor give).  Prints the recovery errors, the held-out feature errors and the wall time of each
4-parameter calibration (all the starts, on the machine's cores); writes docs/results/calibrate.md.
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402
from _results import record  # noqa: E402

from drillstring.calibrate.calibration import calibrate  # noqa: E402
from drillstring.calibrate.model import apply  # noqa: E402
from drillstring.calibrate.synthetic import synthetic_record  # noqa: E402
from drillstring.studies.scenario import load_scenario  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TRUTH = {"friction.mu_static": 0.62, "friction.mu_kinetic": 0.41, "friction.decay": 1.4, "damping.xi": 0.05}
TOLERANCE = {"friction.mu_static": 0.03, "friction.mu_kinetic": 0.03, "friction.decay": 0.03, "damping.xi": 0.10}
CASES = (   # label, scenario, case, record length [s], fit window, check window, channels left out of the record
    ("paper string (96 elements)", "scenarios/paper_rotary_speed.toml", "omega5.24-slip_rate", 60.0, "15:45", "45:60",
     ()),
    ("lab rig (10 elements + disk)", "scenarios/lab_rig.toml", None, 20.0, "2:14", "14:20", ()),
    ("paper string, no torque on bit (surface data and bit speed)", "scenarios/paper_rotary_speed.toml",
     "omega5.24-slip_rate", 60.0, "15:45", "45:60", ("bit_torque",)),
    ("lab rig, no torque on bit", "scenarios/lab_rig.toml", None, 20.0, "2:14", "14:20", ("bit_torque",)),
)


def without(path: Path, drop) -> Path:
    """The record with the channels ``drop`` left out."""
    raw = np.genfromtxt(path, delimiter=",", names=True)
    keep = [n for n in raw.dtype.names if n not in drop]
    np.savetxt(path, np.column_stack([raw[n] for n in keep]), delimiter=",", header=",".join(keep), comments="",
               fmt="%.9g")
    return path


def one(label, scenario, case_name, t_end, fw, cw, drop, tmp: Path):
    sc = load_scenario(ROOT / scenario, engine="core")
    case = sc.case(case_name) if case_name else sc.cases[0]
    rec = without(synthetic_record(apply(case, TRUTH), tmp / "record.csv", t_end), drop)
    cal = calibrate(rec, ROOT / scenario, "mu_static,mu_kinetic,decay,xi", fit_window=fw, check_window=cw,
                    out=tmp / "out", case_name=case_name)
    f = cal.fit
    print(f"## {label}: {t_end:g} s record, fit {fw} s, check {cw} s")
    print(f"wall time {f.wall:.1f} s for {f.evaluations} model runs on {os.cpu_count()} cores; "
          f"{'converged' if f.converged else 'NOT CONVERGED'} ({f.message})")
    print("| parameter | true | fitted | error | tolerance | std (Jacobian) | flags |")
    print("|---|---|---|---|---|---|---|")
    ok = True
    for name, tol in TOLERANCE.items():
        err = f.values[name] / TRUTH[name] - 1.0
        ok &= abs(err) <= tol
        print(f"| {name} | {TRUTH[name]:g} | {f.values[name]:.5g} | {100 * err:+.2f} % | {100 * tol:g} % | "
              f"{f.std[name]:.2g} | {', '.join(f.flags[name]) or '-'} |")
    print("| held-out feature | measured | predicted | error |")
    print("|---|---|---|---|")
    for k in ("stick_slip_period", "stuck_fraction", "bit_speed_peak", "bit_torque_mean", "surface_torque_p2p"):
        if k not in cal.errors["check window"]:
            continue
        m, s, e = cal.errors["check window"][k]
        print(f"| {k} | {m:.4g} | {s:.4g} | {100 * e:+.2f} % |")
    print("refined starts (start -> end, cost):")
    for start, end, cost, _ in f.starts:
        print("  " + ", ".join(f"{k.split('.')[-1]} {start[k]:.4g} -> {end[k]:.4g}" for k in f.names) + f"; {cost:.3g}")
    print(f"recovery within the tolerances: {'yes' if ok else 'NO'}")
    print()
    return ok, f.wall


def basin(tmp: Path):
    """Every start refined (the scenario's values, the friction-curve start, 8 Sobol points) on the lab rig's record:
    how many end within the tolerances."""
    sc = load_scenario(ROOT / "scenarios/lab_rig.toml")
    rec = synthetic_record(apply(sc.cases[0], TRUTH), tmp / "record.csv", 20.0)
    cal = calibrate(rec, ROOT / "scenarios/lab_rig.toml", "mu_static,mu_kinetic,decay,xi", fit_window="2:14",
                    out=tmp / "out", n_starts=8, n_best=10)
    print("## lab rig: every start refined (scenario values, friction-curve start, 8 Sobol points over the ranges)")
    print("| start: mu_s, mu_k, decay, xi | end: mu_s, mu_k, decay, xi | cost | within the tolerances |")
    print("|---|---|---|---|")
    hits = 0
    for start, end, cost, _ in cal.fit.starts:
        ok = all(abs(end[k] / TRUTH[k] - 1.0) <= tol for k, tol in TOLERANCE.items())
        hits += ok
        print("| " + ", ".join(f"{start[k]:.3g}" for k in TRUTH) + " | " + ", ".join(f"{end[k]:.4g}" for k in TRUTH)
              + f" | {cost:.3g} | {'yes' if ok else 'no'} |")
    print(f"{hits} of {len(cal.fit.starts)} starts end within the tolerances; the lowest cost is one of them: "
          f"{'yes' if all(abs(cal.fit.values[k] / TRUTH[k] - 1.0) <= t for k, t in TOLERANCE.items()) else 'NO'}")
    print()


def main():
    walls = []
    for args in CASES:
        with tempfile.TemporaryDirectory() as d:
            ok, wall = one(*args, Path(d))
            walls.append(wall)
    with tempfile.TemporaryDirectory() as d:
        basin(Path(d))
    print(f"4-parameter calibration of the 60 s record (paper string, all channels): {walls[0]:.1f} s wall "
          f"(target <= 60 s on 2 cores: {'met' if walls[0] <= 60.0 else 'missed'})")


if __name__ == "__main__":
    with record("calibrate", "drillstring calibrate: identifiability and wall time"):
        main()
