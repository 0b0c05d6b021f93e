"""Sweeps: stability maps and hysteresis sweeps of a scenario, run on dask.distributed.

A sweep is an ordinary scenario file (``drillstring.studies.scenario``: the base case at the top level, the
grid axes as lists under ``[sweep]``, optional ``[[case]]`` variants) plus two optional tables that
only this module reads (they are taken out before the scenario is validated):

    [map]            what the stability map shows
      x              swept key on the horizontal axis ["rotary_speed.value"]
      y              swept key on the vertical axis ["wob.value"]
      metric         run metric coloured: "stuck_fraction" (share of the statistics window the bit is
                     stuck, the default), "stuck_fraction_steady" or "ssi" (stick-slip severity)
      mark_paper     mark the paper's case points (rotary speed 2.09/5.24/7.33/11.52 rad/s at 40 kN,
                     WOB 10/30/40/50 kN at 6.3 rad/s) [true]
      paper_runs     also run the base case at exactly those points (kind "paper", for every
                     combination of the other swept values) when the map is rotary speed x WOB.
                     Default: only when the base case follows the paper's protocol
                     (``paper_protocol_differences``); true: always (the summary then says plainly
                     that the runs do not follow it and draws no agreement from them); false: never

    [hysteresis]     up- and down-sweep in rotary speed, each run starting from the previous run's
                     final state (``Stepper.get_state``/``set_state``)
      enabled        [false]; when true every run of the scenario belongs to a chain: the runs that
                     share every swept value except ``rotary_speed.value`` form one chain
      directions     ["up", "down"] (either or both); "down" starts from the final state of the last
                     "up" run when both are given, else from rest
      ramp_time      the rotary speed (or set-point) moves linearly from the previous run's value to
                     the new one over this time at the start of each chained run [s] > 0 [5.0]
      map            also run the independent map runs of the same grid [false]

Each run is a pure function of its parameters (nothing random), identified by ``run_id``, a hash of
the resolved parameters (``case_signature``; a chained run's id also includes the previous run's
id).  Engine "core": the core's ``Stepper`` in process (the top drive in the same monolithic
stepper), in the form of ``run_form`` (modal where it applies), recorded by
``drillstring.integrate.simulate.run_sampled`` (only what the metrics read); engine "fmu": the FMUs
through ``drillstring.study.simulate_case`` (``drillstring.cosim.master.run_direct`` /
``run_coupled``).  ``execute_reference_run`` runs every engine through ``simulate_case`` (the core in
the tridiagonal form, every channel): the reference of the tests.  Chained runs use the core's
``Stepper`` in the tridiagonal form (its state is what is carried over).  No physics here.

Execution: ``run_sweep`` submits the runs that are not finished yet to a dask.distributed cluster
(a ``LocalCluster`` of single-threaded worker processes, by default one per core, or an existing
scheduler), independent runs in batches of consecutive runs (one task each), shows a tqdm bar over
runs, and appends the rows of finished runs to ``<out>/runs.parquet`` (a directory of Parquet part
files, a batch's rows in one, each written to a hidden temporary name and renamed into place, so a
killed sweep never leaves a broken file; read it with ``pyarrow.parquet.read_table`` or
``read_runs``).  A run that raises is recorded with its error and the others go on (a batch whose
worker died is submitted again run by run); a re-started sweep skips every run id already recorded.

Per-run columns (SI units): parameters (rotary_speed [rad/s], wob [N], xi, friction_speed,
topdrive_mode, drive, engine, model, t_end [s], sweep_json: every swept key, form), status ("ok",
"error", "skipped": a chained run whose predecessor failed), error, wall_s and cpu_s (wall and CPU
time of the run on its worker [s]), simulate_s and analysis_s (CPU time of the worker thread in its
simulation and in its metrics [s]), and the metrics (see ``run_metrics``).
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import math
import os
import threading
import time
import tomllib
import traceback
import uuid
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from .tables import PAPER_ROTARY_SPEED_CASES, PAPER_WOB_CASES, ResultStore

METRICS_VERSION = 2          # part of every run id: bump when the metric definitions change
MAP_METRICS = ("stuck_fraction", "stuck_fraction_steady", "ssi")
DIRECTIONS = ("up", "down")


# ------------------------------------------------------------------------------------------ definition
@dataclass(frozen=True)
class MapOptions:
    x: str = "rotary_speed.value"
    y: str = "wob.value"
    metric: str = "stuck_fraction"
    mark_paper: bool = True
    paper_runs: bool | None = None    # None: when the base case follows the paper's protocol


@dataclass(frozen=True)
class HysteresisOptions:
    enabled: bool = False
    directions: tuple = DIRECTIONS
    ramp_time: float = 5.0
    map: bool = False


@dataclass
class RunSpec:
    """One run: a resolved ``Case`` plus, for chained (hysteresis) runs, its place in the chain."""

    run_id: str
    case: object                  # drillstring.studies.scenario.Case
    kind: str = "map"             # "map", "paper" (a paper case point) or "hysteresis"
    chain: str = ""               # chain label (the non-speed swept values) + direction
    direction: str = ""           # "up" / "down"
    step: int = 0                 # position in the chain
    prev_run_id: str = ""         # chained runs: the run whose final state this one starts from
    ramp_time: float = 0.0        # chained runs: speed transition time [s]
    fmu_root: str | None = None   # engine "fmu": folder of the FMUs (None: build/fmus); not part of the id


@dataclass
class Sweep:
    scenario: object              # drillstring.studies.scenario.Scenario
    runs: list                    # RunSpec, in submission order (chains in order)
    map: MapOptions
    hysteresis: HysteresisOptions
    paper_protocol: list = field(default_factory=list)   # how the map runs differ from the paper's protocol

    @property
    def follows_paper_protocol(self) -> bool:
        return not self.paper_protocol

    @property
    def name(self) -> str:
        return self.scenario.name

    def run(self, run_id: str) -> RunSpec:
        for r in self.runs:
            if r.run_id == run_id:
                return r
        raise ParameterError("run_id", run_id, "not a run of this sweep")


def load_sweep(path, engine: str | None = None) -> Sweep:
    """Read a sweep scenario: ``[map]`` and ``[hysteresis]`` are checked here, the rest by
    ``drillstring.studies.scenario`` (errors are ``ScenarioError`` naming the file, key and value)."""
    from ..studies.scenario import ScenarioError

    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise ScenarioError(path, "file", str(path), "no such file", "file") from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(path, "toml", str(path), f"not valid TOML: {e}", "syntax") from None
    return sweep_from_dict(doc, path, engine=engine)


def sweep_from_dict(doc: dict, path="<sweep>", engine: str | None = None) -> Sweep:
    from ..studies.scenario import ScenarioError, scenario_from_dict

    doc = copy.deepcopy(doc)
    mp = doc.pop("map", {})
    hy = doc.pop("hysteresis", {})

    def fail(key, value, reason, kind="value"):
        raise ScenarioError(path, key, value, reason, kind)

    mopt = _options(MapOptions, mp, "map", fail)
    hopt = _options(HysteresisOptions, hy, "hysteresis", fail)
    if mopt.metric not in MAP_METRICS:
        fail("map.metric", mopt.metric, f"must be one of {MAP_METRICS}")
    if mopt.x == mopt.y:
        fail("map.y", mopt.y, "must differ from map.x", "conflict")
    dirs = tuple(hopt.directions)
    if not dirs or any(d not in DIRECTIONS for d in dirs) or len(set(dirs)) != len(dirs):
        fail("hysteresis.directions", list(dirs), f"a non-empty list of {DIRECTIONS} without repeats")
    if not (hopt.ramp_time > 0 and math.isfinite(hopt.ramp_time)):
        fail("hysteresis.ramp_time", hopt.ramp_time, "must be > 0")
    hopt = dataclasses.replace(hopt, directions=dirs, ramp_time=float(hopt.ramp_time))
    scenario = scenario_from_dict(doc, path, engine=engine)
    swept = set().union(*(c.sweep.keys() for c in scenario.cases)) if scenario.cases else set()
    if hopt.enabled:
        if "rotary_speed.value" not in swept:
            fail("hysteresis.enabled", True, "needs sweep.rotary_speed.value (the speeds of the chain)", "conflict")
        for c in scenario.cases:
            if c.model == "reference":
                fail("model", "reference", "hysteresis runs need the core stepper (model 'fe' or 'lumped')",
                     "conflict")
            from ..model.profiles import Ramp

            if not isinstance(c.rotary_speed, Ramp):
                fail("rotary_speed", "table", "hysteresis runs need a ramp for the first run of a chain", "conflict")
    runs = []
    differ = sorted({d for c in scenario.cases for d in paper_protocol_differences(c)})
    paper_runs = (not differ) if mopt.paper_runs is None else mopt.paper_runs
    if not hopt.enabled or hopt.map:
        runs += [RunSpec(run_id(c), c) for c in scenario.cases]
        if paper_runs and {mopt.x, mopt.y} == {"rotary_speed.value", "wob.value"} \
                and {"rotary_speed.value", "wob.value"} <= swept:
            have = {r.run_id for r in runs}
            runs += [r for r in _paper_runs(doc, path, engine) if r.run_id not in have]
    if hopt.enabled:
        runs += _chains(scenario.cases, hopt)
    ids = [r.run_id for r in runs]
    if len(set(ids)) != len(ids):
        dup = next(i for i in ids if ids.count(i) > 1)
        fail("sweep", dup, "two runs have identical parameters", "conflict")
    return Sweep(scenario, runs, mopt, hopt, differ)


def paper_protocol_differences(case) -> list:
    """How a case differs from the protocol of the paper's Tables 4 and 5 (empty: it follows it):
    FE model of the Table 1 string, rotary speed prescribed at the top and ramped from rest over
    10 s, constant WOB, xi = 0.03, 110 s simulated, the paper's analysis windows."""
    from ..analysis.protocol import default_windows
    from ..model.geometry import paper_string, same_string
    from ..model.profiles import Ramp

    out = []
    if case.model != "fe":
        out.append(f"model {case.model} (paper: fe)")
    if case.drive != "direct":
        out.append(f"drive {case.drive} (paper: direct)")
    if abs(case.t_end - 110.0) > 1e-9:
        out.append(f"t_end {case.t_end:g} s (paper: 110 s)")
    p = case.rotary_speed
    if not (isinstance(p, Ramp) and abs(p.ramp_time - 10.0) < 1e-9 and p.start == 0.0 and p.initial == 0.0):
        what = f"{p.ramp_time:g} s ramp" if isinstance(p, Ramp) else "a table"
        out.append(f"rotary speed {what} (paper: ramp from rest over 10 s)")
    if case.wob_constant is None:
        out.append("WOB varies in time (paper: constant)")
    if case.xi is None or abs(case.xi - 0.03) > 1e-9:
        out.append(f"xi {case.xi} (paper: 0.03)")
    if not same_string(case.geometry, paper_string()):
        out.append("not the paper's Table 1 string")
    w = case.protocol
    if (w.statistics_window, w.p2p_window, w.steady_window) != tuple(default_windows(110.0).values()):
        out.append("other analysis windows (paper: 10-110, 70-90, 70-110 s)")
    return out


def _paper_runs(doc, path, engine) -> list:
    """The base case at the paper's case points (rotary speed x WOB replaced in the sweep)."""
    from ..studies.scenario import scenario_from_dict

    out = []
    for w, W in [(w, 40e3) for w in PAPER_ROTARY_SPEED_CASES] + [(6.3, W) for W in PAPER_WOB_CASES]:
        d = copy.deepcopy(doc)
        sw = d["sweep"]
        for key, v in (("rotary_speed.value", w), ("wob.value", W)):
            a, b = key.split(".")
            if a in sw and isinstance(sw[a], dict):
                sw[a][b] = [v]
            else:
                sw[key] = [v]
        for c in scenario_from_dict(d, path, engine=engine).cases:
            out.append(RunSpec(run_id(c), c, kind="paper"))
    return out


def _options(cls, table, name, fail):
    if not isinstance(table, dict):
        fail(name, table, "must be a table", "type")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    out = {}
    for k, v in table.items():
        if k not in fields:
            fail(f"{name}.{k}", v, f"unknown key; known keys: {', '.join(fields)}", "unknown_key")
        default = fields[k].default
        if isinstance(default, bool) or default is None:
            if not isinstance(v, bool):
                fail(f"{name}.{k}", v, "must be true or false", "type")
        elif isinstance(default, float):
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                fail(f"{name}.{k}", v, "must be a number", "type")
        elif isinstance(default, str):
            if not isinstance(v, str):
                fail(f"{name}.{k}", v, "must be a string", "type")
        elif isinstance(default, tuple):
            if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
                fail(f"{name}.{k}", v, "must be a list of strings", "type")
            v = tuple(v)
        out[k] = v
    return cls(**out)


def chain_label(case, exclude=("rotary_speed.value",)) -> str:
    parts = [f"{k}={v}" for k, v in sorted(case.sweep.items()) if k not in exclude]
    base = case.name.split("-")[0] if case.name and not case.sweep else ""
    return ",".join(parts) or base or "all"


def _chains(cases, hopt: HysteresisOptions) -> list:
    groups: dict[str, list] = {}
    for c in cases:
        key = json.dumps({k: v for k, v in sorted(c.sweep.items()) if k != "rotary_speed.value"}, sort_keys=True)
        groups.setdefault(key + "|" + _case_group(c), []).append(c)
    out = []
    labels = [chain_label(sorted(m, key=lambda c: c.rotary_speed_value)[0]) for m in groups.values()]
    for gi, members in enumerate(groups.values()):
        up = sorted(members, key=lambda c: c.rotary_speed_value)
        label = labels[gi]
        if labels.count(label) > 1:   # e.g. [[case]] variants with the same swept values
            label = f"{up[0].name.split('-')[0]}/{label}#{gi}"
        prev = ""
        for d in hopt.directions:
            seq = up if d == "up" else up[::-1]
            if d == "down" and "up" not in hopt.directions:
                prev = ""
            for i, c in enumerate(seq):
                rid = run_id(c, extra={"hysteresis": d, "prev": prev, "ramp_time": hopt.ramp_time,
                                       "first": bool(not prev)})
                out.append(RunSpec(rid, c, "hysteresis", f"{label}:{d}", d, i, prev, hopt.ramp_time))
                prev = rid
    return out


def _case_group(case) -> str:
    """[[case]] variants form separate chains (their names differ before the swept labels)."""
    return json.dumps(case_signature(case, skip_speed=True), sort_keys=True)


# ------------------------------------------------------------------------------------------ identity
def case_signature(case, skip_speed: bool = False) -> dict:
    """Every resolved parameter that defines a run (JSON-able)."""

    def prof(p):
        return {"type": type(p).__name__, **dataclasses.asdict(p)}

    sig = {
        "metrics_version": METRICS_VERSION,
        "engine": "reference" if case.model == "reference" else case.engine,
        "model": case.model, "drive": case.drive, "mass": case.mass,
        "geometry": [dataclasses.asdict(s) for s in case.geometry.sections],
        "damping": None if case.damping is None else dataclasses.asdict(case.damping),
        "c_hat": case.c_hat,
        "friction": dataclasses.asdict(case.friction),
        "rotary_speed": prof(case.rotary_speed),
        "wob": prof(case.wob),
        "topdrive": None if case.topdrive is None else dataclasses.asdict(case.topdrive),
        "t_end": case.t_end, "internal_step": case.internal_step, "sample_rate": case.sample_rate,
        "communication_step": case.communication_step if case.engine == "fmu" else None,
        "coupling_scheme": case.coupling_scheme if case.engine == "fmu" and case.drive == "topdrive" else None,
        "extrapolate_inputs": case.extrapolate_inputs if case.engine == "fmu" and case.drive == "topdrive" else None,
        "observation_points": list(case.observation_points),
        "protocol": dataclasses.asdict(case.protocol),
        "pipe_point": case.pipe_point,
        "form": run_form(case),
    }
    if case.well is not None:   # only then: the ids of runs without a well stay as they were
        sig["well"] = {"path": {"type": type(case.well.path).__name__, **dataclasses.asdict(case.well.path)},
                       "hole": dataclasses.asdict(case.well.hole)}
    if skip_speed:
        sig["rotary_speed"] = {k: v for k, v in sig["rotary_speed"].items() if k not in ("value", "values")}
    return sig


def run_form(case, chained: bool = False) -> str:
    """The core stepper's form for a run of the core engine: "modal" where it applies (FE string,
    prescribed top speed: Rayleigh damping and a bit, no well), else "tridiagonal" (top drive, lumped model,
    a well's wall contact, chained runs, whose carried state is in the tridiagonal form); "" for the other
    engines."""
    if case.model == "reference" or (case.engine != "core" and not chained):
        return ""
    modal = case.model == "fe" and case.drive == "direct" and case.well is None and not chained
    return "modal" if modal else "tridiagonal"


def run_id(case, extra: dict | None = None) -> str:
    """Stable id of a run: sha256 of its canonical parameters (16 hex digits)."""
    sig = case_signature(case)
    if extra:
        sig["chained"] = extra
        sig["form"] = run_form(case, chained=True)
    text = json.dumps(sig, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


# ------------------------------------------------------------------------------------------ runs
def run_metrics(run, case) -> dict:
    """Metrics of one run, by the paper's protocol (``drillstring.analysis.protocol``) with the case's windows.

    stuck_fraction, stuck_fraction_steady, stick_slip, ssi, bit_speed_peak, stick_slip_period [s],
    stick_events, micro_slips, backward_rotation      ``bit_metrics`` (stuck fraction over the statistics window;
                                         verdict, SSI, peak, period over the steady window)
    bit_speed_mean/std/p2p [rad/s], bit_dominant_frequency_hz [Hz]      ``point_statistics`` at the bit
    pipe_speed_mean/std/p2p, pipe_dominant_frequency_hz                  the same at ``pipe_point``
    top_speed_mean/std [rad/s]           rotary speed at the top over the statistics window (it moves
                                         in top-drive runs)
    surface_torque_max [N.m]             largest surface torque over the statistics window
    """
    from ..analysis.protocol import bit_metrics, point_statistics

    p = case.protocol
    t = run.time
    out = dict(bit_metrics(t, run.data["bit_speed"], run.data["bit_mode"], p))
    for name, x in (("bit", run.data["bit_speed"]), ("pipe", run.speed_at(case.pipe_point))):
        st = point_statistics(t, np.asarray(x, float), p)
        out[f"{name}_speed_mean"] = st["mean"]
        out[f"{name}_speed_std"] = st["std"]
        out[f"{name}_speed_p2p"] = st["p2p"]
        out[f"{name}_dominant_frequency_hz"] = st["dominant_frequency_hz"]
    w = (t >= p.statistics_window[0] - 1e-9) & (t <= p.statistics_window[1] + 1e-9)
    top = run.data["rotary_speed"][w]
    out["top_speed_mean"] = float(np.mean(top))
    out["top_speed_std"] = float(np.std(top))
    out["surface_torque_max"] = float(np.max(run.data["surface_torque"][w]))
    return out


def parameter_row(spec: RunSpec) -> dict:
    c = spec.case
    engine = "reference" if c.model == "reference" else ("core" if spec.kind == "hysteresis" else c.engine)
    return {"run_id": spec.run_id, "name": c.name, "kind": spec.kind, "engine": engine, "model": c.model,
            "drive": c.drive,
            "topdrive_mode": c.topdrive.label if c.topdrive is not None else "",
            "friction_speed": c.friction_speed, "rotary_speed": c.rotary_speed_value, "wob": c.wob_value,
            "xi": c.xi if c.xi is not None else float("nan"), "t_end": c.t_end, "internal_step": c.internal_step,
            "sweep_json": json.dumps(c.sweep, sort_keys=True), "chain": spec.chain, "direction": spec.direction,
            "step": spec.step, "prev_run_id": spec.prev_run_id,
            "form": run_form(c, chained=spec.kind == "hysteresis")}


def _finish(row, t0, status, error="", c0=None):
    row["status"] = status
    row["error"] = error
    row["wall_s"] = time.perf_counter() - t0
    row["cpu_s"] = time.process_time() - c0 if c0 is not None else None
    row["finished_at"] = time.time()
    row["worker_pid"] = os.getpid()
    return row


def execute_run(spec: RunSpec) -> dict:
    """One independent run (executed on a worker): the case through its engine, then its metrics.
    Engine "core": the core's stepper in the form of ``run_form`` (reused between the runs of a thread
    that share the string, friction and step), recorded by ``run_sampled`` (only what the metrics
    read); other engines: ``drillstring.study.simulate_case``.  Never raises: an error is returned in
    the row."""
    return _execute(spec, _simulate_fast)


def execute_reference_run(spec: RunSpec) -> dict:
    """``execute_run`` through ``drillstring.study.simulate_case`` for every engine (the core engine
    in the tridiagonal form, every channel and observation point recorded): the reference the fast
    path is tested against."""
    from ..studies.study import simulate_case

    return _execute(spec, lambda s: simulate_case(s.case, fmu_root=s.fmu_root))


def _execute(spec: RunSpec, simulate) -> dict:
    t0, c0, s0 = time.perf_counter(), time.process_time(), time.thread_time()
    row = parameter_row(spec)
    try:
        run = simulate(spec)
        s1 = time.thread_time()
        row.update(run_metrics(run, spec.case))
        row["simulate_s"], row["analysis_s"] = s1 - s0, time.thread_time() - s1   # this thread's CPU
    except Exception as e:  # recorded; the sweep goes on
        return _finish(row, t0, "error", f"{type(e).__name__}: {e}\n{traceback.format_exc(limit=4)}", c0)
    return _finish(row, t0, "ok", c0=c0)


def _simulate_fast(spec: RunSpec):
    from ..integrate.simulate import run_sampled
    from ..studies.study import simulate_case

    c = spec.case
    form = run_form(c)
    if form == "":
        return simulate_case(c, fmu_root=spec.fmu_root)
    st = _stepper(c, form)
    st.reset()
    return run_sampled(st, c.rotary_speed, c.wob, c.t_end, sample_rate=c.sample_rate, distances=(c.pipe_point,))


_LOCAL = threading.local()   # per worker thread: .steppers, stepper key -> Stepper (reset before every run)
_MAX_STEPPERS = 8


def _stepper(case, form: str):
    """A core stepper of the case's string, friction, top drive and step in ``form``, reused by the
    runs of this thread that share them (the modal basis is set up once)."""
    from ..integrate.stepper import Stepper

    steppers = _LOCAL.__dict__.setdefault("steppers", {})
    sig = case_signature(case)
    key = json.dumps([sig.get(k) for k in ("model", "drive", "mass", "geometry", "damping", "c_hat", "friction",
                                            "topdrive", "internal_step", "form", "well")], sort_keys=True, default=repr)
    st = steppers.get(key)
    if st is None:
        if len(steppers) >= _MAX_STEPPERS:
            steppers.clear()
        st = steppers[key] = Stepper(case.system(), case.friction, h=case.internal_step, topdrive=case.topdrive,
                                      modal=form == "modal", contact=case.contact())
    return st


def execute_chained(spec: RunSpec, prev: dict | None) -> dict:
    """One chained (hysteresis) run on the core stepper.  ``prev`` is None (start from rest, with
    the case's own rotary-speed profile) or the previous run's ``{"row", "state"}``: the stepper
    starts from that state, the speed moves from the previous value to the case's value over
    ``spec.ramp_time`` and the weight on bit is held at the case's value.  Time restarts at 0 in
    every run, so the case's analysis windows apply to each run.  Returns ``{"row", "state"}``."""
    from ..model.profiles import Ramp, constant
    from ..integrate.simulate import run_sampled
    from ..integrate.stepper import Stepper

    t0, c0 = time.perf_counter(), time.process_time()
    row = parameter_row(spec)
    if prev is not None and (prev.get("state") is None or prev["row"].get("status") != "ok"):
        return {"row": _finish(row, t0, "skipped", f"previous run {spec.prev_run_id} did not finish"),
                "state": None}
    try:
        c = spec.case
        system = c.system()
        st = Stepper(system, c.friction, h=c.internal_step, topdrive=c.topdrive, contact=c.contact())
        if prev is None:
            speed, wob = c.rotary_speed, c.wob
        else:
            st.set_state(np.asarray(prev["state"], float))
            st.t0 = -st.step_count * c.internal_step   # time = t0 + n h restarts at 0 with the state's n
            speed = Ramp(c.rotary_speed_value, spec.ramp_time, start=0.0, initial=float(prev["row"]["rotary_speed"]))
            wob = constant(c.wob_value)
        run = run_sampled(st, speed, wob, c.t_end, sample_rate=c.sample_rate, distances=(c.pipe_point,))
        row.update(run_metrics(run, c))
        state = st.get_state()
    except Exception as e:
        return {"row": _finish(row, t0, "error", f"{type(e).__name__}: {e}\n{traceback.format_exc(limit=4)}", c0),
                "state": None}
    return {"row": _finish(row, t0, "ok", c0=c0), "state": state}


def _safe_run(fn, spec):
    """Worker-side wrapper: whatever ``fn`` raises becomes an error row (dependents still get a value)."""
    t0 = time.perf_counter()
    try:
        return fn(spec)
    except Exception as e:
        return _finish(parameter_row(spec), t0, "error", f"{type(e).__name__}: {e}\n{traceback.format_exc(limit=4)}")


def _safe_batch(fn, specs):
    """One task of independent runs: their rows, in order (each run's failure stays its own row)."""
    return [_safe_run(fn, s) for s in specs]


def _safe_chained(fn, spec, prev):
    t0 = time.perf_counter()
    try:
        return fn(spec, prev)
    except Exception as e:
        return {"row": _finish(parameter_row(spec), t0, "error",
                               f"{type(e).__name__}: {e}\n{traceback.format_exc(limit=4)}"), "state": None}


def warm_up() -> int:
    """Load the C core in this process: a 1-step run of a tiny string."""
    from ..model.damping import Rayleigh
    from ..model.fe import fe_system
    from ..model.friction import BitRockFriction
    from ..model.geometry import paper_string
    from ..model.profiles import constant
    from ..integrate.simulate import run_profile
    from ..integrate.stepper import Stepper
    from ..model.topdrive import TopDriveParams

    g = paper_string(2, 1)
    for td in (None, TopDriveParams.for_string(g)):
        st = Stepper(fe_system(g, Rayleigh.from_ratio(0.03)), BitRockFriction(), topdrive=td)
        run_profile(st, constant(1.0), constant(1e4), 0.025)
    return os.getpid()


# ------------------------------------------------------------------------------------------ execution
@dataclass
class SweepResult:
    sweep: Sweep
    out_dir: Path
    executed: list = field(default_factory=list)   # run ids executed by this call
    skipped: list = field(default_factory=list)    # run ids already recorded before this call
    rows: list = field(default_factory=list)       # every recorded row
    stopped: bool = False                          # stopped before every run finished
    wall: float = 0.0                              # [s] of this call
    workers: int = 0
    files: list = field(default_factory=list)
    io_s: float = 0.0                              # [s] CPU time of this call in reading and writing runs.parquet
    outputs_s: float = 0.0                         # [s] CPU time of this call in the map, plots and summary

    @property
    def complete(self) -> bool:
        ids = {r["run_id"] for r in self.rows}
        return all(s.run_id in ids for s in self.sweep.runs)


# glibc settings of the LocalCluster's worker processes.  dask's default (MALLOC_TRIM_THRESHOLD_=65536, which also
# freezes glibc's mmap threshold at 128 kB) hands every run's arrays of a few MB back to the kernel when they are
# freed and page-faults them in again in the next run: 7-10 ms of a 50 ms run.  Arrays up to 32 MB come from the
# heap instead, and up to 256 MB of freed heap stay with the worker.  Workers of an external scheduler
# (``dask worker``) get the same by these variables in their environment (docs/sweeps.md).
WORKER_MALLOC = {"MALLOC_MMAP_THRESHOLD_": 32 << 20, "MALLOC_TRIM_THRESHOLD_": 256 << 20}


def start_client(scheduler: str | None = None, workers: int | None = None, processes: bool = True):
    """A dask.distributed Client: on ``scheduler`` (address) or on a new LocalCluster with
    ``workers`` single-threaded worker processes (default: one per core; glibc as ``WORKER_MALLOC``)."""
    from distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler), None
    import dask

    n = workers or os.cpu_count() or 1
    saved = dict(os.environ)   # the nannies set their pre-spawn variables in this process too: put it back after
    try:
        with dask.config.set({f"distributed.nanny.pre-spawn-environ.{k}": v for k, v in WORKER_MALLOC.items()}):
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=processes, dashboard_address=":0",
                                   silence_logs=50)
    finally:
        os.environ.clear()
        os.environ.update(saved)
    client = Client(cluster)
    client.wait_for_workers(n, timeout=120)
    return client, cluster


def run_sweep(sweep: Sweep, out_dir=None, scheduler: str | None = None, workers: int | None = None,
              client=None, progress: bool = True, stop_after: int | None = None, retry_failed: bool = False,
              outputs: bool = True, runner=None, chained_runner=None, fmu_root=None,
              batch_size: int | None = None) -> SweepResult:
    """Run every run of ``sweep`` not yet recorded in ``out_dir`` (default results/<name>).

    client        an existing distributed Client (else one is started: ``scheduler`` address or a
                  LocalCluster of ``workers`` processes, closed at the end)
    stop_after    stop (cancel the rest) once this many runs have been recorded by this call
    retry_failed  run again the runs recorded with status "error" or "skipped"
    outputs       write the map, hysteresis plot and summary when every run is recorded
    runner, chained_runner   replace ``execute_run`` / ``execute_chained`` (tests, the reference path)
    batch_size    independent runs per task (default ``default_batch_size``); chained runs are one per task
    fmu_root      engine "fmu": where the FMUs are (or are built, once, before submission; default
                  build/fmus, ``build/fmus/<p>x<c>`` for other element counts); the workers must see it
    """
    t_start = time.perf_counter()
    out = Path(out_dir) if out_dir else Path("results") / sweep.name
    store = ResultStore(out)
    recorded = {r["run_id"]: r for r in store.rows()}
    done = _done_runs(sweep, store, recorded, retry_failed)
    todo = [s for s in sweep.runs if s.run_id not in done]
    if fmu_root is not None:
        todo = [dataclasses.replace(s, fmu_root=str(fmu_root)) for s in todo]
    result = SweepResult(sweep, out, skipped=[s.run_id for s in sweep.runs if s.run_id in done])
    _ensure_fmus(todo, fmu_root)
    own = client is None
    cluster = None
    if own and todo:
        client, cluster = start_client(scheduler, workers)
    try:
        if todo:
            result.workers = len(client.nthreads())  # asked of the scheduler now (scheduler_info() may be stale)
            client.run(warm_up)
            batch = batch_size or default_batch_size(sum(s.kind != "hysteresis" for s in todo), result.workers)
            sub = _Submitter(client, runner or execute_run, chained_runner or execute_chained)
            futures = sub.submit_all(todo, recorded, store, batch)
            _collect(futures, sub, sweep, len(done), store, result, progress, stop_after, len(todo))
    finally:
        if own and client is not None:
            client.close()
            if cluster is not None:
                cluster.close()
    result.rows = store.rows()
    if result.complete:
        store.compact(result.rows)
    result.io_s = store.io_s
    result.wall = time.perf_counter() - t_start
    _log_call(out, result)
    if outputs and result.complete:
        from . import plots as sweep_plots

        t_out = time.thread_time()
        result.files = sweep_plots.write_outputs(result)
        result.outputs_s = time.thread_time() - t_out
    return result


def _done_runs(sweep: Sweep, store: ResultStore, recorded: dict, retry_failed: bool) -> set:
    """Run ids already recorded (failed ones too, unless retried); a chained run counts as done only when
    its final state is stored."""
    done = {rid for rid, r in recorded.items() if not (retry_failed and r["status"] != "ok")}
    for s in sweep.runs:
        if s.kind == "hysteresis" and s.run_id in done and recorded[s.run_id]["status"] == "ok" \
                and not (store.states / f"{s.run_id}.npy").exists():
            done.discard(s.run_id)
    return done


def default_batch_size(n_runs: int, workers: int) -> int:
    """Independent runs per task: about 8 tasks per worker (the scheduling and the Parquet write are
    paid once per task, the last tasks still spread over the workers), at most 16 runs per task."""
    return max(1, min(16, n_runs // (8 * max(1, workers))))


class _Submitter:
    """Submits the runs as tasks: independent runs in batches of consecutive runs, each chained run
    alone with its predecessor's future (or its recorded row and final state) as input."""

    def __init__(self, client, runner, chained_runner):
        self.client, self.runner, self.chained_runner = client, runner, chained_runner
        self.token = uuid.uuid4().hex[:8]
        self.n = 0  # tasks submitted (a run tried again is a new task, with a key of its own)

    def batch(self, specs):
        self.n += 1
        key = f"sweep-{specs[0].run_id}-{len(specs)}-{self.token}-{self.n}"
        return self.client.submit(_safe_batch, self.runner, specs, key=key, pure=False)

    def submit_all(self, todo, recorded, store, batch_size) -> dict:
        """{future: [RunSpec, ...]} of the submitted tasks."""
        futures, by_id = {}, {}
        free = [s for s in todo if s.kind != "hysteresis"]
        for i in range(0, len(free), batch_size):
            specs = free[i:i + batch_size]
            futures[self.batch(specs)] = specs
        for s in todo:
            if s.kind != "hysteresis":
                continue
            if not s.prev_run_id:
                prev = None
            elif s.prev_run_id in by_id:
                prev = by_id[s.prev_run_id]
            else:
                prev = {"row": recorded[s.prev_run_id], "state": store.load_state(s.prev_run_id)}
            fut = self.client.submit(_safe_chained, self.chained_runner, s, prev, key=f"sweep-{s.run_id}-{self.token}",
                                     pure=False)
            by_id[s.run_id] = fut
            futures[fut] = [s]
        return futures


def _collect(futures: dict, sub: _Submitter, sweep: Sweep, n_done: int, store: ResultStore, result: SweepResult,
             progress: bool, stop_after: int | None, n_todo: int) -> None:
    """Record the runs of every task as it finishes (a batch's rows go into one Parquet part).  A task
    that could not run (its worker died) is submitted again run by run; a single run that still could not
    run is tried once more at the end, alone on the cluster, so that only the run that kills a worker is
    recorded as failed (a run that happened to share the dying worker goes on)."""
    from distributed import as_completed
    from tqdm import tqdm

    bar = tqdm(total=len(sweep.runs), initial=n_done, desc=sweep.name, unit="run", disable=not progress,
               smoothing=0.05)
    n_err = 0
    pending = as_completed(list(futures))
    alone, tried_alone = [], set()  # single runs whose worker died: tried again one at a time at the end
    try:
        for fut in _finished(pending, futures, sub, alone):
            specs = futures.pop(fut)
            try:
                res = fut.result()
                out = [(res["row"], res["state"])] if specs[0].kind == "hysteresis" else [(r, None) for r in res]
            except Exception as e:  # the worker died or the task could not run
                if len(specs) > 1:
                    for s in specs:
                        f = sub.batch([s])
                        futures[f] = [s]
                        pending.add(f)
                    continue
                if specs[0].kind != "hysteresis" and specs[0].run_id not in tried_alone:
                    tried_alone.add(specs[0].run_id)
                    alone.append(specs[0])
                    continue
                out = [(_finish(parameter_row(specs[0]), time.perf_counter(), "error", f"{type(e).__name__}: {e}"),
                        None)]
            if stop_after is not None:
                out = out[:max(0, stop_after - len(result.executed))]
            store.add_rows(out)
            result.executed += [row["run_id"] for row, _ in out]
            n_err += sum(row["status"] != "ok" for row, _ in out)
            bar.update(len(out))
            bar.set_postfix_str(f"failed {n_err}" if n_err else "")
            if stop_after is not None and len(result.executed) >= stop_after:
                result.stopped = len(result.executed) < n_todo
                for f in futures:
                    f.cancel()
                break
    finally:
        bar.close()
        store.flush()


def _finished(pending, futures: dict, sub: "_Submitter", alone: list):
    """The futures as they finish; then each run appended to ``alone`` meanwhile, as its own task, one at a
    time (nothing else runs beside it)."""
    from distributed import wait

    yield from pending
    while alone:
        spec = alone.pop(0)
        fut = sub.batch([spec])
        futures[fut] = [spec]
        wait([fut])
        yield fut


def _log_call(out: Path, result: SweepResult) -> None:
    """Append this call to <out>/calls.jsonl (what it executed, on how many workers, in what wall time)."""
    if result.executed:
        with open(out / "calls.jsonl", "a") as f:
            f.write(json.dumps({"finished_at": time.time(), "executed": len(result.executed),
                                "already_done": len(result.skipped), "workers": result.workers,
                                "wall_s": round(result.wall, 3), "stopped": result.stopped}) + "\n")


def _ensure_fmus(todo, fmu_root=None) -> None:
    """Build the FMUs a sweep needs once, before the workers look for them (shared file system)."""
    from ..studies.study import fmu_dir

    if any(s.case.engine == "fmu" and s.case.model != "reference" and s.kind != "hysteresis" for s in todo):
        from ..cosim import master as cosim

        cosim.ensure_fmus(out_dir=fmu_dir(fmu_root))
