"""The rule cases of the fuzzer (benchmarks/fuzz_fmus.py): each checks one rule every FMU must keep and counts
its violations (each case is its own column of the report).

    host_clock      hosts that accumulate time (t += dt in float64 and float32; dt = 1 ms, float32(1 ms),
                    0.0009999999863197218 s) over long runs: every step accepted and the FMU's time t0 + n h
                    (the "time" variable where there is one, and outputs bit-identical to a host on the exact grid)
    clock_jumps     real jumps refused: back 2 h and forward h from an accumulated clock, and at startTime 1e12 a
                    point 0.25 s off (while the exact point is accepted there)
    stop_time       with stopTime defined (fmi2SetupExperiment / fmi3EnterInitializationMode): the last grid step
                    of a rounding host lands, a step past stopTime + h/2 is refused
    state_machine   calls the FMI 2.0 / FMI 3.0.2 co-simulation state machine does not allow in a phase (fmi3Terminate
                    in Initialization Mode, fmi3EnterStepMode in Step Mode, ...): Error, and the instance unchanged
    foreign_states  an FMU state of another model or FMI version passed to get(reuse) / free / set / serialize:
                    Error, no crash (every case in a child process: a crash is counted)
    crafted_states  serialized states with a valid checksum and bad contents (fuzz_crafted.CASES): refused, instance
                    unchanged, outputs finite; the re-checksummed genuine state must be accepted
    unfreed_states  C heap growth per instantiate / 5 x getFMUState (never freed) / freeInstance cycle <= the target
    int_ranges      integer outputs within their declared min/max
    multi_set       a refused multi-value set takes none of its values
    log_categories  every category a log call uses is declared in modelDescription.xml (<LogCategories>)

The grid rule these cases follow is declared once in drillstring.model.parameters (above GRID_TOLERANCE).
"""

from __future__ import annotations

import ast
import ctypes
import math
import struct

import fuzz_crafted
import fuzz_fmus as F


def declared(name):
    """A constant of drillstring.model.parameters, read from the file: the fuzzer's processes do not import
    drillstring, since a pythonfmu FMU refuses to load into a process holding a drillstring from other sources."""
    tree = ast.parse((F.ROOT / "fmu_src" / "drillstring" / "model" / "parameters.py").read_text())
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == name for t in node.targets):
            return ast.literal_eval(node.value)
    raise KeyError(name)


POINT_TOLERANCE = declared("POINT_TOLERANCE")   # the grid rule (fraction of h), declared once

# energy_dissipated of hosts on different communication grids: relative agreement (see same_run)
ENERGY_GRID_TOLERANCE = 1e-12
RULES = ("host_clock", "clock_jumps", "stop_time", "state_machine", "foreign_states", "crafted_states",
         "unfreed_states", "int_ranges", "multi_set", "log_categories")
WINE_RULES = ("host_clock", "clock_jumps", "stop_time", "state_machine", "foreign_states", "crafted_states",
              "int_ranges", "multi_set", "log_categories")
STATE_OPS = ("getFMUState(reuse)", "freeFMUState", "setFMUState", "serializeFMUState")


def f32(x) -> float:
    return struct.unpack("<f", struct.pack("<f", x))[0]


OMS_MS = 0.0009999999863197218   # OMSimulator's rounded 1 ms
# (label, host time precision, dt)
CLOCKS = (("float64 t += 1 ms", 64, 1e-3), ("float64 t += float32(1 ms)", 64, f32(1e-3)),
          ("float64 t += 0.9999999863 ms", 64, OMS_MS), ("float32 t += float32(1 ms)", 32, f32(1e-3)),
          ("float32 t += float32(0.9999999863 ms)", 32, f32(OMS_MS)))


class Rules(F.Batch):
    """The rule cases against one FMU; ``size``: steps of a host_clock run, ``cycles``: of unfreed_states."""

    def __init__(self, desc, unzipdir, seed, size=2000, cycles=100):
        super().__init__(desc, unzipdir, seed)
        self.size, self.cycles = size, cycles
        self.checks = {r: 0 for r in RULES}
        self.viol = {r: 0 for r in RULES}
        self.fixed = {v["name"]: _fixed(v) for v in F.by_causality(desc, "input")}

    def check(self, rule, ok, detail=""):
        """Count one check of ``rule``; a violation keeps its detail (the first 6 of each rule)."""
        self.checks[rule] += 1
        if not ok:
            self.viol[rule] += 1
            if self.viol[rule] <= 6:
                self.examples.append(f"{rule}: {detail}"[:400])
        return ok

    def start(self, t0=0.0, stop=None, name="fuzz"):
        """(instance, worst status of the start): in step mode at t0 with the fixed inputs."""
        inst = F.Instance(self.desc, self.dir, name, stop_time=stop)
        inst.set_values(self.fixed)
        s = max(inst.setup(t0), inst.call(inst.s.exitInitializationMode)[0])
        inst.set_values(self.fixed)
        return inst, s

    def last_error(self, inst, k):
        e = inst.errors_since(k)
        return e[-1] if e else "(no message)"

    def refused(self, rule, inst, what, call):
        """``call()`` must be refused with a named message and leave the instance as it was."""
        before = self.snapshot(inst)
        k = len(inst.logs)
        status = call()
        msgs = inst.errors_since(k)
        ok = self.check(rule, status == 3 and msgs and all(F.named(m) for m in msgs),
                        f"{what}: status {status} (3 = Error expected), messages {msgs[:1]}")
        if status >= 3 and before is not None:
            n0 = self.c["non_atomic_rejections"]
            self.atomic(inst, before, what)
            self.check(rule, self.c["non_atomic_rejections"] == n0, f"{what}: the refused call changed the instance")
        elif before is not None:
            inst.free_state(before[0])
        return ok

    # ---- time ---------------------------------------------------------------------------------------------
    def fmu_time(self, inst):
        v = inst.vr.get("time")
        if not v or v["type"] not in F.REAL_TYPES:
            return None
        f = inst.s.getReal if inst.fmi == "2" else inst.s.getFloat64
        s, r = inst.call(f, [v["vr"]])
        return r[0] if s <= 1 else math.nan

    def on_grid(self, inst, ideal, t0, n, what):
        """The FMU's time is t0 + n h: its "time" variable, and its outputs equal those of a host on the grid."""
        m = ideal.steps_done
        if n > m:
            ideal.step((n - m) * self.h, t0 + m * self.h)
            ideal.steps_done = n
        t = self.fmu_time(inst)
        ok = t is None or t == t0 + n * self.h
        same = self.same_run(inst, inst.outputs(), ideal.outputs())
        ok = self.check("host_clock", ok and same,
                        f"{what}: after {n} internal steps time = {t!r} (t0 + n h = {t0 + n * self.h!r}), outputs "
                        f"{'equal' if same else 'differ from'} a host on the grid")
        return ok

    @staticmethod
    def same_run(inst, a, b):
        """The outputs of two hosts on different communication grids: bit for bit, but energy_dissipated within
        ENERGY_GRID_TOLERANCE (the modal form books the damping work per doStep call from the energy identity, so
        its rounding depends on the calls; docs/native_fmus.md, "The stepper's form")."""
        names = [v["name"] for v in F.by_causality(inst.desc, "output") for _ in range(inst.size(v))]
        if len(a) != len(b) or len(a) != len(names):
            return F._same(a, b)
        for name, x, y in zip(names, a, b):
            if name == "energy_dissipated":
                if not abs(x - y) <= ENERGY_GRID_TOLERANCE * max(abs(x), abs(y), 1.0):
                    return False
            elif not F._same(x, y):
                return False
        return True

    def run_host_clock(self):
        for label, bits, dt in CLOCKS:
            self.clock(label, bits, dt)

    def clock(self, label, bits, dt, t0=0.0):
        """One accumulating host (``bits``: its time's precision) over ``size`` steps of ``dt``."""
        inst, _ = self.start(t0)
        ideal, _ = self.start(t0, name="ideal")
        ideal.steps_done = 0
        k = round(dt / self.h)
        rnd = f32 if bits == 32 else float
        t, dt, every = rnd(t0), rnd(dt), max(1, self.size // 8)
        refused_at = None
        for i in range(self.size):
            j = len(inst.logs)
            if inst.call(inst.s.doStep, t, dt)[0] >= 3:
                refused_at = (i + 1, t, self.last_error(inst, j))
                break
            t = inst.t = rnd(t + dt)   # the host's clock (the refusal checks start from it)
            if (i + 1) % every == 0 and not self.on_grid(inst, ideal, t0, (i + 1) * k, f"{label}, step {i + 1}"):
                break
        self.check("host_clock", refused_at is None, f"{label}: step {refused_at and refused_at[0]} refused at "
                   f"t = {refused_at and refused_at[1]!r}: {refused_at and refused_at[2]}")
        if refused_at is None:
            self.on_grid(inst, ideal, t0, self.size * k, f"{label}, end")
        ideal.free()
        inst.free()

    def run_clock_jumps(self):
        """Jumps of 2 and 4 POINT_TOLERANCE h (forward h, back 2 h) refused; a point 0.9 POINT_TOLERANCE h off the
        FMU's time accepted; at startTime 1e12 the exact point accepted and one 0.25 s off refused."""
        inst, t, dt = self._drifted()
        tol = POINT_TOLERANCE * self.h
        self.refused("clock_jumps", inst, f"jump back {4 * tol!r} s: doStep({t - 4 * tol!r}, {dt!r})",
                     lambda: inst.call(inst.s.doStep, t - 4 * tol, dt)[0])
        self.refused("clock_jumps", inst, f"jump forward {2 * tol!r} s: doStep({t + 2 * tol!r}, {dt!r})",
                     lambda: inst.call(inst.s.doStep, t + 2 * tol, dt)[0])
        inst.free()
        inst, _ = self.start(0.0)
        k = len(inst.logs)
        near = 2 * self.h + 0.9 * tol
        ok = inst.step(2 * self.h, 0.0) <= 1 and inst.call(inst.s.doStep, near, 2 * self.h)[0] <= 1
        self.check("clock_jumps", ok,
                   f"doStep({near!r}, {2 * self.h!r}) (0.9 x {POINT_TOLERANCE} h after the FMU time "
                   f"{2 * self.h!r}) refused: {self.last_error(inst, k)}")
        inst.free()
        t0 = 1e12
        inst, s = self.start(t0)
        ok = self.check("clock_jumps", s <= 1 and inst.call(inst.s.doStep, t0, 2 * self.h)[0] <= 1,
                        f"startTime 1e12: start and the exact step refused: {self.last_error(inst, 0)}")
        if ok:
            now = inst.t = t0 + 2 * self.h
            for off in (0.25, -0.25):
                self.refused("clock_jumps", inst, f"startTime 1e12: doStep({now + off!r}, {2 * self.h!r}) "
                             f"({off} s off)", lambda off=off: inst.call(inst.s.doStep, now + off, 2 * self.h)[0])
        inst.free()

    def _drifted(self, steps=1000):
        """An instance driven by an accumulating host (OMSimulator's 1 ms): (instance, host time, dt)."""
        inst, _ = self.start(0.0)
        t = 0.0
        for _ in range(steps):
            if inst.call(inst.s.doStep, t, OMS_MS)[0] >= 3:
                break
            t = inst.t = t + OMS_MS
        return inst, t, OMS_MS

    # ---- stop time ------------------------------------------------------------------------------------------
    def run_stop_time(self):
        """Every clock of CLOCKS lands on stopTime; one more step of h (beyond stopTime + POINT_TOLERANCE h) and
        a step ending 2 h past stopTime are refused."""
        stop, h = 0.1, self.h
        for label, bits, dt in CLOCKS:
            rnd = f32 if bits == 32 else float
            inst, s = self.start(0.0, stop=stop)
            t, dt = rnd(0.0), rnd(dt)
            landed = s <= 1
            for i in range(round(stop / dt)):
                j = len(inst.logs)
                if inst.call(inst.s.doStep, t, dt)[0] >= 3:
                    landed = False
                    break
                t = inst.t = rnd(t + dt)
            self.check("stop_time", landed, f"stopTime {stop}: {label}: step {i + 1} to the stop time refused: "
                       f"{self.last_error(inst, j) if not landed else ''}")
            if landed:
                self.refused("stop_time", inst, f"stopTime {stop}: {label}: doStep({t!r}, {h!r}) past the stop time",
                             lambda: inst.call(inst.s.doStep, t, h)[0])
            inst.free()
        inst, s = self.start(0.0, stop=stop)
        if inst.step(stop - 2 * h, 0.0) <= 1:
            self.refused("stop_time", inst, f"stopTime {stop}: doStep({stop - 2 * h!r}, {4 * h!r}) ends 2 h past it",
                         lambda: inst.call(inst.s.doStep, stop - 2 * h, 4 * h)[0])
        inst.free()

    # ---- state machine --------------------------------------------------------------------------------------
    PHASES = ("instantiated", "initialization mode", "step mode", "terminated")

    def reach(self, phase):
        inst = F.Instance(self.desc, self.dir)
        p = self.PHASES.index(phase)
        if p >= 1:
            inst.setup(0.0)
            inst.set_values(self.fixed)
        if p >= 2:
            inst.call(inst.s.exitInitializationMode)
            inst.step(2 * self.h, 0.0)
        if p >= 3:
            inst.call(inst.s.terminate)
        return inst

    def go_on(self, inst, phase):
        """The rest of a normal life cycle from ``phase``: statuses and outputs."""
        p, out = self.PHASES.index(phase), []
        if p == 0:
            out.append(inst.setup(0.0))
            inst.set_values(self.fixed)
        if p <= 1:
            out.append(inst.call(inst.s.exitInitializationMode)[0])
            out.append(inst.step(2 * self.h, 0.0))
        if p <= 2:
            out.append(inst.step(2 * self.h, 2 * self.h))
        return out + [inst.outputs()]

    def illegal_calls(self, inst):
        """{call: (function, allowed phases)} of the FMI 2.0 / FMI 3.0.2 co-simulation state machine (an FMU without
        event mode or asynchronous steps; Configuration Mode only from Instantiated, where the FMU has structural
        parameters, all of them fixed)."""
        s, h = inst.s, 2 * self.h
        u = F.by_causality(self.desc, "input")
        p = [v for v in self.desc["variables"] if v["causality"] == "parameter" and v["type"] in F.REAL_TYPES
             and v["start"] is not None and not v["dims"]]
        sp = [v for v in self.desc["variables"] if v["causality"] == "structuralParameter" and v["start"] is not None]
        set_input = (lambda: inst.set_values({u[0]["name"]: self.fixed[u[0]["name"]]})) if u else None
        set_parameter = (lambda: inst.set_values({p[0]["name"]: float(p[0]["start"])})) if p else None
        common = {
            "doStep": (lambda: inst.call(s.doStep, inst.t, h)[0], {"step mode"}),
            "terminate": (lambda: inst.call(s.terminate)[0], {"step mode"}),
            "exitInitializationMode": (lambda: inst.call(s.exitInitializationMode)[0], {"initialization mode"}),
            "set input": (set_input, {"instantiated", "initialization mode", "step mode"}),
            "set fixed parameter": (set_parameter, {"instantiated", "initialization mode"}),
        }
        if inst.fmi == "2":
            return {**common,
                    "setupExperiment": (lambda: inst.call(s.setupExperiment, None, 0.0)[0], {"instantiated"}),
                    "enterInitializationMode": (lambda: inst.call(s.enterInitializationMode)[0], {"instantiated"})}
        return {**common,
                "enterInitializationMode": (lambda: inst.call(s.enterInitializationMode, None, 0.0)[0],
                                            {"instantiated"}),
                "enterStepMode": (lambda: inst.call(s.enterStepMode)[0], set()),
                "enterEventMode": (lambda: inst.call(s.enterEventMode)[0], set()),
                "enterConfigurationMode": (lambda: inst.call(s.enterConfigurationMode)[0],
                                           {"instantiated"} if sp else set()),
                "set structural parameter": ((lambda: inst.set_values({sp[0]["name"]: float(sp[0]["start"])}))
                                             if sp else None, set()),
                "exitConfigurationMode": (lambda: inst.call(s.exitConfigurationMode)[0], set())}

    def run_state_machine(self):
        for phase in self.PHASES:
            ref = self.reach(phase)
            expected = self.go_on(ref, phase)
            names = list(self.illegal_calls(ref))
            ref.free()
            for name in names:
                inst = self.reach(phase)
                f, allowed = self.illegal_calls(inst)[name]
                if f is None or phase in allowed:
                    inst.free()
                    continue
                k = len(inst.logs)
                status = f()
                msgs = inst.errors_since(k)
                self.check("state_machine", status == 3 and msgs and all(F.named(m) for m in msgs),
                           f"FMI {inst.fmi}: {name} in {phase}: status {status} (3 = Error expected) {msgs[:1]}")
                got = self.go_on(inst, phase)
                self.check("state_machine", F._same(got, expected),
                           f"FMI {inst.fmi}: {name} in {phase} changed the instance: then {got[:-1]} "
                           f"(without it {expected[:-1]})")
                inst.free()

    # ---- FMU states of other FMUs (one case per call; the parent runs them in child processes) ------------------
    def foreign_case(self, source_desc, source_dir, op):
        """Pass a state of ``source`` (another model or FMI version) to this FMU's ``op``."""
        inst, _ = self.start(0.0)
        inst.step(2 * self.h, 0.0)
        other = F.Instance(source_desc, source_dir, "source")
        other.setup(0.0)
        other.call(other.s.exitInitializationMode)
        s, st = other.get_state()
        what = f"{op} with a state of {source_desc['label']}"
        calls = {"getFMUState(reuse)": lambda: inst.get_state_into(st)[0],
                 "freeFMUState": lambda: inst.free_state(_copy(st)),
                 "setFMUState": lambda: inst.set_state(st),
                 "serializeFMUState": lambda: inst.serialize(st)[0]}
        if self.refused("foreign_states", inst, what, calls[op]) or op in ("setFMUState", "serializeFMUState"):
            other.free_state(st)   # (a state this FMU wrongly took over is left alone: no double free)
        other.free()
        inst.free()

    # ---- crafted serialized states ------------------------------------------------------------------------------
    def run_crafted_states(self):
        if not self.desc["serialize"]:
            return
        for case in fuzz_crafted.CASES:
            if fuzz_crafted.applicable(case, self.desc):
                self.crafted(case)

    def crafted(self, case):
        inst, _ = self.start(0.0)
        inst.step(20 * self.h, 0.0)
        s, st = inst.get_state()
        s, blob = inst.serialize(st)
        inst.free_state(st)
        try:
            bad = fuzz_crafted.craft(blob, case, self.desc)
        except (ValueError, KeyError, IndexError) as e:
            self.check("crafted_states", False, f"{case}: cannot craft ({e}): update benchmarks/fuzz_crafted.py")
            return inst.free()

        def load():
            s, st2 = inst.deserialize(bad)
            if s <= 1:
                s = inst.set_state(st2)
                inst.free_state(st2)
            return s

        if case.startswith("control"):
            k = len(inst.logs)
            self.check("crafted_states", load() <= 1, f"{case}: refused ({self.last_error(inst, k)}): the fuzzer's "
                       "idea of the format is wrong, the other cases prove nothing")
        elif not self.refused("crafted_states", inst, f"crafted state: {case}", load):
            inst.step(2 * self.h, inst.t)
            out = inst.outputs()
            self.check("crafted_states", all(math.isfinite(x) for x in out), f"{case}: accepted, outputs {out[:6]}")
        inst.free()

    # ---- memory of states never freed ---------------------------------------------------------------------------
    def run_unfreed_states(self):
        if not self.desc["states"]:
            return
        per = unfreed_growth(self.desc, self.dir, self.h, self.cycles)
        self.check("unfreed_states", per <= F.MEMORY_TARGET_B,
                   f"{per:.0f} B per instantiate / 5 x getFMUState / freeInstance cycle (target "
                   f"{F.MEMORY_TARGET_B} B)")

    # ---- integer outputs, multi-value sets ---------------------------------------------------------------------------
    def run_int_ranges(self):
        ints = [v for v in F.by_causality(self.desc, "output", F.INT_TYPES)
                if v["min"] is not None or v["max"] is not None]
        if not ints:
            return
        inst, _ = self.start(0.0)
        f = inst.s.getInteger if inst.fmi == "2" else inst.s.getInt32
        for _ in range(60):
            inst.set_values(self.inputs())
            inst.step(self.steps_of())
            s, vals = inst.call(f, [v["vr"] for v in ints])
            for v, x in zip(ints, vals if s <= 1 else []):
                lo = -math.inf if v["min"] is None else v["min"]
                hi = math.inf if v["max"] is None else v["max"]
                self.check("int_ranges", lo <= x <= hi, f"{v['name']} = {x} outside [{v['min']}, {v['max']}]")
        inst.free()

    def run_multi_set(self):
        ins = F.by_causality(self.desc, "input")
        pars = [v for v in self.desc["variables"] if v["causality"] == "parameter" and v["type"] in F.REAL_TYPES
                and v["name"] != "h"]
        for group, phase in ((ins, "step mode"), (pars, "initialization mode")):
            if len(group) < 2:
                continue
            a, b = group[0], group[1]   # (FMI 3.0 arrays: every element; the nan in the first or the last)
            for bad_first in (False, True):
                inst = F.Instance(self.desc, self.dir)
                inst.setup(0.0)
                if phase == "step mode":
                    inst.call(inst.s.exitInitializationMode)
                setf = inst.s.setReal if inst.fmi == "2" else inst.s.setFloat64
                s0, old = inst.get_reals([a, b])
                if not self.check("multi_set", s0 <= 1, f"get {a['name']}, {b['name']} in {phase}: status {s0}"):
                    inst.free()
                    continue
                n = inst.size(a)
                values = [_inside(a, x) for x in old[:n]] + [_inside(b, x) for x in old[n:]]
                values[0 if bad_first else -1] = math.nan
                status = inst.call(setf, [a["vr"], b["vr"]], values)[0]
                now = inst.get_reals([a, b])[1]
                self.check("multi_set", status >= 3 and list(now) == list(old),
                           f"set{'Real' if inst.fmi == '2' else 'Float64'}([{a['name']}, {b['name']}], {values}) in "
                           f"{phase}: status {status}, values then {list(now)} (before {list(old)})")
                inst.free()


def _fixed(v):
    """A moderate constant input: 5 % of the upper bound (5 rad/s, 50 kN on the bit, 0.5 MN.m load)."""
    lo, hi = _span(v)
    return 0.05 * hi if lo <= 0.05 * hi <= hi else lo


def _span(v):
    lo = v["min"] if v["min"] is not None and math.isfinite(v["min"]) else -1e3
    hi = v["max"] if v["max"] is not None and math.isfinite(v["max"]) else 1e3
    return lo, hi


def _inside(v, old):
    """A valid value other than ``old``."""
    lo, hi = _span(v)
    x = lo + 0.61 * (hi - lo)
    return x if x != old else lo + 0.29 * (hi - lo)


def _copy(st):
    """A second handle to the same state (freeFMUState sets the handle it gets to NULL)."""
    return ctypes.c_void_p(st.value) if isinstance(st, ctypes.c_void_p) else st


class _MallInfo2(ctypes.Structure):
    _fields_ = [(n, ctypes.c_size_t) for n in ("arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks", "fsmblks",
                                               "uordblks", "fordblks", "keepcost")]


def heap_bytes() -> float:
    """Bytes the C heap has handed out (glibc mallinfo2: exact, unlike RSS, which leaked blocks can hide in memory
    freed before); the RSS where mallinfo2 is missing."""
    try:
        f = ctypes.CDLL(None).mallinfo2
    except (AttributeError, OSError):
        return F.rss_kb() * 1024
    f.restype = _MallInfo2
    m = f()
    return float(m.uordblks + m.hblkhd)


def unfreed_growth(desc, unzipdir, h, cycles) -> float:
    """Heap growth [B] per instantiate / 5 x getFMUState (never freed) / freeInstance cycle, after a warm-up."""
    host = F.Instance(desc, unzipdir)
    host.free(unload=False)

    def cycle():
        host.reinstantiate()
        host.setup(0.0)
        host.call(host.s.exitInitializationMode)
        host.step(2 * h, 0.0)
        for _ in range(5):
            host.get_state()
        host.free(unload=False)

    for _ in range(cycles):
        cycle()
    b0 = heap_bytes()
    for _ in range(cycles):
        cycle()
    return (heap_bytes() - b0) / cycles
