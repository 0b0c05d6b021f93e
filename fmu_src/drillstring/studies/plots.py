"""PNG plots of a study (matplotlib, Agg backend), after the paper's figures.

Per case ``<case>.png``: bit (top row) and pipe point (bottom row): angular speed over time with the
rotary speed dashed, phase plane (angular acceleration against angular speed; the acceleration is
the numerical derivative of the recorded speed), normalised amplitude spectrum over the statistics
window with the natural frequencies of the case's model dashed (Figs. 9-17).
Per study: ``bit_time_series.png`` and ``pipe_time_series.png`` (one row per case: time series and
phase plane, Figs. 9/10, 12/13, 15/16), ``spectra.png`` (one row per case: bit and pipe spectra,
Figs. 11/14/17), ``amplitude_along_string.png`` (peak-to-peak amplitude against the distance above
the bit, Fig. 19) and ``std_along_string.png`` (standard deviation, Fig. 20).
Top-drive studies: ``topdrive_signals.png``, one row per signal (quill speed with the set-point dashed,
motor torque, surface torque, bit speed), one column per case, stiff beside soft for each friction
reading, over the same time span and with shared y axes per row.
Studies whose cases differ only in the top drive's controller: ``controllers_<case>.png`` per such group (the
case name without the controller), bit speed, surface torque, motor torque (and in a well the stuck contact nodes)
over time, one line per controller, and the stuck fractions per controller (``controllers_plot``).
Studies in a well: ``torque_along_string.png`` (bit torque plus the contact torque below each measured
depth, steady-window means, the mean surface torque at the top), ``stuck_contact_nodes.png`` (over time),
``well_path.png`` (vertical section and inclination against measured depth).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..analysis.protocol import spectrum  # noqa: E402

F_MAX = 3.0  # [Hz] spectrum plots' upper limit (the first four modes of the paper's string)


def natural_frequencies_hz(case, n_modes: int = 10) -> np.ndarray:
    """Natural frequencies [Hz] of the case's model (top clamped, bit free), from drillstring.model.modal."""
    from ..model.modal import fe_frequencies

    system = case.system()
    return fe_frequencies(system, min(n_modes, system.n_nodes - 1)) / (2.0 * np.pi)


def _series(result, which):
    run, case = result.run, result.case
    t = run.time
    d = 0.0 if which == "bit" else case.pipe_point
    w = run.speed_at(d)
    return t, w, d


def _label(which, d):
    return "bit" if which == "bit" else f"{d:g} m above the bit"


def _time_series(ax, result, which):
    t, w, d = _series(result, which)
    lo = result.case.protocol.statistics_window[0]
    m = t >= lo - 1e-9
    ax.plot(t[m], w[m], lw=0.7)
    ax.axhline(result.case.rotary_speed_value, ls="--", color="k", lw=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("angular speed [rad/s]")
    ax.set_title(f"{result.case.name}: {_label(which, d)}", fontsize=8)


def _phase(ax, result, which):
    t, w, d = _series(result, which)
    lo = result.case.protocol.steady_window[0]
    m = t >= lo - 1e-9
    acc = np.gradient(w, t)
    ax.plot(w[m], acc[m], lw=0.6)
    ax.set_xlabel("angular speed [rad/s]")
    ax.set_ylabel("angular acceleration [rad/s²]")
    ax.set_title(f"{result.case.name}: phase plane ({_label(which, d)}, t >= {lo:g} s)", fontsize=8)


def _spectrum(ax, result, which, fn):
    t, w, d = _series(result, which)
    f, a, fd, _ = spectrum(t, w, result.case.protocol.statistics_window)
    m = f <= F_MAX
    ax.plot(f[m], a[m], lw=0.8)
    for k, x in enumerate(fn[fn <= F_MAX]):
        ax.axvline(x, ls="--", color="grey", lw=0.7, label="natural frequencies" if k == 0 else None)
    ax.set_xlim(0, F_MAX)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("normalised amplitude")
    fd_text = "none (no oscillation)" if fd != fd else f"{fd:.2f} Hz"
    ax.set_title(f"{result.case.name}: spectrum ({_label(which, d)}), f_D = {fd_text}", fontsize=8)


def case_plot(result, out: Path, fn) -> Path:
    fig, axes = plt.subplots(2, 3, figsize=(15, 7))
    fig.subplots_adjust(left=0.05, right=0.99, bottom=0.08, top=0.96, wspace=0.25, hspace=0.35)
    for r, which in enumerate(("bit", "pipe")):
        _time_series(axes[r, 0], result, which)
        _phase(axes[r, 1], result, which)
        _spectrum(axes[r, 2], result, which, fn)
    axes[0, 2].legend(fontsize=7, loc="upper right")
    path = out / f"{result.case.name}.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _rows(results, out: Path, name: str, draw) -> Path:
    n = len(results)
    height = 2.3 * n + 0.6
    fig, axes = plt.subplots(n, 2, figsize=(11, height), squeeze=False)
    # fixed margins in inches (constrained layout costs more than the drawing)
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.5 / height, top=1 - 0.3 / height, wspace=0.3,
                        hspace=0.75)
    for i, r in enumerate(results):
        draw(axes[i], r)
    path = out / name
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def _along(results, out: Path, key: str, ylabel: str, name: str, title: str) -> Path:
    fig, ax = plt.subplots(figsize=(7, 5))
    fig.subplots_adjust(left=0.12, right=0.97, bottom=0.11, top=0.93)
    for r in results:
        pts = r.analysis["points"]
        d = [p["distance_above_bit_m"] for p in pts]
        ax.plot(d, [p[key] for p in pts], marker="o", ms=3, lw=1, label=r.case.name)
    ax.set_xlabel("distance above the bit [m]")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=6, ncol=2)
    path = out / name
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def topdrive_plot(results, out: Path) -> Path | None:
    """Quill speed, motor torque, surface torque and bit speed of the top-drive cases, side by side."""
    rs = [r for r in results if "motor_torque" in r.run.data.dtype.names]
    if not rs:
        return None
    rs.sort(key=lambda r: (r.case.friction_speed, r.case.topdrive.label != "stiff", r.case.name))
    rows = (("rotary_speed", "quill speed [rad/s]", 1.0), ("motor_torque", "motor torque [kN.m]", 1e-3),
            ("surface_torque", "surface torque [kN.m]", 1e-3), ("bit_speed", "bit speed [rad/s]", 1.0))
    fig, axes = plt.subplots(len(rows), len(rs), figsize=(3.6 * len(rs) + 0.6, 8.5), squeeze=False,
                             sharex=True, sharey="row")
    fig.subplots_adjust(left=0.07, right=0.99, bottom=0.07, top=0.89, wspace=0.08, hspace=0.12)
    for j, r in enumerate(rs):
        t = r.run.time
        lo = r.case.protocol.statistics_window[0]
        m = t >= lo - 1e-9
        for i, (key, label, k) in enumerate(rows):
            ax = axes[i, j]
            ax.plot(t[m], k * r.run.data[key][m], lw=0.6)
            if key == "rotary_speed":
                ax.axhline(r.case.rotary_speed_value, ls="--", color="k", lw=0.8, label="set-point")
            if j == 0:
                ax.set_ylabel(label, fontsize=8)
            if i == 0:
                ax.set_title(f"{r.case.name}\n{r.case.topdrive.label} controller, {r.case.friction_speed}", fontsize=8)
            ax.tick_params(labelsize=7)
        axes[-1, j].set_xlabel("time [s]", fontsize=8)
    axes[0, 0].legend(fontsize=7, loc="lower right")
    fig.suptitle("top drive: quill speed, motor torque, surface torque, bit speed (stiff beside soft)", fontsize=9)
    path = out / "topdrive_signals.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


CONTROLLER_ROWS = (("bit_speed", "bit speed [rad/s]", 1.0), ("surface_torque", "surface torque [kN.m]", 1e-3),
                   ("motor_torque", "motor torque [kN.m]", 1e-3), ("stuck_contact_nodes", "stuck contact nodes", 1.0))


def controllers_plot(runs: dict, path: Path, title: str, span: tuple, stuck: dict | None = None) -> Path:
    """One line per controller ({controller: Run}) over ``span`` [s]: bit speed, surface torque, motor torque and,
    when the runs carry them, the stuck contact nodes; with ``stuck`` ({controller: (stuck fraction, stuck fraction
    over the steady window)}) a bar chart of them below."""
    rows = [row for row in CONTROLLER_ROWS if all(row[0] in r.data.dtype.names for r in runs.values())]
    n = len(rows) + (stuck is not None)
    fig, axes = plt.subplots(n, 1, figsize=(9, 2.3 * n + 0.6), squeeze=False)
    axes = axes[:, 0]
    for c, run in runs.items():
        m = (run.time >= span[0] - 1e-9) & (run.time <= span[1] + 1e-9)
        for ax, (key, _, k) in zip(axes, rows):
            ax.plot(run.time[m], k * run.data[key][m], lw=0.8, label=c)
    for ax, (_, label, _) in zip(axes, rows):
        ax.set_ylabel(label, fontsize=8)
        ax.set_xlim(*span)
        ax.grid(True, lw=0.3)
    axes[len(rows) - 1].set_xlabel("time [s]", fontsize=8)
    axes[0].legend(fontsize=8, ncol=len(runs))
    if stuck is not None:
        ax, x = axes[-1], np.arange(len(stuck))
        ax.bar(x - 0.2, [v[0] for v in stuck.values()], 0.4, label="statistics window")
        ax.bar(x + 0.2, [v[1] for v in stuck.values()], 0.4, label="steady window")
        ax.set_xticks(x, list(stuck))
        ax.set_ylabel("stuck fraction", fontsize=8)
        ax.set_ylim(0, 1)
        ax.legend(fontsize=8)
        ax.grid(True, axis="y", lw=0.3)
    axes[0].set_title(title, fontsize=9)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def controller_plots(results, out: Path) -> list:
    """``controllers_plot`` of every group of cases that differ only in the controller (report.controller_groups),
    from 10 s before the steady window to its end."""
    from .report import controller_groups, controller_plot_name

    files = []
    for label, rs in controller_groups(results).items():
        w = next(iter(rs.values())).case.protocol.steady_window
        stuck = {c: (r.analysis["bit"]["stuck_fraction"], r.analysis["bit"]["stuck_fraction_steady"])
                 for c, r in rs.items()}
        files.append(controllers_plot({c: r.run for c, r in rs.items()}, Path(out) / controller_plot_name(label),
                                      f"{label or 'the case'}: each controller", (max(0.0, w[0] - 10.0), w[1]),
                                      stuck))
    return files


def _measured_depths(case) -> np.ndarray:
    """Measured depth of every node of the case's string [m], top -> bit."""
    return case.geometry.length - case.system().positions


def _save(fig, out: Path, name: str) -> Path:
    path = out / name
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def torque_along_string_plot(results, out: Path) -> Path:
    """Torque carried along the string in the steady window: the bit torque plus the contact torque of the
    nodes below each depth, against measured depth; the mean surface torque marked at the top."""
    from .report import steady_mask, torque_split

    fig, ax = plt.subplots(figsize=(8, 5))
    fig.subplots_adjust(left=0.11, right=0.97, bottom=0.11, top=0.92)
    for r in results:
        md = _measured_depths(r.case)
        below = np.cumsum(np.mean(r.run.contact_torques[steady_mask(r)], axis=0)[::-1])[::-1]
        split = torque_split(r)
        line, = ax.plot(md, 1e-3 * (split["bit_torque"] + below), lw=1.2, label=f"{r.case.name}: bit + contact below")
        ax.plot([0.0], [1e-3 * split["surface_torque"]], "o", color=line.get_color(),
                label=f"{r.case.name}: mean surface torque")
        ax.axhline(1e-3 * split["bit_torque"], ls=":", color=line.get_color(), lw=0.8)
    shoe = results[0].case.well.hole.shoe_depth
    if shoe > 0:
        ax.axvline(shoe, ls="--", color="grey", lw=0.8, label="casing shoe")
    ax.set_xlabel("measured depth [m]")
    ax.set_ylabel("torque [kN.m]")
    ax.set_title("torque split along the string (steady-window means; dotted: bit torque)", fontsize=9)
    ax.legend(fontsize=7)
    return _save(fig, out, "torque_along_string.png")


def stuck_nodes_plot(results, out: Path) -> Path:
    """Number of stuck contact nodes over time, one line per case."""
    fig, ax = plt.subplots(figsize=(8, 4))
    fig.subplots_adjust(left=0.09, right=0.97, bottom=0.13, top=0.9)
    for r in results:
        ax.plot(r.run.time, r.run.data["stuck_contact_nodes"], lw=0.7, label=r.case.name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("stuck contact nodes")
    ax.set_title(f"stuck contact nodes over time (of {results[0].run.contact_torques.shape[1] - 2} interior nodes)",
                 fontsize=9)
    ax.legend(fontsize=7)
    return _save(fig, out, "stuck_contact_nodes.png")


def well_path_plot(results, out: Path) -> Path:
    """The well path of each distinct well: vertical section (TVD against horizontal departure) and
    inclination against measured depth, the casing shoe marked."""
    fig, (vs, inc) = plt.subplots(1, 2, figsize=(11, 4.8))
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.11, top=0.91, wspace=0.25)
    wells = {}
    for r in results:
        wells.setdefault(r.case.well, []).append(r.case.name)
    for names in wells.values():
        case = next(r.case for r in results if r.case.name == names[0])
        md = np.linspace(0.0, case.geometry.length, 400)
        p = case.well.survey(case.geometry.length).at(md)
        label = ", ".join(names)
        line, = vs.plot(np.hypot(p["north"], p["east"]), p["tvd"], lw=1.2, label=label)
        inc.plot(md, np.degrees(p["inclination"]), lw=1.2, color=line.get_color(), label=label)
        shoe = case.well.hole.shoe_depth
        if 0 < shoe < case.geometry.length:
            s = case.well.survey(case.geometry.length).at([shoe])
            vs.plot(np.hypot(s["north"], s["east"]), s["tvd"], "v", color=line.get_color(), label="casing shoe")
            inc.axvline(shoe, ls="--", color=line.get_color(), lw=0.8, label="casing shoe")
    vs.invert_yaxis()
    vs.set_aspect("equal", adjustable="datalim")
    vs.set_xlabel("horizontal departure [m]")
    vs.set_ylabel("true vertical depth [m]")
    vs.set_title("vertical section", fontsize=9)
    inc.set_xlabel("measured depth [m]")
    inc.set_ylabel("inclination [deg]")
    inc.set_title("inclination along the well", fontsize=9)
    for ax in (vs, inc):
        ax.legend(fontsize=7)
    return _save(fig, out, "well_path.png")


def well_plots(results, out: Path) -> list:
    """The well plots of the cases run in a well (none without one)."""
    from .report import well_results

    rs = well_results(results)
    if not rs:
        return []
    return [torque_along_string_plot(rs, out), stuck_nodes_plot(rs, out), well_path_plot(rs, out)]


def study_plots(study, out: Path) -> list:
    """Write every plot of a study; returns the paths."""
    out = Path(out)
    ok = [r for r in study.results if r.ok]
    if not ok:
        return []
    cache = {}
    files = []
    for r in ok:
        key = (r.case.model, r.case.mass, r.case.geometry)
        if key not in cache:
            cache[key] = natural_frequencies_hz(r.case)
        r.natural_frequencies_hz = cache[key]
        files.append(case_plot(r, out, cache[key]))

    def ts(which):
        def draw(ax, r):
            _time_series(ax[0], r, which)
            _phase(ax[1], r, which)
        return draw

    files.append(_rows(ok, out, "bit_time_series.png", ts("bit")))
    files.append(_rows(ok, out, "pipe_time_series.png", ts("pipe")))
    files.append(_rows(ok, out, "spectra.png", lambda ax, r: (_spectrum(ax[0], r, "bit", r.natural_frequencies_hz),
                                                             _spectrum(ax[1], r, "pipe", r.natural_frequencies_hz))))
    w = ok[0].case.protocol.p2p_window
    files.append(_along(ok, out, "p2p", "peak-to-peak angular speed [rad/s]", "amplitude_along_string.png",
                        f"peak-to-peak amplitude along the string ({w[0]:g}-{w[1]:g} s)"))
    w = ok[0].case.protocol.statistics_window
    files.append(_along(ok, out, "std", "standard deviation of the angular speed [rad/s]", "std_along_string.png",
                        f"standard deviation along the string ({w[0]:g}-{w[1]:g} s)"))
    td = topdrive_plot(ok, out)
    if td is not None:
        files.append(td)
    return files + controller_plots(ok, out) + well_plots(ok, out)
