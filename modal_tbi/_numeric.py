"""Small numerical building blocks every layer shares, each written once.

- `grid`: the inclusive ``START:STOP:STEP`` grid of every speed range and span range (the
  command line's text, the default study bands, the EN 1991-2 check speeds): ``start + step k``
  for ``k = 0 ... floor((stop - start) / step + 1e-9)``, so a stop that the steps reach up to
  rounding is included and no value lies beyond it.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["grid", "grid_size"]

FloatArray = NDArray[np.float64]


def grid_size(start: float, stop: float, step: float) -> float:
    """Number of values of `grid` (``math.inf`` when the count overflows: a step far too
    small for the range; below 1 when ``stop < start``)."""
    count = (stop - start) / step + 1e-9
    return math.floor(count) + 1 if math.isfinite(count) else math.inf


def grid(start: float, stop: float, step: float) -> FloatArray:
    """``start, start + step, ...`` up to `stop` included (to rounding), in the units given."""
    n = grid_size(start, stop, step)
    return start + step * np.arange(max(int(n), 0))
