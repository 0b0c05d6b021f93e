"""One calibration from the command line's arguments to its outputs (``drillstring calibrate``)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..studies.scenario import load_scenario
from .features import feature_errors
from .fit import MIN_CYCLES, CalibrationError, Fit, Problem, fit
from .model import Coordinates, resolve
from .records import RecordError, quality_report, read_column_map, read_record, to_grid
from . import report as R

FRICTION = ("friction.mu_static", "friction.mu_kinetic", "friction.decay")
SETTLE_FRACTION = 0.1   # default fit window: the record after its first 10 % (the model's start-up transient)


@dataclass
class Calibration:
    fit: Fit
    params: list
    errors: dict          # window label -> feature_errors
    files: dict           # what was written
    quality: str


def parse_window(path, option: str, text: str | None, duration: float, default) -> tuple:
    """(a, b) [s] of ``a:b`` within the record's duration; RecordError names the file and the option."""
    if text is None:
        return default
    try:
        a, b = (float(x) for x in text.split(":"))
    except ValueError:
        raise RecordError(path, option, text, "a window is a:b in seconds from the record's start") from None
    if not 0.0 <= a < b:
        raise RecordError(path, option, text, "needs 0 <= a < b")
    if b > duration + 1e-9:
        raise RecordError(path, option, text, f"the record is shorter than the window: it lasts {duration:.6g} s")
    return a, b


def calibrate(record, scenario, fit_spec: str, fit_window: str | None = None, check_window: str | None = None,
              columns=None, out=None, case_name: str | None = None, n_starts: int = 8, n_best: int = 2,
              max_nfev: int = 60, workers: int | None = None) -> Calibration:
    """Fit ``fit_spec`` of the scenario's case to the record and write the calibrated scenario, the plots and
    report.md into ``out`` (default results/<scenario>_calibrated).  CalibrationError (after report.md is written)
    when the optimiser did not converge; the calibrated scenario is then not written."""
    sc = load_scenario(scenario, engine="core")
    case = sc.case(case_name) if case_name else sc.cases[0]
    params = resolve(case, fit_spec)
    rec = read_record(record, read_column_map(columns) if columns else None)
    T = rec.duration
    fw = parse_window(record, "--fit-window", fit_window, T, (SETTLE_FRACTION * T, T))
    cw = parse_window(record, "--check-window", check_window, T, None)
    dt = 1.0 / case.sample_rate
    t_end = dt * int((max(fw[1], cw[1] if cw else 0.0) + 1e-9) // dt)
    grid = to_grid(rec, dt, t_end)
    problem = Problem(case, Coordinates(params), grid, fw, None)
    problem.measured = problem.features_of(grid.channels, fw)
    _check_cycles(record, problem, params, fw)
    result = fit(problem, n_starts=n_starts, n_best=n_best, max_nfev=max_nfev, workers=workers)
    sim = problem.simulated(result.values, t_end)
    errors = {"fit window": feature_errors(problem.features_of(sim, fw), problem.measured)}
    if cw:
        meas_c = problem.features_of(grid.channels, cw)
        errors["check window"] = feature_errors(problem.features_of(sim, cw), meas_c)
    out = Path(out) if out else Path("results") / f"{sc.name}_calibrated"
    out.mkdir(parents=True, exist_ok=True)
    files = {"fit plot": R.overlay_plot(grid, sim, fw, out, "fit_window.png", f"{rec.path}: fit window {fw}")}
    if cw:
        files["check plot"] = R.overlay_plot(grid, sim, cw, out, "check_window.png", f"{rec.path}: check window {cw}")
    quality = quality_report(rec)
    cal = Calibration(result, params, errors, files, quality)
    if result.converged:
        doc = R.calibrated_document(case, result.values, f"{sc.name}_calibrated",
                                    f"{sc.name} calibrated to {Path(record).name} ({fit_spec})")
        files["scenario"] = R.write_scenario(out / f"{sc.name}_calibrated.toml", doc,
                                             f"drillstring calibrate {record} --scenario {scenario} --fit {fit_spec}\n"
                                             f"fit window {fw[0]:g}:{fw[1]:g} s; report: report.md")
    files["report"] = out / "report.md"
    files["report"].write_text(report_md(cal, record, scenario, fw, cw))
    if not result.converged:
        raise CalibrationError(record, "optimiser", result.message,
                               f"did not converge after {result.evaluations} evaluations; the best point so far is in "
                               f"{files['report']}, no calibrated scenario was written (more evaluations: "
                               "--max-evaluations, or fewer parameters)")
    return cal


def _check_cycles(record, problem: Problem, params, fw) -> None:
    """Too few stick-slip cycles in the fit window to fit a friction law: CalibrationError naming file and window."""
    if not any(p.name in FRICTION for p in params) or not problem.measured.bit:
        return
    n = problem.measured.bit["stick_events"]
    if n < MIN_CYCLES:
        raise CalibrationError(record, "--fit-window", f"{fw[0]:g}:{fw[1]:g}",
                               f"holds {n} stick-slip cycles of the bit; fitting a friction law needs at least "
                               f"{MIN_CYCLES}")


def report_md(cal: Calibration, record, scenario, fw, cw) -> str:
    f = cal.fit
    verdict = ("converged" if f.converged else "**DID NOT CONVERGE**") + f" ({f.message})"
    lines = [f"# Calibration of `{scenario}` to `{record}`", "",
             f"Optimiser: {verdict}; {f.evaluations} model runs in {f.wall:.1f} s; cost {f.cost:.4g} "
             f"(RMS residual {f.rms:.3g}).  Fit window {fw[0]:g}-{fw[1]:g} s"
             + (f", check window {cw[0]:g}-{cw[1]:g} s." if cw else "."), "", "## Record", "", cal.quality, "",
             "## Parameters", "", *R.parameter_table(f, cal.params), "",
             "The standard deviations are the local, statistical ones from the Jacobian at the solution; the spread "
             "of the refined starts below shows how well the optimum is pinned down beyond that.", "",
             "Correlations:", "", *R.correlation_table(f), "", "Refined starts (start -> end, cost, solver status):",
             ""]
    for start, end, cost, status in f.starts:
        lines.append("* " + ", ".join(f"{k.split('.')[-1]} {start[k]:.4g} -> {end[k]:.4g}" for k in f.names)
                     + f"; cost {cost:.4g}, status {status}")
    lines += ["", "## Features, measured against the calibrated model", ""]
    for label, errors in cal.errors.items():
        lines += R.prediction_table(errors, label) + [""]
    lines += [f"![{k}]({Path(v).name})" for k, v in cal.files.items() if k.endswith("plot")]
    if "scenario" in cal.files:
        lines += ["", f"Calibrated scenario: `{Path(cal.files['scenario']).name}` (`drillstring run` it)."]
    return "\n".join(lines) + "\n"
