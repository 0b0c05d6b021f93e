#!/usr/bin/env python
"""Fuzz every FMU a build makes (pythonfmu and native, FMI 2.0 and 3.0 co-simulation).

    python benchmarks/fuzz_fmus.py [--build build] [--runs 10000] [--jobs 2] [--seed 1] [--clock-steps 100000]
                                   [--no-rules] [--no-wine] [--out docs/results/fuzz.md]

FMUs are discovered under the build folder (every *.fmu, e.g. build/fmus/*.fmu from build_fmu.py and
build/fmi2/*.fmu, build/fmi3/*.fmu of the native build); fmiVersion, the variables (value reference,
type, causality, min/max/start) and the default step are read from modelDescription.xml, and the FMU is
driven generically through fmpy (FMU2Slave or FMU3Slave).  Run kinds:

    inputs       random physical input sequences (uniform in each input's [min, max]) over random steps
    parameters   random and hostile parameter values (0, +-tiny, +-huge, nan, inf, bounds, just outside; FMI 3.0
                 structural parameters in Configuration Mode, arrays at the sizes they give)
    steps        hostile and noisy step sizes and communication points (nan, inf, 0, < 0, 1e300, noise)
    states       state round trips (get/set and serialize/deserialize: the run repeats exactly)
    corrupt      corrupted serialized states (bit flips, truncation, padding, random bytes)
    determinism  two instances with the same calls give bit-identical outputs
    memory       instantiate/free cycles and getFMUstate reuse: RSS growth per cycle after warm-up

Every batch of runs is a subprocess with a timeout, so a crash or a hang is counted, not fatal.  Counts:
runs, crashes, hangs, unnamed errors (a refusal without a logged message naming a variable/function and
a value, or with a python repr such as np.float64(...)), non-finite outputs after accepted calls, state
mismatches, non-atomic rejections (a refused call that changed what the instance does next) and memory
per cycle.

Besides the random kinds, the rule cases of benchmarks/fuzz_rules.py (accumulating host clocks, real jumps, stop
time, the FMI 2.0 / 3.0 state machines, foreign and crafted FMU states, states never freed, integer output ranges,
multi-value sets, log categories) run against every FMU, each counted as its own column (violations / checks).
Where mingw-w64 and wine are installed, the win64 DLLs of the native FMUs run the step and state kinds and the rule
cases in tests/c_host/fuzz_host.c under wine (benchmarks/fuzz_wine.py; rows "win64/...").  Writes the markdown
tables (and JSON) to --out; the exit status is 1 when any count is not 0.
"""

from __future__ import annotations

import argparse
import ctypes
import datetime
import json
import math
import os
import random
import re
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))   # fuzz_rules, fuzz_crafted, fuzz_wine beside this file
if __name__ == "__main__":   # one module when run as a script (fuzz_rules imports fuzz_fmus)
    sys.modules.setdefault("fuzz_fmus", sys.modules["__main__"])
KINDS = ("inputs", "parameters", "steps", "states", "corrupt", "determinism")
COUNTS = ("runs", "crashes", "hangs", "unnamed_errors", "non_finite_outputs", "state_mismatches",
          "non_atomic_rejections")
HOSTILE = (0.0, -0.0, -1.0, 5e-324, -5e-324, 1e-300, 1e300, -1e300, 1.7e308, -1.7e308, math.nan, math.inf,
           -math.inf, 1e154, 0.5, 2.0, 1e-3, 1e3)
# hostile values of a String parameter (DrillString's survey text well.survey): empty, junk, format directives, numbers
# out of range, non-increasing depths, too many stations, an over-long line, a valid survey
HOSTILE_TEXT = ("", " \n\t", "x", "%s%n%x%%", "0 0 0", "0 0\n", "0 nan 0\n3000 1 0", "0 0 0\n1e308 200 0",
                "0 0 0\n3000 -1 0", "0 0 0\n-5 0 0", "0 0 0\n1000 20 0\n1000 30 0", "units m rad rad\n0 0 0\n3000 4 0",
                "units m grad grad\n0 0 0", "0 0 0\n" + "1" * 600, "\u00e9 0 0", "0;0;0\n3000,60,1e-300",
                "".join(f"{10.0 * k} 0 0\n" for k in range(301)),
                "# a J well\n0 0 0\n500 0 0\n1100 60 0\n3000 60 0\n")
BAD_TEXT = re.compile(r"np\.float64\(|np\.int64\(|Traceback|internal error|without a logged reason|"
                      r"Fatal py exception|OverflowError|ZeroDivisionError|KeyError")


# --------------------------------------------------------------------------------------------------
# discovery (pure: unit-tested without an FMU)
# --------------------------------------------------------------------------------------------------

def discover(build: Path) -> list[Path]:
    """Every FMU file under ``build`` (sorted; hidden temporary files skipped)."""
    build = Path(build)
    if build.is_file():
        return [build]
    return sorted(p for p in build.rglob("*.fmu") if not p.name.startswith("."))


def describe(path) -> dict:
    """What the fuzzer needs from modelDescription.xml."""
    from fmpy import read_model_description

    md = read_model_description(str(path), validate=False)
    cs = md.coSimulation
    variables = []
    for v in md.modelVariables:
        variables.append(dict(name=v.name, vr=v.valueReference, type=v.type, causality=v.causality,
                              variability=v.variability, min=_float(v.min), max=_float(v.max),
                              start=v.start, dims=_dims(v)))
    step = md.defaultExperiment.stepSize if md.defaultExperiment and md.defaultExperiment.stepSize else None
    return dict(path=str(path), fmi=md.fmiVersion.split(".")[0], guid=md.guid, model=cs.modelIdentifier if cs else None,
                variables=variables, step=float(step) if step else 1e-3,
                states=bool(cs and cs.canGetAndSetFMUstate), serialize=bool(cs and cs.canSerializeFMUstate),
                log_categories=sorted(c.name for c in md.logCategories),
                pythonfmu=(md.generationTool or "").startswith("PythonFMU"))


WINE = "wine:"   # a target "wine:<fmu>": the FMU's win64 DLL in the wine host (benchmarks/fuzz_wine.py)


def target(spec):
    """(desc, unzipdir) of a target: an FMU file, or "wine:" + an FMU file for its win64 DLL."""
    from fmpy import extract

    path = spec[len(WINE):] if spec.startswith(WINE) else spec
    desc = describe(path)
    desc["wine"] = spec.startswith(WINE)
    desc["label"] = label(spec)
    return desc, extract(path)


def label(spec) -> str:
    """fmi2/DrillString.fmu, or win64/fmi2/DrillString.fmu for its DLL under wine."""
    path = Path(spec[len(WINE):] if spec.startswith(WINE) else spec)
    name = path.relative_to(path.parents[1]).as_posix() if len(path.parents) > 1 else path.name
    return ("win64/" if spec.startswith(WINE) else "") + name


def wine_targets(fmus) -> list[str]:
    """"wine:" targets for the native FMUs that carry a win64 DLL (none when wine or mingw-w64 is missing)."""
    import zipfile

    import fuzz_wine

    if not fuzz_wine.available():
        return []
    out = []
    for f in fmus:
        with zipfile.ZipFile(f) as z:
            if any(n.endswith(".dll") for n in z.namelist()) and not describe(f)["pythonfmu"]:
                out.append(WINE + str(f))
    return out


def _dims(v):
    """The dimensions of an FMI 3.0 array: (fixed size, None) or (None, value reference of the structural parameter
    that holds the size); [] for a scalar."""
    return [(int(d.start), None) if d.start is not None else (None, d.valueReference)
            for d in getattr(v, "dimensions", None) or []]


def _float(x):
    try:
        return None if x is None else float(x)
    except (TypeError, ValueError):
        return None


REAL_TYPES = ("Real", "Float64")
INT_TYPES = ("Integer", "Int32")
UINT_TYPES = ("UInt64",)


def by_causality(desc, causality, types=REAL_TYPES):
    return [v for v in desc["variables"] if v["causality"] == causality and v["type"] in types]


def physical_value(rng, v):
    """A random value inside the variable's declared range (a finite default span when unbounded)."""
    lo, hi = v["min"], v["max"]
    lo = -1e3 if lo is None or not math.isfinite(lo) else lo
    hi = 1e3 if hi is None or not math.isfinite(hi) else hi
    if rng.random() < 0.1:
        return rng.choice((lo, hi))
    return rng.uniform(lo, hi)


def hostile_value(rng, v):
    """A hostile value for a variable: one of HOSTILE, a bound, just outside a bound, or random."""
    if v.get("type") == "String":
        return rng.choice(HOSTILE_TEXT)
    c = rng.random()
    lo, hi = v["min"], v["max"]
    if c < 0.5:
        return rng.choice(HOSTILE)
    if c < 0.7 and lo is not None:
        return rng.choice((lo, lo - abs(lo) * 1e-9 - 1e-300, lo * (1 + 1e-12)))
    if c < 0.9 and hi is not None:
        return rng.choice((hi, hi + abs(hi) * 1e-9 + 1e-300))
    return physical_value(rng, v)


def named(message: str) -> bool:
    """Does a refusal message name what it refuses (a 'name = value' or a function) without a repr?"""
    return bool(message) and not BAD_TEXT.search(message) and any(
        k in message for k in (" = ", "fmi2", "fmi3", "FMU state", "FMUstate", "FMUState"))


def corrupt(rng, blob: bytes) -> bytes:
    """One corruption of a serialized state."""
    b = bytearray(blob)
    c = rng.randrange(6)
    if c == 0 and b:        # one bit flipped
        i = rng.randrange(len(b))
        b[i] ^= 1 << rng.randrange(8)
    elif c == 1 and b:      # a few random bytes
        for _ in range(rng.randint(1, 8)):
            b[rng.randrange(len(b))] = rng.randrange(256)
    elif c == 2:            # truncated
        b = b[:rng.randrange(len(b) + 1)]
    elif c == 3:            # garbage appended
        b += bytes(rng.randrange(256) for _ in range(rng.randint(1, 64)))
    elif c == 4:            # random bytes of the same length
        b = bytearray(rng.randrange(256) for _ in range(len(b)))
    else:                   # empty
        b = bytearray()
    return bytes(b)


# --------------------------------------------------------------------------------------------------
# a generic instance (FMI 2 through FMU2Slave, FMI 3 through FMU3Slave)
# --------------------------------------------------------------------------------------------------

class Refused(Exception):
    pass


class Instance:
    """One FMU instance through fmpy (FMU2Slave, FMU3Slave) or, for a ``desc`` with "wine", through the win64 DLL
    in the wine host (fuzz_wine.Slave).  ``logs``: (status, message) of every logged message (the categories go
    to CATEGORIES_SEEN)."""

    def __init__(self, desc, unzipdir, name="fuzz", stop_time=None):
        self.desc, self.logs = desc, []
        self.fmi = desc["fmi"]
        self.vr = {v["name"]: v for v in desc["variables"]}
        if desc.get("wine"):
            import fuzz_wine

            self.s = fuzz_wine.Slave(desc, unzipdir, name, self._log)
            self.s.instantiate()
        elif self.fmi == "2":
            from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                                   fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

            def log(env, inst, status, category, message):
                self._log(status, category and category.decode(errors="replace"), message)

            cb = fmi2CallbackFunctions()
            cb.logger = fmi2CallbackLoggerTYPE(log)
            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(_calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(_free)
            self._cb = cb
            self.s = FMU2Slave(guid=desc["guid"], unzipDirectory=unzipdir, modelIdentifier=desc["model"],
                               instanceName=name)
            self.s.instantiate(callbacks=cb, loggingOn=False)
        else:
            from fmpy.fmi3 import FMU3Slave

            def log(env, status, category, message):
                self._log(status, category and category.decode(errors="replace"), message)

            self._log3 = log
            self.s = FMU3Slave(guid=desc["guid"], unzipDirectory=unzipdir, modelIdentifier=desc["model"],
                               instanceName=name)
            self.s.instantiate(logMessage=log)
        self.t = 0.0
        self.stop_time = stop_time

    def _log(self, status, category, message):
        if isinstance(message, bytes):
            message = message.decode(errors="replace")
        self.logs.append((int(status), message or ""))
        CATEGORIES_SEEN.add(category or "")

    def reinstantiate(self):
        """A new instance of the same FMU through the same host objects (after free)."""
        if self.fmi == "2":
            self.s.instantiate(callbacks=self._cb, loggingOn=False)
        else:
            self.s.instantiate(logMessage=self._log3)
        self.t = 0.0

    # every call returns its status (0 OK .. 4 fatal); refusals are not exceptions here
    def call(self, f, *args):
        from fmpy.fmi1 import FMICallException

        try:
            r = f(*args)
        except FMICallException as e:
            return int(e.status), None
        return 0, r

    def setup(self, t0=0.0):
        """setupExperiment + enterInitializationMode (FMI 3.0: one call), with the instance's stop time."""
        if self.fmi == "2":
            a = self.call(self.s.setupExperiment, None, t0, self.stop_time)[0]
            b = self.call(self.s.enterInitializationMode)[0]
        else:
            a, b = 0, self.call(self.s.enterInitializationMode, None, t0, self.stop_time)[0]
        self.t = t0
        return max(a, b)

    def size(self, v) -> int:
        """How many values a variable has now: 1 for a scalar; an FMI 3.0 array's fixed sizes times the current values
        of the structural parameters that hold the others (0 when one cannot be read)."""
        n = 1
        for fixed, vr in v.get("dims", []):
            if fixed is None:
                s, r = self.call(self.s.getUInt64, [vr])
                fixed = int(r[0]) if s <= 1 else 0
            n *= fixed
        return n

    def set_values(self, values: dict):
        """Set each variable (a scalar value of an array is set in all its elements); the worst status."""
        worst = 0
        for name, value in values.items():
            v = self.vr[name]
            if v["type"] in REAL_TYPES:
                f, conv = (self.s.setReal if self.fmi == "2" else self.s.setFloat64), float
            elif v["type"] in INT_TYPES:
                f, conv = (self.s.setInteger if self.fmi == "2" else self.s.setInt32), _int32
            elif v["type"] in UINT_TYPES:
                f, conv = self.s.setUInt64, _uint64
            elif v["type"] == "Boolean":
                f, conv = self.s.setBoolean, lambda x: bool(x) if math.isfinite(x) else True
            elif v["type"] == "String":
                f, conv = self.s.setString, str
            else:
                continue
            vals = list(value) if isinstance(value, (list, tuple)) else [value] * (self.size(v) if v["dims"] else 1)
            worst = max(worst, self.call(f, [v["vr"]], [conv(x) for x in vals])[0])
        return worst

    def get_reals(self, variables):
        """(status, every value of the Real / Float64 ``variables``, arrays element by element)."""
        if self.fmi == "2":
            return self.call(self.s.getReal, [v["vr"] for v in variables])
        return self.call(self.s.getFloat64, [v["vr"] for v in variables], sum(self.size(v) for v in variables))

    def outputs(self):
        outs = by_causality(self.desc, "output")
        if not outs:
            return []
        status, vals = self.get_reals(outs)
        return [] if status > 1 else list(vals)

    def step(self, h, t=None):
        t = self.t if t is None else t
        status, _ = self.call(self.s.doStep, t, h)
        if status <= 1:
            self.t = t + h
        return status

    def get_state(self):
        f = self.s.getFMUstate if self.fmi == "2" else self.s.getFMUState
        return self.call(f)

    def get_state_into(self, st):
        """getFMUstate with ``st`` handed back for reuse (FMI's reuse of a previous state)."""
        if self.desc.get("wine"):
            return self.call(self.s.getFMUstate, st)
        f = self.s.fmi2GetFMUstate if self.fmi == "2" else self.s.fmi3GetFMUState
        p = ctypes.c_void_p(st.value if isinstance(st, ctypes.c_void_p) else st)
        return self.call(f, self.s.component, ctypes.byref(p))

    def set_state(self, st):
        f = self.s.setFMUstate if self.fmi == "2" else self.s.setFMUState
        return self.call(f, st)[0]

    def free_state(self, st):
        f = self.s.freeFMUstate if self.fmi == "2" else self.s.freeFMUState
        return self.call(f, st)[0]

    def serialize(self, st):
        f = self.s.serializeFMUstate if self.fmi == "2" else self.s.serializeFMUState
        return self.call(f, st)

    def deserialize(self, blob):
        f = self.s.deSerializeFMUstate if self.fmi == "2" else self.s.deserializeFMUState
        return self.call(f, blob)

    def errors_since(self, k):
        return [m for s, m in self.logs[k:] if s >= 3]

    def free(self, unload: bool = True):
        """terminate + freeInstance; ``unload=False`` keeps the library loaded (fmpy's freeInstance unloads it)."""
        self.call(self.s.terminate)
        if unload or self.desc.get("wine"):
            self.s.freeInstance()
        elif self.fmi == "2":
            self.s.fmi2FreeInstance(self.s.component)
        else:
            self.s.fmi3FreeInstance(self.s.component)


def _int32(x):
    return int(x) if math.isfinite(x) and abs(x) < 2 ** 31 else 0


def _uint64(x):
    return int(x) if math.isfinite(x) and 0 <= x < 2 ** 64 else 0


_ALLOCS = {}
CATEGORIES_SEEN = set()   # every log category any instance of this process used ("": NULL)


def _calloc(n, size):
    buf = ctypes.create_string_buffer(max(1, n * size))
    addr = ctypes.addressof(buf)
    _ALLOCS[addr] = buf
    return addr


def _free(p):
    _ALLOCS.pop(p, None)


# --------------------------------------------------------------------------------------------------
# runs (one worker process runs a batch of one kind against one FMU)
# --------------------------------------------------------------------------------------------------

class Batch:
    def __init__(self, desc, unzipdir, seed):
        self.desc, self.dir, self.rng = desc, unzipdir, random.Random(seed)
        self.c = {k: 0 for k in COUNTS}
        self.examples = []
        self.h = self._internal_step()

    def _internal_step(self):
        v = self.desc and next((v for v in self.desc["variables"] if v["name"] == "h"), None)
        return float(v["start"]) if v and v["start"] is not None else self.desc["step"]

    def note(self, what, key, detail):
        self.c[key] += 1
        if len(self.examples) < 5:
            self.examples.append(f"{what}: {key}: {detail}"[:300])

    def refusal(self, inst, k, status, what):
        """Check a refused call: an error status (never fatal) with a named message."""
        if status >= 3:
            msgs = inst.errors_since(k)
            if status == 4 or not msgs or not all(named(m) for m in msgs):
                self.note(what, "unnamed_errors", f"status {status}: {msgs[:2]}")

    def check_finite(self, inst, what):
        out = inst.outputs()
        bad = [x for x in out if not math.isfinite(x)]
        if bad:
            self.note(what, "non_finite_outputs", f"{len(bad)} of {len(out)}")
        return out

    def inputs(self):
        return {v["name"]: physical_value(self.rng, v) for v in by_causality(self.desc, "input")}

    def new(self, params=None, t0=0.0):
        """An instance in step mode with ``params`` set (structural parameters in Configuration Mode first)."""
        inst = Instance(self.desc, self.dir)
        k = len(inst.logs)
        params = params or {}
        structural = {n: x for n, x in params.items() if inst.vr[n]["causality"] == "structuralParameter"}
        s = 0
        if structural:
            s = max(inst.call(inst.s.enterConfigurationMode)[0], inst.set_values(structural),
                    inst.call(inst.s.exitConfigurationMode)[0])
        s = max(s, inst.set_values({n: x for n, x in params.items() if n not in structural}))
        s = max(s, inst.setup(t0))
        s = max(s, inst.call(inst.s.exitInitializationMode)[0])
        if s >= 3:
            self.refusal(inst, k, s, f"init {params}")
        return inst, s

    def steps_of(self):
        return self.h * self.rng.choice((1, 1, 2, 5, 10, 20))

    # ---- kinds ----------------------------------------------------------------------------------
    def run_inputs(self):
        inst, s = self.new()
        for _ in range(self.rng.randint(5, 30)):
            k = len(inst.logs)
            s = inst.set_values(self.inputs())
            if s >= 3:
                self.refusal(inst, k, s, "set inputs")
            s = inst.step(self.steps_of())
            if s >= 3:
                self.refusal(inst, k, s, "step")
            else:
                self.check_finite(inst, "inputs")
        inst.free()

    def run_parameters(self):
        params = [v for v in self.desc["variables"] if v["causality"] in ("parameter", "structuralParameter")]
        chosen = self.rng.sample(params, min(len(params), self.rng.randint(1, 3)))
        values = {v["name"]: hostile_value(self.rng, v) for v in chosen}
        inst, s = self.new(values)
        if s < 3:
            for _ in range(5):
                k = len(inst.logs)
                inst.set_values(self.inputs())
                s = inst.step(self.steps_of())
                if s >= 3:
                    self.refusal(inst, k, s, f"step with {values}")
                    break
                self.check_finite(inst, f"parameters {values}")
        inst.free()

    def run_steps(self):
        inst, s = self.new(t0=self.rng.choice((0.0, 0.0, 5.0, 1234.5)))
        inst.set_values(self.inputs())
        for _ in range(self.rng.randint(3, 10)):
            c = self.rng.random()
            h, t = self.steps_of(), inst.t
            if c < 0.3:   # noise as a host that accumulates time produces it
                h = h * (1 + self.rng.uniform(-3e-8, 3e-8))
                t = t + self.rng.uniform(-1e-12, 1e-12) * max(1.0, abs(t))
            elif c < 0.6:
                h = self.rng.choice((math.nan, math.inf, -math.inf, 0.0, -h, 1e300, 5e-324, 1.7e308, h * 1.3,
                                     h * 1e9))
            elif c < 0.8:
                t = self.rng.choice((math.nan, math.inf, -math.inf, t - h, t + h, -1.0))
            before = self.snapshot(inst)
            k = len(inst.logs)
            s = inst.step(h, t)
            if s >= 3:
                self.refusal(inst, k, s, f"doStep({t!r}, {h!r})")
                self.atomic(inst, before, f"doStep({t!r}, {h!r})")
            else:
                self.check_finite(inst, "steps")
        inst.free()

    def snapshot(self, inst):
        if not self.desc["states"]:
            return None
        s, st = inst.get_state()
        return (st, inst.outputs(), inst.t) if s <= 1 else None

    def atomic(self, inst, before, what):
        """After a refused call: outputs unchanged, and one step does what a step from the saved state does."""
        if before is None:
            return
        st, out0, t = before
        out = inst.outputs()
        h = self.h
        sa = inst.step(h, t)
        a = inst.outputs()
        inst.set_state(st)
        sb = inst.step(h, t)
        b = inst.outputs()
        inst.set_state(st)
        inst.t = t
        inst.free_state(st)
        if not _same(out, out0) or sa != sb or not _same(a, b):
            self.note(what, "non_atomic_rejections", f"after the refusal: status {sa}, from the saved state {sb}")

    def run_states(self):
        if not self.desc["states"]:
            return self.run_inputs()
        inst, _ = self.new()
        seq = [(self.inputs(), self.steps_of()) for _ in range(self.rng.randint(4, 12))]
        for u, h in seq[:2]:
            inst.set_values(u)
            inst.step(h)
        s, st = inst.get_state()
        t = inst.t
        first = self._play(inst, seq[2:])
        inst.set_state(st)
        inst.t = t
        again = self._play(inst, seq[2:])
        if not _same(first, again):
            self.note("get/set state", "state_mismatches", "replay differs")
        if self.desc["serialize"]:
            s, blob = inst.serialize(st)
            other = Instance(self.desc, self.dir, "other")
            other.set_values({})
            other.setup(0.0)
            other.call(other.s.exitInitializationMode)
            s2, st2 = other.deserialize(blob)
            if s2 <= 1 and other.set_state(st2) <= 1:
                other.t = t
                third = self._play(other, seq[2:])
                if not _same(first, third):
                    self.note("serialize", "state_mismatches", "replay in a new instance differs")
                other.free_state(st2)
            else:
                self.note("serialize", "state_mismatches", "own serialized state refused")
            other.free()
        inst.free_state(st)
        inst.free()

    def _play(self, inst, seq):
        rows = []
        for u, h in seq:
            inst.set_values(u)
            inst.step(h)
            rows.append(inst.outputs())
        return rows

    def run_corrupt(self):
        if not self.desc["serialize"]:
            return self.run_steps()
        inst, _ = self.new()
        inst.set_values(self.inputs())
        inst.step(self.steps_of())
        s, st = inst.get_state()
        s, blob = inst.serialize(st)
        inst.free_state(st)
        bad = corrupt(self.rng, blob)
        before = self.snapshot(inst)
        k = len(inst.logs)
        s, st2 = inst.deserialize(bad)
        if s <= 1:
            s = inst.set_state(st2)
            inst.free_state(st2)
        if s >= 3:
            self.refusal(inst, k, s, "corrupted state")
            self.atomic(inst, before, "corrupted state")
        else:
            if before is not None:
                inst.free_state(before[0])
            inst.step(self.h, inst.t)
            self.check_finite(inst, "corrupted state accepted")
        inst.free()

    def run_determinism(self):
        seq = [(self.inputs(), self.steps_of()) for _ in range(self.rng.randint(3, 10))]
        a, _ = self.new()
        ra = self._play(a, seq)
        a.free()
        b, _ = self.new()
        rb = self._play(b, seq)
        b.free()
        if not _same(ra, rb):
            self.note("determinism", "state_mismatches", "two instances differ")


def _same(a, b):
    return json.dumps(a) == json.dumps(b)  # bit-identical (nan == nan here)


def rss_kb():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1024


def memory(desc, unzipdir, cycles):
    """RSS growth per instantiate/free cycle and per getFMUstate reuse, after a warm-up of the same size.

    The host side is set up once (the FMU's library loaded, fmpy's slave object, the callbacks), as a
    simulation tool does; each cycle is the FMU's fmiXInstantiate ... fmiXFreeInstance, so the figure is the
    FMU's own growth, not fmpy's or ctypes'."""
    host = Instance(desc, unzipdir)
    host.free(unload=False)

    def cycle():
        host.reinstantiate()
        host.setup(0.0)
        host.call(host.s.exitInitializationMode)
        host.free(unload=False)

    for _ in range(cycles):
        cycle()
    r0 = rss_kb()
    for _ in range(cycles):
        cycle()
    per_cycle = (rss_kb() - r0) * 1024 / cycles
    host.s.freeLibrary()
    per_state = 0.0
    if desc["states"]:
        inst = Instance(desc, unzipdir)
        inst.setup(0.0)
        inst.call(inst.s.exitInitializationMode)
        f = inst.s.fmi2GetFMUstate if desc["fmi"] == "2" else inst.s.fmi3GetFMUState
        st = ctypes.c_void_p()
        n = 10 * cycles
        for _ in range(n):
            f(inst.s.component, ctypes.byref(st))  # FMI's reuse: the previous state passed back
        r0 = rss_kb()
        for _ in range(n):
            f(inst.s.component, ctypes.byref(st))
        per_state = (rss_kb() - r0) * 1024 / n
        inst.free_state(st)
        inst.free()
    return per_cycle, per_state


def worker(args):
    desc, unzipdir = target(args.fmu)
    if args.kind == "memory":
        per_cycle, per_state = memory(desc, unzipdir, args.runs)
        print(json.dumps({"memory_per_cycle_B": per_cycle, "memory_per_state_B": per_state, "runs": 1}))
        return 0
    kinds = args.kind.split(",")
    if not set(kinds) <= set(KINDS):
        return rule_worker(args, desc, unzipdir)
    batch = Batch(desc, unzipdir, args.seed)
    for kind in kinds:
        for _ in range(args.runs):
            getattr(batch, f"run_{kind}")()
            batch.c["runs"] += 1
    print(json.dumps({**batch.c, "examples": batch.examples, "categories": sorted(CATEGORIES_SEEN)}))
    return 0


def rule_worker(args, desc, unzipdir):
    """Rule cases of fuzz_rules (``--kind`` a comma-separated list); foreign_states prints its counts after every
    case (the parent restarts a crashed worker after the case it died in)."""
    import fuzz_rules

    rules = fuzz_rules.Rules(desc, unzipdir, args.seed, size=args.runs, cycles=args.cycles)

    def report(**extra):
        print(json.dumps({"checks": rules.checks, "viol": rules.viol, "examples": rules.examples,
                          "categories": sorted(CATEGORIES_SEEN), **extra}), flush=True)

    if args.kind == "foreign_states":
        for i, (source, op) in enumerate(foreign_cases(args.sources)):
            if i >= args.skip:
                rules.foreign_case(*target(source), op)
                report(done=i)
        return 0
    for kind in args.kind.split(","):
        getattr(rules, f"run_{kind}")()
    report()
    return 0


def foreign_cases(sources):
    """(source target, operation) of every foreign-state case; ``sources``: a JSON list of targets."""
    import fuzz_rules

    return [(src, op) for src in json.loads(sources or "[]") for op in fuzz_rules.STATE_OPS]


# --------------------------------------------------------------------------------------------------
# the campaign (parent process)
# --------------------------------------------------------------------------------------------------

def batch_process(fmu, kind, runs, seed, timeout, sources="", skip=0, cycles=100):
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", "--fmu", str(fmu), "--kind", kind,
           "--runs", str(runs), "--seed", str(seed), "--sources", sources, "--skip", str(skip),
           "--cycles", str(cycles)]
    t = time.perf_counter()
    # the worker extracts its FMU (and pythonfmu its resources) under TMPDIR: a directory of its own, removed
    # here whether the worker ended, crashed or hung, so a campaign of 10^4 batches leaves nothing behind
    tmp = tempfile.TemporaryDirectory(prefix="fuzz_worker_", ignore_cleanup_errors=True)
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env={**os.environ, "TMPDIR": tmp.name})
    except subprocess.TimeoutExpired as e:
        lines = [ln for ln in (e.stdout or b"").decode(errors="replace").splitlines() if ln.startswith("{")]
        res = json.loads(lines[-1]) if lines else {}
        return {**res, "runs": runs, "hangs": 1, "examples": [f"{kind}: timeout after {timeout} s"],
                "exit": "timeout"}, time.perf_counter() - t
    finally:
        tmp.cleanup()
    lines = [ln for ln in r.stdout.splitlines() if ln.startswith("{")]
    if r.returncode != 0 or not lines:
        res = json.loads(lines[-1]) if lines else {}
        return {**res, "runs": runs, "crashes": 1, "exit": r.returncode,
                "examples": [*res.get("examples", []), f"{kind}: exit {r.returncode}: {r.stderr.strip()[-300:]}"]}, \
            time.perf_counter() - t
    return json.loads(lines[-1]), time.perf_counter() - t


def foreign_process(fmu, sources, seed, timeout):
    """The foreign-state cases of one FMU in child processes: a crash counts as a violation of the case it
    happened in, and the next child goes on after it."""
    import fuzz_rules

    n, skip, total = len(foreign_cases(sources)), 0, {"checks": {}, "viol": {}, "examples": [], "categories": []}
    secs = 0.0
    while skip < n:
        res, dt = batch_process(fmu, "foreign_states", 1, seed, timeout, sources, skip)
        secs += dt
        done = res.get("done", skip - 1)
        if "exit" not in res:
            _merge_rules(total, res)
            break
        died = res["examples"].pop()   # "foreign_states: exit N: <stderr tail>"
        _merge_rules(total, res)
        case = foreign_cases(sources)[done + 1]
        total["checks"]["foreign_states"] = total["checks"].get("foreign_states", 0) + 1
        total["viol"]["foreign_states"] = total["viol"].get("foreign_states", 0) + 1
        total["examples"].append(f"foreign_states: {case[1]} with a state of {label(case[0])} ended the process "
                                 f"({died.split(': ', 1)[1][:160]})")
        total["crashes"] = total.get("crashes", 0) + 1
        skip = done + 2
    assert set(total["checks"]) <= set(fuzz_rules.RULES)
    return total, secs


def rules_process(fmu, rules, clock_steps, cycles, seed, timeout):
    """The rule cases of one FMU in one child process; when it crashes or hangs, each case in its own (the case
    that died counts one violation)."""
    res, secs = batch_process(fmu, ",".join(rules), clock_steps, seed, timeout, cycles=cycles)
    if "exit" not in res or len(rules) == 1:
        if "exit" in res:
            res.setdefault("checks", {})[rules[0]] = res.get("checks", {}).get(rules[0], 0) + 1
            res.setdefault("viol", {})[rules[0]] = res.get("viol", {}).get(rules[0], 0) + 1
        return res, secs
    total = {"checks": {}, "viol": {}, "examples": [], "categories": [], "crashes": 0, "hangs": 0}
    for rule in rules:
        r, dt = rules_process(fmu, [rule], clock_steps, cycles, seed, timeout)
        _merge_rules(total, r)
        total["crashes"] += r.get("crashes", 0)
        total["hangs"] += r.get("hangs", 0)
        secs += dt
    return total, secs


def _merge_rules(row, res):
    for k in ("checks", "viol"):
        for rule, n in res.get(k, {}).items():
            row[k][rule] = row[k].get(rule, 0) + n
    row["examples"] += [e for e in res.get("examples", []) if e not in row["examples"]]
    row["categories"] = sorted(set(row["categories"]) | set(res.get("categories", [])))


WINE_KINDS = ("steps", "states", "corrupt")


def campaign(fmus, runs, seed=1, jobs=2, batch_size=60, memory_cycles=100, timeout=300, rules=True, wine=True,
             clock_steps=2000):
    """Run about ``runs`` fuzz runs spread over the FMUs and kinds, and (``rules``) every rule case of fuzz_rules
    on every FMU (and with ``wine`` on the win64 DLLs); returns {FMU label: counts}."""
    import fuzz_rules

    specs = [str(f) for f in fmus] + (wine_targets(fmus) if wine else [])
    tasks = []
    per_kind = max(1, runs // (len(fmus) * len(KINDS)))
    for i, spec in enumerate(specs):
        w = spec.startswith(WINE)
        for j, (kind, n) in enumerate(batches(WINE_KINDS if w else KINDS, max(1, per_kind // 4) if w else per_kind,
                                               batch_size)):   # the DLLs under wine: 1/4 of the runs
            tasks.append((spec, kind, n, seed * 100003 + i * 1009 + j * 101))
        if memory_cycles and not w:
            tasks.append((spec, "memory", memory_cycles, seed))
        if rules:
            tasks.append((spec, "rules", clock_steps, seed))
            tasks.append((spec, "foreign_states", 1, seed))

    def run(task):
        spec, kind, n, s = task
        if kind == "foreign_states":
            return foreign_process(spec, foreign_sources(spec, specs), s, timeout)
        if kind == "rules":
            todo = [r for r in (fuzz_rules.WINE_RULES if spec.startswith(WINE) else fuzz_rules.RULES)
                    if r not in ("foreign_states", "log_categories")]
            return rules_process(spec, todo, n, memory_cycles or 100, s, timeout)
        return batch_process(spec, kind, n, s, timeout)

    results = {}
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        for (spec, kind, n, s), (res, secs) in zip(tasks, pool.map(run, tasks)):
            row = results.setdefault(label(spec), {**{k: 0 for k in COUNTS}, "memory_per_cycle_B": None,
                                                    "memory_per_state_B": None, "examples": [], "seconds": 0.0,
                                                    "checks": {}, "viol": {}, "categories": [],
                                                    "spec": spec})
            for k in COUNTS:
                if set(kind.split(",")) <= set(KINDS) or k in ("crashes", "hangs"):
                    row[k] += int(res.get(k, 0))
            for k in ("memory_per_cycle_B", "memory_per_state_B"):
                if res.get(k) is not None:
                    row[k] = res[k]
            _merge_rules(row, res)
            row["seconds"] += secs
    for row in results.values():
        if rules:
            log_category_rule(row)
    return results


def batches(kinds, runs, size):
    """(kinds, runs per kind) of the worker processes that run ``runs`` of every kind, <= ``size`` runs each (several
    kinds in one process when they fit)."""
    if runs <= size:
        group = size // runs
        return [(",".join(kinds[k:k + group]), runs) for k in range(0, len(kinds), group)]
    return [(kind, min(size, runs - b)) for kind in kinds for b in range(0, runs, size)]


def foreign_sources(spec, specs) -> str:
    """The other FMUs of the same kind (native or pythonfmu, same backend): other models and FMI versions."""
    def kind(s):
        return (s.startswith(WINE), label(s).split("/")[-2])

    native = {"fmi2", "fmi3"}
    same = [s for s in specs if s != spec and kind(s)[0] == kind(spec)[0]
            and ((kind(s)[1] in native) == (kind(spec)[1] in native))]
    return json.dumps(same)


def log_category_rule(row):
    """log_categories: every category the FMU logged with is declared in its modelDescription.xml (NULL, "",
    needs no declaration); checks: the distinct categories seen."""
    listed = describe(row["spec"][len(WINE):] if row["spec"].startswith(WINE) else row["spec"])["log_categories"]
    undeclared = sorted(set(row["categories"]) - {""} - set(listed))
    row["checks"]["log_categories"] = len(row["categories"])
    row["viol"]["log_categories"] = len(undeclared)
    if undeclared:
        row["examples"].append(f"log_categories: {undeclared} used, modelDescription.xml declares "
                               f"{listed or 'none'}")


def table(results) -> str:
    head = ["FMU", *COUNTS, "memory / instantiate-free cycle [B]", "memory / getFMUstate reuse [B]"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for name, r in results.items():
        mem = [("n/a" if r[k] is None else f"{r[k]:.0f}") for k in ("memory_per_cycle_B", "memory_per_state_B")]
        lines.append("| " + " | ".join([name, *(str(r[k]) for k in COUNTS), *mem]) + " |")
    return "\n".join(lines)


def rules_table(results) -> str:
    """violations / checks per FMU and rule case ("-": the case does not apply)."""
    import fuzz_rules

    head = ["FMU", *fuzz_rules.RULES]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for name, r in results.items():
        cells = [f"{r['viol'].get(k, 0)} / {r['checks'][k]}" if r["checks"].get(k) else "-" for k in fuzz_rules.RULES]
        lines.append("| " + " | ".join([name, *cells]) + " |")
    return "\n".join(lines)


def violations(r) -> dict:
    """Every non-zero count of a result row (the random kinds' counts and the rule cases' violations)."""
    out = {k: r[k] for k in COUNTS if k != "runs" and r[k]}
    out.update({k: v for k, v in r.get("viol", {}).items() if v})
    return out


def digest(examples, per_case=2):
    """The first ``per_case`` examples of every case (the text before the first colon)."""
    count, out = {}, []
    for e in examples:
        case = e.split(":")[0]
        count[case] = count.get(case, 0) + 1
        if count[case] <= per_case:
            out.append(e)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", default=str(ROOT / "build"), help="folder searched for *.fmu (default build/)")
    ap.add_argument("--runs", type=int, default=10000)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--batch", type=int, default=60, help="runs per subprocess")
    ap.add_argument("--memory-cycles", type=int, default=300)
    ap.add_argument("--clock-steps", type=int, default=100000, help="steps of every accumulating-host run")
    ap.add_argument("--no-rules", action="store_true", help="only the random kinds")
    ap.add_argument("--no-wine", action="store_true", help="skip the win64 DLLs under wine")
    ap.add_argument("--timeout", type=int, default=900, help="seconds per worker process")
    ap.add_argument("--out", default=str(ROOT / "docs" / "results" / "fuzz.md"))
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--fmu", help=argparse.SUPPRESS)
    ap.add_argument("--kind", help=argparse.SUPPRESS)
    ap.add_argument("--sources", default="", help=argparse.SUPPRESS)
    ap.add_argument("--skip", type=int, default=0, help=argparse.SUPPRESS)
    ap.add_argument("--cycles", type=int, default=100, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.worker:
        return worker(a)
    import _results
    fmus = discover(Path(a.build))
    if not fmus:
        print(f"no FMUs under {a.build} (build them: python build_fmu.py)", file=sys.stderr)
        return 2
    t = time.perf_counter()
    results = campaign(fmus, a.runs, a.seed, a.jobs, a.batch, a.memory_cycles, a.timeout, not a.no_rules,
                       not a.no_wine, a.clock_steps)
    wall = time.perf_counter() - t
    md = table(results) + ("\n\nRule cases (violations / checks; see the docstring of benchmarks/fuzz_rules.py):\n\n"
                           + rules_table(results) if not a.no_rules else "")
    print(md)
    examples = [f"- {n}: {e}" for n, r in results.items() for e in digest(r["examples"])]
    if a.out:
        out = Path(a.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        cmd = "python benchmarks/fuzz_fmus.py " + " ".join(argv if argv is not None else sys.argv[1:])
        out.write_text(
            f"# FMU fuzz campaign\n\nMade by `{cmd.strip()}` on {datetime.date.today().isoformat()} "
            f"({sum(r['runs'] for r in results.values())} runs, {wall:.0f} s wall, {a.jobs} jobs; every batch "
            f"of <= {a.batch} runs in its own process). Columns: see the docstring of benchmarks/fuzz_fmus.py; "
            f"memory: RSS growth after a warm-up of {a.memory_cycles} cycles; accumulating hosts: {a.clock_steps} "
            f"steps per run; win64/: the Windows DLLs under wine. Machine: {_results.machine()}.\n\n{md}\n\n"
            + ("Examples of findings:\n\n" + "\n".join(examples) + "\n" if examples else "No findings in the counts.\n")
            + "".join(f"\nMemory above the target of {MEMORY_TARGET_B} B per cycle: {n} ({r[k]:.0f} B, {k}).\n"
                      for n, r in results.items() for k in ("memory_per_cycle_B", "memory_per_state_B")
                      if isinstance(r.get(k), (int, float)) and r[k] > MEMORY_TARGET_B))
        (out.with_suffix(".json")).write_text(json.dumps(results, indent=1))
    return 1 if any(violations(r) for r in results.values()) else 0


MEMORY_TARGET_B = 1024  # [B] per instantiate/free cycle and per reused getFMUstate (issue 11, item 14)


if __name__ == "__main__":
    sys.exit(main())
