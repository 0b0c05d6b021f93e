"""The calibration's outputs: the calibrated scenario file, the overlay plots and report.md."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..studies.plots import F_MAX, _save, plt

LABELS = {"bit_speed": ("bit speed", "rad/s"), "bit_torque": ("torque on bit", "N.m"),
          "surface_torque": ("surface torque", "N.m")}


# ------------------------------------------------------------------------------------------ the scenario file
def calibrated_document(case, values: dict, name: str, description: str) -> dict:
    """The scenario document (TOML tables) of ``case`` with the calibrated ``values``: the case's own table with
    the fitted friction and xi, the sections written out with the scaled G and density, the point inertias."""
    from .model import apply

    c = apply(case, values)
    doc = {k: v for k, v in case.raw.items() if k not in ("geometry", "name")}
    doc["scenario"] = {"name": name, "description": description, "engine": "core"}
    doc["friction"] = dict(doc.get("friction", {}), mu_static=c.friction.mu_static, mu_kinetic=c.friction.mu_kinetic,
                           gamma=c.friction.decay)
    if "damping.xi" in values:
        d = {k: v for k, v in doc.get("damping", {}).items() if k not in ("alpha", "beta")}
        doc["damping"] = dict(d, xi=values["damping.xi"])
    geo = {"sections": [{"name": s.name, "length": s.length, "outer_diameter": s.outer_diameter,
                         "inner_diameter": s.inner_diameter, "density": s.density, "shear_modulus": s.shear_modulus,
                         "elements": int(s.elements), **({} if s.contact_diameter is None else
                                                         {"contact_diameter": s.contact_diameter})}
                        for s in c.geometry.sections]}
    if c.point_inertias:
        geo["point_inertias"] = [{"name": p.name, "depth": p.depth, "inertia": p.inertia} for p in c.point_inertias]
    doc["geometry"] = geo
    return doc


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r} to TOML")


def to_toml(doc: dict, prefix: str = "") -> str:
    """TOML text of a document of tables, arrays of tables and plain values (what scenario files hold)."""
    plain = [(k, v) for k, v in doc.items() if not isinstance(v, dict) and not _is_tables(v)]
    lines = [f"{k} = {_toml_value(v)}" for k, v in plain]
    for k, v in doc.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            lines += ["", f"[{key}]", to_toml(v, key + ".").rstrip("\n")]
        elif _is_tables(v):
            for item in v:
                lines += ["", f"[[{key}]]", to_toml(item, key + ".").rstrip("\n")]
    return "\n".join(lines).strip("\n") + "\n"


def _is_tables(v) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def write_scenario(path, doc: dict, header: str) -> Path:
    path = Path(path)
    head = "".join(f"# {line}\n" for line in header.splitlines())
    scenario = {"scenario": doc["scenario"]}
    rest = {k: v for k, v in doc.items() if k != "scenario"}
    path.write_text(head + to_toml(rest) + "\n" + to_toml(scenario))
    return path


# ------------------------------------------------------------------------------------------ plots
def overlay_plot(grid, sim: dict, window, out: Path, name: str, title: str) -> Path:
    """Measured against simulated over ``window``: per response channel its time series (the window's last
    seconds), the bit's phase plane, the spectra, and the torque on bit against the bit speed."""
    chans = [c for c in LABELS if c in sim and c in grid.channels]
    n = sim[chans[0]].size
    t = grid.time[:n]
    m = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9) & grid.valid[:n]
    fig, axes = plt.subplots(2, 3, figsize=(15, 7))
    fig.subplots_adjust(left=0.05, right=0.99, bottom=0.08, top=0.92, wspace=0.25, hspace=0.35)
    fig.suptitle(title, fontsize=9)
    shown = m & (t >= max(window[0], window[1] - 10.0))
    for ax, ch in zip(axes[0], chans):
        label, unit = LABELS[ch]
        ax.plot(t[shown], grid.channels[ch][:n][shown], lw=0.7, label="measured")
        ax.plot(t[shown], sim[ch][shown], lw=0.7, ls="--", label="simulated")
        ax.set_xlabel("time [s]")
        ax.set_ylabel(f"{label} [{unit}]")
        ax.legend(fontsize=7, loc="upper right")
    for ax in axes[0][len(chans):]:
        ax.axis("off")
    if "bit_speed" in chans:
        ax = axes[1, 0]
        for x, ls, lab in ((grid.channels["bit_speed"][:n], "-", "measured"), (sim["bit_speed"], "--", "simulated")):
            ax.plot(x[m], np.gradient(x, t)[m], lw=0.5, ls=ls, label=lab)
        ax.set_xlabel("bit speed [rad/s]")
        ax.set_ylabel("bit acceleration [rad/s²]")
        ax.set_title("phase plane", fontsize=8)
    ax = axes[1, 1]
    ch = chans[0]
    from ..analysis.protocol import spectrum

    f_top = None
    for x, ls, lab in ((grid.channels[ch][:n], "-", "measured"), (sim[ch], "--", "simulated")):
        f, a, fd, _ = spectrum(t, np.where(m, x, np.mean(x[m])), window)
        f_top = f_top or (10.0 * fd if math.isfinite(fd) else F_MAX)   # ten times the measured stick-slip frequency
        k = f <= f_top
        ax.plot(f[k], a[k], lw=0.8, ls=ls, label=lab)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("normalised amplitude")
    ax.set_title(f"spectrum of the {LABELS[ch][0]}", fontsize=8)
    if "bit_speed" in chans and "bit_torque" in chans:
        ax = axes[1, 2]
        ax.plot(grid.channels["bit_speed"][:n][m], grid.channels["bit_torque"][:n][m], ".", ms=1, label="measured")
        ax.plot(sim["bit_speed"][m], sim["bit_torque"][m], ".", ms=1, label="simulated")
        ax.set_xlabel("bit speed [rad/s]")
        ax.set_ylabel("torque on bit [N.m]")
        ax.set_title("torque against bit speed (the friction curve)", fontsize=8)
    for ax in axes[1]:
        if ax.has_data():
            ax.legend(fontsize=7, loc="upper right")
        else:
            ax.axis("off")
    return _save(fig, out, name)


# ------------------------------------------------------------------------------------------ report.md
def _num(x) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:.5g}"


def parameter_table(fit, params) -> list:
    rows = ["| parameter | unit | range | scenario | calibrated | std (Jacobian) | flags |", "|---|---|---|---|---|---|---|"]
    for p in params:
        v, s = fit.values[p.name], fit.std[p.name]
        rows.append(f"| `{p.name}` | {p.unit or '-'} | {_num(p.lower)} .. {_num(p.upper)} | {_num(p.base)} | "
                    f"{_num(v)} | {_num(s)} ({100 * s / abs(v):.2g} %) | {', '.join(fit.flags[p.name]) or '-'} |")
    return rows


def correlation_table(fit) -> list:
    short = [n.split(".")[-1] for n in fit.names]
    rows = ["| | " + " | ".join(short) + " |", "|---" * (len(short) + 1) + "|"]
    for i, n in enumerate(short):
        rows.append(f"| {n} | " + " | ".join(f"{fit.correlation[i, j]:+.2f}" for j in range(len(short))) + " |")
    return rows


def prediction_table(errors: dict, label: str) -> list:
    rows = [f"| feature ({label}) | measured | simulated | error |", "|---|---|---|---|"]
    for k, (m, s, e) in errors.items():
        rows.append(f"| {k} | {_num(m)} | {_num(s)} | {'-' if not math.isfinite(e) else f'{100 * e:+.2f} %'} |")
    return rows
