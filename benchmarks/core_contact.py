"""Cost of the wall-contact solve per internal step, in one run beside the vertical paper case.

The paper's FE string (64 + 32 elements, Fig. 6 start at 7.33 rad/s, 40 kN, 110 s, h = 0.5 ms, tridiagonal form)
vertical, and in wells where every interior node (95) touches the wall: a build from the surface to 60 deg
(kick-off 0) and straight holes; then the J well of the tests (kick-off at 500 m) and kick-off depths that
leave fewer nodes in contact.  Per case: CPU time per step (median of --repeat runs, the cases interleaved),
the ratio to the vertical case, face solves (iterations) per step (mean, max, histogram), the share of steps
with stuck contact nodes.  Then the top drive (set-point 7.33 rad/s from rest) with every controller (stiff,
soft_speed, soft_torque, z_torque: their filters and torque feedback) on the vertical string, and the stiff one in
the J well, each against the stiff top drive's vertical case.  The installed core (pip install -e .) is measured, as the package uses it.

With ``--baseline REV`` (default: the commit before the contact solve) the vertical case is also run on that
revision's core (its sources from git, compiled -O2 like the package), alternating process by process with the
current one: does the vertical step keep its speed?

    python benchmarks/core_contact.py [--repeat 5] [--t-end 110] [--baseline 15c4016]
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def cases():
    """{name: (well or None, top-drive controller or None, modal form)}."""
    from drillstring.model.topdrive import CONTROLLERS
    from drillstring.model.well import Hole, Profile, Survey, Well

    deg = math.radians
    out = {"vertical (no well)": (None, None, False)}
    out["build from surface to 60 deg"] = (Well(Profile(kickoff_depth=0.0, hold_inclination=deg(60.0)), Hole()), None,
                                           False)
    for inc in (30.0, 80.0):
        out[f"straight hole at {inc:g} deg"] = (Well(Survey([0.0, 2150.0], [deg(inc)] * 2, [0.0, 0.0]), Hole()), None,
                                                False)
    for kop in (500.0, 1200.0, 1800.0):
        out[f"J well, kick-off {kop:g} m"] = (Well(Profile(kickoff_depth=kop, hold_inclination=deg(60.0)),
                                                   Hole(shoe_depth=800.0)), None, False)
    out["vertical, modal form"] = (None, None, True)   # the form the DrillString FMU ships where no well is set
    for c in CONTROLLERS:   # "stiff" first: the top-drive cases' reference
        out[f"top drive ({c}), vertical"] = (None, c, False)
    out["top drive (stiff), J well 500 m"] = (out["J well, kick-off 500 m"][0], "stiff", False)
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--t-end", type=float, default=110.0)
    ap.add_argument("--baseline", default="15c4016", help="git revision for the vertical comparison ('' : none)")
    args = ap.parse_args()
    if args.baseline:
        baseline(args.baseline, args.repeat, args.t_end)
    from drillstring import core as K
    from drillstring.integrate.stepper import Stepper
    from drillstring.model.damping import Rayleigh
    from drillstring.model.fe import fe_system
    from drillstring.model.friction import BitRockFriction
    from drillstring.model.geometry import paper_string

    g = paper_string()
    system = fe_system(g, Rayleigh.from_ratio(0.03))
    from drillstring.model.topdrive import TopDriveParams

    steppers = {name: Stepper(system, BitRockFriction(), contact=None if w is None else w.contact(g),
                              topdrive=None if c is None else TopDriveParams.for_string(g, controller=c), modal=modal)
                for name, (w, c, modal) in cases().items()}
    n = int(round(args.t_end / 5e-4))
    om, wb, ld = np.array([7.33]), np.array([40e3]), np.zeros(1)
    cpu = {name: [] for name in steppers}
    for _ in range(args.repeat):   # interleaved: the machine's load affects every case alike
        for name, st in steppers.items():
            st.reset(7.33)
            c = time.thread_time()
            st._run(n, om, wb, ld)
            cpu[name].append(time.thread_time() - c)
    print(f"dscore {K.LIBRARY_PATH.rsplit('/', 1)[-1]}; paper FE string 64+32, Fig. 6 start (7.33 rad/s, 40 kN), "
          f"{args.t_end:g} s = {n} steps at h = 0.5 ms; CPU time per step, median of {args.repeat} interleaved runs; "
          "the top-drive cases: set-point 7.33 rad/s from rest, each controller's default tuning (docs/topdrive.md), "
          "ratio to the stiff top drive's vertical case")
    base_prescribed = float(np.median(cpu["vertical (no well)"])) / n
    base_td = float(np.median(cpu["top drive (stiff), vertical"])) / n
    print(f"{'case':34s} {'contact':>7s} {'ns/step':>8s} {'ratio':>6s} {'contact ns/step':>15s} "
          f"{'iter/step':>9s} {'max':>4s} {'stuck steps':>11s}  iterations per step: steps")
    for name, st in steppers.items():
        per = float(np.median(cpu[name])) / n
        base = base_td if name.startswith("top drive") else base_prescribed
        ts, _ = st.contact_node_bounds()
        it = st.contact_iterations
        mean = it["total"] / it["steps"] if it["steps"] else 0.0
        hist = _histogram(st, n, om, wb, ld) if st.contact is not None else {}
        stuck = _stuck_share(st, n, om, wb, ld) if st.contact is not None else 0.0
        print(f"{name:34s} {int((ts > 0).sum()):7d} {per * 1e9:8.1f} {per / base:6.2f} {(per - base) * 1e9:15.1f} "
              f"{mean:9.4f} {it['max']:4d} {stuck:11.3f}  " + ", ".join(f"{k}: {v}" for k, v in hist.items()))


VERTICAL = """
import sys, time, numpy as np
from drillstring import core as K
from drillstring.integrate.stepper import Stepper
from drillstring.model.damping import Rayleigh
from drillstring.model.fe import fe_system
from drillstring.model.friction import BitRockFriction
from drillstring.model.geometry import paper_string
st = Stepper(fe_system(paper_string(), Rayleigh.from_ratio(0.03)), BitRockFriction())
n = int(round(float(sys.argv[1]) / 5e-4))
st.reset(7.33)
c = time.thread_time()
st._run(n, np.array([7.33]), np.array([40e3]), np.zeros(1))
print((time.thread_time() - c) / n * 1e9, st.bit_speed, K.LIBRARY_PATH)
"""


def baseline(rev: str, repeat: int, t_end: float) -> None:
    """The vertical paper case on revision ``rev``'s core and on the current one, in alternating processes."""
    root = Path(__file__).resolve().parents[1]
    tmp = Path(tempfile.mkdtemp())
    subprocess.run(f"git -C {root} archive {rev} fmu_src | tar -x -C {tmp}", shell=True, check=True)
    core = tmp / "fmu_src" / "drillstring" / "core"
    lib = tmp / "libdscore_baseline.so"
    subprocess.run(["cc", "-std=c99", "-O2", "-fPIC", "-shared", "-o", str(lib), *map(str, sorted(core.glob("*.c"))),
                    "-lm"], check=True)
    runs = {"baseline": [], "current": []}
    for _ in range(repeat):
        for name in runs:
            env = dict(os.environ)
            if name == "baseline":
                env.update(PYTHONPATH=str(tmp / "fmu_src"), DRILLSTRING_DSCORE_LIB=str(lib))
            out = subprocess.run([sys.executable, "-c", VERTICAL, str(t_end)], env=env, cwd=tmp, capture_output=True,
                                 text=True, check=True).stdout.split()
            runs[name].append((float(out[0]), out[1]))
    same = {b for _, b in runs["baseline"]} == {b for _, b in runs["current"]}
    b, c = (float(np.median([x for x, _ in runs[k]])) for k in ("baseline", "current"))
    print(f"vertical paper case, {t_end:g} s, CPU ns/step (median of {repeat} alternating processes): baseline {rev} "
          f"{b:.1f}, current {c:.1f} (ratio {c / b:.3f}); final bit speed identical: {same}")


def _histogram(st, n, om, wb, ld) -> dict:
    """Face solves per step over one run (stepped one at a time, untimed)."""
    st.reset(7.33)
    counts = {}
    for _ in range(n):
        st._run(1, om, wb, ld)
        k = st.contact_iterations["last"]
        counts[k] = counts.get(k, 0) + 1
    return dict(sorted(counts.items()))


def _stuck_share(st, n, om, wb, ld) -> float:
    """Share of the steps that end with at least one stuck contact node (sampled every 10 steps)."""
    st.reset(7.33)
    hits = 0
    for _ in range(n // 10):
        st._run(10, om, wb, ld)
        hits += st.stuck_contact_nodes > 0
    return hits / (n // 10)


if __name__ == "__main__":
    from _results import record

    with record("core_contact", "C core: the wall-contact solve per step (paper string in deviated wells)",
                note="Ratios: CPU time per step over the vertical tridiagonal case's (the top-drive cases: over the "
                     "stiff top drive's vertical case) in the same run; target for the deviated cases <= 3x. The "
                     "machine is shared with other jobs (the load average is in the header): absolute figures move "
                     "with it, the ratios of the interleaved cases much less."):
        main()
