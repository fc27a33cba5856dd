"""The one set of number validators: each raises `InvalidModelError` with the standard
one-line message ``parameter=value is invalid: fix`` (see `errors.bad_value`).

Used by the models (bridges, trains, vehicles), the analyses and the studies alike, so a bad
number gets the same kind of message wherever it is given.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .errors import bad_value

__all__ = ["at_least", "boolean", "check_int", "finite", "fraction", "positive"]


def _as_float(parameter: str, value: Any, fix: str) -> float:
    if isinstance(value, bool):
        raise bad_value(parameter, value, fix)
    try:
        return float(value)
    except (TypeError, ValueError):
        raise bad_value(parameter, value, fix) from None


def check_int(value: Any, parameter: str, low: int, high: int | None, fix: str) -> int:
    """Validate an integer parameter in ``[low, high]`` (``high=None``: no upper bound)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise bad_value(parameter, value, fix)
    value = int(value)
    if value < low or (high is not None and value > high):
        raise bad_value(parameter, value, fix)
    return value


#: the magnitudes a positive physical input may have: beyond them products of a few such
#: numbers overflow (or underflow) double precision in the computation
MAGNITUDE = (1e-30, 1e30)


def positive(parameter: str, value: Any, unit: str, fix: str | None = None) -> float:
    """A finite number > 0 in `unit`, within `MAGNITUDE`; `fix` replaces the standard fix of a
    value that is not a positive number (e.g. to name a flag's unit)."""
    v = _as_float(parameter, value, fix or f"give a positive number in {unit}")
    if not math.isfinite(v) or v <= 0:
        raise bad_value(parameter, value, fix or f"give a positive, finite number in {unit}")
    if not MAGNITUDE[0] <= v <= MAGNITUDE[1]:
        raise bad_value(
            parameter,
            value,
            f"give a positive number in {unit} between {MAGNITUDE[0]:g} and {MAGNITUDE[1]:g} "
            "(beyond them the computation overflows): check the unit",
        )
    return v


def finite(parameter: str, value: Any, unit: str) -> float:
    """A finite number (of any sign) in `unit`; text is not a number here."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
        raise bad_value(parameter, value, f"give a finite number in {unit}")
    if not math.isfinite(float(value)):
        raise bad_value(parameter, value, f"give a finite number in {unit}")
    return float(value)


def boolean(parameter: str, value: Any) -> bool:
    """True or False (a numpy boolean too); text such as ``"false"`` is refused."""
    if not isinstance(value, bool | np.bool_):
        raise bad_value(parameter, value, "use True or False (a boolean, not text)")
    return bool(value)


def at_least(parameter: str, value: Any, low: float, fix: str) -> float:
    """A finite number >= `low`."""
    v = _as_float(parameter, value, fix)
    if not math.isfinite(v) or v < low:
        raise bad_value(parameter, value, fix)
    return v


def fraction(
    parameter: str, value: Any, example: str, percent_hint: str, upper: float = 0.5
) -> float:
    """A damping-like fraction ``0 <= value < upper``; values >= `upper` are taken to be a
    percentage given by mistake.  `example` shows the right form (``"0.01 for 1 %"``),
    `percent_hint` is the message for that mistake (``"0.01 means 1 %"``)."""
    z = _as_float(parameter, value, f"give a fraction, e.g. {example}")
    if not math.isfinite(z) or z < 0:
        raise bad_value(parameter, value, f"give a fraction >= 0, e.g. {example}")
    if z >= upper:
        raise bad_value(parameter, value, f"it is a fraction, not a percentage: {percent_hint}")
    return z
