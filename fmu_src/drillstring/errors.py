"""Errors raised for bad input."""

from __future__ import annotations

import math


class ParameterError(ValueError):
    """A parameter or input has an impossible value.

    Attributes
    ----------
    field : str   name of the parameter or input (as the user spells it)
    value : object  the offending value
    reason : str  what is wrong with it
    """

    def __init__(self, field: str, value, reason: str):
        self.field = field
        self.value = value
        self.reason = reason
        super().__init__(f"{field} = {value!r}: {reason}")


def check_finite(field: str, value) -> float:
    """Return ``value`` as float, or raise ParameterError if it is not a finite number."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(field, value, "must be a number") from None
    if not math.isfinite(x):
        raise ParameterError(field, value, "must be finite")
    return x


def check_positive(field: str, value) -> float:
    x = check_finite(field, value)
    if x <= 0.0:
        raise ParameterError(field, value, "must be > 0")
    return x


def check_nonnegative(field: str, value) -> float:
    x = check_finite(field, value)
    if x < 0.0:
        raise ParameterError(field, value, "must be >= 0")
    return x


def check_count(field: str, value, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, (int,)) and not (
        isinstance(value, float) and value.is_integer()
    ):
        try:
            import numpy as np

            if isinstance(value, np.integer):
                value = int(value)
            else:
                raise ParameterError(field, value, "must be a whole number")
        except ImportError:  # pragma: no cover
            raise ParameterError(field, value, "must be a whole number") from None
    n = int(value)
    if n < minimum:
        raise ParameterError(field, value, f"must be >= {minimum}")
    return n
