"""FMI variable declarations with unit / min / max (pythonfmu writes neither), and the plain value
formatting every message of the FMUs uses (``num``: ``repr(float(x))``, never ``np.float64(...)``)."""

from __future__ import annotations

import math
from numbers import Integral, Real as _RealNumber

from pythonfmu.enums import Fmi2Causality, Fmi2Initial, Fmi2Variability
from pythonfmu.variables import Boolean, Integer, Real, String


def num(value) -> str:
    """A value as a message shows it: floats as repr(float(x)) (0.1, 1e+300, nan), ints plainly, anything
    else (a corrupted state's null, list, text, ...) with repr."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, Integral):
        return str(int(value))
    if isinstance(value, _RealNumber):
        return repr(float(value))
    return repr(value)


def _fmt(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return f"{v:.17g}"
    return str(v)


def range_error(name, value, lo, hi, unit=None) -> str | None:
    """Why ``value`` lies outside [lo, hi] (None: inside, or no bound declared).  FMI min/max are inclusive."""
    if (lo is None or value >= lo) and (hi is None or value <= hi):
        if isinstance(value, float) and not math.isfinite(value):
            return f"{name} = {num(value)}: must be finite"
        return None
    u = f" {unit}" if unit and unit != "1" else ""
    lo_s = "-inf" if lo is None else num(lo)
    hi_s = "inf" if hi is None else num(hi)
    return f"{name} = {num(value)}{u}: must be >= {lo_s} and <= {hi_s}{u} (its range, see modelDescription)"


class _Attrs:
    def _extra_attrs(self, element):
        child = element[0]
        for key, value in self.extra.items():
            if value is not None:
                child.set(key, _fmt(value))
        return element


class RealVar(_Attrs, Real):
    def __init__(self, name, unit=None, min=None, max=None, nominal=None, **kw):
        super().__init__(name, **kw)
        self.unit = unit
        self.min, self.max = min, max
        self.extra = {"unit": unit, "min": min, "max": max, "nominal": nominal}

    def to_xml(self):
        return self._extra_attrs(super().to_xml())


class IntegerVar(_Attrs, Integer):
    def __init__(self, name, min=None, max=None, **kw):
        super().__init__(name, **kw)
        self.unit = None
        self.min, self.max = min, max
        self.extra = {"min": min, "max": max}

    def to_xml(self):
        return self._extra_attrs(super().to_xml())


class BooleanVar(Boolean):
    unit = None
    min = max = None


class StringVar(String):
    unit = None
    min = max = None


class Declarations:
    """The slave's variable declarations (a mixin of fmi_plumbing.CoreSlave, which holds the tables they fill:
    p, u, _types, _getter, _reals, _inputs, _defaults, _kind, _ranges, _input_ranges, _bind, _zero,
    _constants)."""

    def _register(self, var, kind, getter, setter):
        """setter: takes a value already checked (plumbing_access.Access._set_error), or None: not settable."""
        var.getter, var.setter = getter, setter
        self.register_variable(var)
        self._types[var.value_reference] = kind
        self._getter[var.value_reference] = getter
        if kind is float:
            self._reals.add(var.value_reference)
        if var.causality == Fmi2Causality.input:
            self._inputs[var.value_reference] = var.name
        return var

    def parameter(self, name, start, description, unit=None, min=None, max=None, kind=float):
        """A fixed parameter; values outside [min, max] are refused at fmi2ExitInitializationMode."""
        self.p[name] = start
        self._defaults[name] = start
        self._kind[name] = kind
        cls = {float: RealVar, int: IntegerVar, bool: BooleanVar, str: StringVar}[kind]
        extra = {} if kind in (bool, str) else dict(min=min, max=max)
        if kind is float:
            extra["unit"] = unit
        if kind in (float, int):
            self._ranges[name] = (min, max, unit)
        if kind is str:
            extra["start"] = start
        var = cls(name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
                  initial=Fmi2Initial.exact, description=description, **extra)
        return self._register(var, kind, lambda: self.p[name], lambda v: self.p.__setitem__(name, kind(v)))

    def input(self, name, start, description, unit=None, min=None, max=None):
        """A continuous Real input; a step with a value outside [min, max] is refused."""
        var = RealVar(name, causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                      description=description, unit=unit, min=min, max=max)
        var = self._register(var, float, lambda: self.u[name], lambda v: self.u.__setitem__(name, float(v)))
        self.u.declare(name, var.value_reference, start)
        self._input_ranges.append((name, -math.inf if min is None else min, math.inf if max is None else max,
                                   unit))
        return var

    def output(self, name, read, description, unit=None, kind=float, min=None, max=None):
        """An output read from the core's Stepper after every step.

        read: the name of a Stepper attribute (e.g. "bit_speed"), ("node", i) for the speed of node i,
        or a callable stepper -> value.  Getters are bound to the stepper when it is built, so that a
        get costs one attribute read.
        """
        if kind is int:
            var = IntegerVar(name, causality=Fmi2Causality.output, variability=Fmi2Variability.discrete,
                             description=description, min=min, max=max)
        else:
            var = RealVar(name, causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                          description=description, unit=unit, min=min, max=max)
        zero = (lambda: 0) if kind is int else (lambda: 0.0)
        var = self._register(var, kind, zero, None)
        self._bind[var.value_reference] = read
        self._zero[var.value_reference] = zero
        return var

    def constant(self, name, value, description):
        var = IntegerVar(name, causality=Fmi2Causality.local, variability=Fmi2Variability.constant,
                         description=description)
        self._constants[name] = value
        return self._register(var, int, lambda: value, None)
