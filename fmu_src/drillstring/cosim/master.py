"""Co-simulation of our FMUs with fmpy (FMI 2.0 co-simulation), and the monolithic truth.

A small multi-FMU master on fmpy's ``FMU2Slave``:

* connections are data (``Connection.parse("TopDrive.rotary_speed -> DrillString.rotary_speed")``)
  and are checked against every FMU's modelDescription (variable exists, causality output -> input,
  same type) before anything is instantiated;
* FMI 2.0 initialisation order: instantiate, setupExperiment, parameters, enterInitializationMode,
  initial inputs, exitInitializationMode;
* fixed communication step H with drift-free time t_n = t0 + n H;
* Gauss-Seidel (FMUs stepped in the given order, later FMUs see the new outputs of earlier ones;
  default order: top drive first) or Jacobi (every FMU sees the outputs at t_n), optionally with
  linear extrapolation of the coupled inputs (2 y_n - y_{n-1});
* external inputs are profiles of time, given to the FMU as the value to reach at the end of the
  communication interval, u(t_{n+1}) (our FMUs move their driven speed linearly to a new input over
  their first internal step and then hold it);
* outputs are recorded at ``sample_rate`` into a structured array with ``time`` first, and can be
  streamed to an fmpy cross-check CSV while the run goes on;
* an FMU error stops the run with the FMU's logged reason (``CoSimulationError``), every instance is
  terminated and freed, and what was recorded up to then is kept (``error.partial``).

The physics stays in the FMUs (that is, in the core they wrap); ``run_monolithic`` integrates the
same top drive + string in one core stepper for the convergence check.
"""

from __future__ import annotations

import csv
import difflib
import re
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ParameterError, check_positive
from ..integrate.simulate import CHANNELS, Run, run_profile

from ..model.parameters import FMU_MODELS as MODELS
from ..model.parameters import SYSTEM_MODEL
STRING_OUTPUTS = ("rotary_speed", "bit_speed", "bit_torque", "surface_torque", "twist", "bit_mode")
SCHEMES = ("gauss-seidel", "jacobi")


class CoSimulationError(RuntimeError):
    """An FMU failed during a run.  ``partial`` holds the samples recorded before the failure,
    ``log`` the FMUs' logged messages."""

    def __init__(self, message: str, partial: np.ndarray | None = None, log=None):
        super().__init__(message)
        self.partial = partial
        self.log = list(log or [])


@dataclass(frozen=True)
class Connection:
    """``src_fmu.src_var -> dst_fmu.dst_var``: the output feeds the input."""

    src_fmu: str
    src_var: str
    dst_fmu: str
    dst_var: str

    _RE = re.compile(r"^\s*([A-Za-z_]\w*)\.([^\s]+)\s*->\s*([A-Za-z_]\w*)\.([^\s]+)\s*$")

    @classmethod
    def parse(cls, text: str) -> "Connection":
        m = cls._RE.match(text)
        if not m:
            raise ParameterError("connection", text, "expected 'Fmu.output -> Fmu.input'")
        return cls(*m.groups())

    def __str__(self):
        return f"{self.src_fmu}.{self.src_var} -> {self.dst_fmu}.{self.dst_var}"


TOPDRIVE_CONNECTIONS = (
    Connection.parse("TopDrive.rotary_speed -> DrillString.rotary_speed"),
    Connection.parse("DrillString.surface_torque -> TopDrive.load_torque"),
)


# ---------------------------------------------------------------------------------------- FMUs
def _embedded_digest(fmu: Path) -> str | None:
    import json
    import zipfile

    with zipfile.ZipFile(fmu) as z:
        for name in z.namelist():
            if name.startswith("resources/dscore_") and name.endswith("/core_manifest.json"):
                return json.loads(z.read(name)).get("digest")
    return None


def ensure_fmus(out_dir=None, rebuild: bool = False) -> dict:
    """Paths of DrillString.fmu, DrillStringLumped.fmu and TopDrive.fmu in ``out_dir`` (default
    :func:`drillstring.fmi.build.default_fmu_dir`), (re)built when missing, when DrillString is a build from
    before the point-inertia slots, or when the core they embed is not this package's core (an FMU refuses to share
    a process with a different core).  The string and its mesh are parameters: one build serves every case."""
    from ..fmi import build as fmu_build
    from ..fmi.plumbing_core import core_digest

    out = Path(out_dir) if out_dir else fmu_build.default_fmu_dir()
    paths = {m: out / f"{m}.fmu" for m in MODELS}
    need = rebuild or any(not p.exists() for p in paths.values())
    if not need:
        from fmpy import read_model_description

        md = read_model_description(str(paths["DrillString"]))
        need = not any(v.name == "point_inertia[1].inertia" for v in md.modelVariables)   # a build before them
    if not need:
        here = core_digest(fmu_build.CORE_SRC)
        need = any(_embedded_digest(p) != here for p in paths.values())
    if need:
        fmu_build.build(out)
    return {m: str(p) for m, p in paths.items()}


class Instance:
    """One FMU instance under fmpy, addressed by variable names."""

    def __init__(self, name: str, path: str, log: list):
        from fmpy import extract, read_model_description

        self.name = name
        self.path = str(path)
        self.md = read_model_description(self.path)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.log = log
        self._unzip = None
        self.fmu = None

    def variable(self, var: str, causality=None, value=None, role: str = "variable"):
        """The model variable ``var``.  An unknown name or a wrong causality raises ParameterError:
        with ``value`` (a parameter being set) as ``Fmu.var = value: ...``, else as
        ``<role> = 'Fmu.var': ...``."""
        v = self.vars.get(var)
        field, shown = (f"{self.name}.{var}", value) if value is not None else (role, f"{self.name}.{var}")
        if v is None:
            close = difflib.get_close_matches(var, list(self.vars), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ParameterError(field, shown, f"no such variable in {Path(self.path).name}{hint}")
        if causality is not None and v.causality not in causality:
            raise ParameterError(field, shown, f"is a variable of causality {v.causality}; "
                                               f"expected {' or '.join(causality)}")
        return v

    def instantiate(self, t0: float):
        from ctypes import byref

        from fmpy import extract
        from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, \
            fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
        from fmpy.fmi2 import calloc, free  # type: ignore[attr-defined]

        self._unzip = extract(self.path, unzipdir=tempfile.mkdtemp(prefix=f"{self.name}_"))
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self._unzip,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=self.name)
        log = self.log
        inst = self.name

        def logger(env, instance, status, category, message):
            text = message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)
            log.append((inst, int(status), text))

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(logger)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(byref(cb))
        except Exception:  # pragma: no cover - formatting proxy is optional
            pass
        self._callbacks = cb  # keep alive
        self.fmu.instantiate(callbacks=cb, loggingOn=True)
        self.fmu.setupExperiment(startTime=t0)

    def set(self, values: dict):
        """Set variables by name (Real, Integer, Boolean, String)."""
        for var, value in values.items():
            v = self.variable(var)
            vr = [v.valueReference]
            if v.type == "Real":
                self.fmu.setReal(vr, [float(value)])
            elif v.type in ("Integer", "Enumeration"):
                if isinstance(value, bool) or float(value) != int(float(value)):
                    raise ParameterError(f"{self.name}.{var}", value, "must be a whole number")
                self.fmu.setInteger(vr, [int(value)])
            elif v.type == "Boolean":
                self.fmu.setBoolean(vr, [bool(value)])
            elif v.type == "String":
                self.fmu.setString(vr, [str(value)])
            else:  # pragma: no cover
                raise ParameterError(f"{self.name}.{var}", v.type, "unsupported variable type")

    def getter(self, names):
        """A function returning the current values of ``names`` (as floats), batched by type."""
        reals = [(i, self.variable(n).valueReference) for i, n in enumerate(names) if self.vars[n].type == "Real"]
        ints = [(i, self.variable(n).valueReference) for i, n in enumerate(names)
                if self.vars[n].type in ("Integer", "Enumeration")]
        bools = [(i, self.variable(n).valueReference) for i, n in enumerate(names) if self.vars[n].type == "Boolean"]
        n = len(names)
        fmu = self.fmu
        rvr = [vr for _, vr in reals]
        ivr = [vr for _, vr in ints]
        bvr = [vr for _, vr in bools]
        ri = np.array([i for i, _ in reals], dtype=int)
        ii = np.array([i for i, _ in ints], dtype=int)
        bi = np.array([i for i, _ in bools], dtype=int)

        def get():
            out = np.empty(n)
            if rvr:
                out[ri] = fmu.getReal(rvr)
            if ivr:
                out[ii] = fmu.getInteger(ivr)
            if bvr:
                out[bi] = fmu.getBoolean(bvr)
            return out

        return get

    def free(self):
        if self.fmu is not None:
            try:
                self.fmu.terminate()
            except Exception:
                pass
            try:
                self.fmu.freeInstance()
            except Exception:
                pass
            self.fmu = None
        if self._unzip:
            shutil.rmtree(self._unzip, ignore_errors=True)
            self._unzip = None


# ---------------------------------------------------------------------------------------- recording
class Recorder:
    """Samples into a structured array (``time`` first); optionally streamed to an fmpy
    cross-check CSV in blocks while the run goes on.  With ``keep=False`` only one block is held
    in memory (long runs): the CSV is then the result."""

    def __init__(self, names, n_max: int, csv_path=None, keep: bool = True, block: int = 2000):
        if not keep and not csv_path:
            raise ParameterError("csv_path", csv_path, "needed when samples are not kept in memory")
        self.names = ["time", *names]
        self.keep = keep
        self.buf = np.zeros((n_max if keep else block, len(self.names)))
        self.block = block
        self.n = 0          # samples added
        self.flushed = 0    # samples written to the CSV
        self._csv = None
        if csv_path:
            Path(csv_path).parent.mkdir(parents=True, exist_ok=True)
            self._csv = open(csv_path, "w", newline="")
            csv.writer(self._csv, quoting=csv.QUOTE_NONNUMERIC).writerow(self.names)

    def _slot(self, i: int) -> int:
        return i if self.keep else i - self.flushed

    def add(self, t: float, values) -> None:
        if not self.keep and self.n - self.flushed >= self.block:
            self.flush()
        row = self.buf[self._slot(self.n)]
        row[0] = t
        row[1:] = values
        self.n += 1
        if self._csv and self.n - self.flushed >= self.block:
            self.flush()

    def flush(self) -> None:
        if self._csv is not None and self.n > self.flushed:
            rows = self.buf[self._slot(self.flushed):self._slot(self.n)]
            self._csv.write("".join(",".join(map(repr, r.tolist())) + "\n" for r in rows))
            self._csv.flush()
        self.flushed = self.n

    def _structured(self, a: np.ndarray) -> np.ndarray:
        out = np.zeros(a.shape[0], dtype=[(n, "f8") for n in self.names])
        for k, n in enumerate(self.names):
            out[n] = a[:, k]
        return out

    def close(self) -> np.ndarray:
        tail = self.buf[self._slot(self.flushed):self._slot(self.n)].copy() if not self.keep else None
        self.flush()
        if self._csv:
            self._csv.close()
            self._csv = None
        return self._structured(self.buf[:self.n] if self.keep else tail)


# ---------------------------------------------------------------------------------------- master
@dataclass
class Master:
    """Fixed-step co-simulation of named FMUs.

    fmus         {name: path}; the dict order is the Gauss-Seidel order
    connections  list of Connection (or strings)
    parameters   {fmu name: {variable: value}} set before initialisation
    inputs       {(fmu name, input): profile(t)} external inputs
    record       list of (fmu name, variable) to record; recorded column names are 'Fmu.var'
                 unless ``column_names`` maps them
    step         communication step H [s];   scheme  'gauss-seidel' or 'jacobi'
    extrapolate  Jacobi/Gauss-Seidel coupled inputs linearly extrapolated (2 y_n - y_{n-1})
    """

    fmus: dict
    connections: list = field(default_factory=list)
    parameters: dict = field(default_factory=dict)
    inputs: dict = field(default_factory=dict)
    record: list = field(default_factory=list)
    column_names: dict = field(default_factory=dict)
    step: float = 1e-3
    scheme: str = "gauss-seidel"
    extrapolate: bool = False
    t0: float = 0.0

    def __post_init__(self):
        self.step = check_positive("step", self.step)
        if self.scheme not in SCHEMES:
            raise ParameterError("scheme", self.scheme, f"must be one of {SCHEMES}")
        self.connections = [c if isinstance(c, Connection) else Connection.parse(c) for c in self.connections]
        self.log = []
        self.instances = {name: Instance(name, path, self.log) for name, path in self.fmus.items()}
        self.check()

    def check(self) -> None:
        """Check connections, inputs, parameters and recorded names against the modelDescriptions."""
        seen = set()
        for c in self.connections:
            for fmu in (c.src_fmu, c.dst_fmu):
                if fmu not in self.instances:
                    raise ParameterError("connection", str(c), f"unknown FMU '{fmu}'")
            src = self.instances[c.src_fmu].variable(c.src_var, ("output",), role="connection source")
            dst = self.instances[c.dst_fmu].variable(c.dst_var, ("input",), role="connection target")
            if src.type != dst.type:
                raise ParameterError("connection", str(c), f"type mismatch {src.type} -> {dst.type}")
            if (c.dst_fmu, c.dst_var) in seen:
                raise ParameterError("connection", str(c), "input connected twice")
            seen.add((c.dst_fmu, c.dst_var))
        for (fmu, var) in self.inputs:
            if fmu not in self.instances:
                raise ParameterError("input", f"{fmu}.{var}", f"unknown FMU '{fmu}'")
            self.instances[fmu].variable(var, ("input",), role="input")
            if not callable(self.inputs[(fmu, var)]):
                raise ParameterError(f"input {fmu}.{var}", self.inputs[(fmu, var)],
                                     "must be a profile of time (a callable t -> value)")
            if (fmu, var) in seen:
                raise ParameterError("input", f"{fmu}.{var}", "is also connected")
        for fmu, values in self.parameters.items():
            if fmu not in self.instances:
                raise ParameterError("parameters", fmu, "unknown FMU")
            for var, value in values.items():
                self.instances[fmu].variable(var, ("parameter", "input"), value=value)
        for fmu, var in self.record:
            if fmu not in self.instances:
                raise ParameterError("record", f"{fmu}.{var}", "unknown FMU")
            self.instances[fmu].variable(var, role="record")

    def _fail(self, what: str, exc: Exception, rec: Recorder | None):
        reasons = [f"{inst}: {msg}" for inst, status, msg in self.log if status >= 2]
        reason = reasons[-1] if reasons else str(exc)
        partial = rec.close() if rec is not None else None
        return CoSimulationError(f"{what}: {reason}", partial=partial, log=self.log)

    def run(self, t_end: float, sample_rate: float = 80.0, csv_path=None, keep: bool = True,
            progress=None, block: int = 2000) -> np.ndarray:
        """Run from t0 to t_end; returns the recorded structured array.  ``progress(t)`` is called
        at every sample; with ``csv_path`` the samples are written in blocks of ``block`` rows as
        the run goes on, and ``keep=False`` holds only the last block in memory."""
        n_steps, k_rec = self._grid(t_end, sample_rate)
        try:
            self._initialise()
        except Exception as e:
            err = self._fail("initialisation failed", e, None)
            self.free()
            raise err from e
        rec = None
        t = self.t0
        try:
            names = [self.column_names.get(r, f"{r[0]}.{r[1]}") for r in self.record]
            rec = Recorder(names, n_steps // k_rec + 1, csv_path=csv_path, keep=keep, block=block)
            getters, sample = self._bind(rec, progress)
            for t in self._loop(n_steps, k_rec, getters, sample):
                pass
        except Exception as e:
            err = self._fail(f"run stopped at t = {t:.6g} s", e, rec)
            self.free()
            raise err from e
        data = rec.close()
        self.free()
        return data

    def _grid(self, t_end: float, sample_rate: float) -> tuple:
        """(communication steps to t_end, steps per sample), checked."""
        H = self.step
        n_steps = int(round((t_end - self.t0) / H))
        if n_steps < 1 or abs(self.t0 + n_steps * H - t_end) > 1e-9 * max(1.0, abs(t_end)):
            raise ParameterError("t_end", t_end, f"must be t0 + a whole number of steps of {H!r} s")
        per = (1.0 / sample_rate) / H
        k_rec = int(round(per))
        if k_rec < 1 or abs(per - k_rec) > 1e-9 * per:
            raise ParameterError("sample_rate", sample_rate,
                                 f"the sample interval must be a whole multiple of the communication step {H!r} s")
        return n_steps, k_rec

    def _input_values(self, name: str, t: float) -> dict:
        """The external inputs of FMU ``name`` at time t; an input that cannot be evaluated is named."""
        vals = {}
        for (fmu, var), prof in self.inputs.items():
            if fmu != name:
                continue
            try:
                vals[var] = float(prof(t))
            except Exception as e:
                raise ParameterError(f"input {fmu}.{var}", prof,
                                     f"could not be evaluated at t = {t!r} s ({type(e).__name__}: {e})") from e
        return vals

    def _initialise(self) -> None:
        """FMI 2.0 order: instantiate, setupExperiment, parameters, enterInitializationMode, initial
        inputs, exitInitializationMode."""
        inst = self.instances
        for i in inst.values():
            i.instantiate(self.t0)
        for name, values in self.parameters.items():
            inst[name].set(values)
        for i in inst.values():
            i.fmu.enterInitializationMode()
        for name in inst:
            vals = self._input_values(name, self.t0)
            if vals:
                inst[name].set(vals)
        for i in inst.values():
            i.fmu.exitInitializationMode()

    def _bind(self, rec: Recorder, progress) -> tuple:
        """Batched getters of the coupled outputs ({fmu: (names, get)}) and the sampling function."""
        inst = self.instances
        src_names = {}
        for c in self.connections:
            vs = src_names.setdefault(c.src_fmu, [])
            if c.src_var not in vs:
                vs.append(c.src_var)
        getters = {fmu: (vs, inst[fmu].getter(vs)) for fmu, vs in src_names.items()}
        rec_by = {}
        for col, (fmu, var) in enumerate(self.record):
            rec_by.setdefault(fmu, []).append((col, var))
        rec_get = {fmu: ([c for c, _ in lst], inst[fmu].getter([v for _, v in lst])) for fmu, lst in rec_by.items()}
        row = np.zeros(len(self.record))

        def sample(t):
            for fmu, (cols, g) in rec_get.items():
                row[cols] = g()
            rec.add(t, row)
            if progress is not None:
                progress(t)

        return getters, sample

    def _loop(self, n_steps: int, k_rec: int, getters: dict, sample):
        """The communication steps; yields the time of each step's start (for error messages)."""
        inst = self.instances
        H = self.step

        def outputs():
            return {fmu: dict(zip(vs, g())) for fmu, (vs, g) in getters.items()}

        sample(self.t0)
        y_now = outputs()
        y_prev = y_now
        order = list(inst)
        for n in range(n_steps):
            t = self.t0 + n * H
            yield t
            t_next = self.t0 + (n + 1) * H
            y_new = {}
            for name in order:
                vals = {}
                for c in self.connections:
                    if c.dst_fmu != name:
                        continue
                    if self.scheme == "gauss-seidel" and c.src_fmu in y_new:
                        x = y_new[c.src_fmu][c.src_var]
                    else:
                        x = y_now[c.src_fmu][c.src_var]
                        if self.extrapolate and n > 0:
                            x = 2.0 * x - y_prev[c.src_fmu][c.src_var]
                    vals[c.dst_var] = x
                vals.update(self._input_values(name, t_next))
                if vals:
                    inst[name].set(vals)
                inst[name].fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
                if self.scheme == "gauss-seidel" and name in getters:
                    vs, g = getters[name]
                    y_new[name] = dict(zip(vs, g()))
            if self.scheme == "jacobi":
                y_new = outputs()
            y_prev, y_now = y_now, {**y_now, **y_new}
            if (n + 1) % k_rec == 0:
                sample(t_next)

    def free(self):
        for i in self.instances.values():
            i.free()


# ---------------------------------------------------------------------------------------- studies
def _speed_channels(instance: Instance) -> list:
    """The speed outputs along the string, top first: DrillString's virtual sensors (sensor 1 at the top, see
    drillstring.model.parameters.sensor_depths), DrillStringLumped's node_speed[i]."""
    sensors = [n for n in instance.vars if n.startswith("sensor[") and n.endswith("].speed")]
    return sensors or [n for n in instance.vars if n.startswith("node_speed[")]


def _string_positions(instance: Instance, parameters: dict) -> np.ndarray:
    """Distances above the bit of the speed channels of a DrillString (its sensors) / DrillStringLumped FMU
    (its nodes) from its parameters."""
    from ..model.geometry import slot_string
    from ..model.lumped import lumped_node_positions
    from ..model.parameters import MAX_NODES, core_values, slot_values

    values = {n: float(parameters.get(n, v.start)) for n, v in instance.vars.items()
              if n.startswith(("section[", "sensor[", "pipe_", "collar_")) and v.causality == "parameter"}
    if not instance.md.coSimulation.modelIdentifier.startswith("DrillStringLumped"):
        length = slot_string(slot_values(values), MAX_NODES).length
        return np.array([length - values[n.replace(".speed", ".depth")] for n in _speed_channels(instance)])
    pipe, collar = (core_values("DrillStringLumped", g, values) for g in ("pipe", "collar"))
    return lumped_node_positions(pipe["length"], collar["length"])


def _string_record(name: str, instance: Instance):
    speeds = _speed_channels(instance)
    rec = [(name, v) for v in ("bit_speed", "bit_torque", "surface_torque", "twist", "bit_mode", *_well_channels(instance))]
    return rec + [(name, v) for v in speeds], speeds


def _well_channels(instance: Instance) -> tuple:
    """The well's outputs a string FMU has (DrillString: hook load, contact torque, stuck contact nodes)."""
    from ..integrate.simulate import WELL_CHANNELS

    return tuple(n for n in WELL_CHANNELS if n in instance.vars)


def _to_run(data: np.ndarray, speed_channels, positions, extra=(), meta=None) -> Run:
    names = ["time", *CHANNELS, *extra]
    out = np.zeros(data.size, dtype=[(n, "f8") for n in names])
    out["time"] = data["time"]
    speeds = np.column_stack([data[n] for n in speed_channels])
    out["rotary_speed"] = speeds[:, 0]
    for n in ("bit_speed", "bit_torque", "surface_torque", "twist", "bit_mode", *extra):
        out[n] = data[n]
    return Run(out, np.asarray(positions, float), speeds, meta=meta or {})


def as_profile(name: str, value):
    """An external input as a profile of time: a callable t -> value is used as it is, a number
    becomes a constant, None becomes 0.  Anything else raises ParameterError naming ``name``."""
    from ..model.profiles import constant

    if value is None:
        return constant(0.0)
    if callable(value):
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(name, value, "must be a number (a constant input) or a profile of time "
                                          "(e.g. drillstring.model.profiles.Ramp)")
    return constant(float(value))


def run_direct(fmu_path, parameters: dict | None = None, rotary_speed=None, wob=None, t_end: float = 110.0,
               step: float = 0.0125, sample_rate: float = 80.0, csv_path=None, progress=None) -> Run:
    """DrillString (or DrillStringLumped) alone, rotary speed [rad/s] and WOB [N] prescribed, each a
    number (constant) or a profile of time (``drillstring.model.profiles``); default 0."""
    parameters = dict(parameters or {})
    rotary_speed = as_profile("rotary_speed", rotary_speed)
    wob = as_profile("wob", wob)
    probe = Instance("DrillString", fmu_path, [])
    record, speeds = _string_record("DrillString", probe)
    m = Master({"DrillString": str(fmu_path)}, [], {"DrillString": parameters},
               {("DrillString", "rotary_speed"): rotary_speed, ("DrillString", "wob"): wob},
               record, {r: r[1] for r in record}, step=step)
    data = m.run(t_end, sample_rate, csv_path=csv_path, progress=progress)
    return _to_run(data, speeds, _string_positions(probe, parameters), extra=_well_channels(probe),
                   meta={"engine": "fmu", "fmu": str(fmu_path), "step": step, "log": m.log})


def ensure_system_fmu(out_dir=None) -> str:
    """The native FMI 2.0 DrillingSystem.fmu beside the pythonfmu FMUs' folder ``out_dir`` (build/fmi2/ for the
    default build/fmus), built when missing or older than a file it is made from."""
    from ..fmi import build as fmu_build
    from ..fmi import native_build

    fmi2 = fmu_build.native_dir(Path(out_dir) if out_dir else fmu_build.default_fmu_dir())
    path = fmi2 / f"{SYSTEM_MODEL}.fmu"
    newest = max(p.stat().st_mtime_ns for p in native_build.source_files(SYSTEM_MODEL) if p.exists())
    if not path.is_file() or path.stat().st_mtime_ns < newest:
        native_build.build(fmi2.parent, only=[SYSTEM_MODEL], versions=(2,), quiet=True)
    return str(path)


def run_system(fmu_path, parameters: dict | None = None, speed_setpoint=None, wob=None, t_end: float = 110.0,
               step: float = 0.01, sample_rate: float = 80.0, csv_path=None, progress=None) -> Run:
    """The DrillingSystem FMU alone: the top drive and the string in one FMU, no coupling (what run_coupled
    co-simulates, as run_monolithic computes it).  ``speed_setpoint`` [rad/s] and ``wob`` [N]: a number
    (constant) or a profile of time; records what run_coupled records."""
    parameters = dict(parameters or {})
    speed_setpoint = as_profile("speed_setpoint", speed_setpoint)
    wob = as_profile("wob", wob)
    probe = Instance(SYSTEM_MODEL, fmu_path, [])
    record, speeds = _string_record(SYSTEM_MODEL, probe)
    record += [(SYSTEM_MODEL, "motor_torque"), (SYSTEM_MODEL, "setpoint_error")]
    m = Master({SYSTEM_MODEL: str(fmu_path)}, [], {SYSTEM_MODEL: parameters},
               {(SYSTEM_MODEL, "speed_setpoint"): speed_setpoint, (SYSTEM_MODEL, "wob"): wob},
               record, {r: r[1] for r in record}, step=step)
    data = m.run(t_end, sample_rate, csv_path=csv_path, progress=progress)
    return _to_run(data, speeds, _string_positions(probe, parameters), extra=("motor_torque", "setpoint_error"),
                   meta={"engine": "fmu", "fmu": str(fmu_path), "step": step, "log": m.log})


def run_coupled(string_fmu, topdrive_fmu, string_parameters: dict | None = None,
                topdrive_parameters: dict | None = None, speed_setpoint=None, wob=None, t_end: float = 110.0,
                step: float = 0.0025, scheme: str = "gauss-seidel", extrapolate: bool = False,
                sample_rate: float = 80.0, csv_path=None, progress=None) -> Run:
    """TopDrive + DrillString co-simulated (top drive first in Gauss-Seidel).  ``speed_setpoint``
    [rad/s] and ``wob`` [N]: a number (constant) or a profile of time; default 0."""
    speed_setpoint = as_profile("speed_setpoint", speed_setpoint)
    wob = as_profile("wob", wob)
    sp = dict(string_parameters or {})
    tp = dict(topdrive_parameters or {})
    probe = Instance("DrillString", string_fmu, [])
    record, speeds = _string_record("DrillString", probe)
    record += [("TopDrive", "motor_torque"), ("TopDrive", "setpoint_error")]
    names = {r: r[1] for r in record}
    m = Master({"TopDrive": str(topdrive_fmu), "DrillString": str(string_fmu)}, list(TOPDRIVE_CONNECTIONS),
               {"DrillString": sp, "TopDrive": tp},
               {("TopDrive", "speed_setpoint"): speed_setpoint, ("DrillString", "wob"): wob},
               record, names, step=step, scheme=scheme, extrapolate=extrapolate)
    data = m.run(t_end, sample_rate, csv_path=csv_path, progress=progress)
    run = _to_run(data, speeds, _string_positions(probe, sp), extra=("motor_torque", "setpoint_error",
                                                                     *_well_channels(probe)),
                  meta={"engine": "fmu", "step": step, "scheme": scheme, "extrapolate": extrapolate, "log": m.log})
    return run


def run_monolithic(system, friction, topdrive, speed_setpoint, wob, t_end: float, h: float = 5e-4,
                   sample_rate: float = 80.0) -> Run:
    """The same top drive + string in one core stepper (the truth for the co-simulation);
    ``speed_setpoint`` and ``wob`` as in ``run_coupled``."""
    from ..integrate.stepper import Stepper

    st = Stepper(system, friction, h=h, topdrive=topdrive)
    return run_profile(st, as_profile("speed_setpoint", speed_setpoint), as_profile("wob", wob), t_end,
                       sample_rate=sample_rate)


def convergence_study(fmus: dict | None = None, steps=(0.01, 0.005, 0.002, 0.001), schemes=SCHEMES,
                      t_end: float = 20.0, omega: float = 7.33, wob: float = 40e3, mode: str = "stiff",
                      friction_speed: str = "slip_rate", h: float = 1e-4, pipe_elements: int = 64,
                      collar_elements: int = 32) -> list:
    """Co-simulation error against the monolithic truth as the communication step shrinks.

    Case: the paper's string driven through the top drive, set-point ramp 0 -> omega over 5 s, wob
    constant.  Errors over the whole run, sampled at 100 Hz: RMS and max of the bit speed and of the
    rotary speed difference [rad/s], RMS of the surface torque difference [N.m]."""
    from ..model.damping import Rayleigh
    from ..model.fe import fe_system
    from ..model.friction import BitRockFriction
    from ..model.geometry import paper_string
    from ..model.profiles import Ramp, constant
    from ..model.parameters import slot_name
    from ..model.topdrive import TopDriveParams

    g = paper_string(pipe_elements, collar_elements)
    fr = BitRockFriction(friction_speed=friction_speed)
    td = TopDriveParams.for_string(g, mode=mode)
    sp, wb = Ramp(omega, 5.0), constant(wob)
    truth = run_monolithic(fe_system(g, Rayleigh.from_ratio(0.03)), fr, td, sp, wb, t_end, h=h, sample_rate=100.0)
    fmus = fmus or ensure_fmus()
    rows = []
    for scheme in schemes:
        for H in steps:
            run = run_coupled(fmus["DrillString"], fmus["TopDrive"],
                              {"friction_speed": 0 if friction_speed == "angular" else 1, "h": h,
                               slot_name(1, "elements"): pipe_elements, slot_name(2, "elements"): collar_elements},
                              {"soft_mode": mode == "soft", "h": h},
                              sp, wb, t_end, step=H, scheme=scheme, sample_rate=100.0)
            db = run.data["bit_speed"] - truth.data["bit_speed"]
            dr = run.data["rotary_speed"] - truth.data["rotary_speed"]
            dt = run.data["surface_torque"] - truth.data["surface_torque"]
            rows.append({"scheme": scheme, "step_s": H,
                         "bit_speed_rms": float(np.sqrt(np.mean(db ** 2))), "bit_speed_max": float(np.max(np.abs(db))),
                         "rotary_speed_rms": float(np.sqrt(np.mean(dr ** 2))),
                         "surface_torque_rms": float(np.sqrt(np.mean(dt ** 2)))})
    return rows
