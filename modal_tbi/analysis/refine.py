"""Adaptive refinement in speed of the local maxima of a sweep (`sweep(..., refine=True)`).

A resonance peak over speed is sharp: for ICE 2 on the ERRI 10 m beam (MF) a 5 km/h grid
misses the maximum by 11 %.  After the grid, every local maximum of every curve (per train,
quantity and output point; with ``deck_max`` the maximum over the deck grid is one curve) whose
grid value is at least `THRESHOLD` of the curve's largest, and every resonance speed
v = d f_n / k (d the train's characteristic length, f_n its modes) that the grid shows only as a
shoulder, is bracketed by its grid neighbours and located by a batched derivative-free search:

1. the bracket is filled with `FIRST_FILL` equally spaced speeds;
2. then, while not converged, a stencil of `STENCIL` speeds centred on the vertex of the
   parabola through the best speed and its two neighbours, spaced a `SHRINK`-th of the
   smaller gap there (never below half the speed tolerance), inside the bracket.

A maximum is located when the gaps on both sides of the best speed are within the speed
tolerance (`SPEED_TOL_KMH`), or when the parabola's vertex lies within it of the best speed
and predicts no more than `PEAK_RTOL` above its value, after at least one stencil.  Every
value reported is a computed one (the best evaluated speed), so the refined maximum is never
below the grid maximum.  A bracket whose best speed ends at its end inside the speed range
holds no maximum of its own (a shoulder without a hidden peak) and is dropped; at the range's
ends the maximum may stay there.

All brackets of one train and vehicle model are evaluated together, one solver call per
iteration (the interaction models march all those speeds in one batch).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .._numeric import parabola_vertex
from ..errors import ModalTBIError
from ..modes import ModeSet
from ..results import RefinedPeak
from ..solvers.peak_result import PeakResult
from ..trains import Train, characteristic_length
from ..units import KMH_PER_MS
from .options import REFINE_THRESHOLD

FloatArray = NDArray[np.float64]

#: speed tolerance of a located maximum [km/h]
SPEED_TOL_KMH = 0.01
#: relative peak tolerance of a located maximum (the parabola's predicted gain) [-]
PEAK_RTOL = 1e-4
#: local maxima below this fraction of the curve's grid maximum are not refined [-] (the
#: default of `AnalysisOptions.refine_threshold`, written there)
THRESHOLD = REFINE_THRESHOLD
#: speeds filling a bracket in the first iteration
FIRST_FILL = 8
#: speeds filling the bracket of a maximum at an end of the speed range (it usually stays)
EDGE_FILL = 3
#: speeds of each later stencil (centred on the parabola's vertex)
STENCIL = 5
#: the stencil spacing is this fraction of the smaller gap beside the best speed
SHRINK = 8.0
#: iterations after which a bracket is reported as not converged
MAX_ITER = 8
#: highest resonance order k of the candidates v = d f_n / k
MAX_ORDER = 40


@dataclass(frozen=True)
class Curve:
    """One refined curve: a quantity at one output point, or its maximum over the deck grid."""

    quantity: str  # "acceleration" | "displacement"
    index: NDArray[np.int_]  # output points (indices into x_obs) the curve is the max of
    deck: bool


@dataclass
class _Bracket:
    curve: int
    x: FloatArray  # speeds evaluated in the bracket, sorted [m/s]
    y: FloatArray  # the curve's values there
    pos: FloatArray  # where on the deck the value is [m]
    lo: float  # the sweep's speed range
    hi: float
    grid_speed: float
    grid_value: float
    probe: float = np.nan  # a resonance candidate to evaluate first (a possible hidden peak)
    fill: int = FIRST_FILL  # speeds of the first fill (after the probe)
    extra: tuple = ()  # resonance candidates inside the bracket, added to its first fill
    filled: bool = False
    floor: float = -np.inf  # maxima below this are not refined (THRESHOLD x the curve's max)
    grow: int = 0  # -1 / +1: a maximum at the low / high end may be looked for beyond it
    prev: float = np.nan  # the previous vertex
    iterations: int = 0
    state: str = "active"  # active | located | edge | outside | max_iter


def curves(x_obs: FloatArray, deck: NDArray[np.bool_] | None) -> list[Curve]:
    """The curves refined per train: per quantity, the deck grid's maximum (when `deck`
    marks grid points) and every other output point."""
    groups: list[tuple[NDArray[np.int_], bool]] = []
    if deck is not None and deck.any():
        groups.append((np.flatnonzero(deck), True))
        singles = np.flatnonzero(~deck)
    else:
        singles = np.arange(x_obs.size)
    groups += [(np.array([i]), False) for i in singles]
    return [Curve(q, idx, d) for q in ("acceleration", "displacement") for idx, d in groups]


def curve_values(pk: PeakResult, cv: Curve, x_obs: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The curve's value per speed of `pk` and where on the deck it is."""
    arr = getattr(pk, cv.quantity)[:, cv.index]  # (n_v, n_idx)
    arr = np.where(np.isnan(arr), -np.inf, arr)
    j = np.argmax(arr, axis=1)
    return arr[np.arange(arr.shape[0]), j], x_obs[cv.index][j]


def resonance_speeds(train: Train, modes: ModeSet, lo: float, hi: float) -> FloatArray:
    """The resonance speeds d f_n / k [m/s] inside [lo, hi] (none for a train without a
    repeated axle group)."""
    try:
        d = characteristic_length(train)
    except ModalTBIError:
        return np.empty(0)
    k = np.arange(1, MAX_ORDER + 1)
    v = (d * np.asarray(modes.f, dtype=float)[:, None] / k[None, :]).ravel()
    return np.unique(v[(v > lo) & (v < hi)])


def refine(
    evaluate: Callable[[FloatArray], PeakResult],
    v: FloatArray,
    grid: PeakResult,
    cvs: list[Curve],
    x_obs: FloatArray,
    train: str,
    candidates: FloatArray,
    *,
    speed_tol: float = SPEED_TOL_KMH / KMH_PER_MS,
    rtol: float = PEAK_RTOL,
    threshold: float = THRESHOLD,
) -> tuple[list[RefinedPeak], list[tuple[FloatArray, PeakResult]]]:
    """Locate the local maxima of every curve of one train (see the module docstring).

    `evaluate` maps speeds [m/s] to the solver's `PeakResult` there; `v` and `grid` are the
    sweep's speeds (ascending) and result.  Returns the located maxima and every evaluation
    made, as (speeds, result), e.g. for the contact checks.
    """
    brackets: list[_Bracket] = []
    for ci, cv in enumerate(cvs):
        y, pos = curve_values(grid, cv, x_obs)
        brackets += _brackets(ci, v, y, pos, candidates, threshold)
    evaluations = []
    while True:
        proposals = [(b, _propose(b, speed_tol, rtol)) for b in brackets if b.state == "active"]
        proposals = [(b, p) for b, p in proposals if p.size]
        if not proposals:
            break
        speeds = np.unique(np.concatenate([p for _, p in proposals]))
        pk = evaluate(speeds)
        evaluations.append((speeds, pk))
        values = [curve_values(pk, cv, x_obs) for cv in cvs]
        for b, p in proposals:
            i = np.searchsorted(speeds, p)
            y, pos = values[b.curve]
            fill = b.filled and b.iterations == int(np.isfinite(b.probe))
            _insert(b, p, y[i], pos[i])
            b.iterations += 1
            if fill:  # the fill may show more than one maximum: one bracket each
                brackets += _split(b)
    return _located(brackets, cvs, train, speed_tol), evaluations


def _brackets(
    ci: int, v: FloatArray, y: FloatArray, pos: FloatArray, candidates: FloatArray, threshold
) -> list[_Bracket]:
    """Brackets of the grid's local maxima above `threshold` of the curve's maximum and of the
    resonance `candidates` between grid speeds that no such bracket covers."""
    n = v.size
    if n < 2 or not np.isfinite(y).any():
        return []
    floor = threshold * np.max(y)
    lo, hi = float(v[0]), float(v[-1])

    def make(i0: int, i1: int, ig: int, **kw) -> _Bracket:
        sl = slice(i0, i1 + 1)
        return _Bracket(
            ci,
            v[sl].copy(),
            y[sl].copy(),
            pos[sl].copy(),
            lo,
            hi,
            float(v[ig]),
            float(y[ig]),
            floor=floor,
            **kw,
        )

    out = []
    for i in range(n):
        left = y[i - 1] if i > 0 else -np.inf
        right = y[i + 1] if i < n - 1 else -np.inf
        rise = y[i] - min(left if i > 0 else y[i], right if i < n - 1 else y[i])
        if y[i] > left and y[i] >= right and y[i] + rise >= floor:
            edge = i in (0, n - 1)
            out.append(
                make(max(i - 1, 0), min(i + 1, n - 1), i, fill=EDGE_FILL if edge else FIRST_FILL)
            )
    covered = [(b.x[0], b.x[-1]) for b in out]
    for b in out:
        b.extra = tuple(float(c) for c in candidates if b.x[0] < c < b.x[-1])
    for c in candidates:
        if any(a <= c <= b for a, b in covered):
            continue
        i = int(np.searchsorted(v, c)) - 1  # v[i] < c < v[i + 1]
        if 0 <= i < n - 1 and max(y[i], y[i + 1]) + abs(y[i + 1] - y[i]) >= floor:
            ig = i if y[i] >= y[i + 1] else i + 1
            out.append(make(i, i + 1, ig, probe=float(c)))
            covered.append((v[i], v[i + 1]))
    return out


def _split(b: _Bracket) -> list[_Bracket]:
    """New brackets for the local maxima of `b`'s samples other than its best (inner ones,
    and an end of the speed range), at least `b.floor`; `b` keeps its best."""
    x, y = b.x, b.y
    n = x.size
    best = int(np.argmax(y))
    out = []
    for j in range(n):
        if j == best:
            continue
        # an end of the bracket above its inner neighbour: a maximum at or beyond it, which
        # the new bracket may look for outward (`grow`); at the speed range's ends it stays
        grow = -1 if (j == 0 and x[j] > b.lo) else 1 if (j == n - 1 and x[j] < b.hi) else 0
        left = y[j - 1] if j > 0 else -np.inf
        right = y[j + 1] if j < n - 1 else -np.inf
        rise = y[j] - min(y[max(j - 1, 0)], y[min(j + 1, n - 1)])
        if y[j] > left and y[j] >= right and y[j] + rise >= b.floor and not (grow and b.grow):
            sl = slice(max(j - 1, 0), min(j + 2, n))
            out.append(
                _Bracket(
                    b.curve,
                    x[sl].copy(),
                    y[sl].copy(),
                    b.pos[sl].copy(),
                    b.lo,
                    b.hi,
                    b.grid_speed,
                    b.grid_value,
                    floor=b.floor,
                    filled=True,
                    iterations=b.iterations,
                    grow=grow,
                )
            )
    return out


def _propose(b: _Bracket, tol: float, rtol: float) -> FloatArray:
    """The next speeds of bracket `b` (empty when it is finished; its state says why)."""
    if b.iterations >= MAX_ITER:
        b.state = "max_iter"
        return np.empty(0)
    x, y = b.x, b.y
    j = int(np.argmax(y))
    if np.isfinite(b.probe) and b.iterations == 0:  # a resonance candidate: probe it first
        new = _new(b, np.array([b.probe]), tol)
        if new.size == 0:  # a grid speed: the grid has it
            b.state = "outside"
        return new
    if not b.filled and (not np.isfinite(b.probe) or 0 < j < x.size - 1):
        b.filled = True
        fill = np.linspace(x[0], x[-1], b.fill + 2)[1:-1]
        return _new(b, np.concatenate([fill, b.extra]), tol)
    if j in (0, x.size - 1) and b.grow == (-1 if j == 0 else 1):  # look beyond, once
        h = x[1] - x[0] if j == 0 else x[-1] - x[-2]
        b.grow = 0
        out = np.clip(
            x[j] + np.sign(h) * (-1 if j == 0 else 1) * abs(h) * np.arange(1, 4), b.lo, b.hi
        )
        return _new(b, out, tol)
    if j in (0, x.size - 1):  # the best at an end of the bracket
        b.state = "edge" if (x[j] <= b.lo if j == 0 else x[j] >= b.hi) else "outside"
        return np.empty(0)
    gl, gr = x[j] - x[j - 1], x[j + 1] - x[j]
    if max(gl, gr) <= tol:
        b.state = "located"
        return np.empty(0)
    xv, yv = parabola_vertex(x[j - 1 : j + 2], y[j - 1 : j + 2])
    gain = yv - y[j]
    if abs(xv - x[j]) <= tol and gain <= rtol * abs(y[j]) and abs(xv - b.prev) <= tol:
        b.state = "located"
        return np.empty(0)
    b.prev = xv
    h = max(min(gl, gr) / SHRINK, 0.5 * tol)
    stencil = xv + h * (np.arange(STENCIL) - STENCIL // 2)
    stencil = stencil[(stencil > x[j - 1]) & (stencil < x[j + 1])]
    new = _new(b, stencil, tol)
    if new.size == 0:
        b.state = "located"
    return new


def _new(b: _Bracket, p: FloatArray, tol: float) -> FloatArray:
    """The speeds of `p` not yet evaluated in `b` (closer than tol / 20 counts as evaluated)."""
    p = np.unique(np.asarray(p, dtype=float))
    if p.size == 0:
        return p
    i = np.clip(np.searchsorted(b.x, p), 1, b.x.size - 1)
    near = np.minimum(np.abs(p - b.x[i - 1]), np.abs(p - b.x[i]))
    return p[near > tol / 20]


def _insert(b: _Bracket, p: FloatArray, y: FloatArray, pos: FloatArray) -> None:
    x = np.concatenate([b.x, p])
    order = np.argsort(x, kind="stable")
    b.x, b.y, b.pos = x[order], np.concatenate([b.y, y])[order], np.concatenate([b.pos, pos])[order]


def _located(brackets: list[_Bracket], cvs: list[Curve], train: str, tol: float):
    """The maxima found, one per curve and location (those within 2 tol merged)."""
    found: dict[int, list[RefinedPeak]] = {}
    for b in brackets:
        if b.state == "outside":
            continue
        j = int(np.argmax(b.y))
        cv = cvs[b.curve]
        pk = RefinedPeak(
            train=train,
            quantity=cv.quantity,
            point_m=float(b.pos[j]),
            deck=cv.deck,
            speed=float(b.x[j]),
            value=float(b.y[j]),
            grid_speed=b.grid_speed,
            grid_value=b.grid_value,
            converged=b.state != "max_iter",
        )
        same = [p for p in found.setdefault(b.curve, []) if abs(p.speed - pk.speed) <= 2 * tol]
        if same:
            if pk.value > same[0].value:
                found[b.curve][found[b.curve].index(same[0])] = pk
        else:
            found[b.curve].append(pk)
    return [p for ci in sorted(found) for p in sorted(found[ci], key=lambda p: p.speed)]
