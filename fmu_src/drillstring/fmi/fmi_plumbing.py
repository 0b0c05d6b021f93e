"""FMI plumbing shared by the three slaves (DrillString, DrillStringLumped, TopDrive): the slave base.

No physics lives here: :class:`CoreSlave` declares FMI variables with units and ranges, keeps parameter
and input values, hands them to the physics core (package ``drillstring``) when the importer leaves
initialisation mode, turns communication steps into core steps, reports every bad call or value through
the FMI logger (status fmi2Error, naming the variable and the value), and saves/restores the core's
complete hidden state.  Its parts live in small modules beside this one:

    plumbing_core    the embedded physics core (imported first)
    plumbing_vars    variables with unit/min/max, their declaration (Declarations), value formatting, ranges
    plumbing_access  the guarded FMI entry points' wrapper and the getters/setters (Access)
    plumbing_grid    the communication grid: step tolerance, snapping, maximum internal steps
    plumbing_lane    the fast lane shared with the FMU's loader (explicit C handshake)
    plumbing_state   FMU state content checks and the serialized form
    plumbing_groups  parameter/output groups of the two drill-string FMUs

The slave scripts subclass :class:`CoreSlave` (imported there under the name ``Fmi2Slave``, because
pythonfmu's binary finds the slave class with the pattern ``class X(Fmi2Slave):``).  Inside a built FMU
these files are stored as ``resources/dsfmu_<module>_<tag>.py`` (``<tag>``: a digest of the build), so
FMUs of different builds never share module names in one interpreter.  The slave script is
``resources/<Model>_<tag>.py``; pythonfmu loads the stub ``resources/<Model>_fmu_<tag>.py`` that imports it
(see :func:`entry_module`: pythonfmu 0.7 re-runs its entry file at every instantiate).

Every method pythonfmu calls is wrapped by :func:`guarded`: an exception never reaches pythonfmu (which
would return fmi2Fatal and drop the Python instance); it is logged as an fmi2Error instead.
"""

from __future__ import annotations

import functools
import math
import re
import sys
import time

from plumbing_core import (BUILD_OPTIONS, CORE_MANIFEST, _same_core, core_digest, core_files,  # noqa: F401
                           load_core, read_build_options)

load_core()

import numpy as np  # noqa: E402
from drillstring.errors import ParameterError  # noqa: E402
from pythonfmu import Fmi2Slave as _PythonFmuSlave  # noqa: E402
from pythonfmu.enums import Fmi2Causality, Fmi2Initial, Fmi2Status, Fmi2Variability  # noqa: E402, F401

from plumbing_access import Access, _false, _izeros, _nothing, _zeros, guarded  # noqa: E402, F401
from plumbing_grid import (MAX_STEPS, internal_steps, point_error, point_tolerance,  # noqa: E402, F401
                           start_time_error, stop_error, stop_time_error)
from plumbing_groups import (bit_friction, check_sensors, declare_gains, declare_inputs,  # noqa: E402, F401
                             declare_parameters, declare_string_outputs, declare_topdrive_outputs, fe_string,
                             sensor_depths, string_geometry, string_well, survey_error, survey_text_error,
                             topdrive_params)
from plumbing_lane import IO_INTEGER_OUTPUT, IO_REAL_INPUT, IO_REAL_OUTPUT, Inputs, Lane, loader_stop_time  # noqa: E402
from plumbing_state import (INIT, INSTANTIATED, STEP, TERMINATED, from_bytes, has_model,  # noqa: E402
                            state_error, to_bytes)
from plumbing_vars import (BooleanVar, Declarations, IntegerVar,  # noqa: E402, F401
                            RealVar, num, range_error)

_STEP_CACHE = 64  # step sizes remembered (noisy hosts pass many distinct ones)


class CoreSlave(Declarations, Access, _PythonFmuSlave):
    """Base of the three slaves.

    Subclasses declare their variables in ``__init__`` with :meth:`parameter`, :meth:`input`,
    :meth:`output` and :meth:`constant`, and implement

    * ``make_stepper(p)``: build the core's Stepper from the parameter dict ``p`` (raises
      ``ParameterError`` for bad values; called at exitInitializationMode and when a saved state
      with other parameters is restored);
    * ``advance(stepper, n, u)``: advance the stepper n internal steps with the inputs ``u``
      (an :class:`Inputs`, indexed by input name).
    """

    author = "drillstring project"
    license = "MIT"
    # core field name -> FMU variable name, where they differ (see variable_for)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        _forget_duplicate_path(self.resources)
        self.options = read_build_options(self.resources)
        self.p = {}           # parameter values by name
        self.u = Inputs()     # input values by name
        self._kind = {}       # parameter name -> float/int/bool
        self._defaults = {}   # parameter name -> declared start value
        self._types = {}      # value reference -> python type (float/int/bool)
        self._getter = {}     # value reference -> callable
        self._ranges = {}     # parameter name -> (min, max, unit)
        self._input_ranges = []  # (name, min, max, unit) per input
        self.stepper = None
        self.phase = INSTANTIATED  # of the FMI 2.0 co-simulation state machine (plumbing_state.PHASES)
        self.t0 = 0.0         # start time (fmi2SetupExperiment)
        self.t_stop = math.inf  # stop time (fmi2SetupExperiment; inf: none defined)
        self._constants = {}  # constant name -> value (structural, per build: a state must carry the same)
        self._steps_per = {}  # communication step size -> number of internal steps
        self._bind = {}       # output value reference -> how to read it from the stepper (see output)
        self._zero = {}       # output value reference -> getter used while there is no stepper
        self._nodes = None    # node speed vector of the current step (read once per step)
        self._reals = set()   # value references of Real variables
        self._inputs = {}     # input value reference -> name
        self._lane = None     # plumbing_lane.Lane once initialised
        self._t_next = math.nan  # FMU time t0 + n h at which the next step starts (fast path of do_step)
        self._host_next = 0.0    # the host's expected next point: its last accepted point + step (plumbing_grid)
        self._t_tol = 0.0        # accepted distance of the communication point from either
        self._end_max = math.inf  # latest accepted end of a step (stop time + tolerance)
        self._saved = None    # pre-step state (a step that yields a non-finite state is undone)

    def _bind_outputs(self):
        st = self.stepper
        eager, nodes = [], []
        for vr, read in self._bind.items():
            if st is None:
                g = self._zero[vr]
            elif isinstance(read, str):
                prop = getattr(type(st), read, None)
                g = functools.partial(prop.fget, st) if isinstance(prop, property) else \
                    functools.partial(getattr, st, read)
            elif isinstance(read, tuple) and read[0] == "node":
                g = functools.partial(self._node, read[1])
            else:
                g = functools.partial(read, st)
            self._getter[vr] = g
            self.vars[vr].getter = g
            if isinstance(read, str):
                eager.append((vr, g))
            elif isinstance(read, tuple):
                nodes.append(vr)
        self._nodes = None
        self._eager = eager
        self._node_vrs = nodes
        if self._lane is not None:
            self._lane.eager = eager
        self._publish()

    def _node_values(self):
        v = self._nodes
        if v is None:
            v = self._nodes = self.stepper.node_speeds
        return v

    def _node(self, i):
        return self._node_values()[i]

    # ---- the loader's fast lane (see plumbing_lane) ---------------------------------------------

    def _attach_lane(self):
        if self._lane is not None:
            return
        lane = self._lane = Lane(len(self.vars))
        for vr in self._inputs:
            lane.wanted[vr] = IO_REAL_INPUT
        self.u.attach(lane.io)
        self._bind_outputs()
        for vr, _ in self._eager:
            lane.wanted[vr] = IO_INTEGER_OUTPUT if self._types[vr] is int else IO_REAL_OUTPUT
        nodes = self._node_vrs
        if nodes and nodes == list(range(nodes[0], nodes[0] + len(nodes))):
            lane.node_slice = slice(nodes[0], nodes[0] + len(nodes))
            for vr in nodes:
                lane.wanted[vr] = IO_REAL_OUTPUT
        self._fast_step = self.do_step
        lane.offer(self.resources, self.modelName, self._fast_step)
        self._publish()

    def _serve_lane(self):
        """The loader serves sets of inputs until fmi2Terminate only (the FMI 2.0 state machine): afterwards they
        reach the slave, which refuses them."""
        if self._lane is not None:
            self._lane.serve(inputs=self.phase != TERMINATED)

    def _release(self):
        """Called by the FMU's loader at fmi2FreeInstance and fmi2Reset, just before pythonfmu drops this
        instance (nothing calls it afterwards): its attributes hold closures and bound methods that refer
        back to it; dropping them lets the instance and its model be freed at once rather than by a later
        full cyclic garbage collection."""
        self.__dict__.clear()

    def _publish(self):
        if self._lane is not None:
            self._lane.publish(self.stepper, self.time)

    @property
    def time(self) -> float:
        """The FMU's time: t0 + n h (the start time before the model exists)."""
        st = self.stepper
        return self.t0 if st is None else st.time

    # ---- logging ------------------------------------------------------------------------------

    def error(self, message: str) -> None:
        """Report a refused call: logged with status fmi2Error (the FMU's loader then returns fmi2Error)."""
        self.log(message, Fmi2Status.error, "logStatusError")

    def refused_in_phase(self, function: str, *allowed: str) -> bool:
        """Is ``function`` not allowed in the current phase (then logged as an error, as the native FMUs'
        dsi_check_phase words it)?"""
        if self.phase in allowed:
            return False
        where = f"in {self.phase}" if self.phase in (INIT, STEP) else self.phase
        self.error(f"{function}: not allowed when the FMU is {where} (FMI 2.0 co-simulation state machine)")
        return True

    # ---- parameters -> model ------------------------------------------------------------------

    def variable_for(self, field: str) -> str:
        """The FMU variable a core ParameterError field refers to (e.g. sections[0] ... .density ->
        section[1].density in DrillString, pipe_density in DrillStringLumped)."""
        from drillstring.model.parameters import fmu_parameters, slot_name

        model = type(self).__name__
        m = re.match(r"sections\[(\d+)\][^.]*\.(\w+)$", field)
        if m and model != "DrillStringLumped":   # DrillString's section slots (also DrillingSystem's)
            return slot_name(int(m.group(1)) + 1, m.group(2))
        if m and int(m.group(1)) < 2:
            return f"{('pipe', 'collar')[int(m.group(1))]}_{m.group(2)}"
        for p in fmu_parameters(model):
            if p.field == field and p.group not in ("pipe", "collar") and not p.group.startswith("section["):
                return p.fmu
        return field

    def describe(self, e: ParameterError) -> str:
        if e.field.startswith("survey"):   # the survey text's stations (DrillString's well.survey)
            return survey_text_error(e)
        return f"{self.variable_for(e.field)} = {num(e.value)}: {e.reason}"

    def _model_for(self, p, t0):
        """(stepper, None) for the parameter values p, or (None, [reasons]); changes nothing."""
        bad = [r for r in (range_error(name, p[name], lo, hi, unit)
                           for name, (lo, hi, unit) in self._ranges.items()) if r]
        if bad:
            return None, bad
        e = start_time_error(t0, p["h"])
        if e:
            return None, [e]
        try:
            st = self.make_stepper(dict(p))
        except ParameterError as e:   # a derived quantity (an assembled matrix): the parameters changed say which
            known = self.variable_for(e.field) in p
            return None, [self.describe(e) + ("" if known else f"; changed from the defaults: {self._changed(p)}")]
        except (ArithmeticError, ValueError) as e:  # a combination the ranges let through
            return None, [f"the parameters give no usable model ({type(e).__name__}: {e}); changed from the "
                          f"defaults: {self._changed(p)}"]
        if not _finite_model(st):
            return None, [f"the parameters give a non-finite model; changed from the defaults: {self._changed(p)}"]
        st.t0 = t0
        return st, None

    def _changed(self, p):
        d = self._defaults
        return ", ".join(f"{k} = {num(v)}" for k, v in p.items() if d.get(k) != v) or "none"

    def _new_model(self):
        """After the stepper was replaced (built or restored): forget what belonged to the previous one."""
        st = self.stepper
        self._steps_per.clear()
        self._t_next = math.nan  # the next step takes the slow path
        self._t_tol = 0.0 if st is None else point_tolerance(st.h)
        self._end_max = math.inf if st is None else self.t_stop + self._t_tol
        self._saved = None
        self._bind_outputs()

    # ---- life cycle ---------------------------------------------------------------------------

    # The calls of the FMI 2.0 co-simulation state machine (FMI 2.0.4, section 4.2.4), in the phases the native
    # FMUs allow them (fmu_src/drillstring/fmi/native/ds_cosim.c); pythonfmu 0.7 forwards each of them to the
    # slave.  A refused call changes nothing.

    @guarded(_nothing)
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        """pythonfmu 0.7 passes the start time only: the stop time then comes from our loader."""
        if self.refused_in_phase("fmi2SetupExperiment", INSTANTIATED):
            return
        if stop_time is None:
            stop_time = loader_stop_time(self.resources, self.modelName)
        e = start_time_error(start_time) or (stop_time is not None and stop_time_error(start_time, stop_time))
        if e:
            self.error(f"fmi2SetupExperiment: {e}")
            return
        self.t0 = self._host_next = float(start_time)
        self.t_stop = math.inf if stop_time is None else float(stop_time)

    @guarded(_nothing)
    def enter_initialization_mode(self):
        if not self.refused_in_phase("fmi2EnterInitializationMode", INSTANTIATED):
            self.phase = INIT

    @guarded(_nothing)
    def exit_initialization_mode(self):
        """Build the model; with bad parameters the instance stays in Initialization Mode (as the native FMUs:
        set valid values and call it again)."""
        if self.refused_in_phase("fmi2ExitInitializationMode", INIT):
            return
        st, reasons = self._model_for(self.p, self.t0)
        if st is None:
            for r in reasons:
                self.error(f"bad parameter: {r} (still in Initialization Mode: set a valid value and call "
                           "fmi2ExitInitializationMode again)")
            return
        self.phase = STEP
        self.stepper = st
        self._host_next = self.t0
        self._new_model()
        self._attach_lane()
        self._serve_lane()

    @guarded(_nothing)
    def terminate(self):
        if self.refused_in_phase("fmi2Terminate", STEP):
            return
        self.phase = TERMINATED
        self._steps_per.clear()  # every later step takes the slow path, which refuses it
        self._t_next = math.nan
        self._serve_lane()

    @guarded(_false)
    def do_step(self, current_time, step_size):
        # fast path: a step size seen before, starting where the previous step ended
        st = self.stepper
        n = self._steps_per.get(step_size)
        tol = self._t_tol
        if n is None or st is None or not (abs(current_time - self._host_next) < tol or
                                           abs(current_time - self._t_next) < tol) \
                or current_time + step_size > self._end_max:  # nan: slow path
            n = self._check_step(current_time, step_size)
            if n is None:
                return False
            st = self.stepper
        if n == 0:  # a rounding remnant of the host's clock: nothing to step
            self._host_next = current_time + step_size
            return True
        u = self.u
        for name, lo, hi, unit in self._input_ranges:
            v = u[name]
            if not lo <= v <= hi:
                self.error(f"{range_error(name, v, lo, hi, unit)}: step refused (set a value in range)")
                return False
        saved = self._saved = st.get_state() if self._saved is None else \
            np.concatenate((st.u, st.v, st.sc), out=self._saved)
        try:
            self.advance(st, n, u)
        except ParameterError as e:
            st.set_state(saved)
            self.error(f"bad input: {self.describe(e)}")
            return False
        self._nodes = None
        if not (math.isfinite(st.sc.sum()) and math.isfinite(st.v.sum())):
            st.set_state(saved)
            self.error(f"the step from t = {num(current_time)} s produced a non-finite state and was undone "
                       f"(inputs {self._inputs_text()}; parameters changed from the defaults: {self._changed(self.p)})")
            return False
        self._t_next = st.time
        self._host_next = current_time + step_size
        self._publish()
        return True

    def _inputs_text(self):
        return ", ".join(f"{k} = {num(v)}" for k, v in self.u.as_dict().items())

    def _check_step(self, current_time, step_size):
        """The slow path of do_step: the reasons a step cannot be taken, or its number of internal steps."""
        st = self.stepper
        if self.phase == TERMINATED:
            self.error("fmi2DoStep after fmi2Terminate: the instance only answers gets now (use fmi2Reset to "
                       "start over)")
            return None
        if self.refused_in_phase("fmi2DoStep", STEP):
            return None
        n, e = internal_steps(step_size, st.h)
        e = point_error(current_time, st.time, self._host_next, st.h) or e or \
            stop_error(current_time, step_size, self.t_stop, st.h)
        if e:
            self.error(f"fmi2DoStep: {e}")
            return None
        if len(self._steps_per) >= _STEP_CACHE:
            self._steps_per.clear()
        self._steps_per[step_size] = n
        self._t_next = st.time
        return n

    # ---- FMU state (see plumbing_state) ---------------------------------------------------------

    @guarded(_nothing)
    def _get_fmu_state(self):
        st = self.stepper
        return {
            "model": self.modelName,
            "p": dict(self.p),
            "u": {k: float(v) for k, v in self.u.as_dict().items()},
            "phase": self.phase,
            "t0": self.t0,
            "t_stop": None if self.t_stop == math.inf else self.t_stop,
            "host_next": self._host_next,
            "constants": dict(self._constants),
            "core": None if st is None else st.get_state().copy(),
        }

    @guarded(_nothing)
    def _set_fmu_state(self, state):
        """Apply a state only when all of it is valid: a refused state leaves the instance as it was."""
        reason, st = self._state_model(state)
        if reason is not None:
            self.error(f"FMU state rejected (the instance is unchanged): {reason}")
            return
        self.p = {k: self._kind[k](v) for k, v in state["p"].items()}
        for name, value in state["u"].items():
            self.u[name] = float(value)
        self.phase, self.t0 = state["phase"], float(state["t0"])
        self.t_stop = math.inf if state["t_stop"] is None else float(state["t_stop"])
        self._host_next = float(state["host_next"])
        self.stepper = st
        self._new_model()
        if st is not None:
            self._attach_lane()
        self._serve_lane()

    def _state_model(self, state):
        """(why the state is refused or None, its stepper or None): the state is checked as setup_experiment,
        exit_initialization_mode and the core would check it."""
        reason = state_error(state, self.modelName, self._kind, list(self.u.names()), self._constants) or \
            start_time_error(state["t0"])
        if reason is not None or not has_model(state["phase"]):
            return reason, None
        st, reasons = self._model_for(state["p"], float(state["t0"]))
        if st is None:
            return "; ".join(reasons), None
        try:
            st.set_state(state["core"])
        except ParameterError as e:
            return f"core state: {e.field} = {num(e.value)}: {e.reason}", None
        return _core_state_error(st), st

    @staticmethod
    def _fmu_state_to_bytes(state):
        try:
            return to_bytes(state)
        except Exception:  # noqa: BLE001 (the loader hands only live states of this instance)
            return b""

    @staticmethod
    def _fmu_state_from_bytes(data):
        return from_bytes(data)

    # ---- build-time helper --------------------------------------------------------------------

    @classmethod
    def warm_up(cls, resources, seconds=0.05, step=None):
        """Run the slave briefly (used by build_fmu.py to check the embedded core loads and steps)."""
        s = cls(instance_name="warmup", resources=str(resources))
        s.enter_initialization_mode()
        s.exit_initialization_mode()
        if s.stepper is None:
            raise RuntimeError(f"warm-up of {cls.__name__} failed: {s.log_queue[-1].msg}")
        t0 = time.perf_counter()
        dt = step or s.stepper.h * 10
        t = 0.0
        for _ in range(max(1, int(round(seconds / dt)))):
            if not s.do_step(t, dt):
                raise RuntimeError(f"warm-up of {cls.__name__} failed: {s.log_queue[-1].msg}")
            t += dt
        return time.perf_counter() - t0


def _finite_model(st) -> bool:
    """Are the stepper's assembled matrices and factors finite (and the factor positive)?"""
    arrays = [st._sl, st._sdinv, st._g_top, st._f_top, st._td, st._fr, st.system.m_diag, st.system.c_diag,
              st.system.k_el]
    return all(np.all(np.isfinite(a)) for a in arrays) and bool(np.all(st._sdinv > 0)) and \
        math.isfinite(st._sigma_max)


def _core_state_error(st):
    """Why a finite core state vector is still not a state (None: it is)."""
    from drillstring import core as K

    sc = st.sc
    n = sc[K.I_N]
    if not (n >= 0 and n == math.floor(n) and n < 2.0 ** 52):
        return f"core step count = {num(n)}: must be a whole number >= 0"
    if sc[K.I_MODE] not in (-1.0, 0.0, 1.0):
        return f"core bit mode = {num(sc[K.I_MODE])}: must be -1, 0 or 1"
    if not math.isfinite(st.time):
        return f"core time = {num(st.time)} s: must be finite"
    return None


def _forget_duplicate_path(resources):
    """pythonfmu inserts the resources folder into sys.path at every instantiation: keep one entry."""
    if not resources:
        return
    first = True
    keep = []
    for p in sys.path:
        if p == resources:
            if not first:
                continue
            first = False
        keep.append(p)
    if len(keep) != len(sys.path):
        sys.path[:] = keep


# ---- the FMU's entry module (written by the build, see build.entry_source) ----------------------------
#
# pythonfmu 0.7's binary (findClass, at every fmi2Instantiate) imports the entry module, then compiles its
# file and runs it again with the module's dict as globals and a fresh dict as locals; it takes every
# class bound in those locals, keeps a list copy of its __mro__ and the repr of each entry (never
# released), picks the name of the one with Fmi2Slave deepest in its MRO, and returns
# getattr(module, that name).  Afterwards it releases a reference to the module's dict that it never owned
# (PyModule_GetDict returns a borrowed one).  Run on the slave script, every instance thus created and
# leaked a new class with new methods (11-17 kB per instance); the methods' references to the dict hid the
# wrong release.  The entry module binds no class in that run (nothing to copy or leak), so the binary
# picks the name "" (no class found): the module maps "" to the slave class.  The run gives the dict back
# the reference the binary then releases (harmless if a later binary no longer releases it: the dict
# lives as long as the module anyway).

def entry_module(namespace: dict, cls) -> None:
    """At the import of the entry module: the name "" gives the slave class (see above)."""
    namespace[""] = cls


def entry_rerun(namespace: dict) -> None:
    """At pythonfmu's run of the entry module's file: one reference for the one the binary releases."""
    import ctypes

    incref = ctypes.pythonapi.Py_IncRef
    incref.argtypes = (ctypes.py_object,)
    incref.restype = None
    incref(namespace)
