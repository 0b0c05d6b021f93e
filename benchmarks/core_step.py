#!/usr/bin/env python
"""ns per step of the C core's stepper (the paper's 110 s case), portable -O2 build.

    python benchmarks/core_step.py [--flags "-O3 -march=native"] [--repeat 5]

Compiles the C core (fmu_src/drillstring/core/ds*.c) with the given flags (default the portable "-O2" the FMUs
ship) into a temporary library, loads it through DRILLSTRING_DSCORE_LIB, and times one ds_stepper_advance
call over the whole 110 s (220000 steps of 0.5 ms, inputs held: Fig. 6 start, 7.33 rad/s and 40 kN applied
at once) at 96 and 2000 elements, median of --repeat runs.  Prints ns per step (wall clock and thread CPU time: the machine may be shared), the real-time factor and
the setup time (Stepper construction: factorisation, or the modal basis).  Then the cost per step against the
element count (96 to 4000, both forms, CPU time of 2 s runs) with each form's set-up, plotted into
docs/results/core_step_elements.png.  With --baseline REV: only the modal form's kernel and set-up against
revision REV's core (alternating processes; docs/results/core_step_baseline_REV.md).
"""

from __future__ import annotations

import argparse
import os
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = sorted((ROOT / "fmu_src" / "drillstring" / "core").glob("ds*.c"))   # the core's C files (not _dscore_pyinit.c)


def use_core_build(flags: str = "-O2") -> Path:
    """Compile the C core with ``flags`` into a temporary library and make this process's drillstring load it
    (call before importing drillstring).  Returns the library's path."""
    lib = Path(tempfile.mkdtemp()) / "libdscore_bench.so"
    cc = os.environ.get("CC", "cc")
    subprocess.run([cc, "-std=c99", *shlex.split(flags), "-fPIC", "-shared", "-o", str(lib), *map(str, SRC), "-lm"],
                   check=True)
    os.environ["DRILLSTRING_DSCORE_LIB"] = str(lib)
    sys.path.insert(0, str(ROOT / "fmu_src"))
    return lib


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--flags", default="-O2")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--t-end", type=float, default=110.0)
    ap.add_argument("--baseline", default="", help="git revision: only compare the modal form (kernel and set-up) "
                    "with that revision's core, in alternating processes")
    args = ap.parse_args()
    if args.baseline:
        baseline(args.baseline, args.repeat)
        return
    cc = os.environ.get("CC", "cc")
    lib = use_core_build(args.flags)
    import ctypes as C

    import numpy as np

    from drillstring import core as K
    from drillstring.model.damping import Rayleigh
    from drillstring.model.fe import fe_system
    from drillstring.model.friction import BitRockFriction
    from drillstring.model.geometry import paper_string
    from drillstring.integrate.stepper import HF_THETA, Stepper

    assert Path(K.LIBRARY_PATH) == lib, K.LIBRARY_PATH
    print(f"dscore built with: {cc} -std=c99 {args.flags}; {args.t_end:g} s at h = 0.5 ms, median of {args.repeat}")
    for pe, ce in ((64, 32), (1334, 666)):
        for theta, modal in ((0.5, False), (HF_THETA, False), (0.5, True), (HF_THETA, True)):
            t = time.perf_counter()
            st = Stepper(fe_system(paper_string(pe, ce), Rayleigh.from_ratio(0.03)), BitRockFriction(), theta=theta,
                         modal=modal)
            setup = time.perf_counter() - t
            n = int(round(args.t_end / st.h))
            om, wb, ld = np.array([7.33]), np.array([40e3]), np.zeros(1)
            times, cpu = [], []
            for _ in range(args.repeat):
                st.reset(7.33)
                t, c = time.perf_counter(), time.thread_time()
                st._run(n, om, wb, ld)
                times.append(time.perf_counter() - t)
                cpu.append(time.thread_time() - c)
            med = float(np.median(times))
            med_cpu = float(np.median(cpu))
            form = "modal      " if modal else "tridiagonal"
            print(f"{pe + ce:5d} elements, {form}, theta {theta:.2f}: {med / n * 1e9:8.1f} ns/step, "
                  f"real-time factor {args.t_end / med:8.0f}x (CPU time: {med_cpu / n * 1e9:7.1f} ns/step), "
                  f"setup {setup * 1e3:7.1f} ms  "
                  f"(runs: {', '.join(f'{x:.3f}' for x in times)} s)")

    sweep(args.repeat)


MODAL_RUN = """
import sys, time, numpy as np
from drillstring.integrate.stepper import Stepper
from drillstring.model.damping import Rayleigh
from drillstring.model.fe import fe_system
from drillstring.model.friction import BitRockFriction
from drillstring.model.geometry import paper_string
out = []
for pe, ce, t_end in ((64, 32, 50.0), (1334, 666, 2.5)):
    system = fe_system(paper_string(pe, ce), Rayleigh.from_ratio(0.03))
    c = time.thread_time()
    st = Stepper(system, BitRockFriction(), modal=True)
    setup = time.thread_time() - c
    n = int(round(t_end / st.h))
    st.reset(7.33)
    c = time.thread_time()
    st._run(n, np.array([7.33]), np.array([40e3]), np.zeros(1))
    out += [(time.thread_time() - c) / n * 1e9, setup * 1e3]
print(*out)
"""


def baseline(rev: str, repeat: int) -> None:
    """The modal form at 96 and 2000 elements (CPU ns per step of the Fig. 6 start, set-up in ms) on revision
    ``rev``'s core and on the current one (both -O2), in alternating processes."""
    import numpy as np

    tmp = Path(tempfile.mkdtemp())
    subprocess.run(f"git -C {ROOT} archive {rev} fmu_src | tar -x -C {tmp}", shell=True, check=True)
    libs = {"baseline": tmp / "libdscore_baseline.so", "current": tmp / "libdscore_current.so"}
    for name, src in (("baseline", tmp / "fmu_src" / "drillstring" / "core"), ("current", SRC[0].parent)):
        subprocess.run(["cc", "-std=c99", "-O2", "-fPIC", "-shared", "-o", str(libs[name]),
                        *map(str, sorted(src.glob("ds*.c"))), "-lm"], check=True)
    runs = {name: [] for name in libs}
    for _ in range(repeat):
        for name, lib in libs.items():
            env = dict(os.environ, DRILLSTRING_DSCORE_LIB=str(lib),
                       PYTHONPATH=str((tmp if name == "baseline" else ROOT) / "fmu_src"))
            out = subprocess.run([sys.executable, "-c", MODAL_RUN], env=env, cwd=tmp, capture_output=True, text=True,
                                 check=True).stdout.split()
            runs[name].append([float(x) for x in out])
    med = {name: np.median(np.array(r), axis=0) for name, r in runs.items()}
    print(f"modal form, CPU time, median of {repeat} alternating processes: baseline {rev} / current")
    for i, n_el in enumerate((96, 2000)):
        (bk, bs), (ck, cs) = med["baseline"][2 * i:2 * i + 2], med["current"][2 * i:2 * i + 2]
        print(f"{n_el:5d} elements: kernel {bk:8.1f} / {ck:8.1f} ns/step (ratio {ck / bk:.3f}), "
              f"set-up {bs:8.1f} / {cs:8.1f} ms (ratio {cs / bs:.3f})")


SWEEP_ELEMENTS = (96, 192, 384, 750, 1000, 1500, 2000, 3000, 4000)


def sweep(repeat: int, t_end: float = 2.0) -> None:
    """Cost per step (thread CPU time, median of ``repeat`` runs of ``t_end`` s from the Fig. 6 start) against the
    element count (the paper string split 2:1 between pipe and collars), both forms at theta 1/2; the plot goes to
    docs/results/core_step_elements.png."""
    import time

    import numpy as np

    from drillstring.model.damping import Rayleigh
    from drillstring.model.fe import fe_system
    from drillstring.model.friction import BitRockFriction
    from drillstring.model.geometry import paper_string
    from drillstring.integrate.stepper import Stepper

    print(f"cost per step against the element count ({t_end:g} s runs, CPU time, median of {repeat}; setup = "
          "Stepper construction)")
    cost = {False: [], True: []}
    for n_el in SWEEP_ELEMENTS:
        pe = round(n_el * 2 / 3)
        system = fe_system(paper_string(pe, n_el - pe), Rayleigh.from_ratio(0.03))
        for modal in (False, True):
            c = time.thread_time()
            st = Stepper(system, BitRockFriction(), modal=modal)
            setup = time.thread_time() - c
            n = int(round(t_end / st.h))
            runs = []
            for _ in range(repeat):
                st.reset(7.33)
                c = time.thread_time()
                st._run(n, np.array([7.33]), np.array([40e3]), np.zeros(1))
                runs.append(time.thread_time() - c)
            cost[modal].append(float(np.median(runs)) / n)
            print(f"{n_el:5d} elements, {'modal      ' if modal else 'tridiagonal'}: {cost[modal][-1] * 1e9:8.1f} ns/step, "
                  f"setup {setup * 1e3:8.1f} ms")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for modal, label in ((False, "tridiagonal (LDL')"), (True, "modal")):
        ax.loglog(SWEEP_ELEMENTS, np.array(cost[modal]) * 1e6, "o-", label=label)
    ax.set_xlabel("elements")
    ax.set_ylabel("cost per internal step [us] (CPU time)")
    ax.set_title("C core, paper string, theta 1/2, portable -O2")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    out = ROOT / "docs" / "results" / "core_step_elements.png"
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    print(f"wrote {out.relative_to(ROOT)}")


if __name__ == "__main__":
    from _results import record

    with record("core_step*", "C core: cost per internal step (paper case, portable -O2 build)"):
        main()
