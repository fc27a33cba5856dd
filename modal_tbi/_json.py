"""Standard JSON for every document the package writes or prints: a non-finite number is
``null`` (Python's ``json`` would write ``NaN``/``Infinity``, which JSON readers reject), numpy
scalars and arrays are plain numbers and lists."""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np


def number(x: Any) -> float | None:
    """`x` as a float, or None where it is None or not finite (the one "non-finite -> null"
    of the package's documents)."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def plain(obj: Any) -> Any:
    """`obj` with numpy values made plain and non-finite floats made None (recursively)."""
    if isinstance(obj, dict):
        return {k: plain(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return plain(obj.tolist())
    if isinstance(obj, bool | np.bool_):
        return bool(obj)
    if isinstance(obj, int | np.integer):
        return int(obj)
    if isinstance(obj, float | np.floating):
        return number(obj)
    return obj


def dumps(obj: Any, **kwargs: Any) -> str:
    """`json.dumps` of `plain(obj)`, refusing anything non-standard that is left."""
    return json.dumps(plain(obj), allow_nan=False, **kwargs)
