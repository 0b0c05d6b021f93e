#!/usr/bin/env python
"""The stability map `map_rotary_speed_wob` (1302 grid runs + 16 paper points, 110 s each) on a
LocalCluster, against the core's own time for the same runs.

    python benchmarks/sweep_map.py                      # the full map, 2 workers
    python benchmarks/sweep_map.py --every 10           # every 10th run (a spread subset), while developing
    python benchmarks/sweep_map.py --every 10 --reference   # also the reference path on the same runs

The cluster is started and warmed (``warm_up`` on every worker) before the clock starts; the timed part
is ``run_sweep`` into an empty folder: submission, runs, Parquet parts and their compaction, map and
summary.  Then, on the same workers, the core alone for the same runs: the same stepper form, one
``ds_stepper_advance`` call over each whole run (no recording, no analysis).

Printed per run, as CPU times (a shared machine stretches wall times more than CPU times): core (the
core-only time), recording (the rest of the simulation: inputs, the call per sample, the copy into the
block, the channels), analysis (``run_metrics``), I/O (Parquet, on the client), map and summary,
scheduling (the rest of the CPU time of the workers: tasks, transfer, and of the client: scheduler,
collection), their total over the core; then the ratio of the sweep's wall time to the core-only time
divided by the workers (target <= 1.5).  ``--reference`` runs the same runs through
``execute_reference_run`` (every channel and observation point in the tridiagonal form, one run per
task: the path before the fast one) and prints its split and whether the verdicts agree.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "map_rotary_speed_wob.toml"


def core_only(specs) -> list:
    """CPU seconds of the core alone for each run: its stepper form, one advance call over the run."""
    from drillstring.integrate.simulate import _inputs
    from drillstring.sweeps import runner as S

    out = []
    for s in specs:
        c = s.case
        st = S._stepper(c, S.run_form(c))
        st.reset()
        _, _, om, wb, ld = _inputs(st, c.rotary_speed, c.wob, None, c.t_end, c.sample_rate)
        t0 = time.thread_time()
        st._run(om.size, om, wb, ld)
        out.append(time.thread_time() - t0)
    return out


def _cpu() -> float:
    return time.process_time()


def timed_sweep(sweep, client, out: Path, **kw) -> dict:
    """Wall and CPU time of ``run_sweep`` into an empty folder: the client process (scheduler, collection,
    Parquet, outputs) and the workers (everything they did, runs or not)."""
    from drillstring.sweeps import runner as S

    w0 = sum(client.run(_cpu).values())
    t0, c0 = time.perf_counter(), time.process_time()
    res = S.run_sweep(sweep, out, client=client, progress=False, **kw)
    wall, client_cpu = time.perf_counter() - t0, time.process_time() - c0
    worker_cpu = sum(client.run(_cpu).values()) - w0
    rows = res.rows
    assert len(rows) == len(sweep.runs) and all(r["status"] == "ok" for r in rows), "some runs failed"
    return {"wall": wall, "rows": rows, "io": res.io_s, "outputs": res.outputs_s, "workers": res.workers,
            "client_cpu": client_cpu, "worker_cpu": worker_cpu}


def split(t: dict, core: float | None) -> str:
    """CPU time per run [ms] by part (core None: core and recording as one) and its total; scheduling is
    the rest of the CPU time of the workers (tasks, transfer) and of the client (scheduler, collection)."""
    rows = t["rows"]
    sim = sum(r["simulate_s"] for r in rows)
    ana = sum(r["analysis_s"] for r in rows)
    parts = {"core": core, "recording": sim - core} if core is not None else {"core and recording": sim}
    parts.update({"analysis": ana, "I/O (Parquet)": t["io"], "map and summary": t["outputs"],
                  "scheduling": t["worker_cpu"] - sim - ana + t["client_cpu"] - t["io"] - t["outputs"]})
    ms = 1e3 / len(rows)
    total = sum(parts.values())
    body = ", ".join(f"{k} {v * ms:.1f}" for k, v in parts.items())
    out = f"per run [ms]: {body}; total {total * ms:.1f}"
    return out + (f" = {total / core:.2f} x the core" if core is not None else "")


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--every", type=int, default=1, help="time every n-th run of the map (1: the full map)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--reference", action="store_true", help="also time the reference path on the same runs")
    args = ap.parse_args()
    from drillstring.sweeps import runner as S

    load = os.getloadavg()
    t0 = time.perf_counter()
    full = S.load_sweep(SCENARIO)
    t_load = time.perf_counter() - t0
    sweep = S.Sweep(full.scenario, full.runs[::args.every], full.map, full.hysteresis, full.paper_protocol)
    n = len(sweep.runs)
    print(f"{sweep.name}: {n} of {len(full.runs)} runs (every {args.every}), {args.workers} workers; "
          f"load average at start {load[0]:.2f} on {os.cpu_count()} cores; loading the scenario took {t_load:.2f} s")
    t0 = time.perf_counter()
    client, cluster = S.start_client(workers=args.workers)
    client.run(S.warm_up)
    t_start = time.perf_counter() - t0
    print(f"cluster start and warm-up {t_start:.2f} s (not in the sweep's wall time)")
    try:
        with tempfile.TemporaryDirectory() as tmp:
            fast = timed_sweep(sweep, client, Path(tmp) / "fast")
            batches = [sweep.runs[i::args.workers] for i in range(args.workers)]
            core = sum(sum(x) for x in client.gather(client.map(core_only, batches, pure=False)))
            forms = sorted({r["form"] for r in fast["rows"]})
            print(f"fast path (forms {', '.join(forms)}): {fast['wall']:.2f} s wall for {n} runs "
                  f"(Parquet {fast['io']:.2f} s CPU, map and summary {fast['outputs']:.2f} s CPU); "
                  f"{1e3 * fast['wall'] * fast['workers'] / n:.1f} ms wall per run and worker")
            print("  " + split(fast, core))
            ratio = fast["wall"] / (core / fast["workers"])
            print(f"core alone for the same runs: {core:.2f} s CPU ({1e3 * core / n:.1f} ms per run), "
                  f"/ {fast['workers']} workers = {core / fast['workers']:.2f} s")
            print(f"ratio wall / (core / workers): {ratio:.2f} (target <= 1.5); "
                  f"full map of 1318 runs at this rate: {fast['wall'] * len(full.runs) / n:.1f} s")
            if args.reference:
                ref = timed_sweep(sweep, client, Path(tmp) / "reference", runner=S.execute_reference_run,
                                  batch_size=1)
                print(f"reference path (tridiagonal, every channel, one run per task): {ref['wall']:.2f} s wall; "
                      f"{1e3 * ref['wall'] * ref['workers'] / n:.1f} ms wall per run and worker")
                print("  " + split(ref, None))
                key = lambda r: (r["kind"], r["friction_speed"], r["rotary_speed"], r["wob"])  # noqa: E731
                a = {key(r): r for r in fast["rows"]}
                same = all(a[key(r)][k] == r[k] for r in ref["rows"]
                           for k in ("stick_slip", "stick_events", "micro_slips", "backward_rotation"))
                print(f"verdicts, stick events, micro-slips, backward rotation identical: {same}; "
                      f"speed-up of the wall {ref['wall'] / fast['wall']:.2f}x")
    finally:
        client.close()
        cluster.close()
    return 0


if __name__ == "__main__":
    from _results import record

    with record("sweep_map*", "Stability map map_rotary_speed_wob on dask.distributed"):
        sys.exit(main())
