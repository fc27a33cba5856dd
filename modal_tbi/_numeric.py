"""Small numerical building blocks every layer shares, each written once.

- `grid`: the inclusive ``START:STOP:STEP`` grid of every speed range and span range (the
  command line's text, the default study bands, the EN 1991-2 check speeds): ``start + step k``
  for ``k = 0 ... floor((stop - start) / step + 1e-9)``, so a stop that the steps reach up to
  rounding is included and no value lies beyond it.
- The parabola through three points around a sampled maximum: `parabolic_peak` for samples at
  equal spacing (the peaks in time of the interaction solvers, the largest value of a mode
  shape on its grid), `sampled_maximum` for the largest sample of an array refined by it, and
  `parabola_vertex` for three points at any spacing (the refinement in speed).  The two forms
  are one parabola written in two arithmetics: the equal-spacing one gives the vertex as a
  shift in samples; expressing one through the other would change the last bits of every
  refined peak time and speed, so both stay, side by side.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["grid", "grid_size", "parabola_vertex", "parabolic_peak", "sampled_maximum"]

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


def parabolic_peak(
    y0: FloatArray, y1: FloatArray, y2: FloatArray, valid: NDArray[np.bool_]
) -> tuple[FloatArray, FloatArray]:
    """Refine sampled maxima ``y1`` by the parabola through ``(y0, y1, y2)`` (equal spacing).

    Returns the refined value (never below ``y1``) and the shift of the vertex in samples
    (within [-1, 1]; 0 where `valid` is False or the samples are not concave).
    """
    den = y0 - 2 * y1 + y2
    with np.errstate(divide="ignore", invalid="ignore"):
        sh = np.where(valid & (den < 0), 0.5 * (y0 - y2) / den, 0.0)
    sh = np.clip(np.nan_to_num(sh), -1, 1)
    return np.where(valid, np.maximum(y1 - 0.25 * (y0 - y2) * sh, y1), y1), sh


def sampled_maximum(
    y: FloatArray, axis: int = -1
) -> tuple[NDArray[np.int_], FloatArray, FloatArray]:
    """The largest sample of `y` along `axis`, refined by `parabolic_peak` through it and its
    two neighbours where it has both: (its index, the refined value, the vertex's shift in
    samples), each with `axis` removed."""
    i = np.argmax(y, axis=axis)
    n = y.shape[axis]
    inner = (i > 0) & (i < n - 1)
    i0 = np.clip(i, 1, n - 2)

    def take(k):
        return np.take_along_axis(y, np.expand_dims(k, axis), axis=axis).squeeze(axis)

    refined, shift = parabolic_peak(take(i0 - 1), take(i0), take(i0 + 1), inner)
    return i, np.where(inner, refined, take(i)), shift


def parabola_vertex(x: FloatArray, y: FloatArray) -> tuple[float, float]:
    """Vertex of the parabola through three points (x ascending, y[1] the largest), clipped
    to [x[0], x[2]]."""
    d0, d2 = x[1] - x[0], x[2] - x[1]
    s0, s2 = (y[1] - y[0]) / d0, (y[2] - y[1]) / d2  # slopes of the two chords
    curv = (s2 - s0) / (d0 + d2)  # half the second derivative
    if not curv < 0:  # flat or not concave: the best point itself
        return float(x[1]), float(y[1])
    # derivative at x[1] of the interpolating parabola: s0 + curv * d0
    slope = s0 + curv * d0
    dx = -slope / (2 * curv)
    xv = float(np.clip(x[1] + dx, x[0], x[2]))
    dxv = xv - x[1]
    return xv, float(y[1] + slope * dxv + curv * dxv**2)
