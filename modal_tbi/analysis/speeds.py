"""Speed (and other range) specifications as text: ``START:STOP:STEP`` or ``V1,V2,...``.

Used by the command line and by the study input files (screening designs), so both read a
range the same way.  Text in km/h, arrays in m/s.
"""

from __future__ import annotations

import math

import numpy as np

from .. import _limits
from .._numeric import grid, grid_size
from .._validate import positive
from ..codes.erri_d214 import SPEED_BAND_KMH
from ..errors import bad_value
from ..units import KMH, KMH_PER_MS

__all__ = [
    "FREIGHT_SPEED_BAND_KMH",
    "SPEED_BAND_KMH",
    "default_band_kmh",
    "default_speeds",
    "parse_range",
    "parse_speeds",
]

#: the default speed band of the studies for freight trains [km/h]: realistic freight speeds
#: (below ~150 km/h in the seed thesis; 160 km/h is the top speed of European freight wagons
#: and locomotives of the catalogue, e.g. the TRAXX F140 AC)
FREIGHT_SPEED_BAND_KMH = (40.0, 160.0)

#: bytes per value of a parsed range (the array, its index and the scaled copy)
_BYTES_PER_VALUE = 24.0


def _range_size(text: str, flag: str, a: float, b: float, st: float, example: str) -> float:
    """Number of values of ``a:b:st`` (inclusive), refused beyond the resource limits."""
    n = grid_size(a, b, st)
    if not math.isfinite(n):
        raise bad_value(
            flag, text, f"the range has too many values: use a larger STEP, e.g. {example}"
        )
    _limits.check(
        flag,
        text,
        memory_bytes=_BYTES_PER_VALUE * n,
        evaluations=float(n),
        fix=f"{n:.3g} values is too many, use a larger STEP, e.g. {example}",
    )
    return n


def _range(text: str, flag: str, parts: list[float], example: str, unit: str = "") -> np.ndarray:
    """The values of ``START:STOP:STEP`` text already split into numbers, each mistake one
    line naming `flag`, the text and the fix (`example` of the flag's form)."""
    if len(parts) != 3:
        raise bad_value(flag, text, f"write START:STOP:STEP{unit}, e.g. {example}")
    a, b, st = parts
    if not all(math.isfinite(p) for p in parts):
        raise bad_value(flag, text, f"write START:STOP:STEP with finite numbers, e.g. {example}")
    if not st > 0:
        raise bad_value(flag, text, f"STEP must be positive, e.g. {example}")
    if b < a:
        raise bad_value(flag, text, "the range is empty: STOP must be >= START")
    _range_size(text, flag, a, b, st, example)
    return grid(a, b, st)


def parse_speeds(text: str) -> np.ndarray:
    """``START:STOP:STEP`` (inclusive) or ``V1,V2,...`` in km/h -> speeds [m/s]."""
    t = text.strip()
    try:
        parts = [float(p) for p in (t.split(":") if ":" in t else t.split(",")) if p.strip()]
    except ValueError:
        raise bad_value("--speeds", text, "write START:STOP:STEP in km/h, e.g. 150:350:1") from None
    v = _range(text, "--speeds", parts, "150:350:1", " in km/h") if ":" in t else np.array(parts)
    if v.size == 0:
        raise bad_value("--speeds", text, "the speed range is empty")
    if np.any(v <= 0):
        raise bad_value("--speeds", text, "speeds must be positive km/h")
    if np.any(~np.isfinite(v)):
        raise bad_value("--speeds", text, "speeds must be finite numbers in km/h, e.g. 150,200")
    return v * KMH


def parse_range(text: str, flag: str) -> np.ndarray:
    """``START:STOP:STEP`` (inclusive) or one value -> array (e.g. spans [m])."""
    try:
        parts = [float(p) for p in text.split(":")]
    except ValueError:
        raise bad_value(flag, text, "write START:STOP:STEP, e.g. 5:30:1") from None
    return np.array(parts) if len(parts) == 1 else _range(text, flag, parts, "5:30:1")


def default_band_kmh(trains) -> tuple[float, float]:
    """The default study band [km/h] for `trains` (names or trains): the freight band when
    every train is a freight train (`Train.category`), else the ERRI D214 band 150-350 km/h."""
    from ..trains import Train, load_train

    loaded = [load_train(t) for t in trains]
    if loaded and all(isinstance(t, Train) and t.category == "freight" for t in loaded):
        return FREIGHT_SPEED_BAND_KMH
    return SPEED_BAND_KMH


def default_speeds(trains, step_kmh: float = 1.0) -> np.ndarray:
    """The default study band of `trains` (`default_band_kmh`) at `step_kmh`, ends included,
    in m/s."""
    step = positive("step_kmh", step_kmh, "km/h", "give a speed step > 0 in km/h, e.g. 1")
    return grid(*default_band_kmh(trains), step) / KMH_PER_MS  # as erri_d214.band_speeds
