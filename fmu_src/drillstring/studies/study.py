"""Run every case of a scenario and write the results.

``run_study(scenario, out_dir)`` runs the cases one after the other through the scenario's engine
(``fmu``: the FMUs under the fmpy master of ``drillstring.cosim.master``; ``core``: the same physics in
process; the ``reference`` model is always the in-process RK45 reference), with a progress bar over
the cases and over the simulated time of the running case.  A case that fails is recorded with its
error and the others go on.  Written to ``out_dir`` (default ``results/<scenario name>/``):

    <case>.csv      time series in fmpy's cross-check CSV format: a header of quoted names, ``time``
                    first, then rotary_speed, bit_speed [rad/s], bit_torque, surface_torque [N.m],
                    twist [rad], bit_mode (-1, 0 stuck, 1), the motor channels in top-drive mode, and
                    ``speed_<d>m`` [rad/s] at every observation point d [m above bit]
    summary.csv     one row per case and observation point: the paper's statistics at the point plus
                    the bit metrics and the case's parameters (a failed case: one row with ``error``)
    cases.csv       one row per case: parameters, bit metrics, paper verdict, wall time, error
    *.png           plots (see ``drillstring.studies.plots``)
    report.md       our figures beside the paper's (see ``drillstring.studies.report``)

No physics here: the runs are the core's or the FMUs', the analysis is ``drillstring.analysis.protocol``.
"""

from __future__ import annotations

import csv
import math
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..analysis.protocol import analyse
from ..errors import ParameterError
from .scenario import Case, Scenario
from ..integrate.simulate import Run, run_profile
from ..model.parameters import SYSTEM_MODEL

PROGRESS_CHUNK = 1.0  # [s] of simulated time between progress updates of the core engine


@dataclass
class CaseResult:
    case: Case
    run: Run | None = None            # samples at the case's observation points
    analysis: dict | None = None      # drillstring.analysis.protocol.analyse of ``run``
    error: str | None = None
    wall: float = 0.0                 # [s]
    files: list = field(default_factory=list)
    traceback: str | None = None      # of the error
    partial: np.ndarray | None = None  # samples recorded before a co-simulation error
    natural_frequencies_hz: np.ndarray | None = None   # of the case's model, set by the plots

    @property
    def ok(self) -> bool:
        return self.error is None


@dataclass
class StudyResult:
    scenario: Scenario
    out_dir: Path
    results: list
    wall: float = 0.0
    files: list = field(default_factory=list)

    @property
    def failed(self) -> list:
        return [r for r in self.results if not r.ok]


# ------------------------------------------------------------------------------------------ engines
def fmu_dir(root=None) -> Path:
    """Where the FMUs live: build/fmus (one build for every string and mesh: they are FMU parameters)."""
    from ..fmi.build import default_fmu_dir

    return Path(root) if root else default_fmu_dir()


def _observe(run: Run, case: Case, system) -> Run:
    """The run's speeds at the case's observation points (linear between nodes, by the core's
    observation weights)."""
    pos = np.asarray(run.distances, float)
    if pos.size != system.n_nodes or np.max(np.abs(pos - system.positions)) > 1e-6:
        raise ParameterError("observation_points", list(case.observation_points),
                             "the run's nodes do not match the case's model")
    W = system.observation_weights(case.observation_points)
    return Run(run.data, np.asarray(case.observation_points, float), run.speeds @ W.T, run.energy, run.meta)


def _run_core(case: Case, progress) -> Run:
    from ..integrate.stepper import Stepper

    system = case.system()
    st = Stepper(system, case.friction, h=case.internal_step, topdrive=case.topdrive,
                 contact=case.contact())
    dt = 1.0 / case.sample_rate
    per_chunk = max(1, int(round(PROGRESS_CHUNK / dt)))
    n_samples = int(round(case.t_end / dt))
    parts = []
    done = 0
    while done < n_samples:
        nxt = min(n_samples, done + per_chunk)
        part = run_profile(st, case.rotary_speed, case.wob, nxt * dt, sample_rate=case.sample_rate,
                           distances=case.observation_points)
        parts.append(part if not parts else Run(part.data[1:], part.distances, part.speeds[1:], part.energy,
                                                contact_torques=None if part.contact_torques is None
                                                else part.contact_torques[1:]))
        done = nxt
        if progress:
            progress(nxt * dt)
    data = np.concatenate([p.data for p in parts])
    speeds = np.concatenate([p.speeds for p in parts])
    node_torques = None if case.well is None else np.concatenate([p.contact_torques for p in parts])
    return Run(data, np.asarray(case.observation_points, float), speeds, parts[-1].energy,
               {"engine": "core", "h": case.internal_step}, node_torques)


def _run_reference(case: Case, progress) -> Run:
    from ..integrate.reference import simulate_lumped_reference

    run = simulate_lumped_reference(case.lumped_parameters(), case.friction, case.rotary_speed, case.wob_constant,
                                    case.t_end, sample_rate=case.sample_rate)
    if progress:
        progress(case.t_end)
    run.meta["engine"] = "reference"
    return _observe(run, case, case.system())


def _run_fmu(case: Case, progress, fmu_root=None) -> Run:
    from ..cosim import master as cosim

    if case.ssp:  # the drilling-system SSP under our master
        from .system import run_case as run_ssp_case

        return _sensors_observed(run_ssp_case(case, progress, fmu_root), case)
    if case.system_fmu:   # the top drive and the string in one FMU
        run = cosim.run_system(cosim.ensure_system_fmu(fmu_dir(fmu_root)), case.fmu_parameters(SYSTEM_MODEL),
                               case.rotary_speed, case.wob, case.t_end, step=case.communication_step,
                               sample_rate=case.sample_rate, progress=progress)
        run.meta.pop("log", None)
        return _sensors_observed(run, case)
    fmus = cosim.ensure_fmus(out_dir=fmu_dir(fmu_root))
    string = fmus["DrillString" if case.model == "fe" else "DrillStringLumped"]
    sp = case.fmu_parameters("DrillString" if case.model == "fe" else "DrillStringLumped")
    if case.drive == "direct":
        run = cosim.run_direct(string, sp, case.rotary_speed, case.wob, case.t_end, step=case.communication_step,
                               sample_rate=case.sample_rate, progress=progress)
    else:
        run = cosim.run_coupled(string, fmus["TopDrive"], sp, case.fmu_parameters("TopDrive"), case.rotary_speed,
                                case.wob, case.t_end, step=case.communication_step, scheme=case.coupling_scheme,
                                extrapolate=case.extrapolate_inputs, sample_rate=case.sample_rate,
                                progress=progress)
    run.meta.pop("log", None)
    if case.model == "fe":   # DrillString's sensors: the top, then the observation points (Case.fmu_parameters)
        return _sensors_observed(run, case)
    return _observe(run, case, case.system())


def _sensors_observed(run: Run, case: Case) -> Run:
    """A DrillString FMU run's speeds at the case's observation points: its sensors 2 .. (sensor 1: the top)."""
    pts = np.asarray(case.observation_points, float)
    pos = np.asarray(run.distances, float)[1:1 + pts.size]
    if pos.shape != pts.shape or np.max(np.abs(pos - pts)) > 1e-6 * max(1.0, case.geometry.length):
        raise ParameterError("observation_points", list(case.observation_points),
                             "the run's sensors do not sit at the case's observation points")
    return Run(run.data, pts, run.speeds[:, 1:1 + pts.size], run.energy, run.meta)


def prepare_fmus(cases, fmu_root=None) -> None:
    """Build (once, when missing or stale) the FMUs the fmu-engine cases need, before any progress bar
    is drawn: the build's messages then never cut into the bars, and the first case's time estimate
    does not include the build.  A build error is left to the case that needs the FMUs."""
    from ..cosim import master as cosim

    if any(c.engine == "fmu" and c.model != "reference" for c in cases):
        try:
            cosim.ensure_fmus(out_dir=fmu_dir(fmu_root))
        except Exception:  # recorded by each case that needs these FMUs
            pass


def simulate_case(case: Case, progress=None, fmu_root=None) -> Run:
    """One case through its engine; the Run holds the speeds at the observation points.
    ``progress(t)`` is called as simulated time goes on."""
    if case.model == "reference":
        return _run_reference(case, progress)
    if case.engine == "core":
        return _run_core(case, progress)
    return _run_fmu(case, progress, fmu_root)


# ------------------------------------------------------------------------------------------ study
def run_case(case: Case, progress=None, fmu_root=None) -> CaseResult:
    t0 = time.perf_counter()
    res = CaseResult(case)
    try:
        res.run = simulate_case(case, progress, fmu_root)
        res.analysis = analyse(res.run, case.protocol, case.observation_points)
    except Exception as e:  # recorded; the study goes on
        res.error = f"{type(e).__name__}: {e}"
        res.traceback = traceback.format_exc()
        partial = getattr(e, "partial", None)
        if partial is not None and len(partial):
            res.partial = partial
    res.wall = time.perf_counter() - t0
    return res


def run_study(scenario: Scenario, out_dir=None, progress: bool = True, cases=None, plots: bool = True,
              fmu_root=None) -> StudyResult:
    """Run the scenario's cases (all, or the names in ``cases``) and write every artifact."""
    from tqdm import tqdm

    from . import plots as plotting
    from . import report

    out = Path(out_dir) if out_dir else Path("results") / scenario.name
    out.mkdir(parents=True, exist_ok=True)
    todo = scenario.cases if not cases else [scenario.case(n) for n in cases]
    t_start = time.perf_counter()
    prepare_fmus(todo, fmu_root)   # any build prints its messages here, before the bars start
    results = []
    bar = tqdm(todo, desc=scenario.name, unit="case", disable=not progress, position=0)
    for case in bar:
        bar.set_postfix_str(case.name)
        inner = tqdm(total=case.t_end, desc=f"  {case.name}", unit="s", disable=not progress, position=1,
                     leave=False, bar_format="{l_bar}{bar}| {n:.0f}/{total:.0f} s simulated [{elapsed}<{remaining}]")
        last = [0.0]

        def tick(t, inner=inner, last=last):
            if t - last[0] >= 0.5 or t >= inner.total - 1e-9:
                inner.update(t - last[0])
                last[0] = t

        res = run_case(case, tick, fmu_root)
        inner.close()
        if res.ok:
            res.files.append(write_timeseries(out / f"{case.name}.csv", res.run))
        else:
            bar.write(f"case {case.name} failed: {res.error}")
            if res.partial is not None:
                p = out / f"{case.name}.partial.csv"
                write_structured_csv(p, res.partial)
                res.files.append(p)
        results.append(res)
    bar.close()
    study = StudyResult(scenario, out, results)
    study.files.append(write_summary(out / "summary.csv", study))
    study.files.append(write_cases(out / "cases.csv", study))
    if plots:
        study.files += plotting.study_plots(study, out)
    study.wall = time.perf_counter() - t_start
    study.files.append(report.write_report(study, out / "report.md"))
    return study


# ------------------------------------------------------------------------------------------ files
def speed_column(d: float) -> str:
    return f"speed_{d:g}m"


def write_structured_csv(path, data: np.ndarray) -> Path:
    """fmpy's cross-check CSV: quoted names in the header, ``time`` first, numbers unquoted."""
    path = Path(path)
    names = list(data.dtype.names)
    if names[0] != "time":
        raise ParameterError("columns", names[0], "time must come first")
    arr = np.column_stack([data[n] for n in names]) if len(data) else np.zeros((0, len(names)))
    with open(path, "w") as f:
        f.write(",".join(f'"{n}"' for n in names) + "\n")
        np.savetxt(f, arr, delimiter=",", fmt="%.17g")
    return path


def write_timeseries(path, run: Run) -> Path:
    names = list(run.data.dtype.names)
    cols = [speed_column(d) for d in run.distances]
    out = np.zeros(run.data.size, dtype=[(n, "f8") for n in names + cols])
    for n in names:
        out[n] = run.data[n]
    for j, c in enumerate(cols):
        out[c] = run.speeds[:, j]
    return write_structured_csv(path, out)


def case_parameters(case: Case) -> dict:
    return {"model": case.model, "drive": case.drive, "engine": "reference" if case.model == "reference" else case.engine,
            "rotary_speed": case.rotary_speed_value, "wob": case.wob_value,
            "xi": "" if case.xi is None else case.xi, "friction_speed": case.friction_speed,
            "topdrive_mode": case.topdrive.label if case.topdrive else ""}


BIT_KEYS = ("stuck_fraction", "stuck_fraction_steady", "ssi", "stick_slip", "bit_speed_peak", "stick_slip_period",
            "stick_events", "micro_slips", "backward_rotation")
POINT_KEYS = ("mean", "std", "p2p", "dominant_frequency_hz")
SUMMARY_COLUMNS = ("case", "distance_above_bit_m", *POINT_KEYS, *BIT_KEYS, "rotary_speed", "wob", "xi",
                   "friction_speed", "model", "drive", "engine", "topdrive_mode", "paper_mean", "paper_stick_slip",
                   "error")


def _fmt(x):
    if isinstance(x, bool) or x is None:
        return "" if x is None else ("true" if x else "false")
    if isinstance(x, float):
        return "" if math.isnan(x) else repr(x)
    return x


def write_summary(path, study: StudyResult) -> Path:
    from .report import paper_reference

    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, SUMMARY_COLUMNS)
        w.writeheader()
        for r in study.results:
            ref = paper_reference(study.scenario.paper, r.case)
            base = {"case": r.case.name, **case_parameters(r.case),
                    "paper_stick_slip": _fmt(ref.get("stick_slip")) if ref else ""}
            if not r.ok:
                w.writerow({**base, "error": r.error})
                continue
            bit = r.analysis["bit"]
            for p in r.analysis["points"]:
                pm = ""
                if ref and ref.get("means"):
                    pm = _fmt(ref["means"].get(p["distance_above_bit_m"]))
                w.writerow({**base, **{k: _fmt(v) for k, v in p.items()}, **{k: _fmt(bit[k]) for k in BIT_KEYS},
                            "paper_mean": pm, "error": ""})
    return Path(path)


def write_cases(path, study: StudyResult) -> Path:
    from .report import paper_reference

    cols = ("case", "model", "drive", "engine", "rotary_speed", "wob", "xi", "friction_speed", "topdrive_mode",
            *BIT_KEYS, "bit_dominant_frequency_hz", "pipe_point_m", "pipe_dominant_frequency_hz",
            "paper_stick_slip", "verdict_matches_paper", "wall_s", "error")
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, cols)
        w.writeheader()
        for r in study.results:
            ref = paper_reference(study.scenario.paper, r.case) or {}
            row = {"case": r.case.name, **case_parameters(r.case), "paper_stick_slip": _fmt(ref.get("stick_slip")),
                   "wall_s": f"{r.wall:.3f}", "error": r.error or "", "pipe_point_m": r.case.pipe_point}
            if r.ok:
                bit = r.analysis["bit"]
                row.update({k: _fmt(bit[k]) for k in BIT_KEYS})
                pts = {p["distance_above_bit_m"]: p for p in r.analysis["points"]}
                row["bit_dominant_frequency_hz"] = _fmt(pts[0.0]["dominant_frequency_hz"])
                row["pipe_dominant_frequency_hz"] = _fmt(pts[r.case.pipe_point]["dominant_frequency_hz"])
                if ref.get("stick_slip") is not None:
                    row["verdict_matches_paper"] = _fmt(bool(bit["stick_slip"]) == bool(ref["stick_slip"]))
            w.writerow(row)
    return Path(path)


# ------------------------------------------------------------------------------------------ validation
FIG6_SCENARIO = "paper_fig6_fe_vs_lumped.toml"

# acceptance limits of the validation set (relative unless stated)
LIMITS = {
    "lumped_vs_reference_peak": 0.005,       # bit-speed peak, lumped model vs RK45 reference
    "lumped_vs_reference_period": 0.01,      # stick-slip period
    "lumped_vs_reference_stuck": 0.02,       # stuck fraction
    "fe_vs_reference_peak": 0.03,            # Fig. 6 'good agreement': FE (same start) vs reference
    "fe_vs_reference_period": 0.03,
    "fe_vs_reference_frequency_hz": 0.02,    # dominant frequency, absolute [Hz]
    "cosim_final_bit_rms": 0.05,             # co-simulation at the smallest step vs monolithic [rad/s]
    "cosim_error_floor": 1e-3,               # [rad/s] below it an error counts as converged (0.014 % of 7.33)
    "modal_fe_vs_exact_pct": 0.5,            # modes 1-8, FE 64+32 vs the exact shaft
    "modal_exact_vs_paper_pct": 2.5,         # modes 2-10, exact shaft vs the paper's Table 2
}


def scenarios_dir() -> Path:
    from ..fmi.build import CHECKOUT

    return CHECKOUT / "scenarios"


def _criterion(name, measured, limit, ok, detail="", info=False):
    status = "info" if info else ("not run" if ok is None else ("pass" if ok else "fail"))
    return {"criterion": name, "measured": measured, "limit": limit, "status": status, "detail": detail}


def _rel(a, b):
    return abs(a / b - 1.0) if b else float("inf")


def convergence_criteria(rows) -> list:
    """Pass/fail of the co-simulation convergence rows (``drillstring.cosim.master.convergence_study``):
    per scheme the rotary-speed and bit-speed RMS errors decrease as the step shrinks (or are below
    LIMITS['cosim_error_floor']), and the bit-speed error at the smallest step is within
    LIMITS['cosim_final_bit_rms']."""
    crit = []
    fl = LIMITS["cosim_error_floor"]
    for scheme in sorted({r["scheme"] for r in rows}):
        rs = sorted((r for r in rows if r["scheme"] == scheme), key=lambda r: -r["step_s"])
        for key, what in (("rotary_speed_rms", "rotary-speed"), ("bit_speed_rms", "bit-speed")):
            e = [r[key] for r in rs]
            crit.append(_criterion(f"co-simulation ({scheme}): {what} RMS error decreases with the step",
                                   ", ".join(f"{1e3 * r['step_s']:g} ms: {r[key]:.3g}" for r in rs) + " rad/s",
                                   f"decreasing, or below {fl:g} rad/s",
                                   all(b < a or b <= fl for a, b in zip(e, e[1:]))))
        last = rs[-1]["bit_speed_rms"]
        crit.append(_criterion(f"co-simulation ({scheme}): bit-speed RMS error at {1e3 * rs[-1]['step_s']:g} ms",
                               f"{last:.3g} rad/s", f"{LIMITS['cosim_final_bit_rms']:g} rad/s",
                               last <= LIMITS["cosim_final_bit_rms"]))
    return crit


def _fig6_criteria(study, engine: str, crit: list) -> list:
    """Criteria 1-2 (appended to ``crit``): the lumped model and the FE string against the RK45 reference
    at Fig. 6, per friction reading; returns the Fig. 6 table rows."""
    by = {(r.case.model, r.case.name.split("-")[0], r.case.friction_speed): r for r in study.results}
    fig6 = []
    for fs in ("angular", "slip_rate"):
        ref = by.get(("reference", "reference", fs))
        lum = by.get(("lumped", "lumped", fs))
        fe = by.get(("fe", "fe", fs))
        if ref is None or not ref.ok:
            crit.append(_criterion(f"RK45 reference runs ({fs})", ref.error if ref else "missing", "-", False))
            continue
        rb = ref.analysis["bit"]
        for label, r, kind in ((f"lumped ({engine}) vs RK45 reference", lum, "lumped"),
                               ("FE 64+32 (same start) vs RK45 reference", fe, "fe")):
            tag = f"{label}, friction {fs}"
            if r is None or not r.ok:
                crit.append(_criterion(tag, r.error if r else "missing", "-", False))
                continue
            b = r.analysis["bit"]
            both = b["stick_slip"] and rb["stick_slip"]
            crit.append(_criterion(f"{tag}: both stick and slip", f"{b['stick_slip']} / {rb['stick_slip']}",
                                   "both true", bool(both)))
            dp = _rel(b["bit_speed_peak"], rb["bit_speed_peak"])
            dT = _rel(b["stick_slip_period"], rb["stick_slip_period"]) if both else float("nan")
            crit.append(_criterion(f"{tag}: bit-speed peak", f"{b['bit_speed_peak']:.4f} vs {rb['bit_speed_peak']:.4f} "
                                   f"rad/s ({100 * dp:.3f} %)", f"{100 * LIMITS[kind + '_vs_reference_peak']:g} %",
                                   dp <= LIMITS[kind + "_vs_reference_peak"]))
            crit.append(_criterion(f"{tag}: stick-slip period", f"{b['stick_slip_period']:.4f} vs "
                                   f"{rb['stick_slip_period']:.4f} s ({100 * dT:.3f} %)",
                                   f"{100 * LIMITS[kind + '_vs_reference_period']:g} %",
                                   bool(dT <= LIMITS[kind + "_vs_reference_period"])))
            if kind == "lumped":
                ds = _rel(b["stuck_fraction"], rb["stuck_fraction"])
                crit.append(_criterion(f"{tag}: stuck fraction", f"{b['stuck_fraction']:.4f} vs "
                                       f"{rb['stuck_fraction']:.4f} ({100 * ds:.2f} %)",
                                       f"{100 * LIMITS['lumped_vs_reference_stuck']:g} %",
                                       ds <= LIMITS["lumped_vs_reference_stuck"]))
            else:
                fb = r.analysis["points"][-1]["dominant_frequency_hz"]
                fr = ref.analysis["points"][-1]["dominant_frequency_hz"]
                crit.append(_criterion(f"{tag}: dominant frequency", f"{fb:.2f} vs {fr:.2f} Hz",
                                       f"{LIMITS['fe_vs_reference_frequency_hz']:g} Hz",
                                       abs(fb - fr) <= LIMITS["fe_vs_reference_frequency_hz"] + 1e-9))
        for r in (ref, lum, fe, by.get(("fe", "fe_ramp", fs))):
            if r is not None and r.ok:
                b = r.analysis["bit"]
                fig6.append({"case": r.case.name, "model": r.case.model, "engine": r.case.engine if r.case.model !=
                             "reference" else "reference", "friction_speed": fs, "stick_slip": b["stick_slip"],
                             "bit_speed_peak": b["bit_speed_peak"], "stick_slip_period": b["stick_slip_period"],
                             "stuck_fraction": b["stuck_fraction"],
                             "dominant_frequency_hz": r.analysis["points"][-1]["dominant_frequency_hz"]})
    return fig6


def run_validation(out_dir, engine: str = "fmu", progress: bool = True, cosim: bool = True, fmu_root=None,
                   scenario_path=None, convergence_kw=None) -> dict:
    """The validation set; writes validation.md and validation.json into ``out_dir`` (and the Fig. 6
    study into ``out_dir/fig6``).  Returns {'criteria': [...], 'modal': [...], 'convergence': [...],
    'report': path}."""
    import json

    from .report import write_validation_report
    from .scenario import load_scenario

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    crit = []
    # 1-2. Fig. 6 and lumped vs reference
    sc = load_scenario(scenario_path or scenarios_dir() / FIG6_SCENARIO, engine=engine)
    study = run_study(sc, out / "fig6", progress=progress, fmu_root=fmu_root)
    fig6 = _fig6_criteria(study, engine, crit)
    # 3. co-simulation vs monolithic
    conv = []
    if not cosim:
        crit.append(_criterion("co-simulation converges to the monolithic truth", "skipped (--no-cosim)", "-", None))
    elif engine != "fmu":
        crit.append(_criterion("co-simulation converges to the monolithic truth", "needs the FMUs (engine fmu)",
                               "-", None))
    else:
        from ..cosim import master as cs

        kw = dict(convergence_kw or {})
        if fmu_root is not None:
            kw.setdefault("fmus", cs.ensure_fmus(fmu_dir(fmu_root)))
        try:
            conv = cs.convergence_study(**kw)
        except Exception as e:  # recorded as a failed criterion
            crit.append(_criterion("co-simulation convergence study runs", f"{type(e).__name__}: {e}", "-", False))
        crit += convergence_criteria(conv)
    # 4. modal table
    from ..model.geometry import paper_string
    from ..model.modal import modal_table

    modal = modal_table(paper_string(), 10)
    w1 = max(abs(m["fe_vs_exact_pct"]) for m in modal[:8])
    crit.append(_criterion("modal: FE 64+32 vs exact shaft, modes 1-8", f"max {w1:.3f} %",
                           f"{LIMITS['modal_fe_vs_exact_pct']:g} %", w1 <= LIMITS["modal_fe_vs_exact_pct"]))
    w2 = max(abs(m["exact_vs_paper_pct"]) for m in modal[1:])
    crit.append(_criterion("modal: exact shaft vs paper Table 2, modes 2-10", f"max {w2:.2f} %",
                           f"{LIMITS['modal_exact_vs_paper_pct']:g} %", w2 <= LIMITS["modal_exact_vs_paper_pct"]))
    crit.append(_criterion("modal: mode 1 vs paper Table 2 (3-D beam model; not a criterion)",
                           f"{modal[0]['exact_rad_s']:.4f} vs {modal[0]['paper_rad_s']} rad/s "
                           f"({modal[0]['exact_vs_paper_pct']:+.2f} %)", "-", None,
                           "torsion-only models cannot reproduce the paper's first mode", info=True))
    res = {"engine": engine, "criteria": crit, "fig6": fig6, "convergence": conv, "modal": modal,
           "wall_s": time.perf_counter() - t0, "limits": LIMITS}
    (out / "validation.json").write_text(json.dumps(res, indent=1, default=str))
    res["report"] = write_validation_report(res, out / "validation.md")
    return res
