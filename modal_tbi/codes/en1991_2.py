"""EN 1991-2 rules used by the analyses: mode cut-off, additional damping, damping table,
first-frequency limits, check speeds.

References
----------
EN 1991-2:2003, Actions on structures – Part 2: Traffic loads on bridges, clause 6.4.6.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import bad_value
from ..units import KMH
from .en1990_a2 import ACC_LIMIT_BALLASTED, ACC_LIMIT_DIRECT_FASTENED  # noqa: F401 (re-export)


def mode_cutoff_hz(frequencies_hz: Sequence[float]) -> float:
    """Highest frequency to include: max(30 Hz, 1.5 f1, f3) (EN 1991-2, 6.4.6.5(3)).

    Parameters
    ----------
    frequencies_hz : sequence of float
        At least the first three natural frequencies, ascending [Hz].

    Returns
    -------
    float
        The cut-off frequency [Hz]; all modes with f <= cut-off are used.
    """
    f = list(frequencies_hz)
    if len(f) < 3:
        raise ValueError("mode_cutoff_hz needs the first three frequencies")
    return max(30.0, 1.5 * f[0], f[2])


def additional_damping_percent(span: float) -> float:
    """Additional damping for MF analyses of simply supported spans, EN 1991-2 eq. (6.13) [%].

    ``dz = (0.0187 L - 0.00064 L^2) / (1 - 0.0441 L - 0.0044 L^2 + 0.000255 L^3)`` for
    L < 30 m, 0 for L >= 30 m (ERRI D214 calibration, see domain notes).

    Parameters
    ----------
    span : float
        Span L [m], > 0.

    Returns
    -------
    float
        Additional damping [%] (0.16 % at 6.5 m, 0.65 % at 15.25 m).
    """
    L = _span(span)
    if L >= 30.0:
        return 0.0
    dz = (0.0187 * L - 0.00064 * L**2) / (1.0 - 0.0441 * L - 0.0044 * L**2 + 0.000255 * L**3)
    # the numerator L (0.0187 - 0.00064 L) changes sign at L = 29.22 m: the curve of EN 1991-2
    # Figure 6.15 is zero there, not slightly negative (-0.005 % at 29.9 m)
    return max(dz, 0.0)


#: lower-bound structural damping (EN 1991-2 Table 6.6): (value at L >= 20 m, slope per m below)
_DAMPING_TABLE = {
    "steel-composite": (0.5, 0.125),
    "prestressed-concrete": (1.0, 0.07),
    "reinforced-concrete": (1.5, 0.07),
}
_DAMPING_ALIASES = {
    "steel": "steel-composite",
    "composite": "steel-composite",
    "steel-and-composite": "steel-composite",
    "prestressed": "prestressed-concrete",
    "filler-beam": "reinforced-concrete",
    "filler-beam-reinforced-concrete": "reinforced-concrete",
    "concrete": "reinforced-concrete",
}


def lower_bound_damping_percent(span: float, bridge_type: str) -> float:
    """Lower-bound structural damping for design, EN 1991-2 Table 6.6 [%].

    Parameters
    ----------
    span : float
        Span L [m].
    bridge_type : str
        ``"steel-composite"``, ``"prestressed-concrete"`` or ``"reinforced-concrete"``
        (filler beam and reinforced concrete); a few aliases are accepted.

    Returns
    -------
    float
        Damping [%]: e.g. steel and composite 0.5 + 0.125 (20 - L) for L < 20 m, 0.5 above.
    """
    key = str(bridge_type).strip().lower().replace(" ", "-").replace("_", "-")
    key = _DAMPING_ALIASES.get(key, key)
    if key not in _DAMPING_TABLE:
        raise bad_value("bridge_type", bridge_type, f"use one of {', '.join(_DAMPING_TABLE)}")
    base, slope = _DAMPING_TABLE[key]
    L = _span(span)
    return base + slope * (20.0 - L) if L < 20.0 else base


def first_frequency_limits_hz(span: float) -> tuple[float, float]:
    """Lower and upper limits of the first natural frequency, EN 1991-2 Fig. 6.10 [Hz].

    Upper ``94.76 L^-0.748``; lower ``80 / L`` for 4 m <= L <= 20 m and ``23.58 L^-0.592`` for
    20 m < L <= 100 m.

    Parameters
    ----------
    span : float
        Span L [m], 4 <= L <= 100.

    Returns
    -------
    (float, float)
        (lower, upper) [Hz].
    """
    L = _span(span)
    if not 4.0 <= L <= 100.0:
        raise bad_value("span", span, "the EN 1991-2 frequency limits cover 4 m <= L <= 100 m")
    upper = 94.76 * L**-0.748
    lower = 80.0 / L if L <= 20.0 else 23.58 * L**-0.592
    return lower, upper


def max_check_speed(line_speed: float) -> float:
    """Highest speed of the dynamic check: 1.2 x the maximum line speed (EN 1991-2 6.4.6.2) [m/s].

    Parameters
    ----------
    line_speed : float
        Maximum line speed [m/s], > 0.
    """
    v = float(line_speed)
    if not v > 0:
        raise bad_value("line_speed", line_speed, "give a positive speed in m/s")
    return 1.2 * v


def check_speeds(line_speed: float, step: float = KMH, v_min: float = 40.0):
    """Speeds of an EN 1991-2 check: from `v_min` (40 m/s) to 1.2 x line speed in `step` [m/s].

    Parameters
    ----------
    line_speed : float
        Maximum line speed [m/s].
    step : float
        Speed step [m/s] (default 1 km/h).
    v_min : float
        Lowest speed [m/s] (EN 1991-2: 40 m/s).
    """
    v_max = max_check_speed(line_speed)
    if not (step > 0):
        raise bad_value("step", step, "give a positive speed step in m/s")
    n = int(np.floor((v_max - v_min) / step + 1e-9)) + 1
    if n < 1:
        raise bad_value(
            "line_speed", line_speed, f"1.2 x line speed is below v_min = {v_min:g} m/s"
        )
    return v_min + step * np.arange(n)


def _span(span: float) -> float:
    try:
        L = float(span)
    except (TypeError, ValueError):
        L = float("nan")
    if not (L > 0) or L == float("inf"):
        raise bad_value("span", span, "give a positive span in m")
    return L
