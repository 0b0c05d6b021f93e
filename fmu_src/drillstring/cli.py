"""Command-line interface: ``drillstring COMMAND``.  User mistakes give one line and exit code 2.

    drillstring modes      natural frequencies of a scenario's string: FE vs the exact shaft
    drillstring tune       the top drive's controllers tuned for a scenario's string, R(f) at its modes
    drillstring run        run a scenario file: time series, summary.csv, plots, report.md
    drillstring validate   the validation set, one report with pass/fail per criterion
    drillstring build      build the FMUs (build_fmu.py)
    drillstring sweep      stability maps and hysteresis sweeps (drillstring.sweeps.runner)
    drillstring calibrate  fit friction, damping and an equivalent string to a measured record
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


from .errors import ParameterError
from .model.parameters import NATIVE_MODELS


class UserError(Exception):
    """A mistake of the user: printed as one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _modes_string(args):
    """(label, geometry, mass, JSON head) of the string whose modes ``modes`` prints."""
    from .model.geometry import paper_string

    mesh = (args.pipe_elements, args.collar_elements)
    if args.scenario is None:
        mesh = tuple(d if n is None else n for n, d in zip(mesh, (64, 32)))
        for k, n in zip(("--pipe-elements", "--collar-elements"), mesh):
            if n < 1:
                raise ParameterError(k, n, "must be >= 1")
        mass = args.mass or "consistent"
        head = {"scenario": None, "cases": None, "pipe_elements": mesh[0], "collar_elements": mesh[1]}
        return "the paper's string", paper_string(*mesh), mass, head
    if mesh != (None, None):
        raise UserError("--pipe-elements/--collar-elements: the scenario's sections give the mesh")
    from .studies.scenario import load_scenario

    sc = load_scenario(args.scenario, engine="core")     # the engine does not change the string
    cases = [sc.case(args.case)] if args.case else sc.cases
    strings = {}
    for c in cases:
        strings.setdefault((c.geometry, args.mass or c.mass), []).append(c.name)
    if len(strings) > 1:
        raise UserError(f"{sc.path}: the cases have {len(strings)} different strings or mass matrices; "
                        f"choose one with --case (one of {', '.join(c.name for c in cases)})")
    (geometry, mass), names = next(iter(strings.items()))
    return str(sc.path), geometry, mass, {"scenario": str(sc.path), "cases": names}


def _section_dict(s) -> dict:
    return {"name": s.name, "length": s.length, "outer_diameter": s.outer_diameter,
            "inner_diameter": s.inner_diameter, "polar_moment": s.polar_moment, "density": s.density,
            "shear_modulus": s.shear_modulus, "elements": int(s.elements), "element_length": s.element_length}


def _modes(args) -> int:
    from .model.modal import modal_table

    label, geometry, mass, head = _modes_string(args)
    rows = modal_table(geometry, args.n_modes, mass)
    if args.json:
        print(json.dumps({**head, "mass": mass, "sections": [_section_dict(s) for s in geometry.sections],
                          "modes": rows}, indent=1))
        return 0
    paper = any(r["paper_rad_s"] is not None for r in rows)
    secs = "; ".join(f"{s.name} {s.length:g} m, {s.elements} elements" for s in geometry.sections)
    print(f"Torsional natural frequencies, top clamped, bit free: {label} ({secs}; {mass} mass): FE vs the exact "
          f"continuous shaft" + (" vs the paper's Table 2 (3-D beam model)" if paper else ""))
    print(f"{'mode':>4} {'FE Hz':>9} {'exact Hz':>9} {'FE rad/s':>10} {'exact rad/s':>12} {'FE-exact %':>10}"
          + (f" {'paper rad/s':>11} {'exact-paper %':>13}" if paper else ""))
    for r in rows:
        p = "" if r["paper_rad_s"] is None else f" {r['paper_rad_s']:11.2f} {r['exact_vs_paper_pct']:13.2f}"
        print(f"{r['mode']:>4} {r['fe_hz']:9.4f} {r['exact_hz']:9.4f} {r['fe_rad_s']:10.4f} {r['exact_rad_s']:12.4f} "
              f"{r['fe_vs_exact_pct']:10.3f}{p}")
    return 0


def _tune_topdrive(args, geometry):
    """The scenario's top drive (its case's [topdrive]; the defaults for the string when it has none)."""
    from .model.topdrive import TopDriveParams
    from .studies.scenario import load_scenario

    if args.scenario is not None:
        sc = load_scenario(args.scenario, engine="core")
        case = sc.case(args.case) if args.case else sc.cases[0]
        if case.topdrive is not None:
            return case.topdrive
    return TopDriveParams.for_string(geometry)


def _tune(args) -> int:
    from .studies.tune import plot, ssp_set, tune

    label, geometry, mass, head = _modes_string(args)
    topdrive = _tune_topdrive(args, geometry)
    res = {**head, "mass": mass, **tune(geometry, topdrive, mass)}
    files = []
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "tune.json").write_text(json.dumps(res, indent=1))
        files += [out / "tune.json", plot(res, topdrive, out / "reflection.png")]
    if args.ssp_set:
        files.append(ssp_set(res, topdrive, args.controller or topdrive.controller_in_use, Path(args.ssp_set)))
    if args.json:
        print(json.dumps({**res, "files": [str(f) for f in files]}, indent=1))
        return 0
    modes = ", ".join(f"{f:.4f}" for f in res["modes_hz"])
    print(f"Top-drive tuning for {label}: FE modes {modes} Hz ({mass} mass), top-section impedance zeta = "
          f"{res['pipe_impedance']:.6g} N.m.s/rad, top-drive inertia {res['top_inertia']:.6g} kg.m2, "
          f"drive lag {res['lag']:g} s, encoder filter {res['encoder_lag']:g} s; f_c = first mode")
    if res["note"]:
        print(f"note: {res['note']}")
    print(f"{'controller':<12} {'kp N.m.s/rad':>13} {'ki N.m/rad':>12} {'Z rad/(N.m.s)':>14}  "
          + " ".join(f"{'R(f' + str(k + 1) + ')':>7}" for k in range(len(res["modes_hz"]))))
    for r in res["controllers"]:
        print(f"{r['controller']:<12} {r['kp']:13.6g} {r['ki']:12.6g} {r['torque_feedback']:14.6g}  "
              + " ".join(f"{x:7.4f}" for x in r["reflection_at_modes"]))
    for f in files:
        print(f"wrote {f}")
    return 0


def _run(args) -> int:
    from .studies.scenario import load_scenario
    from .studies.study import run_study

    sc = load_scenario(args.scenario, engine=args.engine)
    if args.case:
        for name in args.case:
            sc.case(name)
    if args.check:
        print(f"{sc.path}: valid; study '{sc.name}', engine {sc.engine}, {len(sc.cases)} cases:")
        for c in sc.cases:
            print(f"  {c.name}: model {c.model}, drive {c.drive}, rotary speed {c.rotary_speed_value:g} rad/s, "
                  f"wob {c.wob_value:g} N, xi {'-' if c.xi is None else c.xi}, friction {c.friction_speed}, "
                  f"t_end {c.t_end:g} s")
        return 0
    out = Path(args.out) if args.out else Path("results") / sc.name
    if out.exists() and not out.is_dir():
        raise UserError(f"--out {out}: exists and is not a folder")
    study = run_study(sc, out, progress=not args.quiet, cases=args.case, plots=not args.no_plots,
                      fmu_root=args.fmu_dir)
    n_bad = len(study.failed)
    print(f"{sc.name}: {len(study.results) - n_bad} of {len(study.results)} cases done in {study.wall:.1f} s; "
          f"report: {out / 'report.md'}")
    for r in study.failed:
        print(f"  failed: {r.case.name}: {r.error}", file=sys.stderr)
    return 1 if n_bad else 0


def _validate(args) -> int:
    from .studies.study import run_validation

    out = Path(args.out) if args.out else Path("results") / "validation"
    res = run_validation(out, engine=args.engine, progress=not args.quiet, cosim=not args.no_cosim,
                         fmu_root=args.fmu_dir)
    n_fail = sum(1 for c in res["criteria"] if c["status"] == "fail")
    n_pass = sum(1 for c in res["criteria"] if c["status"] == "pass")
    n_skip = sum(1 for c in res["criteria"] if c["status"] == "not run")
    print(f"validation: {n_pass} passed, {n_fail} failed, {n_skip} not run; "
          f"report: {res['report']}")
    return 1 if n_fail else 0


def _build(args) -> int:
    from .build import build
    from .fmi.build import check

    paths = build(args.out, args.only)
    for p in paths:
        print(p)
    if args.check and check(paths):
        return 1
    return 0


def _sweep(args) -> int:
    from .sweeps.runner import load_sweep, run_sweep

    if args.workers is not None and args.workers < 1:
        raise ParameterError("--workers", args.workers, "must be >= 1")
    sw = load_sweep(args.scenario, engine=args.engine)
    res = run_sweep(sw, args.out, scheduler=args.scheduler, workers=args.workers, progress=not args.no_progress,
                    retry_failed=args.retry_failed, fmu_root=args.fmu_dir)
    ok = sum(r["status"] == "ok" for r in res.rows)
    print(f"{sw.name}: {len(res.executed)} runs executed, {len(res.skipped)} already done, {ok}/{len(sw.runs)} ok, "
          f"wall {res.wall:.1f} s on {res.workers} workers -> {res.out_dir}")
    for f in res.files:
        print(f"  {f}")
    return 0 if ok == len(sw.runs) else 1


def _calibrate(args) -> int:
    from .calibrate.calibration import calibrate

    cal = calibrate(args.record, args.scenario, args.fit, fit_window=args.fit_window, check_window=args.check_window,
                    columns=args.columns, out=args.out, case_name=args.case, n_starts=args.starts,
                    max_nfev=args.max_evaluations, workers=args.workers)
    f = cal.fit
    print(f"converged ({f.message}); {f.evaluations} model runs in {f.wall:.1f} s")
    for p in cal.params:
        flags = ", ".join(f.flags[p.name])
        print(f"  {p.name} = {f.values[p.name]:.6g} +- {f.std[p.name]:.2g} {p.unit}" + (f"  [{flags}]" if flags else ""))
    for label, errors in cal.errors.items():
        print(f"  {label}: " + ", ".join(f"{k} {100 * e:+.1f} %" for k, (_, _, e) in errors.items()
                                         if k in ("stick_slip_period", "stuck_fraction", "bit_speed_peak")))
    print(f"calibrated scenario: {cal.files['scenario']}; report: {cal.files['report']}")
    return 0



def _string_arguments(parser, scenario_help, case_help):
    """The arguments that name a string: a scenario (and its case), else the paper's with its element counts."""
    parser.add_argument("scenario", nargs="?", metavar="SCENARIO", help=scenario_help)
    parser.add_argument("--case", metavar="NAME", help=case_help)
    parser.add_argument("--pipe-elements", type=int, help="without SCENARIO: elements in the drill pipe (default 64)")
    parser.add_argument("--collar-elements", type=int,
                        help="without SCENARIO: elements in the collars (default 32)")
    parser.add_argument("--mass", choices=("consistent", "lumped", "mixed"),
                        help="FE mass matrix (default: the scenario's, else consistent)")

def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="drillstring", description="Torsional stick-slip of drill strings: models, FMUs, studies.")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    m = sub.add_parser("modes", help="natural frequencies: FE vs the exact continuous shaft (any scenario's string)",
                       description="FE natural frequencies of a string (top clamped, bit free) against the exact "
                                   "continuous multi-section shaft; the paper's string (with its Table 2) when no "
                                   "scenario is given.")
    _string_arguments(m, "scenario file (TOML) whose string to analyse (default: the paper's Table 1 string)",
                      "the case whose string to use, when the cases differ")
    m.add_argument("--n-modes", type=int, default=10, help="number of modes (default 10)")
    m.add_argument("--json", action="store_true", help="print JSON (structure: docs/scenarios.md)")
    m.set_defaults(func=_modes)

    t = sub.add_parser("tune", help="the top drive's controllers tuned for a string, R(f) at its first modes",
                       description="For a scenario's string (default: the paper's): its first torsional modes "
                                   "(FE), the impedance of its top section, the gains of each controller "
                                   "(stiff, soft_speed, soft_torque, z_torque; f_c = the first mode) and their "
                                   "reflection coefficient R at the first three modes (docs/topdrive.md).")
    _string_arguments(t, "scenario file (TOML); its [topdrive] gives the inertia, filters and limits (default: the "
                      "paper's string and the default top drive)", "the case whose string and top drive to use")
    t.add_argument("--json", action="store_true", help="print JSON")
    t.add_argument("--out", metavar="DIR", help="write tune.json and reflection.png (R(f) of each controller) there")
    t.add_argument("--ssp-set", metavar="FILE", help="write one controller's tuning as an SSP parameter set (.ssv)")
    t.add_argument("--controller", choices=("stiff", "soft_speed", "soft_torque", "z_torque"),
                   help="the controller of --ssp-set (default: the scenario's)")
    t.set_defaults(func=_tune)

    r = sub.add_parser("run", help="run a scenario file (time series, summary.csv, plots, report.md)",
                       description="Run every case of a scenario file and write results/<scenario>/: per-case "
                                   "time series (fmpy cross-check CSV), summary.csv, cases.csv, PNG plots and "
                                   "report.md beside the paper's tables. The file is validated before any run.")
    r.add_argument("scenario", metavar="SCENARIO", help="scenario file (TOML), e.g. scenarios/paper_rotary_speed.toml")
    r.add_argument("--out", metavar="DIR", help="output folder (default results/<scenario name>)")
    r.add_argument("--engine", choices=("fmu", "core"), help="fmu: the FMUs under the fmpy master; core: the same "
                   "physics in-process (default: the file's [scenario].engine, else fmu)")
    r.add_argument("--case", nargs="+", metavar="NAME", help="run only these cases")
    r.add_argument("--check", action="store_true", help="validate the file and list its cases, run nothing")
    r.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    r.add_argument("--quiet", action="store_true", help="no progress bars")
    r.add_argument("--fmu-dir", metavar="DIR", help="folder of the FMUs, built there when missing or stale (default build/fmus; other element "
                   "counts in <DIR>/<pipe>x<collar>)")
    r.set_defaults(func=_run)

    v = sub.add_parser("validate", help="run the validation set and write one pass/fail report",
                       description="Fig. 6 (FE vs lumped vs the RK45 reference), lumped model vs the standalone "
                                   "reference, co-simulation vs the monolithic truth (communication steps 10, 5, 2, "
                                   "1 ms, Gauss-Seidel and Jacobi), modal table; writes validation.md and "
                                   "validation.json with pass/fail per criterion and the measured figures.")
    v.add_argument("--out", metavar="DIR", help="output folder (default results/validation)")
    v.add_argument("--engine", choices=("fmu", "core"), default="fmu",
                   help="engine of the Fig. 6 runs (default fmu; core skips the FMU criteria)")
    v.add_argument("--no-cosim", action="store_true", help="skip the co-simulation convergence study")
    v.add_argument("--quiet", action="store_true", help="no progress bars")
    v.add_argument("--fmu-dir", metavar="DIR", help="folder of the FMUs, built there when missing or stale (default build/fmus; other element "
                   "counts in <DIR>/<pipe>x<collar>)")
    v.set_defaults(func=_validate)

    b = sub.add_parser("build", help="build the FMUs (DrillString, DrillStringLumped, TopDrive; native DrillingSystem) "
                       "and the SSP", description="Build the FMUs and the SSP as build_fmu.py does.")
    b.add_argument("--out", metavar="DIR", help="output folder (default build/fmus)")
    b.add_argument("--only", nargs="+", choices=NATIVE_MODELS, help="build only these FMUs")
    b.add_argument("--check", action="store_true", help="validate the built FMUs with fmpy")
    b.set_defaults(func=_build)
    s = sub.add_parser("sweep", help="stability map / hysteresis sweep of a scenario on dask.distributed",
                       description="Run a sweep scenario (docs/sweeps.md) on dask.distributed.")
    s.add_argument("scenario", help="sweep scenario (TOML)")
    s.add_argument("--scheduler", metavar="ADDR", default=None,
                   help="address of an existing dask scheduler (default: a LocalCluster on this machine)")
    s.add_argument("--workers", type=int, default=None, help="LocalCluster worker processes (default: all cores)")
    s.add_argument("--out", metavar="DIR", default=None, help="output directory (default results/<name>)")
    s.add_argument("--engine", choices=("core", "fmu"), default=None, help="override [scenario].engine")
    s.add_argument("--fmu-dir", metavar="DIR", default=None,
                   help="engine fmu: folder of the FMUs, built there once when missing (default build/fmus; other "
                        "element counts in <DIR>/<p>x<c>); the workers must see it")
    s.add_argument("--retry-failed", action="store_true", help="run again the runs recorded as failed")
    s.add_argument("--no-progress", action="store_true", help="no progress bar")
    s.set_defaults(func=_sweep)

    c = sub.add_parser("calibrate", help="fit friction, damping and an equivalent string to a measured record",
                       description="Fit parameters of a scenario's string to a measured record (CSV, Parquet or .mat) "
                                   "driven by its top speed and WOB, on the C core; writes the calibrated scenario, "
                                   "plots and report.md (docs/calibration.md).")
    c.add_argument("record", metavar="RECORD", help="the record: .csv (header row), .parquet or .mat")
    c.add_argument("--scenario", required=True, metavar="BASE.toml", help="the scenario whose string is calibrated")
    c.add_argument("--fit", required=True, metavar="NAMES",
                   help="comma-separated parameters, e.g. mu_static,mu_kinetic,decay,xi; also stiffness_scale, "
                        "inertia_scale, point_inertias[k].inertia; NAME=lo:hi narrows a range")
    c.add_argument("--fit-window", metavar="A:B", help="fit on A..B s of the record (default: after its first 10 %%)")
    c.add_argument("--check-window", metavar="C:D", help="report the calibrated model's feature errors on C..D s")
    c.add_argument("--columns", metavar="MAP.toml", help="column map: channel = { column = ..., unit = ... }")
    c.add_argument("--case", metavar="NAME", help="the scenario's case (default: its first)")
    c.add_argument("--out", metavar="DIR", help="output folder (default results/<scenario>_calibrated)")
    c.add_argument("--starts", type=int, default=8, help="spread starts over the ranges (default 8)")
    c.add_argument("--max-evaluations", type=int, default=60, help="model runs per least-squares run of a "
                   "refinement, which restarts up to 5 times (default 60)")
    c.add_argument("--workers", type=int, default=None, help="processes for the starts (default: the cores)")
    c.set_defaults(func=_calibrate)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except (ParameterError, UserError) as e:
        print(f"drillstring {args.command}: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:  # unwritable output folder, full disk, ...
        print(f"drillstring {args.command}: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"drillstring {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
