"""Speed (and other range) specifications as text: ``START:STOP:STEP`` or ``V1,V2,...``.

Used by the command line and by the study input files (screening designs), so both read a
range the same way.  Text in km/h, arrays in m/s.
"""

from __future__ import annotations

import math

import numpy as np

from ..codes.erri_d214 import SPEED_BAND_KMH
from ..errors import bad_value
from ..units import KMH

__all__ = ["SPEED_BAND_KMH", "parse_range", "parse_speeds"]


def parse_speeds(text: str) -> np.ndarray:
    """``START:STOP:STEP`` (inclusive) or ``V1,V2,...`` in km/h -> speeds [m/s]."""
    t = text.strip()
    try:
        parts = [float(p) for p in (t.split(":") if ":" in t else t.split(",")) if p.strip()]
    except ValueError:
        raise bad_value("--speeds", text, "write START:STOP:STEP in km/h, e.g. 150:350:1") from None
    if ":" in t:
        if len(parts) != 3:
            raise bad_value("--speeds", text, "write START:STOP:STEP in km/h, e.g. 150:350:1")
        a, b, st = parts
        if not (st > 0) or not all(math.isfinite(p) for p in parts):
            raise bad_value("--speeds", text, "STEP must be positive, e.g. 150:350:1")
        if b < a:
            raise bad_value("--speeds", text, "the range is empty: STOP must be >= START")
        n = int(math.floor((b - a) / st + 1e-9)) + 1
        v = a + st * np.arange(n)
    else:
        v = np.array(parts)
    if v.size == 0:
        raise bad_value("--speeds", text, "the speed range is empty")
    if np.any(v <= 0):
        raise bad_value("--speeds", text, "speeds must be positive km/h")
    return v * KMH


def parse_range(text: str, flag: str) -> np.ndarray:
    """``START:STOP:STEP`` (inclusive) or one value -> array (e.g. spans [m])."""
    try:
        parts = [float(p) for p in text.split(":")]
    except ValueError:
        raise bad_value(flag, text, "write START:STOP:STEP, e.g. 5:30:1") from None
    if len(parts) == 1:
        return np.array(parts)
    if len(parts) != 3 or not parts[2] > 0 or parts[1] < parts[0]:
        raise bad_value(flag, text, "write START:STOP:STEP with STEP > 0 and STOP >= START")
    a, b, st = parts
    return a + st * np.arange(int(math.floor((b - a) / st + 1e-9)) + 1)
