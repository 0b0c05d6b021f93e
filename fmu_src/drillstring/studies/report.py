"""report.md of a study: our figures beside the paper's (Tables 4, 5, 7, the stick-slip verdicts,
the dominant frequencies, Fig. 6), with the differences stated plainly.

``paper_reference(paper, case)`` finds the paper's column for a case: Table 4 by the rotary speed,
Table 5 by the weight on bit, Table 7 by xi (the FE model; xi 0.13 and the lumped model from the
text of section 4.3: both models stick at xi = 0.10, at 0.13 only the FE model does), Fig. 6 and the
field test (Fig. 7): stick-slip.
"""

from __future__ import annotations

import datetime as _dt
import math
from pathlib import Path

import numpy as np

from ..paper import tables

TABLE_KEYS = {"table4": "table4_mean_speed_vs_rotary_speed", "table5": "table5_mean_speed_vs_wob",
              "table7": "table7_mean_speed_vs_damping"}
TABLE_TITLES = {"table4": "Table 4 (mean angular speed vs rotary speed, 40 kN, xi 0.03)",
                "table5": "Table 5 (mean angular speed vs weight on bit, 6.3 rad/s, xi 0.03)",
                "table7": "Table 7 (mean angular speed vs damping ratio, 5.24 rad/s, 40 kN)"}


def _match(value, keys, rel=1e-6):
    for k in keys:
        try:
            if abs(float(k) - value) <= rel * max(1.0, abs(value)):
                return k
        except ValueError:
            continue
    return None


def paper_reference(paper: str, case) -> dict | None:
    """{'table', 'column', 'means' {distance: mean} or None, 'stick_slip' bool or None,
    'dominant_frequency' text or None, 'source'} or None when the paper has nothing for the case."""
    t = tables()
    if paper in TABLE_KEYS:
        tab = t[TABLE_KEYS[paper]]
        value = {"table4": case.rotary_speed_value, "table5": case.wob_value,
                 "table7": case.xi if case.xi is not None else float("nan")}[paper]
        keys = list(tab["stick_slip"])
        col = _match(value, keys)
        dist = tab["distance_above_bit_m"]
        if paper == "table7":
            if case.model != "fe":
                # section 4.3 / Fig. 18: lumped model sticks at 0.10, not at 0.13
                lumped = {0.10: True, 0.13: False}
                k = next((x for x in lumped if abs(x - value) < 1e-9), None)
                if k is None:
                    return None
                return {"table": paper, "column": f"{k:.2f}", "means": None, "stick_slip": lumped[k],
                        "dominant_frequency": None, "source": "section 4.3 and Fig. 18, lumped model"}
            if col is None and abs(value - 0.13) < 1e-9:
                return {"table": paper, "column": "0.13", "means": None, "stick_slip": True,
                        "dominant_frequency": None, "source": "section 4.3 and Fig. 18, FE model"}
        if col is None:
            return None
        means = tab["columns"].get(col)
        fd = tab.get("dominant_frequency_Hz")
        if isinstance(fd, dict):
            fd = fd.get(col)
        return {"table": paper, "column": col, "means": dict(zip(map(float, dist), means)) if means else None,
                "stick_slip": bool(tab["stick_slip"][col]), "dominant_frequency": None if fd is None else str(fd),
                "source": TABLE_TITLES[paper].split(" (")[0]}
    if paper == "fig6":
        return {"table": "fig6", "column": case.model, "means": None, "stick_slip": True,
                "dominant_frequency": None, "source": "Fig. 6 (FE and lumped models both stick and slip)"}
    if paper == "field":
        return {"table": "field", "column": "field", "means": None, "stick_slip": True, "dominant_frequency": None,
                "source": "Fig. 7 (field test and both models stick and slip; qualitative)"}
    return None


def _f(x, nd=3):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    return f"{x:.{nd}f}"


def _cell(text) -> str:
    """Text safe inside a markdown table cell (one line, no column bars)."""
    return " ".join(str(text).split()).replace("|", "/")


def _column_label(paper, col) -> str:
    if paper == "table4":
        return f"Ω_r {col} rad/s"
    if paper == "table5":
        return f"W {float(col) / 1e3:g} kN"
    if paper == "table7":
        return f"ξ {col}"
    return str(col)


def _verdict(b):
    return "-" if b is None else ("stick-slip" if b else "no stick-slip")


def _bit_point(r, d):
    for p in r.analysis["points"]:
        if abs(p["distance_above_bit_m"] - d) < 1e-9:
            return p
    return None


def write_report(study, path) -> Path:
    """report.md of a study: one function per section, each returning its lines."""
    path = Path(path)
    refs = {r.case.name: paper_reference(study.scenario.paper, r.case) for r in study.results}
    diffs = []          # the differences from the paper, filled by the sections that find them
    lines = []
    for section in (_header, _protocol, _cases, _topdrive, _controllers, _well, _verdicts_by_reading,
                    _mean_speed_tables, _dominant_frequencies, _fig6, _differences, _files):
        lines += section(study, refs, diffs)
    path.write_text("\n".join(lines), encoding="utf-8")
    return path


def _ok(study):
    return [r for r in study.results if r.ok]


def _header(study, refs, diffs) -> list:
    sc = study.scenario
    L = [f"# {sc.name}", ""]
    if sc.description:
        L += [sc.description, ""]
    engines = sorted({("reference" if r.case.model == "reference" else r.case.engine) for r in study.results})
    L += [f"Scenario file `{sc.path}`; engine {', '.join(engines)}; {len(study.results)} cases, "
          f"{len(study.failed)} failed; wall time {study.wall:.1f} s; written "
          f"{_dt.datetime.now(_dt.timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}.", ""]
    return L


def _window_source(case) -> str:
    from ..analysis.protocol import PAPER_T_END, default_windows

    w = case.protocol
    d = default_windows(case.t_end)
    mine = {"statistics_window": w.statistics_window, "p2p_window": w.p2p_window, "steady_window": w.steady_window}
    if any(abs(a - b) > 1e-9 for k in d for a, b in zip(d[k], mine[k])):
        return "set in the scenario file"
    if case.t_end >= PAPER_T_END - 1e-9:
        return "the paper's windows"
    return (f"derived from t_end = {case.t_end:g} s (the run is shorter than the paper's 110 s): statistics from "
            "10 s (or t_end/2 if earlier) to t_end, peak-to-peak and steady windows scaled by t_end / 110 = "
            f"{case.t_end / PAPER_T_END:.4g}")


def _protocol(study, refs, diffs) -> list:
    ok = _ok(study)
    if not ok:
        return []
    L = []
    groups = {}
    for r in ok:
        w = r.case.protocol
        key = (w.statistics_window, w.p2p_window, w.steady_window, w.sample_rate, _window_source(r.case))
        groups.setdefault(key, []).append(r.case.name)
    for (sw, pw, tw, sr, src), names in groups.items():
        which = "" if len(groups) == 1 else f" ({', '.join(names)})"
        L += [f"Analysis windows{which}: {src}. Mean, std, spectrum and stuck fraction over {sw[0]:.4g}-{sw[1]:.4g} s, "
              f"peak-to-peak over {pw[0]:.4g}-{pw[1]:.4g} s, stick-slip verdict, SSI, bit-speed peak and period over "
              f"{tw[0]:.4g} s to {tw[1]:.4g} s (clipped to the end of the run), samples at {sr:g} Hz.", ""]
    frac = ok[0].case.protocol.micro_slip_fraction
    L += [f"Stick-slip cycle: a stick phase followed by a slip phase. A slip phase whose peak bit speed stays below "
          f"{100 * frac:g} % of the bit-speed peak of the steady window is a micro-slip: it does not end the stick "
          "phase (counted separately, column micro-slips). The period is the mean interval between the onsets of "
          "consecutive cycles in the steady window. A signal with fewer than two turning points over the statistics "
          "window (no oscillation) has no dominant frequency (-).", ""]
    return L


def _cases(study, refs, diffs) -> list:
    sc = study.scenario
    ok = _ok(study)
    L = ["## Cases and stick-slip verdicts", "",
         "| case | model | drive | Ω_r [rad/s] | W [kN] | ξ | friction speed | ours | paper | agrees | "
         "stuck fraction | SSI | bit peak [rad/s] | cycles | micro-slips | period [s] | f_D bit [Hz] | "
         "f_D pipe [Hz] |",
         "|" + "---|" * 18]
    for r in study.results:
        c = r.case
        ref = refs[c.name]
        pv = ref.get("stick_slip") if ref else None
        head = (f"| {c.name} | {c.model} | {c.drive}{' (' + c.topdrive.label + ')' if c.topdrive else ''} | "
                f"{c.rotary_speed_value:g} | {c.wob_value / 1e3:g} | {_f(c.xi, 2) if c.xi is not None else '-'} | "
                f"{c.friction_speed} |")
        if not r.ok:
            L.append(head + f" **failed** | {_verdict(pv)} | - | - | - | - | - | - | - | - | - |")
            continue
        b = r.analysis["bit"]
        agree = "-" if pv is None else ("yes" if b["stick_slip"] == pv else "**no**")
        fb = _bit_point(r, 0.0)["dominant_frequency_hz"]
        fp = _bit_point(r, c.pipe_point)["dominant_frequency_hz"]
        L.append(head + f" {_verdict(b['stick_slip'])} | {_verdict(pv)} | {agree} | {_f(b['stuck_fraction'])} | "
                 f"{_f(b['ssi'])} | {_f(b['bit_speed_peak'])} | {b['stick_events']} | {b['micro_slips']} | "
                 f"{_f(b['stick_slip_period'])} | {_f(fb, 2)} | {_f(fp, 2)} |")
    L.append("")
    if ok:
        L += ["ours: the bit sticks (speed exactly zero) at least once in the steady window; SSI = (max - min)/(2 mean) "
              "of the bit speed there; cycles: stick-slip cycle onsets in the steady window; f_D: dominant frequency "
              "of the normalised spectrum (zero excluded); the pipe point is "
              f"{ok[0].case.pipe_point:g} m above the bit.", ""]
    return L


TOPDRIVE_SIGNALS = (("quill_speed", "quill speed", "rad/s", 1.0), ("motor_torque", "motor torque", "kN.m", 1e-3),
                    ("surface_torque", "surface torque", "kN.m", 1e-3))


def _topdrive(study, refs, diffs) -> list:
    rs = [r for r in _ok(study) if r.analysis.get("topdrive")]
    if not rs:
        return []
    L = ["## Top drive: quill speed, motor torque, surface torque", "",
         "Statistics over the analysis windows (mean and std over the statistics window, peak-to-peak over the "
         "peak-to-peak window, min/max over the steady window); stiff beside soft for each friction reading. "
         "Plot: `topdrive_signals.png`.", "",
         "| signal | case | controller | friction speed | mean | std | p2p | min | max | f_D [Hz] |",
         "|---|---|---|---|---|---|---|---|---|---|"]
    order = sorted(rs, key=lambda r: (r.case.friction_speed, r.case.topdrive.label != "stiff", r.case.name))
    for key, label, unit, k in TOPDRIVE_SIGNALS:
        for r in order:
            s = r.analysis["topdrive"][key]
            L.append(f"| {label} [{unit}] | {r.case.name} | {r.case.topdrive.label} | {r.case.friction_speed} | "
                     f"{_f(k * s['mean'])} | {_f(k * s['std'])} | {_f(k * s['p2p'])} | {_f(k * s['min'])} | "
                     f"{_f(k * s['max'])} | {_f(s['dominant_frequency_hz'], 2)} |")
    L.append("")
    return L


CONTROLLER_KEYS = ("topdrive.controller", "topdrive.mode")


def controller_groups(results) -> dict:
    """The top-drive results that differ only in the controller, with the stiff PI among them:
    {group label (the case name without the controller): {controller: result}}, in the cases' order."""
    import json

    groups = {}
    for r in results:
        if not (r.ok and r.case.topdrive):
            continue
        raw = {k: dict(v) if isinstance(v, dict) else v for k, v in r.case.raw.items()}
        for key in CONTROLLER_KEYS:
            raw.get("topdrive", {}).pop(key.split(".")[1], None)
        raw.pop("name", None)
        key = json.dumps(raw, sort_keys=True, default=str)
        label = "-".join(p for p in r.case.name.split("-") if p != r.case.topdrive.label)
        groups.setdefault(key, (label, {}))[1][r.case.topdrive.controller_in_use] = r
    return {label: rs for label, rs in groups.values() if len(rs) > 1 and "stiff" in rs}


def against_stiff(result, stiff) -> str:
    """The stick-slip verdict against the stiff PI's on the same case: cured, made worse, or as stiff."""
    a, b = bool(stiff.analysis["bit"]["stick_slip"]), bool(result.analysis["bit"]["stick_slip"])
    return "cured" if a and not b else ("made worse" if b and not a else ("still sticks" if b else "no stick-slip"))


def controller_rows(results: dict) -> list:
    """One table row per controller of a group (``controller_groups``): the controller's gains, stuck fraction,
    verdict against the stiff PI, bit speed, surface and motor torque, and in a well the contact torque's share
    of the surface torque and the stuck contact nodes (steady window)."""
    stiff = results["stiff"]
    rows = []
    for c, r in results.items():
        g, b, t = r.case.topdrive.gains(), r.analysis["bit"], r.analysis["topdrive"]
        well = "- | - |"
        if r.run.contact_torques is not None:
            s = torque_split(r)
            well = f"{_f(s['contact_torque'] / s['surface_torque'])} | {_f(s['stuck_mean'], 1)} / {s['stuck_max']} |"
        d = b["stuck_fraction_steady"] - stiff.analysis["bit"]["stuck_fraction_steady"]
        rows.append(f"| {c} | {g['kp']:.6g} | {g['ki']:.6g} | {g['torque_feedback']:.4g} | {b['stuck_fraction']:.4f} | "
                    f"{b['stuck_fraction_steady']:.4f} | {d:+.4f} | {_verdict(b['stick_slip'])} | "
                    f"{b['stick_events']} | "
                    f"{against_stiff(r, stiff) if c != 'stiff' else '-'} | {_f(b['bit_speed_peak'])} | "
                    f"{_f(_bit_point(r, 0.0)['std'])} | {t['surface_torque']['min'] / 1e3:.2f} .. "
                    f"{t['surface_torque']['max'] / 1e3:.2f} | {t['motor_torque']['min'] / 1e3:.2f} .. "
                    f"{t['motor_torque']['max'] / 1e3:.2f} | {well}")
    return rows


CONTROLLER_HEAD = ("| controller | kp [N.m.s/rad] | ki [N.m/rad] | Z [rad/(N.m.s)] | stuck fraction | stuck fraction, "
                   "steady | change vs stiff, steady | stick-slip | cycles | against the stiff PI | "
                   "bit speed peak [rad/s] | bit speed std [rad/s] | surface torque, steady [kN.m] | "
                   "motor torque, steady [kN.m] | contact torque / surface torque | stuck contact nodes mean / max |\n"
                   + "|---" * 16 + "|")


def controller_plot_name(label: str) -> str:
    return f"controllers_{label}.png" if label else "controllers.png"


def controller_tables(results, link=lambda name: f"`{name}`") -> list:
    """Per group of ``controller_groups``: its table, which controllers cure its stick-slip or make it worse, and
    its plot (``link(file name)``)."""
    L = []
    for label, rs in controller_groups(results).items():
        cured = [c for c, r in rs.items() if c != "stiff" and against_stiff(r, rs["stiff"]) == "cured"]
        worse = [c for c, r in rs.items() if c != "stiff" and against_stiff(r, rs["stiff"]) == "made worse"]
        first = "The stiff PI does not stick and slip here"
        if rs["stiff"].analysis["bit"]["stick_slip"]:
            first = f"Cured against the stiff PI: {', '.join(cured) or 'none'}"
        L += [f"### {label or 'the case'}", "", CONTROLLER_HEAD, *controller_rows(rs), "",
              f"{first}; made worse: {', '.join(worse) or 'none'}. Plot: {link(controller_plot_name(label))}.", ""]
    return L


def _controllers(study, refs, diffs) -> list:
    tables = controller_tables(study.results)
    if not tables:
        return []
    return ["## Controllers side by side", "",
            "The cases that differ only in the top drive's controller, each against the stiff PI: stuck fraction over "
            "the statistics window and the steady window (and its change from the stiff PI's), the stick-slip verdict "
            "(cured: the stiff PI sticks in the steady window, the controller does not; made worse: the reverse) and "
            "the stick-slip cycles in the steady window (one stick that lasts into the window is 0 or 1 cycles, not a "
            "limit cycle), "
            "bit-speed peak (steady window) and std (statistics window), surface and motor torque min .. max "
            "(steady window), and in a well the contact torque's share of the surface torque and the stuck contact "
            "nodes (steady-window means). Plots: bit speed, surface torque, motor torque (and stuck contact nodes) "
            "over time, one line per controller, and the stuck fractions.", "", *tables]


def well_results(results) -> list:
    """The results of cases run in a well (their runs carry the contact channels)."""
    return [r for r in results if r.ok and r.run.contact_torques is not None]


def steady_mask(result):
    w = result.case.protocol.steady_window
    t = result.run.time
    return (t >= w[0] - 1e-9) & (t <= w[1] + 1e-9)


def torque_split(result) -> dict:
    """Means over the steady window [N.m]: surface, bit and contact torque, and the residual
    surface - bit - contact (the change of the string's angular momentum over the window, and the drag of
    any mass-proportional damping); the hook load [N]; the stuck contact nodes (mean, max, share of the
    samples with any stuck)."""
    m = steady_mask(result)
    d = result.run.data
    mean = {k: float(np.mean(d[k][m])) for k in ("surface_torque", "bit_torque", "contact_torque", "hook_load")}
    stuck = d["stuck_contact_nodes"][m]
    return {**mean, "residual": mean["surface_torque"] - mean["bit_torque"] - mean["contact_torque"],
            "stuck_mean": float(np.mean(stuck)), "stuck_max": int(np.max(stuck)),
            "stuck_share": float(np.mean(stuck > 0))}


def _well_path_text(case) -> str:
    from ..model.well import Profile

    p, h = case.well.path, case.well.hole
    if isinstance(p, Profile):
        path = (f"J/S profile: kick-off {p.kickoff_depth:g} m, build {math.degrees(p.build_rate) * 30:.3g} deg/30 m "
                f"to {math.degrees(p.hold_inclination):.4g} deg"
                + (f", drop from {p.drop_depth:g} m to {math.degrees(p.final_inclination):.4g} deg" if p.drop_rate > 0
                   else ", hold"))
    else:
        path = f"{len(p.md)} survey stations to {p.length:g} m"
    return (f"{path}; casing shoe {h.shoe_depth:g} m, mud {h.mud_density:g} kg/m3, wall friction cased "
            f"{h.mu_static_cased:g}/{h.mu_kinetic_cased:g}, open hole {h.mu_static_open:g}/{h.mu_kinetic_open:g} "
            "(static/kinetic)")


def _well(study, refs, diffs) -> list:
    rs = well_results(study.results)
    if not rs:
        return []
    L = ["## The well: torque split, hook load, stuck contact nodes", ""]
    wells = {}
    for r in rs:
        wells.setdefault(r.case.well, []).append(r.case)
    L += [f"- {_well_path_text(cases[0])} ({', '.join(c.name for c in cases)})." for cases in wells.values()]
    L += ["", "Means over the steady window: surface torque = bit torque + contact torque + residual. The residual is "
          "the change of the string's angular momentum over the window plus the drag of the mass-proportional "
          "damping (alpha of the case) on the rotating string; in steady rotation with alpha = 0 it vanishes. "
          "Stuck contact nodes: interior nodes held by the wall (speed exactly 0). Plots: `torque_along_string.png`, "
          "`stuck_contact_nodes.png`, `well_path.png`.", "",
          "| case | Ω_r [rad/s] | α [1/s] | surface [kN.m] | bit [kN.m] | contact [kN.m] | residual [N.m] | "
          "residual / surface | hook load [kN] | stuck nodes mean / max | share of time any stuck |",
          "|" + "---|" * 11]
    for r in rs:
        s = torque_split(r)
        alpha = r.case.damping.alpha if r.case.damping is not None else float("nan")
        rel = s["residual"] / s["surface_torque"] if s["surface_torque"] else float("nan")
        L.append(f"| {r.case.name} | {r.case.rotary_speed_value:g} | {alpha:g} | {_f(s['surface_torque'] / 1e3, 4)} | "
                 f"{_f(s['bit_torque'] / 1e3, 4)} | {_f(s['contact_torque'] / 1e3, 4)} | {s['residual']:.4g} | "
                 f"{rel:.3e} | {_f(s['hook_load'] / 1e3, 1)} | "
                 f"{_f(s['stuck_mean'], 2)} / {s['stuck_max']} of {r.run.contact_torques.shape[1] - 2} | "
                 f"{_f(s['stuck_share'])} |")
    L.append("")
    return L


def _verdicts_by_reading(study, refs, diffs) -> list:
    ok = _ok(study)
    have = [r for r in ok if refs[r.case.name] and refs[r.case.name].get("stick_slip") is not None]
    if not have:
        return []
    L = ["## Which friction reading reproduces which verdict", "",
         "| friction speed | paper verdicts reproduced | cases that differ |", "|---|---|---|"]
    for fs in ("angular", "slip_rate"):
        rs = [r for r in have if r.case.friction_speed == fs]
        if not rs:
            continue
        bad = [r for r in rs if r.analysis["bit"]["stick_slip"] != refs[r.case.name]["stick_slip"]]
        txt = "; ".join(f"{r.case.name} (paper {_verdict(refs[r.case.name]['stick_slip'])}, ours "
                        f"{_verdict(r.analysis['bit']['stick_slip'])})" for r in bad) or "none"
        L.append(f"| {fs} | {len(rs) - len(bad)} of {len(rs)} | {txt} |")
        for r in bad:
            diffs.append(f"Verdict differs for {r.case.name}: the paper reports "
                         f"{_verdict(refs[r.case.name]['stick_slip'])} ({refs[r.case.name]['source']}), we get "
                         f"{_verdict(r.analysis['bit']['stick_slip'])} (stuck fraction "
                         f"{_f(r.analysis['bit']['stuck_fraction_steady'])} in the steady window, bit speed "
                         f"{_f(_bit_point(r, 0.0)['mean'], 2)} ± {_f(_bit_point(r, 0.0)['std'], 2)} rad/s).")
    L.append("")
    return L


def _mean_speed_tables(study, refs, diffs) -> list:
    sc = study.scenario
    if sc.paper not in TABLE_KEYS:
        return []
    ok = _ok(study)
    tab = tables()[TABLE_KEYS[sc.paper]]
    dist = [float(d) for d in tab["distance_above_bit_m"]]
    L = [f"## Paper {TABLE_TITLES[sc.paper]} beside ours", ""]
    for fs in ("angular", "slip_rate"):
        rs = [r for r in ok if r.case.friction_speed == fs and refs[r.case.name] and refs[r.case.name]["means"]
              and r.case.model == "fe"]
        if not rs:
            continue
        L += [f"Friction decay on the {'bit angular speed' if fs == 'angular' else 'slip rate R_b |ω_b|'} "
              f"(`friction_speed = \"{fs}\"`); mean angular speed [rad/s], paper / ours / ours - paper:", "",
              "| distance above bit [m] | " + " | ".join(f"{_column_label(sc.paper, refs[r.case.name]['column'])}: "
                                                        f"paper | ours | diff" for r in rs) + " |",
              "|---|" + "---|---|---|" * len(rs)]
        worst = {}
        for d in dist:
            cells = []
            for r in rs:
                pm = refs[r.case.name]["means"].get(d)
                p = _bit_point(r, d)
                if p is None or pm is None:
                    cells.append("- | - | -")
                    continue
                dd = p["mean"] - pm
                worst[r.case.name] = max(worst.get(r.case.name, 0.0), abs(dd))
                nd = 4 if sc.paper == "table5" else 2
                cells.append(f"{pm:.{nd}f} | {p['mean']:.{nd + 1}f} | {dd:+.{nd + 1}f}")
            L.append(f"| {d:g} | " + " | ".join(cells) + " |")
        L.append("")
        for r in rs:
            if r.case.name in worst:
                pm0 = refs[r.case.name]["means"][0.0]
                diffs.append(f"{r.case.name}: mean speeds differ from the paper's column "
                             f"{refs[r.case.name]['column']} by up to {worst[r.case.name]:.3f} rad/s "
                             f"({100 * worst[r.case.name] / max(pm0, 1e-9):.1f} % of the paper's bit mean).")
    return L


def _dominant_frequencies(study, refs, diffs) -> list:
    sc = study.scenario
    if sc.paper not in TABLE_KEYS:
        return []
    L = ["Dominant frequencies [Hz] (paper: text of section 4; ours: bit / pipe point; 1/period: the inverse of "
         "the stick-slip period):", "", "| case | paper | ours, bit | ours, pipe | 1/period [Hz] |", "|---|---|---|---|---|"]
    for r in _ok(study):
        ref = refs[r.case.name]
        pf = (ref or {}).get("dominant_frequency")
        if sc.paper == "table5":
            pf = "about 0.19"
        T = r.analysis["bit"]["stick_slip_period"]
        L.append(f"| {r.case.name} | {pf or '-'} | {_f(_bit_point(r, 0.0)['dominant_frequency_hz'], 2)} | "
                 f"{_f(_bit_point(r, r.case.pipe_point)['dominant_frequency_hz'], 2)} | "
                 f"{_f(1.0 / T if T == T and T > 0 else None, 3)} |")
    L.append("")
    return L


def _fig6(study, refs, diffs) -> list:
    ok = _ok(study)
    if study.scenario.paper != "fig6" or not ok:
        return []
    L = ["## Fig. 6: FE vs lumped vs the standalone RK45 reference", "",
         "| case | model | bit-speed peak [rad/s] | period [s] | stuck fraction | f_D [Hz] | peak vs reference | "
         "period vs reference |", "|---|---|---|---|---|---|---|---|"]
    refrun = {r.case.friction_speed: r for r in ok if r.case.model == "reference"}
    for r in ok:
        b = r.analysis["bit"]
        rr = refrun.get(r.case.friction_speed)
        rel = rel2 = "-"
        if rr is not None and rr is not r:
            rb = rr.analysis["bit"]
            rel = f"{100 * (b['bit_speed_peak'] / rb['bit_speed_peak'] - 1):+.3f} %"
            if not math.isnan(b["stick_slip_period"]) and not math.isnan(rb["stick_slip_period"]):
                rel2 = f"{100 * (b['stick_slip_period'] / rb['stick_slip_period'] - 1):+.3f} %"
        L.append(f"| {r.case.name} | {r.case.model} | {_f(b['bit_speed_peak'])} | {_f(b['stick_slip_period'])} | "
                 f"{_f(b['stuck_fraction'], 4)} | {_f(_bit_point(r, 0.0)['dominant_frequency_hz'], 2)} | {rel} | "
                 f"{rel2} |")
    L += ["", "The paper shows the two models' bit speeds (Fig. 6) in 'good agreement' without figures; "
          "the table above is the quantitative comparison.", ""]
    return L


def _first_mode_lines(study) -> list:
    """Our string's first torsional mode; beside the paper's only when the string is the paper's."""
    from ..model.geometry import paper_string, same_string
    from ..model.modal import exact_frequencies

    ok = _ok(study)
    g = ok[0].case.geometry
    f1 = float(exact_frequencies(g, 1)[0]) / (2.0 * math.pi)
    if same_string(g, paper_string()):
        f1p = tables()["table2_torsional_natural_frequencies"]["text_values"]["f1_Hz"]
        return [f"- The first torsional natural frequency of our string (pure torsion, continuous shaft) is {f1:.4f} Hz, "
                f"{100 * (f1 / f1p - 1):+.1f} % from the paper's {f1p} Hz for the same string (a 3-D beam model); "
                "our dominant stick-slip frequencies are to be read against our first mode."]
    fb = [p["dominant_frequency_hz"] for r in ok for p in r.analysis["points"] if p["distance_above_bit_m"] == 0.0]
    fb = [x for x in fb if x == x]
    ratio = (f"; the bit's dominant frequency is {min(fb):.2f}-{max(fb):.2f} Hz, "
             f"{min(fb) / f1:.2f}-{max(fb) / f1:.2f} times it") if fb else ""
    return [f"- The first torsional natural frequency of this study's string (pure torsion, continuous shaft) is "
            f"{f1:.4f} Hz{ratio}. The paper gives no natural frequency for this string, so none is compared."]


def _differences(study, refs, diffs) -> list:
    sc = study.scenario
    ok = _ok(study)
    L = ["## Differences from the paper, stated plainly", ""]
    L += [f"- {d}" for d in diffs]
    if sc.paper in ("table4", "table5", "table7", "fig6", "field") and ok:
        L += _first_mode_lines(study)
        L.append("- Our model is torsion only (no axial-torsional coupling, no bit bounce); the paper's FE model is a "
                 "3-D ABAQUS beam model.")
    if sc.paper in TABLE_KEYS:
        L.append("- The paper's Eq. 2 does not say which speed the friction decay uses; each case runs with both "
                 "readings (`angular`: |ω_b| in rad/s, `slip_rate`: R_b |ω_b| in m/s) and the table above says which "
                 "reproduces which verdict.")
    for r in study.failed:
        L.append(f"- Case {r.case.name} failed: {_cell(r.error)}")
    if not diffs and not study.failed and sc.paper == "none":
        L.append("- The paper has no figures for this study.")
    L.append("")
    return L


def _files(study, refs, diffs) -> list:
    L = ["## Files", "",
         "`summary.csv` (one row per case and observation point), `cases.csv` (one row per case), per-case time "
         "series `<case>.csv` (fmpy cross-check CSV), plots:", ""]
    L += [f"- [{f}]({f})" for f in sorted(p.name for p in Path(study.out_dir).glob("*.png"))]
    L.append("")
    return L


def write_validation_report(res: dict, path) -> Path:
    """validation.md: pass/fail per criterion with the measured figures."""
    path = Path(path)
    L = ["# Validation", ""]
    crit = res["criteria"]
    n_pass = sum(c["status"] == "pass" for c in crit)
    n_fail = sum(c["status"] == "fail" for c in crit)
    n_skip = sum(c["status"] == "not run" for c in crit)
    L += [f"Written by `drillstring validate` (engine {res['engine']}) on "
          f"{_dt.datetime.now(_dt.timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}: {n_pass} passed, {n_fail} failed, "
          f"{n_skip} not run; wall time {res['wall_s']:.1f} s. The per-case time series (CSV) of fig6/ are not "
          "committed; the command writes them.", ""]
    L += ["| criterion | measured | limit | result |", "|---|---|---|---|"]
    for c in crit:
        st = {"pass": "PASS", "fail": "**FAIL**"}.get(c["status"], c["status"])
        det = f" ({c['detail']})" if c.get("detail") else ""
        L.append(f"| {_cell(c['criterion'] + det)} | {_cell(c['measured'])} | {_cell(c['limit'])} | {st} |")
    L.append("")
    if res["fig6"]:
        L += ["## Fig. 6 (7.33 rad/s, 40 kN, xi 0.03)", "",
              "`fe` and `lumped` start like the paper's lumped model (rotary speed applied at once); `fe_ramp` uses "
              "the paper's 10 s FE ramp. Full study: [fig6/report.md](fig6/report.md).", "",
              "| case | model | engine | stick-slip | bit-speed peak [rad/s] | period [s] | stuck fraction | f_D [Hz] |",
              "|---|---|---|---|---|---|---|---|"]
        for r in res["fig6"]:
            L.append(f"| {r['case']} | {r['model']} | {r['engine']} | {_f(r['stick_slip'])} | {_f(r['bit_speed_peak'])} | "
                     f"{_f(r['stick_slip_period'])} | {_f(r['stuck_fraction'], 4)} | {_f(r['dominant_frequency_hz'], 2)} |")
        L.append("")
    if res["convergence"]:
        keys = [k for k in res["convergence"][0] if k not in ("scheme", "step_s")]
        L += ["## Co-simulation vs the monolithic truth", "",
              "TopDrive.fmu + DrillString.fmu against the same top drive and string in one core stepper "
              "(`drillstring.cosim.master.convergence_study`).", "",
              "| scheme | step [ms] | " + " | ".join(keys) + " |", "|---|---|" + "---|" * len(keys)]
        for r in res["convergence"]:
            L.append(f"| {r['scheme']} | {1e3 * r['step_s']:g} | " + " | ".join(f"{r[k]:.4g}" for k in keys) + " |")
        L.append("")
    L += ["## Natural frequencies (top clamped, bit free)", "",
          "| mode | FE 64+32 [rad/s] | exact [rad/s] | FE - exact | paper Table 2 [rad/s] | exact - paper |",
          "|---|---|---|---|---|---|"]
    for m in res["modal"]:
        L.append(f"| {m['mode']} | {m['fe_rad_s']:.4f} | {m['exact_rad_s']:.4f} | {m['fe_vs_exact_pct']:+.3f} % | "
                 f"{m['paper_rad_s']:.2f} | {m['exact_vs_paper_pct']:+.2f} % |")
    L.append("")
    path.write_text("\n".join(L), encoding="utf-8")
    return path
