"""Outputs of a sweep: stability map PNG, hysteresis PNG, markdown summary (from runs.parquet rows).

stability_map.png   the map metric (stuck fraction or SSI) over the two map axes, one panel per
                    combination of the other swept values (e.g. controller mode, friction reading);
                    one cell per run, centred on its swept values, reaching half way to the
                    neighbouring values (the outermost cells as far out as inwards); ticks at the
                    swept values; white line: the cell edges between sticking and sliding cells; the
                    paper's case points that lie inside the swept ranges marked (filled: the paper
                    reports stick-slip, open: it does not; only when the runs follow the paper's
                    protocol); grey x: failed runs; the legend below the panels
hysteresis.png      steady stuck fraction and bit-speed standard deviation against rotary speed, up-
                    and down-sweep, one row per chain
summary.md          runs, failures, the paper's cases read off the map, the stick-slip boundary per
                    map row, the hysteresis band per chain
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from .tables import (PAPER_ROTARY_SPEED_CASES, PAPER_WOB_CASES, hysteresis_band, hysteresis_curves,
                    paper_case_rows, read_calls, stability_grid)

AXIS_LABELS = {"rotary_speed.value": ("rotary speed [rad/s]", 1.0), "wob.value": ("WOB [kN]", 1e-3),
               "damping.xi": ("damping ratio xi [-]", 1.0),
               "well.hold_inclination": ("hold inclination [deg]", 180.0 / np.pi)}
METRIC_LABELS = {"stuck_fraction": "stuck fraction (statistics window)",
                 "stuck_fraction_steady": "stuck fraction (steady window)", "ssi": "SSI = (max-min)/(2 mean)"}


def paper_points() -> list:
    """[(rotary speed [rad/s], wob [N], paper verdict stick-slip or None)] of Tables 4 and 5."""
    from ..paper import tables

    t = tables()
    t4 = t["table4_mean_speed_vs_rotary_speed"]["stick_slip"]
    t5 = t["table5_mean_speed_vs_wob"]["stick_slip"]
    pts = [(w, 40e3, t4.get(f"{w:g}")) for w in PAPER_ROTARY_SPEED_CASES]
    pts += [(6.3, W, t5.get(f"{W:g}")) for W in PAPER_WOB_CASES]
    return pts


def _axis(key):
    return AXIS_LABELS.get(key, (key, 1.0))


def cell_edges(values) -> np.ndarray:
    """Edges of cells centred on sorted ``values``: midpoints between neighbours, the outer edges as
    far out as the nearest inner edge (a single value: +-5 % of it, or +-0.5)."""
    v = np.asarray(values, float)
    if v.size == 1:
        half = 0.05 * abs(v[0]) or 0.5
        return np.array([v[0] - half, v[0] + half])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.r_[2 * v[0] - mid[0], mid, 2 * v[-1] - mid[-1]]


def verdict_boundary(V, xe, ye) -> list:
    """Segments [((x0, y0), (x1, y1)), ...] along the cell edges between a sticking (V > 0.5) and a
    sliding cell (V <= 0.5); cells without a verdict (NaN) have no boundary."""
    seg = []
    ny, nx = V.shape
    for j in range(ny):
        for i in range(nx):
            a = V[j, i]
            if not np.isfinite(a):
                continue
            if i + 1 < nx and np.isfinite(V[j, i + 1]) and (a > 0.5) != (V[j, i + 1] > 0.5):
                seg.append(((xe[i + 1], ye[j]), (xe[i + 1], ye[j + 1])))
            if j + 1 < ny and np.isfinite(V[j + 1, i]) and (a > 0.5) != (V[j + 1, i] > 0.5):
                seg.append(((xe[i], ye[j + 1]), (xe[i + 1], ye[j + 1])))
    return seg


def stability_map_png(rows, path, x="rotary_speed.value", y="wob.value", metric="stuck_fraction",
                      mark_paper=True, title="") -> Path | None:
    """The stability map: one panel per combination of the other swept values, a cell per run centred on its
    swept values, the verdict boundary along the cell edges, the paper's points inside the grid."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    grids = stability_grid(rows, x, y, metric)
    if not grids:
        return None
    verdict = stability_grid(rows, x, y, "stick_slip")
    paper = paper_case_rows(rows, x, y) if mark_paper and {x, y} == {"rotary_speed.value", "wob.value"} else None
    n = len(grids)
    ncol = min(n, 2 if n == 4 else 3)
    nrow = math.ceil(n / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(5.6 * ncol + 1.0, 4.6 * nrow + 1.2), squeeze=False)
    vmax = 1.0 if metric.startswith("stuck") else max(1e-9, max(float(np.nanmax(g[2])) if np.isfinite(g[2]).any()
                                                                 else 0.0 for g in grids.values()))
    mesh, boundary_drawn, paper_drawn = None, False, False
    for ax, (panel, grid) in zip(axes.flat, grids.items()):
        m, b, pd = _map_panel(ax, panel, grid, verdict[panel][2], x, y, metric, vmax,
                              None if paper is None else paper.get(panel, {}))
        mesh = m or mesh
        boundary_drawn |= b
        paper_drawn |= pd
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    lo, hi = _map_legend(fig, list(axes.flat)[:n], boundary_drawn, paper_drawn)
    if mesh is not None:
        cax = fig.add_axes([0.88, lo, 0.02, hi - lo])
        fig.colorbar(mesh, cax=cax, label=METRIC_LABELS.get(metric, metric))
    fig.suptitle(title or "stability map (white line: stick-slip verdict boundary)", fontsize=10,
                 y=1 - 0.12 / fig.get_figheight())
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _map_panel(ax, panel, grid, verdict, x, y, metric, vmax, paper_rows):
    """One panel: cells (or a line for a one-dimensional sweep), the verdict boundary, failed runs, the paper's
    points (``paper_rows`` None: not drawn).  Returns (mesh or None, boundary drawn, paper points drawn)."""
    xs, ys, Z = grid
    (xl, xs_), (yl, ys_) = _axis(x), _axis(y)
    X, Y = xs * xs_, ys * ys_
    if len(xs) == 1 or len(ys) == 1:   # a one-dimensional sweep: the metric along the swept axis
        line, along, lab, other = (Z[0], X, xl, f"{yl} = {Y[0]:g}") if len(ys) == 1 else (Z[:, 0], Y, yl,
                                                                                   f"{xl} = {X[0]:g}")
        ax.plot(along, line, "o-")
        ax.set_xlabel(lab)
        ax.set_ylabel(METRIC_LABELS.get(metric, metric))
        ax.set_title(f"{panel} ({other})", fontsize=9)
        return None, False, False
    xe, ye = cell_edges(X), cell_edges(Y)
    mesh = ax.pcolormesh(xe, ye, np.ma.masked_invalid(Z), shading="flat", vmin=0.0, vmax=vmax, cmap="magma")
    seg = verdict_boundary(verdict, xe, ye)
    if seg:
        from matplotlib.collections import LineCollection

        ax.add_collection(LineCollection(seg, colors="white", linewidths=2.0))
    bad = [(X[i], Y[j]) for j in range(Z.shape[0]) for i in range(Z.shape[1]) if not np.isfinite(Z[j, i])]
    if bad:
        ax.plot(*zip(*bad), "x", color="0.6", ms=5, label="failed / missing")
    drawn = False
    for w, W, ss in (paper_points() if paper_rows is not None else ()):
        px, py = (w, W) if x == "rotary_speed.value" else (W, w)
        if not (_inside(xs, px) and _inside(ys, py)):
            continue
        r = paper_rows.get((w, W))
        agree = None if r is None or r["status"] != "ok" else bool(r["stick_slip"]) == bool(ss)
        edge = {None: "cyan", True: "lime", False: "red"}[agree]
        ax.plot(px * xs_, py * ys_, "o", ms=8, mec=edge, mew=1.8, mfc="cyan" if ss else "none")
        drawn = True
    ax.set_xlim(xe[0], xe[-1])
    ax.set_ylim(ye[0], ye[-1])
    for values, ticks, labels, rot in ((X, ax.set_xticks, ax.set_xticklabels, 90 if len(X) > 8 else 0),
                                       (Y, ax.set_yticks, ax.set_yticklabels, 0)):
        step = max(1, len(values) // 12)
        ticks(values[::step])
        labels([f"{v:.3g}" for v in values[::step]], fontsize=7, rotation=rot)
    ax.set_xlabel(xl)
    ax.set_ylabel(yl)
    ax.set_title(panel, fontsize=9)
    return mesh, bool(seg), drawn


def _map_legend(fig, axes, boundary_drawn, paper_drawn):
    """The legend below the panels (never over a cell); returns the panels' (bottom, top) figure fractions."""
    from matplotlib.lines import Line2D

    handles, labels = [], []
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    if boundary_drawn:
        handles.append(Line2D([], [], color="white", mec="k", lw=2.0, label="stick-slip boundary (white)"))
    if paper_drawn:
        handles += [Line2D([], [], ls="", marker="o", mfc="cyan", mec="cyan", label="paper: stick-slip"),
                    Line2D([], [], ls="", marker="o", mfc="none", mec="cyan", label="paper: no stick-slip"),
                    Line2D([], [], ls="", marker="o", mfc="none", mec="lime", mew=1.8,
                           label="our run at the point agrees"),
                    Line2D([], [], ls="", marker="o", mfc="none", mec="red", mew=1.8, label="our run disagrees")]
    labels = [h.get_label() for h in handles]
    H = fig.get_figheight()
    legend_h = (0.25 + 0.2 * math.ceil(len(handles) / 3)) if handles else 0.0   # [in]
    if handles:
        fig.legend(handles, labels, fontsize=7, loc="lower center", ncol=min(len(handles), 3), frameon=True,
                   facecolor="0.85")
    lo, hi = (legend_h + 0.65) / H, 1 - 0.7 / H
    fig.subplots_adjust(bottom=lo, top=hi, left=0.9 / fig.get_figwidth(), right=0.86, wspace=0.3, hspace=0.45)
    return lo, hi


def hysteresis_png(rows, path, title="") -> Path | None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    curves = hysteresis_curves(rows)
    if not curves:
        return None
    fig, axes = plt.subplots(len(curves), 2, figsize=(11, 3.4 * len(curves)), squeeze=False)
    for (label, dirs), (a1, a2) in zip(sorted(curves.items()), axes):
        for d, style in (("up", "o-"), ("down", "s--")):
            rs = [r for r in dirs.get(d, []) if r["status"] == "ok"]
            if not rs:
                continue
            w = [r["rotary_speed"] for r in rs]
            a1.plot(w, [r["stuck_fraction_steady"] for r in rs], style, label=f"{d}-sweep", ms=4)
            a2.plot(w, [r["bit_speed_std"] for r in rs], style, label=f"{d}-sweep", ms=4)
        band = hysteresis_band(dirs)
        if band:   # widen to the grid cells: half a speed step either side
            grid = sorted({r["rotary_speed"] for d in dirs.values() for r in d})
            i, j = grid.index(band[0]), grid.index(band[1])
            lo = band[0] - 0.5 * (grid[i] - grid[i - 1] if i > 0 else (grid[1] - grid[0] if len(grid) > 1 else 0.25))
            hi = band[1] + 0.5 * (grid[j + 1] - grid[j] if j + 1 < len(grid) else (grid[-1] - grid[-2]
                                                                               if len(grid) > 1 else 0.25))
        for a in (a1, a2):
            if band:
                a.axvspan(lo, hi, color="orange", alpha=0.2, label="speeds where up and down disagree")
            a.set_xlabel("rotary speed [rad/s]")
            a.legend(fontsize=7)
        a1.set_ylabel("stuck fraction (steady window)")
        a2.set_ylabel("bit speed std [rad/s]")
        a1.set_title(label, fontsize=9)
    fig.suptitle(title or "hysteresis: each run starts from the previous run's final state", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.35 / fig.get_figheight()))
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _ranges(xs, idx) -> str:
    """'a - b, c' for the grid indices ``idx`` (contiguous runs joined)."""
    runs, start = [], idx[0]
    for a, b in zip(idx, idx[1:] + [None]):
        if b != a + 1:
            runs.append(f"{xs[start]:.3g}" if start == a else f"{xs[start]:.3g} - {xs[a]:.3g}")
            start = b
    return ", ".join(runs)


def _win(w) -> str:
    return f"{w[0]:.4g}-{w[1]:.4g}"


def _inside(xs, v) -> bool:
    return xs.min() - 1e-9 * abs(v) <= v <= xs.max() + 1e-9 * abs(v)


def _nearest(xs, v):
    return int(np.argmin(np.abs(np.asarray(xs) - v)))


def summary_md(result, files) -> str:
    """summary.md of a sweep: what ran, the paper's cases, the stick-slip boundary, hysteresis, failures."""
    sw = result.sweep
    rows = result.rows
    m = sw.map
    grids = stability_grid(rows, m.x, m.y, m.metric)
    verdicts = stability_grid(rows, m.x, m.y, "stick_slip")
    speed_wob = bool(grids) and {m.x, m.y} == {"rotary_speed.value", "wob.value"}
    lines = _summary_head(result)
    if speed_wob:
        lines += _paper_section(sw, rows, grids, verdicts) + _boundary_section(m, verdicts)
    lines += _modes_section(rows) + _controllers_section(rows) + _hysteresis_section(sw, rows) + _failures_section(rows)
    lines += ["## Files", ""] + [f"* `{Path(f).name}`" for f in files] + ["* `runs.parquet/` (one row per run)", ""]
    return "\n".join(lines)


def _summary_head(result) -> list:
    sw, rows = result.sweep, result.rows
    sc = sw.scenario
    ok = [r for r in rows if r["status"] == "ok"]
    err = [r for r in rows if r["status"] == "error"]
    skip = [r for r in rows if r["status"] == "skipped"]
    c0 = sc.cases[0]
    earlier = read_calls(result.out_dir)
    if result.executed:
        earlier = earlier[:-1]   # the last entry is this call
    return [f"# Sweep `{sw.name}`", "", sc.description or "", "",
            f"* runs: {len(sw.runs)} ({len(ok)} ok, {len(err)} failed, {len(skip)} skipped after a failed "
            f"predecessor); this call executed {len(result.executed)} on {result.workers} workers in "
            f"{result.wall:.1f} s wall",
            *[f"* earlier call: {c['executed']} runs on {c['workers']} workers in {c['wall_s']:.1f} s wall"
              + (" (stopped)" if c.get("stopped") else "") for c in earlier][-10:],
            f"* engine `{c0.engine}`, model `{c0.model}`, t_end {c0.t_end:g} s per run, internal step "
            f"{c0.internal_step * 1e3:g} ms, statistics window {_win(c0.protocol.statistics_window)} s, "
            f"steady window {_win(c0.protocol.steady_window)} s",
            f"* CPU time in the recorded runs: {sum(r['wall_s'] or 0 for r in rows):.1f} s", ""]


def _paper_section(sw, rows, grids, verdicts) -> list:
    """The paper's case points: compared with the paper only when the runs follow its protocol."""
    m = sw.map
    follows = sw.follows_paper_protocol
    ran = any(r["kind"] == "paper" for r in rows)   # paper_runs = true
    lines = []
    if not follows:
        lines += ["## The paper's cases", "",
                  "These runs do **not** follow the paper's protocol (" + "; ".join(sw.paper_protocol) + "), so the "
                  "map is not compared with the paper's Tables 4 and 5 and the paper's points are not marked."
                  + (" The base case was also run at the paper's points (`paper_runs = true`); those runs are listed "
                     "below with the paper's verdicts for reference only, not as agreement." if ran else
                     " No run was added at the paper's points."), ""]
    else:
        lines += ["## The paper's cases on the map", "",
                  f"Nearest grid point of each case inside the grid (metric `{m.metric}`; verdict = the bit sticks "
                  "in the steady window).", ""]
    if not (follows or ran):
        return lines
    lines += ["| panel | paper case | paper: stick-slip | nearest grid point: " + m.metric + ", verdict | "
              "run at the point: stuck fraction | SSI | bit speed mean [rad/s] | verdict | agrees |",
              "|---|---|---|---|---|---|---|---|---|"]
    exact = paper_case_rows(rows, m.x, m.y)
    agreement = []
    for panel, (xs, ys, Z) in grids.items():
        agree_n = [0, 0]
        for w, W, ss in paper_points():
            px, py = (w, W) if m.x == "rotary_speed.value" else (W, w)
            near = ""
            if _inside(xs, px) and _inside(ys, py):
                i, j = _nearest(xs, px), _nearest(ys, py)
                gx, gy = (xs[i], ys[j]) if m.x == "rotary_speed.value" else (ys[j], xs[i])
                vd = verdicts[panel][2][j, i]
                verdict = "" if not np.isfinite(vd) else ("stick-slip" if vd > 0.5 else "no stick")
                near = f"{gx:.3g} rad/s, {gy / 1e3:.3g} kN: {Z[j, i]:.3f}, {verdict}"
            r = exact.get(panel, {}).get((w, W))
            if r is not None and r["status"] == "ok":
                ours = "stick-slip" if r["stick_slip"] else "no stick"
                ok = bool(r["stick_slip"]) == bool(ss)
                agree_n[0] += ok
                agree_n[1] += 1
                run = (f"{r['stuck_fraction']:.3f} | {r['ssi']:.3f} | {r['bit_speed_mean']:.3f} | {ours} | "
                       f"{('yes' if ok else '**no**') if follows else 'not compared'}")
            else:
                run = " | | | | "
            lines.append(f"| {panel} | {w:g} rad/s, {W / 1e3:g} kN | {'yes' if ss else 'no'} | {near} | {run} |")
        if agree_n[1] and follows:
            agreement.append(f"* {panel}: our verdict agrees with the paper at {agree_n[0]} of {agree_n[1]} "
                             "case points")
    return lines + [""] + agreement + [""]


def _boundary_section(m, verdicts) -> list:
    lines = ["## Stick-slip boundary", "",
             "Per WOB: the rotary speeds of the grid where the bit sticks in the steady window, and the highest "
             "of them.", ""]
    if m.x != "rotary_speed.value":
        return lines
    for panel, (xs, ys, V) in verdicts.items():
        lines += [f"**{panel}**", "", "| WOB [kN] | stick-slip at [rad/s] | highest stick-slip speed [rad/s] |",
                  "|---|---|---|"]
        for j, W in enumerate(ys):
            stick = [i for i in range(len(xs)) if V[j, i] > 0.5]
            if stick:
                lines.append(f"| {W / 1e3:.4g} | {_ranges(xs, stick)} | {xs[stick[-1]]:.3g} |")
            else:
                lines.append(f"| {W / 1e3:.4g} | none | - |")
        lines.append("")
    return lines


def _modes_section(rows) -> list:
    """Stiff against soft top drive, cell by cell (when both modes were swept): stick-slip cells of each, the
    cells the soft tuning cures and those it makes worse, the median largest surface torque."""
    import statistics

    ok = [r for r in rows if r["kind"] == "map" and r["status"] == "ok" and r.get("drive") == "topdrive"]
    if {r["topdrive_mode"] for r in ok} != {"stiff", "soft"}:
        return []
    lines = ["## Stiff against soft top drive", "",
             "Cell by cell over the map (the same set-point, WOB and every other swept value).", "",
             "| friction | cells | stick-slip, stiff | stick-slip, soft | cured by soft | made worse by soft | "
             "median largest surface torque, stiff / soft [kN.m] |", "|---|---|---|---|---|---|---|"]
    for fs in sorted({r["friction_speed"] for r in ok}):
        by = {}
        for r in ok:
            if r["friction_speed"] == fs:
                key = tuple(sorted((k, v) for k, v in json.loads(r["sweep_json"] or "{}").items()
                                   if k != "topdrive.mode"))
                by.setdefault(key, {})[r["topdrive_mode"]] = r
        pairs = [v for v in by.values() if len(v) == 2]
        stiff = sum(bool(v["stiff"]["stick_slip"]) for v in pairs)
        soft = sum(bool(v["soft"]["stick_slip"]) for v in pairs)
        cured = sum(bool(v["stiff"]["stick_slip"]) and not v["soft"]["stick_slip"] for v in pairs)
        worse = sum(bool(v["soft"]["stick_slip"]) and not v["stiff"]["stick_slip"] for v in pairs)
        tq = [statistics.median(v[m]["surface_torque_max"] for v in pairs) / 1e3 for m in ("stiff", "soft")]
        lines.append(f"| {fs} | {len(pairs)} | {stiff} | {soft} | {cured} | {worse} | {tq[0]:.2f} / {tq[1]:.2f} |")
    return lines + [""]


def _controllers_section(rows) -> list:
    """Every swept top-drive controller against the stiff PI, cell by cell (when the controller was swept with
    stiff among its values; stiff against soft alone is _modes_section): the stick-slip cells of each, the cells
    each cures and those it makes worse, the median largest surface torque."""
    import statistics

    ok = [r for r in rows if r["kind"] == "map" and r["status"] == "ok" and r.get("drive") == "topdrive"]
    labels = sorted({r["topdrive_mode"] for r in ok} - {"stiff"})
    if not labels or {"stiff", *labels} == {"stiff", "soft"} or "stiff" not in {r["topdrive_mode"] for r in ok}:
        return []
    lines = ["## Top-drive controllers against the stiff PI", "",
             "Cell by cell over the map (the same set-point, WOB and every other swept value).", "",
             "| friction | controller | cells | stick-slip, stiff | stick-slip, controller | cured | made worse | "
             "median largest surface torque, stiff / controller [kN.m] |", "|---|---|---|---|---|---|---|---|"]
    for fs in sorted({r["friction_speed"] for r in ok}):
        by = {}
        for r in ok:
            if r["friction_speed"] == fs:
                key = tuple(sorted((k, v) for k, v in json.loads(r["sweep_json"] or "{}").items()
                                   if k not in ("topdrive.mode", "topdrive.controller")))
                by.setdefault(key, {})[r["topdrive_mode"]] = r
        for c in labels:
            pairs = [v for v in by.values() if "stiff" in v and c in v]
            if not pairs:
                continue
            stiff = sum(bool(v["stiff"]["stick_slip"]) for v in pairs)
            other = sum(bool(v[c]["stick_slip"]) for v in pairs)
            cured = sum(bool(v["stiff"]["stick_slip"]) and not v[c]["stick_slip"] for v in pairs)
            worse = sum(bool(v[c]["stick_slip"]) and not v["stiff"]["stick_slip"] for v in pairs)
            tq = [statistics.median(v[m]["surface_torque_max"] for v in pairs) / 1e3 for m in ("stiff", c)]
            lines.append(f"| {fs} | {c} | {len(pairs)} | {stiff} | {other} | {cured} | {worse} | "
                         f"{tq[0]:.2f} / {tq[1]:.2f} |")
    return lines + [""]


def _hysteresis_section(sw, rows) -> list:
    curves = hysteresis_curves(rows)
    if not curves:
        return []
    lines = ["## Hysteresis", "",
             f"Each run starts from the previous run's final state; the speed moves to the new value over "
             f"{sw.hysteresis.ramp_time:g} s.", "",
             "| chain | stick-slip (up-sweep) [rad/s] | stick-slip (down-sweep) [rad/s] | bistable band [rad/s] |",
             "|---|---|---|---|"]

    def ss(dirs, d):
        w = [r["rotary_speed"] for r in dirs.get(d, []) if r["status"] == "ok" and r["stick_slip"]]
        return f"{min(w):.3g} - {max(w):.3g}" if w else "none"

    for label, dirs in sorted(curves.items()):
        band = hysteresis_band(dirs)
        lines.append(f"| {label} | {ss(dirs, 'up')} | {ss(dirs, 'down')} | "
                     f"{'none' if not band else f'{band[0]:.3g} - {band[1]:.3g}'} |")
    return lines + [""]


def _failures_section(rows) -> list:
    err = [r for r in rows if r["status"] == "error"]
    if not err:
        return []
    return ["## Failed runs", ""] + [f"* `{r['name']}` ({r['run_id']}): {(r['error'] or '').splitlines()[0]}"
                                     for r in err[:20]] + [""]


def write_outputs(result) -> list:
    out = Path(result.out_dir)
    files = []
    m = result.sweep.map
    p = stability_map_png(result.rows, out / "stability_map.png", m.x, m.y, m.metric,
                          m.mark_paper and result.sweep.follows_paper_protocol,
                          title=f"{result.sweep.name}: {METRIC_LABELS.get(m.metric, m.metric)}")
    if p:
        files.append(p)
    p = hysteresis_png(result.rows, out / "hysteresis.png", title=f"{result.sweep.name}: hysteresis")
    if p:
        files.append(p)
    md = out / "summary.md"
    md.write_text(summary_md(result, files))
    files.append(md)
    return files
