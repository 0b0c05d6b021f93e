"""The FMI getters and setters of the slaves (a mixin of fmi_plumbing.CoreSlave), and :func:`guarded`, the
wrapper of every method pythonfmu calls: an exception never reaches pythonfmu (which would return fmi2Fatal
and drop the Python instance); it is logged as an fmi2Error and a harmless default returned."""

from __future__ import annotations

import functools
import math

from plumbing_state import INIT, INSTANTIATED, TERMINATED
from plumbing_vars import num


def guarded(default):
    """Run a pythonfmu entry point; an unexpected exception is logged as fmi2Error and ``default(args)``
    returned (never raised into pythonfmu)."""
    def wrap(f):
        @functools.wraps(f)
        def g(self, *args):
            try:
                return f(self, *args)
            except Exception as e:  # noqa: BLE001
                self.error(f"{f.__name__}: internal error {type(e).__name__}: {e}")
                return default(*args)
        return g
    return wrap


def _nothing(*args):
    return None


def _false(*args):
    return False


def _zeros(vrs=(), *args):
    return [0.0] * len(vrs)


def _izeros(vrs=(), *args):
    return [0] * len(vrs)


_KIND_NAMES = {float: "Real", int: "Integer", bool: "Boolean", str: "String"}


class Access:
    """get_*/set_* of pythonfmu: type and causality checks, the phases of the FMI 2.0 state machine for sets
    (parameters before fmi2ExitInitializationMode, inputs before fmi2Terminate), inputs finite, every refusal
    logged naming the variable and the value; a set call with a refused value takes none of its values."""

    def _not_a(self, vr, what):
        self.error(f"value reference {num(vr)} is not {what} variable of {self.modelName}")

    def _set_error(self, vr, value, kind):
        """Why fmi2Set<kind>(vr, value) is refused (None: the value can be taken)."""
        var = self.vars.get(vr)
        if self._types.get(vr) is not kind or var is None or var.setter is None:
            return f"value reference {num(vr)} is not a settable {_KIND_NAMES[kind]} variable of {self.modelName}"
        name = var.name
        if vr in self._inputs:
            if self.phase == TERMINATED:
                return (f"{name} = {num(value)}: an input cannot be set after fmi2Terminate (use fmi2Reset to start "
                        "over)")
            return None if math.isfinite(value) else f"{name} = {num(value)}: input must be finite (value not taken)"
        if self.phase not in (INSTANTIATED, INIT):
            return (f"{name} = {num(value)}: a fixed parameter can only be set before "
                    "fmi2ExitInitializationMode (use fmi2Reset to start over)")
        if kind is float and not math.isfinite(value):
            return f"{name} = {num(value)}: must be finite"
        if kind is str:
            return self.string_error(name, value)
        return None

    def string_error(self, name, value):
        """Why a String parameter's value is refused at set time (None: taken); the slaves with a String refine it."""
        return None

    def _set_all(self, vrs, values, kind):
        """Check every value of one set call, then take all of them, or none: each refused value is logged."""
        pairs = list(zip(vrs, values))
        errors = [e for e in (self._set_error(vr, v, kind) for vr, v in pairs) if e]
        for e in errors:
            self.error(e)
        if errors and len(pairs) > len(errors):
            self.error(f"fmi2Set{_KIND_NAMES[kind]}: {len(errors)} of the {len(pairs)} values refused, so none of "
                       "this call's values was taken")
        if not errors:
            for vr, v in pairs:
                self.vars[vr].setter(v)

    @guarded(_zeros)
    def get_real(self, vrs):
        g = self._getter
        if self._reals.issuperset(vrs):
            return [g[vr]() for vr in vrs]
        for vr in vrs:
            if vr not in self._reals:
                self._not_a(vr, "a Real")
        return [g[vr]() if vr in self._reals else 0.0 for vr in vrs]  # pythonfmu reads len(vrs) values

    @guarded(_izeros)
    def get_integer(self, vrs):
        g, t = self._getter, self._types
        out = []
        for vr in vrs:
            if t.get(vr) is int:
                out.append(int(g[vr]()))
            else:
                self._not_a(vr, "an Integer")
                out.append(0)
        return out

    @guarded(lambda vrs=(), *a: [False] * len(vrs))
    def get_boolean(self, vrs):
        out = []
        for vr in vrs:
            if self._types.get(vr) is bool:
                out.append(bool(self._getter[vr]()))
            else:
                self._not_a(vr, "a Boolean")
                out.append(False)
        return out

    @guarded(lambda vrs=(), *a: [""] * len(vrs))
    def get_string(self, vrs):
        out = []
        for vr in vrs:
            if self._types.get(vr) is str:
                out.append(str(self._getter[vr]()))
            else:
                self._not_a(vr, "a String")
                out.append("")
        return out

    @guarded(_nothing)
    def set_real(self, vrs, values):
        inputs, u = self._inputs, self.u
        for vr, v in zip(vrs, values):
            # not only finite inputs before fmi2Terminate (the per-step fast path): check all
            if vr not in inputs or v - v != 0.0 or self.phase == TERMINATED:
                self._set_all(vrs, values, float)
                return
        for vr, v in zip(vrs, values):
            u[inputs[vr]] = v

    @guarded(_nothing)
    def set_integer(self, vrs, values):
        self._set_all(vrs, values, int)

    @guarded(_nothing)
    def set_boolean(self, vrs, values):
        self._set_all(vrs, values, bool)

    @guarded(_nothing)
    def set_string(self, vrs, values):
        self._set_all(vrs, values, str)
