"""Sweep results as tables: the run store (``<out>/runs.parquet``, crash-safe part files) and the grids,
paper points and hysteresis curves the plots and summaries read from its rows.  No physics here."""

from __future__ import annotations

import json
import os
import time
import uuid
from pathlib import Path

import numpy as np

PAPER_ROTARY_SPEED_CASES = (2.09, 5.24, 7.33, 11.52)   # [rad/s] at 40 kN (Table 4)
PAPER_WOB_CASES = (10e3, 30e3, 40e3, 50e3)             # [N] at 6.3 rad/s (Table 5)

# swept key -> column of runs.parquet holding its value
KEY_COLUMNS = {"rotary_speed.value": "rotary_speed", "wob.value": "wob", "damping.xi": "xi",
               "topdrive.mode": "topdrive_mode", "topdrive.controller": "topdrive_mode",
               "friction.friction_speed": "friction_speed"}


# ------------------------------------------------------------------------------------------ storage
def _schema():
    import pyarrow as pa

    s, f, i, b = pa.string(), pa.float64(), pa.int64(), pa.bool_()
    cols = [("run_id", s), ("name", s), ("kind", s), ("status", s), ("error", s),
            ("engine", s), ("model", s), ("drive", s), ("topdrive_mode", s), ("friction_speed", s),
            ("rotary_speed", f), ("wob", f), ("xi", f), ("t_end", f), ("internal_step", f), ("sweep_json", s),
            ("chain", s), ("direction", s), ("step", i), ("prev_run_id", s),
            ("stuck_fraction", f), ("stuck_fraction_steady", f), ("stick_slip", b), ("ssi", f),
            ("bit_speed_peak", f), ("stick_slip_period", f), ("stick_events", i), ("micro_slips", i),
            ("backward_rotation", b),
            ("bit_speed_mean", f), ("bit_speed_std", f), ("bit_speed_p2p", f), ("bit_dominant_frequency_hz", f),
            ("pipe_speed_mean", f), ("pipe_speed_std", f), ("pipe_speed_p2p", f), ("pipe_dominant_frequency_hz", f),
            ("top_speed_mean", f), ("top_speed_std", f), ("surface_torque_max", f),
            ("form", s), ("wall_s", f), ("cpu_s", f), ("simulate_s", f), ("analysis_s", f), ("finished_at", f),
            ("worker_pid", i)]
    return pa.schema(cols)


METRIC_COLUMNS = ("stuck_fraction", "stuck_fraction_steady", "stick_slip", "ssi", "bit_speed_peak",
                  "stick_slip_period", "stick_events", "micro_slips", "backward_rotation", "bit_speed_mean", "bit_speed_std",
                  "bit_speed_p2p", "bit_dominant_frequency_hz", "pipe_speed_mean", "pipe_speed_std",
                  "pipe_speed_p2p", "pipe_dominant_frequency_hz", "top_speed_mean", "top_speed_std",
                  "surface_torque_max")


class ResultStore:
    """``<out>/runs.parquet``: a directory of Parquet part files (one per flush), each written to a
    hidden temporary file and renamed into place (atomic on POSIX), plus ``<out>/states/<id>.npy``
    (final states of chained runs, written the same way).  Rows are deduplicated by run id on
    reading (the latest ``finished_at`` wins)."""

    def __init__(self, out_dir, flush_rows: int = 8, flush_seconds: float = 5.0):
        self.out = Path(out_dir)
        self.dir = self.out / "runs.parquet"
        self.states = self.out / "states"
        self.dir.mkdir(parents=True, exist_ok=True)
        self.flush_rows = flush_rows
        self.flush_seconds = flush_seconds
        self.buffer: list = []
        self._last = time.monotonic()
        self.io_s = 0.0     # [s] CPU time of the calling thread in reading and writing part files
        self._rows = None   # run id -> row of the part files (read on the first rows())

    def parts(self) -> list:
        return sorted(p for p in self.dir.glob("part-*.parquet"))

    def rows(self) -> list:
        """All recorded rows (dicts), one per run id: the part files, read once; later writes of this
        store are added as they are made."""
        if self._rows is None:
            import pyarrow.parquet as pq

            t0 = time.thread_time()
            self._rows = {}
            for p in self.parts():
                self._keep(pq.read_table(p).to_pylist())
            self.io_s += time.thread_time() - t0
        return list(self._rows.values())

    def _keep(self, rows) -> None:
        best = self._rows
        for r in rows:
            old = best.get(r["run_id"])
            if old is None or (r["finished_at"] or 0) >= (old["finished_at"] or 0):
                best[r["run_id"]] = r

    def add_rows(self, rows) -> None:
        """Buffer (row, final state or None) pairs; write them when ``flush_rows`` rows are buffered or
        ``flush_seconds`` have passed since the last write (one part file for all of them)."""
        for row, state in rows:
            if state is not None:
                self.states.mkdir(exist_ok=True)
                tmp = self.states / f".{row['run_id']}.{uuid.uuid4().hex}.tmp.npy"
                np.save(tmp, np.asarray(state, float))
                os.replace(tmp, self.states / f"{row['run_id']}.npy")
            self.buffer.append(row)
        if len(self.buffer) >= self.flush_rows or time.monotonic() - self._last >= self.flush_seconds:
            self.flush()

    def load_state(self, rid: str):
        p = self.states / f"{rid}.npy"
        return np.load(p) if p.exists() else None

    def flush(self) -> None:
        self._last = time.monotonic()
        if not self.buffer:
            return
        self._write(self.buffer)
        self.buffer = []

    def _write(self, rows) -> Path:
        import pyarrow as pa
        import pyarrow.parquet as pq

        t0 = time.thread_time()
        schema = _schema()
        table = pa.Table.from_pylist([{k: r.get(k) for k in schema.names} for r in rows], schema=schema)
        name = f"part-{time.time_ns():020d}-{uuid.uuid4().hex[:8]}.parquet"
        tmp = self.dir / f".{name}.tmp"
        pq.write_table(table, tmp)
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        os.replace(tmp, self.dir / name)
        self.io_s += time.thread_time() - t0
        if self._rows is not None:
            self._keep(table.to_pylist())
        return self.dir / name

    def compact(self, rows=None) -> None:
        """Rewrite the parts as one (the new part is in place before the old ones go); ``rows``: what
        ``rows()`` returned just before (saves reading the parts again)."""
        self.flush()
        old = self.parts()
        if len(old) <= 1:
            return
        rows = self.rows() if rows is None else rows
        self._write(sorted(rows, key=lambda r: r["finished_at"] or 0))
        for p in old:
            p.unlink()


def read_calls(out_dir) -> list:
    """The log of the calls that executed runs (``<out_dir>/calls.jsonl``; a torn last line is skipped)."""
    p = Path(out_dir) / "calls.jsonl"
    out = []
    if p.exists():
        for line in p.read_text().splitlines():
            try:
                out.append(json.loads(line))
            except json.JSONDecodeError:
                pass
    return out


def read_runs(out_dir) -> list:
    """Rows of ``<out_dir>/runs.parquet`` as dicts (one per run id)."""
    return ResultStore(out_dir).rows()


# ------------------------------------------------------------------------------------------ grids
def axis_value(row: dict, key: str):
    """The row's value of a swept key (or of an unswept key with its own column, e.g. wob.value)."""
    sw = json.loads(row["sweep_json"] or "{}")
    if key in sw:
        return sw[key]
    col = KEY_COLUMNS.get(key)
    return row.get(col) if col is not None else None


def panel_key(row: dict, x: str, y: str) -> str:
    sw = json.loads(row["sweep_json"] or "{}")
    parts = [f"{k}={v}" for k, v in sorted(sw.items()) if k not in (x, y)]
    base = row["name"].split("-")[0] if not sw else ""
    return ", ".join(parts) or base or "all"


def stability_grid(rows, x: str = "rotary_speed.value", y: str = "wob.value", metric: str = "stuck_fraction",
                   kind: str = "map") -> dict:
    """{panel: (xs, ys, Z)}: the metric of every map run on the x-by-y grid (Z[j, i] at ys[j], xs[i];
    NaN where a run is missing or failed), one panel per combination of the other swept values."""
    panels: dict = {}
    for r in rows:
        if r["kind"] != kind:
            continue
        xv, yv = axis_value(r, x), axis_value(r, y)
        if xv is None or yv is None:
            continue
        panels.setdefault(panel_key(r, x, y), []).append((xv, yv, r))
    out = {}
    for p, pts in sorted(panels.items()):
        xs = sorted({a for a, _, _ in pts})
        ys = sorted({b for _, b, _ in pts})
        Z = np.full((len(ys), len(xs)), np.nan)
        for a, b, r in pts:
            v = r.get(metric)
            if r["status"] == "ok" and v is not None:
                Z[ys.index(b), xs.index(a)] = float(v)
        out[p] = (np.asarray(xs, float), np.asarray(ys, float), Z)
    return out


def paper_case_rows(rows, x: str = "rotary_speed.value", y: str = "wob.value") -> dict:
    """{panel: {(rotary speed, wob): row}} of the runs exactly at the paper's case points (kind
    "paper", or a map run that falls on one)."""
    targets = [(w, 40e3) for w in PAPER_ROTARY_SPEED_CASES] + [(6.3, W) for W in PAPER_WOB_CASES]
    out: dict = {}
    for r in rows:
        if r["kind"] not in ("map", "paper"):
            continue
        w, W = axis_value(r, "rotary_speed.value"), axis_value(r, "wob.value")
        for tw, tW in targets:
            if w is not None and W is not None and abs(w - tw) < 1e-9 and abs(W - tW) < 1e-6:
                out.setdefault(panel_key(r, x, y), {})[(tw, tW)] = r
    return out


def hysteresis_curves(rows) -> dict:
    """{chain label: {"up": [rows by speed], "down": [...]}} of the chained runs."""
    out: dict = {}
    for r in rows:
        if r["kind"] != "hysteresis":
            continue
        label = r["chain"].rsplit(":", 1)[0]
        out.setdefault(label, {}).setdefault(r["direction"], []).append(r)
    for d in out.values():
        for k in d:
            d[k].sort(key=lambda r: r["step"])
    return out


def hysteresis_band(curves: dict) -> tuple | None:
    """(lowest, highest) rotary speed [rad/s] at which the up- and down-sweeps disagree on the
    stick-slip verdict, or None."""
    up = {r["rotary_speed"]: r["stick_slip"] for r in curves.get("up", []) if r["status"] == "ok"}
    down = {r["rotary_speed"]: r["stick_slip"] for r in curves.get("down", []) if r["status"] == "ok"}
    diff = sorted(w for w in up if w in down and bool(up[w]) != bool(down[w]))
    return (diff[0], diff[-1]) if diff else None
