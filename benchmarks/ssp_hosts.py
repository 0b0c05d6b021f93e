"""libcosim and Ecos on build/DrillingSystem_osp.ssp, recorded in docs/results/ssp_hosts.md.

    python benchmarks/ssp_hosts.py [--t-end 110]

Each host as a user runs it (libcosimpy's ``CosimExecution.from_ssp_file``, ecospy's ``EcosSimulation``;
:mod:`drillstring.cosim.ssp_hosts`), the file's step and bound set (fig6_stiff, set-point and WOB held
from t0): warnings and errors in its log, and the bit speed against our master's Jacobi run of
DrillingSystem.ssp and against the monolithic truth.  Then the same with a z_torque TopDrive: the set
``drillstring tune --ssp-set z.ssv --controller z_torque`` writes for the paper's string over fig6_stiff
(:func:`drillstring.studies.system.write_tuned_ssp`), our master's Jacobi run of it against its truth too.
OMSimulator: benchmarks/omsimulator_runs.py.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import tempfile
import time
from pathlib import Path

import numpy as np

from drillstring import cli
from drillstring.cosim import ssp, ssp_hosts
from drillstring.studies import system

TEST_WINDOW = 20.0   # s, the run tests/test_ssp_hosts.py makes


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--t-end", type=float, default=ssp.STOP_TIME)
    a = ap.parse_args()
    path = system.ensure_ssp()
    refs = system.host_references(path, t_end=a.t_end)
    host_runs(ssp.DEFAULT_SET, ssp.osp_path(path), refs, a.t_end)
    with tempfile.TemporaryDirectory(prefix="ssp_tuned_") as tmp:
        ssv = Path(tmp) / "z.ssv"
        with contextlib.redirect_stdout(io.StringIO()):   # its table: docs/topdrive.md
            assert cli.main(["tune", "--ssp-set", str(ssv), "--controller", "z_torque"]) == 0
        tuned, name, case = system.write_tuned_ssp(Path(tmp) / "z_torque.ssp", ssv)
        refs = system.host_references(tuned, name, a.t_end, case)
        d = refs["master"] - refs["truth"]
        print(f"\n\n{name} (drillstring tune --ssp-set z.ssv --controller z_torque): our master (Jacobi) vs the "
              f"monolithic truth: max {np.max(np.abs(d)):.3g}  RMS {np.sqrt(np.mean(d ** 2)):.3g} rad/s")
        host_runs(name, ssp.osp_path(tuned), refs, a.t_end)


def host_runs(name, osp, refs, t_end) -> None:
    print(f"{name}, {t_end} s, step {refs['step']} s; bit speed of the truth: peak to peak "
          f"{np.ptp(refs['truth']):.3g} rad/s")
    n_test = int(round(TEST_WINDOW / refs["step"]))
    for host in ssp_hosts.HOSTS[1:]:
        t = time.perf_counter()
        r = ssp_hosts.run_in_python(host, osp, t_end)
        wall = time.perf_counter() - t
        print(f"\n{host}: {r.command}\n  {r.warnings} warnings, {r.errors} errors, {len(r.bit_speed)} steps, "
              f"wall {wall:.1f} s")
        for k, what in (("master", "our master (Jacobi)"), ("truth", "the monolithic truth")):
            d = r.bit_speed - refs[k]
            print(f"  bit speed vs {what:22s} max {np.max(np.abs(d)):.3g}  RMS {np.sqrt(np.mean(d ** 2)):.3g} rad/s"
                  f"  (first {TEST_WINDOW:g} s: RMS {np.sqrt(np.mean(d[:n_test] ** 2)):.3g})")


if __name__ == "__main__":
    from _results import record

    with record("ssp_hosts", "DrillingSystem_osp.ssp in libcosim and Ecos (stiff and a tuned z_torque top drive)"):
        main()
