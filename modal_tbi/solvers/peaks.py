"""Peak search over time on exact modal solutions.

Peaks
-----
The maximum over time is found by bound-and-refine on the exact solution: a rigorous upper
bound of ``|y(t)|`` on each inter-event interval (sum of the moduli of its terms) is compared
with a lower bound from a few exact evaluations; only intervals whose bound exceeds it are
sampled (``samples_per_period`` per period of the fastest contributing component), and the best
samples are polished by Newton's method on the exact derivative.  The free vibration after the
last axle leaves is followed until its bound (decaying as ``exp(-zeta omega t)``) falls below the
peak found, so a late peak cannot be missed.  (Undamped bridges: followed for ``tail_periods``
periods of f1.)

The result type of every solver, `PeakResult`, is in `peak_result` (importable from here too).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from .._numeric import parabolic_peak as parabolic_peak  # re-exported: its home until it moved
from ..errors import InvalidModelError
from ..modes import ModeShapes
from . import _compiled
from .moving_forces import _EXP_CLIP, MAX_SAMPLES, ModalSolution, _chunks, _homogeneous
from .peak_result import PeakResult as PeakResult  # re-exported: its home until it moved

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


@dataclass(frozen=True)
class PeakSearch:
    """Result of `peaks`: maxima of |y| over time per speed and output point.

    Attributes
    ----------
    value : (n_v, n_obs)   max |y| [m or m/s^2]
    time : (n_v, n_obs)    time of the maximum [s] (t = 0: first axle enters)
    """

    value: FloatArray
    time: FloatArray


def _interval_bounds(
    sol: ModalSolution,
    phi_obs: FloatArray,
    orders: tuple[int, ...],
    dur: FloatArray,
    mid: dict[int, FloatArray] | None = None,
) -> dict[int, FloatArray]:
    """Upper bounds of |y^(p)| on every interval: p -> (n_v, n_ev, n_obs).

    The smaller of the sum of the terms' moduli (`_modulus_bounds`) and, on a forced interval
    [0, d] whose end is continuous in y^(p), the bound of a C2 function by its end values,
    ``max(|y(0)|, |y(d)|) + d^2 / 8 max |y^(p+2)|`` (the linear interpolant plus its error
    bound), with the exact start values of this and the next interval (no exponential: tau = 0)
    and the modulus bound of y^(p+2); with the exact midpoint values `mid` (p -> (n_v,
    n_ev - 1, n_obs), `_coarse_lower_bound`) on each half, ``max(|y(0)|, |y(d/2)|, |y(d)|) +
    d^2 / 32 max |y^(p+2)|``.  The second is what prunes where the modes cancel at a
    point (a continuous beam's span away from the load: the moduli add up to ten times the
    response there).  y and y' are continuous at every event; y'' and higher only where the
    modal forces do not jump (`ModalSolution.force_jump`).
    """
    wanted = tuple(sorted(set(orders) | {p + 2 for p in orders}))
    use = _compiled.default() if sol.compiled is None else bool(sol.compiled)
    if use:
        mods, starts = _compiled.interval_moduli(
            sol._cA,  # type: ignore[attr-defined]
            sol._cB,  # type: ignore[attr-defined]
            sol._cs0,  # type: ignore[attr-defined]
            sol._cmu,  # type: ignore[attr-defined]
            np.ascontiguousarray(dur),
            np.asarray(wanted, dtype=np.int64),
            np.asarray(orders, dtype=np.int64),
        )
        aphi = np.abs(phi_obs)
        crude = {p: _project(mods[j], aphi) for j, p in enumerate(wanted)}
        start = {p: np.abs(_project(starts[j], phi_obs)) for j, p in enumerate(orders)}
    else:
        crude = _modulus_bounds(sol, phi_obs, wanted, dur)
        start = _start_values(sol, phi_obs, orders)
    jump = np.ones(sol.events.pos.size, dtype=bool) if sol.force_jump is None else sol.force_jump
    d2 = (dur[:, :-1] ** 2 / (8.0 if mid is None else 32.0))[:, :, None]  # (n_v, n_ev - 1, 1)
    out = {}
    for p in orders:
        b = crude[p].copy()
        ends = np.maximum(start[p][:, :-1], start[p][:, 1:])
        if mid is not None:
            ends = np.maximum(ends, mid[p])
        tight = ends + d2 * crude[p + 2][:, :-1]
        valid = np.ones(jump.size - 1, dtype=bool) if p <= 1 else ~jump[1:]
        b[:, :-1] = np.where(valid[None, :, None], np.minimum(b[:, :-1], tight), b[:, :-1])
        out[p] = b
    return out


def _project(modal: FloatArray, phi: FloatArray) -> FloatArray:
    """(n_ev, n_v, n_m) modal values at the output points phi (n_obs, n_m): (n_v, n_ev, n_obs)."""
    return np.ascontiguousarray(np.matmul(modal, phi.T).transpose(1, 0, 2))


def _start_values(
    sol: ModalSolution, phi_obs: FloatArray, orders: tuple[int, ...]
) -> dict[int, FloatArray]:
    """|y^(p)| at the start of every interval (tau = 0): p -> (n_v, n_ev, n_obs)."""
    s = sol.s[None]  # (1, n_v, n_m)
    out = {}
    for p in orders:
        modal = (sol.A * s**p + (sol.B * (sol.mu[None] ** p)).sum(-1)).real  # (n_ev, n_v, n_m)
        out[p] = np.abs(np.einsum("evm,om->veo", modal, phi_obs))
    return out


def _modulus_bounds(
    sol: ModalSolution, phi_obs: FloatArray, orders: tuple[int, ...], dur: FloatArray
) -> dict[int, FloatArray]:
    """Upper bounds of |y^(p)| on every interval by the sum of the terms' moduli:
    p -> (n_v, n_ev, n_obs).

    ``|Re(a e^{s tau})| <= |a|`` (decaying) and ``|e^{mu tau}| <= max(1, e^{Re(mu) dur})``.
    """
    abs_s = np.abs(sol.s)[None]  # (1, n_v, n_m)
    absA = np.abs(sol.A)  # (n_ev, n_v, n_m)
    absB = np.abs(sol.B)  # (n_ev, n_v, n_m, n_k)
    grow_k = np.nonzero(np.any(sol.mu.real > 0, axis=(0, 1)))[0]
    if grow_k.size:
        rate = np.clip(sol.mu.real[:, :, grow_k], 0, None)  # (n_v, n_m, n_g)
        arg = np.minimum(rate[None] * dur.T[:, :, None, None], _EXP_CLIP)
        absB[..., grow_k] *= np.exp(arg)
    abs_mu = np.abs(sol.mu)[None]  # (1, n_v, n_m, n_k)
    phi = np.abs(phi_obs)
    out = {}
    for p in orders:
        modal = absA * abs_s**p + (absB * abs_mu**p).sum(-1)  # (n_ev, n_v, n_m)
        out[p] = np.einsum("evm,om->veo", modal, phi)
    return out


def _dense_samples(
    iv_s: NDArray[np.int_], ie_s: NDArray[np.int_], dur: FloatArray, h: float
) -> tuple[NDArray[np.int_], NDArray[np.int_], FloatArray, NDArray[np.int_]]:
    """Uniform samples (spacing <= h, both ends included) of the intervals (iv_s, ie_s)."""
    d = dur[iv_s, ie_s]
    n_pts = np.ceil(d / h).astype(int) + 1
    total = int(n_pts.sum())
    if total > MAX_SAMPLES:
        raise InvalidModelError(
            f"n_modes: the peak search would need {total:.3g} samples (highest component "
            f"{1 / (8 * h):.4g} Hz over {d.max():.3g} s): use fewer modes (n_modes or fmax), "
            "fewer speeds per call, or give the bridge some damping"
        )
    iv_f = np.repeat(iv_s, n_pts)
    ie_f = np.repeat(ie_s, n_pts)
    start = np.repeat(np.cumsum(n_pts) - n_pts, n_pts)
    k = np.arange(total) - start
    tau_f = np.repeat(d / np.maximum(n_pts - 1, 1), n_pts) * k
    block = np.repeat(np.arange(iv_s.size), n_pts)
    return iv_f, ie_f, tau_f, block


def _abs_response(
    sol: ModalSolution,
    phi_obs: FloatArray,
    iv: NDArray[np.int_],
    ie: NDArray[np.int_],
    tau: FloatArray,
    orders: tuple[int, ...],
) -> dict[int, FloatArray]:
    """|y^(p)| at the output points for a flat list of samples: p -> (N, n_obs)."""
    n_m = sol.s.shape[1]
    out = {p: np.empty((iv.size, phi_obs.shape[0])) for p in orders}
    for sl in _chunks(iv.size, n_m):
        vals = sol.evaluate(iv[sl], ie[sl], tau[sl], orders)
        for p, q in zip(orders, vals, strict=True):
            np.abs(np.matmul(q, phi_obs.T, out=out[p][sl]), out=out[p][sl])
    return out


@dataclass(frozen=True, eq=False)
class _Samples:
    """A flat list of samples (speed iv, interval ie, local time tau) and |y^(p)| at them.

    ``block`` numbers the sampled intervals: consecutive samples of one block are neighbours
    in time (local maxima are searched within a block only).
    """

    iv: NDArray[np.int_]
    ie: NDArray[np.int_]
    tau: FloatArray
    block: NDArray[np.int_]
    ay: dict[int, FloatArray]  # p -> (N, n_obs); empty for a merged index set


@dataclass(frozen=True, eq=False)
class _Grid:
    """Time scales of a search: event times, interval durations and the sample spacing."""

    t_ev: FloatArray  # (n_v, n_ev) event times [s]
    dur: FloatArray  # (n_v, n_ev) interval durations [s]; the last (free vibration) is set later
    sig_min: float  # slowest modal decay rate [1/s]
    h: float  # sample spacing [s]
    T1: float  # period of the first mode [s]


def contributing_modes(phi_obs: FloatArray) -> NDArray[np.bool_]:
    """(n_m,) the modes that move some output point (|phi| above 1e-12 of the largest)."""
    scale = max(float(np.abs(phi_obs).max(initial=0.0)), 1e-300)
    return np.any(np.abs(phi_obs) > 1e-12 * scale, axis=0)


def _contributing(sol: ModalSolution, phi_obs: FloatArray) -> tuple[ModalSolution, FloatArray]:
    """Drop the modes that vanish at every output point (e.g. antisymmetric ones at midspan)."""
    contributing = contributing_modes(phi_obs)
    if not np.all(contributing):
        sol = sol.select_modes(contributing)
        phi_obs = phi_obs[:, contributing]
    return sol, phi_obs


def _grid(sol: ModalSolution, samples_per_period: float) -> _Grid:
    """Event times, durations (free vibration 0 for now) and the spacing of dense samples."""
    t_ev = sol.event_times()  # (n_v, n_ev)
    dur = np.zeros_like(t_ev)
    dur[:, :-1] = np.diff(t_ev, axis=1)
    sigma = -sol.s.real[0]
    omega_n = np.abs(sol.s[0])
    w1 = omega_n.min()
    sig_min = sigma.min()
    w_hi = max(omega_n.max(), np.abs(sol.mu.imag).max())  # fastest component [rad/s]
    h = 2 * np.pi / w_hi / samples_per_period  # sample spacing [s]
    T1 = 2 * np.pi / w1
    return _Grid(t_ev=t_ev, dur=dur, sig_min=sig_min, h=h, T1=T1)


def _coarse_lower_bound(
    sol: ModalSolution, phi_obs: FloatArray, orders: tuple[int, ...], grid: _Grid
) -> tuple[dict[int, FloatArray], FloatArray, dict[int, FloatArray]]:
    """Step 1a: one exact evaluation per interval (its midpoint) and a probe of the free vibration.

    Returns the lower bound ``low`` of max |y^(p)| (p -> (n_v, n_obs)), a score of every
    forced interval (n_v, n_ev - 1): its midpoint value relative to ``low``, over the orders
    and output points, and the midpoint values |y^(p)| (p -> (n_v, n_ev - 1, n_obs)).
    """
    n_v = sol.s.shape[0]
    n_ev = sol.events.pos.size
    n_obs = phi_obs.shape[0]
    iv_m: NDArray[np.int_]
    ie_m: NDArray[np.int_]
    iv_m, ie_m = np.meshgrid(np.arange(n_v), np.arange(n_ev - 1), indexing="ij")
    iv_m, ie_m = iv_m.ravel(), ie_m.ravel()
    tau_m = 0.5 * grid.dur[iv_m, ie_m]
    probe = np.linspace(0.0, grid.T1, 9)
    iv0 = np.concatenate([iv_m, np.repeat(np.arange(n_v), probe.size)])
    ie0 = np.concatenate([ie_m, np.full(n_v * probe.size, n_ev - 1)])
    tau0 = np.concatenate([tau_m, np.tile(probe, n_v)])
    y0 = _abs_response(sol, phi_obs, iv0, ie0, tau0, orders)
    lower = {}
    mids = {}
    score = np.zeros((n_v, n_ev - 1))
    for p in orders:
        lower[p] = np.zeros((n_v, n_obs))
        lower[p] = np.maximum(lower[p], _group_max(iv0, y0[p], n_v)[0])
        mid = y0[p][: iv_m.size].reshape(n_v, n_ev - 1, n_obs)
        mids[p] = mid
        score = np.maximum(score, (mid / np.maximum(lower[p][:, None, :], 1e-300)).max(-1))
    return lower, score, mids


def _promising_intervals(
    score: FloatArray,
    bounds: dict[int, FloatArray],
    lower: dict[int, FloatArray],
    orders: tuple[int, ...],
) -> NDArray[np.bool_]:
    """Step 1b: per speed, the intervals with the best midpoints and with the largest bounds.

    Sampling these first raises ``low`` close to the maximum, so that few other intervals
    remain whose bound reaches it.  Returns a mask (n_v, n_ev).
    """
    n_v, n_forced = score.shape
    k_top = min(2, n_forced)
    picks = [np.argsort(-score, axis=1)[:, :k_top]]
    for p in orders:
        rel = (bounds[p][:, :-1, :] / np.maximum(lower[p][:, None, :], 1e-300)).max(-1)
        picks.append(np.argsort(-rel, axis=1)[:, :k_top])
    done = np.zeros((n_v, n_forced + 1), dtype=bool)
    for pk in picks:
        done[np.arange(n_v)[:, None], pk] = True
    return done


def _sample(
    sol: ModalSolution,
    phi_obs: FloatArray,
    orders: tuple[int, ...],
    grid: _Grid,
    iv_s: NDArray[np.int_],
    ie_s: NDArray[np.int_],
    compiled: bool = False,
) -> _Samples:
    """Dense samples of the intervals (iv_s, ie_s) and |y^(p)| at them (`compiled`: by
    `_compiled.dense_abs`, else `_abs_response`, the reference)."""
    iv_f, ie_f, tau_f, blk = _dense_samples(iv_s, ie_s, grid.dur, grid.h)
    if compiled and iv_s.size:
        d = grid.dur[iv_s, ie_s]
        n_pts = np.ceil(d / grid.h).astype(np.int64) + 1
        dh = d / np.maximum(n_pts - 1, 1)
        vals = _compiled.dense_abs(
            np.ascontiguousarray(iv_s, dtype=np.int64),
            np.ascontiguousarray(ie_s, dtype=np.int64),
            n_pts,
            dh,
            sol._cA,  # type: ignore[attr-defined]
            sol._cB,  # type: ignore[attr-defined]
            sol._cs0,  # type: ignore[attr-defined]
            sol._cmu,  # type: ignore[attr-defined]
            sol._active,  # type: ignore[attr-defined]
            np.ascontiguousarray(phi_obs, dtype=float),
            np.asarray(orders, dtype=np.int64),
        )
        ay = dict(zip(orders, vals, strict=True))
    else:
        ay = _abs_response(sol, phi_obs, iv_f, ie_f, tau_f, orders)
    return _Samples(iv=iv_f, ie=ie_f, tau=tau_f, block=blk, ay=ay)


def _sample_above(
    sol: ModalSolution,
    phi_obs: FloatArray,
    orders: tuple[int, ...],
    grid: _Grid,
    iv_s: NDArray[np.int_],
    ie_s: NDArray[np.int_],
    floor: dict[int, FloatArray],
) -> _Samples:
    """Dense samples of the intervals (iv_s, ie_s) of an envelope search, keeping only those
    whose bound over all points, ``sum_m max_o |phi_om| |q_m^(p)|``, reaches ``floor[p]`` (n_v,)
    for some order: the others can be neither the best sample nor a Newton start of any point
    (`peaks`).  A block is split where samples were dropped, so that local maxima are only
    compared with true neighbours (a split can only add Newton starts)."""
    iv_f, ie_f, tau_f, blk = _dense_samples(iv_s, ie_s, grid.dur, grid.h)
    phi_max = np.abs(phi_obs).max(axis=0)  # (n_m,)
    kept: list[NDArray[np.int_]] = []
    parts: dict[int, list[FloatArray]] = {p: [] for p in orders}
    for sl in _chunks(iv_f.size, sol.s.shape[1]):
        vals = sol.evaluate(iv_f[sl], ie_f[sl], tau_f[sl], orders)
        keep = np.zeros(sl.stop - sl.start, dtype=bool)
        for p, q in zip(orders, vals, strict=True):
            keep |= np.abs(q) @ phi_max >= floor[p][iv_f[sl]]
        idx = np.flatnonzero(keep)
        kept.append(sl.start + idx)
        for p, q in zip(orders, vals, strict=True):
            parts[p].append(np.abs(q[idx] @ phi_obs.T))
    k = np.concatenate(kept) if kept else np.zeros(0, dtype=int)
    n_obs = phi_obs.shape[0]
    ay = {p: np.concatenate(v) if v else np.zeros((0, n_obs)) for p, v in parts.items()}
    new_block = np.r_[True, (np.diff(k) != 1) | (blk[k][1:] != blk[k][:-1])] if k.size else k
    return _Samples(iv=iv_f[k], ie=ie_f[k], tau=tau_f[k], block=np.cumsum(new_block), ay=ay)


def _tail_length(
    bounds: dict[int, FloatArray],
    lower: dict[int, FloatArray],
    orders: tuple[int, ...],
    grid: _Grid,
    tail_periods: float,
) -> FloatArray:
    """Step 2a: length of the free vibration to search, per speed (n_v,).

    Its bound decays as ``exp(-sig_min tau)``: past ``log(bound / low) / sig_min`` it cannot
    reach ``low`` (capped at max(tail_periods, 200) periods of f1).  Undamped: `tail_periods`.
    """
    n_v = grid.t_ev.shape[0]
    tail_len = np.zeros(n_v)
    for p in orders:
        b0 = bounds[p][:, -1, :]
        ratio = b0 / np.maximum(lower[p], 1e-300)
        if grid.sig_min > 0:
            need = (np.log(np.maximum(ratio, 1.0)) / grid.sig_min).max(axis=1)
            need = np.minimum(need, grid.T1 * max(tail_periods, 200.0))
        else:
            need = np.full(n_v, grid.T1 * tail_periods)
        tail_len = np.maximum(tail_len, need)
    return tail_len


def _intervals_reaching(
    bounds: dict[int, FloatArray],
    lower: dict[int, FloatArray],
    orders: tuple[int, ...],
    shape: tuple[int, int],
) -> NDArray[np.bool_]:
    """Step 2b: every interval whose rigorous bound reaches ``low`` (the others cannot hold the
    maximum), plus the free vibration (at least its first instant) for every speed."""
    select = np.zeros(shape, dtype=bool)
    for p in orders:
        select |= np.any(bounds[p] >= lower[p][:, None, :] * (1 - 1e-12), axis=2)
    select[:, -1] = True
    return select


def _group_max(
    rows: NDArray[np.int_], y: FloatArray, n_rows: int
) -> tuple[FloatArray, NDArray[np.int_]]:
    """Per row index (speed), the maximum of the samples `y` (N, n_obs) with that row, and the
    index of its first occurrence (N where a row has no sample; its maximum is then -1).

    The same as ``np.maximum.at`` / ``np.minimum.at`` over the rows, by a stable sort and
    ``reduceat`` (the unbuffered ``.at`` loops dominated searches over many output points), or
    by `_compiled.group_max` in one pass where the kernels are on."""
    n_obs = y.shape[1]
    total = rows.size
    if total and _compiled.default():  # one pass, no sort (the same result: exact selection)
        return _compiled.group_max(
            np.ascontiguousarray(rows, dtype=np.int64), np.ascontiguousarray(y), int(n_rows)
        )
    value = np.full((n_rows, n_obs), -1.0)
    first = np.full((n_rows, n_obs), total)
    if total == 0:
        return value, first
    if np.all(rows[1:] >= rows[:-1]):  # the samples of a stage come sorted by speed
        order, rs, ys = np.arange(total), rows, y
    else:
        order = np.argsort(rows, kind="stable")
        rs, ys = rows[order], y[order]
    starts = np.flatnonzero(np.r_[True, rs[1:] != rs[:-1]])
    present = rs[starts]
    value[present] = np.maximum.reduceat(ys, starts, axis=0)
    grp = np.repeat(np.arange(starts.size), np.diff(np.r_[starts, total]))
    idx = np.where(ys == value[present][grp], order[:, None], total)
    first[present] = np.minimum.reduceat(idx, starts, axis=0)
    return value, first


def _best_samples(
    stages: list[tuple[_Samples, FloatArray]], n_v: int, t_ev: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Step 3a: the largest sample per speed and point over the sample stages (samples and
    their |y|), and the time of its first occurrence (stages in order)."""
    value = np.full((n_v, stages[0][1].shape[1]), -1.0)
    time = np.zeros_like(value)
    for smp, ay in stages:
        if smp.iv.size == 0:
            continue
        v_k, first = _group_max(smp.iv, ay, n_v)
        first = np.minimum(first, smp.iv.size - 1)  # a speed without samples here keeps -1
        t_k = t_ev[smp.iv[first], smp.ie[first]] + smp.tau[first]
        better = v_k > value
        value = np.where(better, v_k, value)
        time = np.where(better, t_k, time)
    return value, time


def _nonzero2(mask: NDArray[np.bool_]) -> tuple[NDArray[np.int_], NDArray[np.int_]]:
    """``np.nonzero`` of a 2-d mask, typed as the pair it is."""
    return cast("tuple[NDArray[np.int_], NDArray[np.int_]]", np.nonzero(mask))


def _newton_candidates(
    smp: _Samples, ay: FloatArray, value: FloatArray, samples_per_period: float
) -> tuple[NDArray[np.int_], NDArray[np.int_]]:
    """Step 3b: local maxima (within one block) within ``1.5 (1 - cos(pi / samples_per_period))``
    of the best sample `value` (n_v, n_obs, or (n_v, 1) for the deck envelope): (sample index,
    output point) of every Newton start."""
    blk = smp.block
    same = np.zeros(smp.iv.size, dtype=bool)
    same[1:] = blk[1:] == blk[:-1]
    loc = np.ones_like(ay, dtype=bool)
    loc[1:] &= ~same[1:, None] | (ay[1:] >= ay[:-1])
    loc[:-1] &= ~same[1:, None] | (ay[:-1] >= ay[1:])
    loc &= ay >= (1.0 - 1.5 * _delta(samples_per_period)) * value[smp.iv]
    return _nonzero2(loc)


def _delta(samples_per_period: float) -> float:
    """Largest relative shortfall of the best sample below a sinusoid's maximum, 1 - cos(pi/n)."""
    return 1.0 - math.cos(math.pi / samples_per_period)


def _locate(pos: FloatArray, t: FloatArray, v: FloatArray) -> tuple[NDArray[np.int_], FloatArray]:
    """Interval and local time of absolute times `t` at speeds `v`."""
    ie = np.clip(np.searchsorted(pos, t * v, side="right") - 1, 0, pos.size - 1)
    return ie, t - pos[ie] / v


#: a Newton step shorter than this fraction of the sample spacing ends a candidate's search
CONVERGED_STEP = 1e-7


def _newton_polish(
    sol: ModalSolution,
    phi_c: FloatArray,
    p: int,
    civ: NDArray[np.int_],
    cie: NDArray[np.int_],
    tau: FloatArray,
    t_c: FloatArray,
    h: float,
    newton_steps: int,
) -> tuple[FloatArray, FloatArray]:
    """Step 3c: Newton's method on the exact derivative from each candidate (speed civ,
    interval cie, local time tau = absolute time t_c; shapes phi_c (Nc, n_m)).

    Returns the best |y^(p)| met on the way and its time, per candidate.  Newton runs in
    absolute time; the interval is looked up again at every iterate so that a maximum just
    across an event is reached from either side.  Steps are limited to one sample spacing h.
    """
    pos = sol.events.pos
    # one evaluation per iterate gives its value (for the best met) and the two derivatives
    # of the next step (the exponentials are shared by the three orders)
    d0, d1, d2 = sol.evaluate(civ, cie, tau, (p, p + 1, p + 2))
    y = np.einsum("nm,nm->n", d0, phi_c)
    sgn = np.sign(y)
    bestv = np.abs(y)
    bestt = t_c.copy()
    # the candidates still moving: a Newton step below CONVERGED_STEP h leaves the value
    # unchanged to rounding (its gain is ~ step^2 |y''|), so the candidate stops there
    live = np.arange(civ.size)
    t_l, phi_l = t_c, phi_c
    for it in range(newton_steps):
        g1 = np.einsum("nm,nm->n", d1, phi_l) * sgn[live]
        g2 = np.einsum("nm,nm->n", d2, phi_l) * sgn[live]
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(g2 < 0, -g1 / g2, np.sign(g1) * 0.25 * h)
        step = np.clip(np.nan_to_num(step), -h, h)
        moving = np.abs(step) > CONVERGED_STEP * h
        if not moving.all():
            live, step, t_l, phi_l = live[moving], step[moving], t_l[moving], phi_l[moving]
            if live.size == 0:
                break
        t_l = np.maximum(t_l + step, 0.0)
        ie_c, tau_c = _locate(pos, t_l, sol.speeds[civ[live]])
        orders = (p,) if it == newton_steps - 1 else (p, p + 1, p + 2)
        d0, *rest = sol.evaluate(civ[live], ie_c, tau_c, orders)
        if rest:
            d1, d2 = rest
        yv = np.abs(np.einsum("nm,nm->n", d0, phi_l))
        better = yv > bestv[live]
        bestv[live[better]] = yv[better]
        bestt[live[better]] = t_l[better]
    return bestv, bestt


def _order_peaks(
    sol: ModalSolution,
    phi_obs: FloatArray,
    p: int,
    stages: list[tuple[_Samples, FloatArray]],
    grid: _Grid,
    samples_per_period: float,
    newton_steps: int,
    envelope: NDArray[np.bool_] | None = None,
) -> PeakSearch:
    """Step 3: maxima of |y^(p)| from the sample stages (samples and their |y^(p)|), polished by
    Newton where it finds more.

    At the `envelope` points only the candidates that may hold the maximum over all points are
    polished (`peaks`)."""
    n_v = sol.s.shape[0]
    value, time = _best_samples(stages, n_v, grid.t_ev)
    ref = value
    if envelope is not None:
        ref = np.where(envelope[None, :], value.max(axis=1, keepdims=True), value)
    picks = []
    for smp, ay in stages:
        gidx, gobs = _newton_candidates(smp, ay, ref, samples_per_period)
        picks.append((smp.iv[gidx], smp.ie[gidx], smp.tau[gidx], gobs))
    civ, cie, tau_c, gobs = (np.concatenate(a) for a in zip(*picks, strict=True))
    if civ.size:
        t_c = grid.t_ev[civ, cie] + tau_c
        bestv, bestt = _newton_polish(
            sol, phi_obs[gobs], p, civ, cie, tau_c, t_c, grid.h, newton_steps
        )
        cur = np.full(value.shape, -1.0)
        np.maximum.at(cur, (civ, gobs), bestv)
        upd = cur > value
        if np.any(upd):
            win = np.nonzero(upd[civ, gobs] & (bestv == cur[civ, gobs]))[0]
            time[civ[win], gobs[win]] = bestt[win]
            value = np.where(upd, cur, value)
    if envelope is not None:
        value, time = _envelope_band(value, time, samples_per_period, envelope)
    return PeakSearch(value=value, time=time)


def _envelope_mask(envelope: bool | NDArray[np.bool_], n_obs: int) -> NDArray[np.bool_] | None:
    """The points of an envelope search as a mask (n_obs,), or None (no envelope search)."""
    if isinstance(envelope, bool | np.bool_):
        return np.ones(n_obs, dtype=bool) if envelope and n_obs > 1 else None
    mask = np.asarray(envelope, dtype=bool)
    if mask.shape != (n_obs,):
        raise InvalidModelError(f"envelope: a mask of {n_obs} output points, got {mask.shape}")
    return mask if mask.any() else None


def _join_points(mask: NDArray[np.bool_], a: PeakSearch, b: PeakSearch) -> PeakSearch:
    """The search `a` of the points `mask` and `b` of the others, as one (n_v, n_obs)."""
    value = np.empty((a.value.shape[0], mask.size))
    time = np.empty_like(value)
    value[:, mask], value[:, ~mask] = a.value, b.value
    time[:, mask], time[:, ~mask] = a.time, b.time
    return PeakSearch(value=value, time=time)


def _band(samples_per_period: float) -> float:
    """The relative band of an envelope search, ``(1 - 1.5 delta) / (1 - delta)``."""
    d = _delta(samples_per_period)
    return (1.0 - 1.5 * d) / (1.0 - d)


def _envelope_floor(
    lower: FloatArray, samples_per_period: float, envelope: NDArray[np.bool_]
) -> FloatArray:
    """The pruning floor of an envelope search (n_v, n_obs): at the `envelope` points the band
    below the largest lower bound over the points (every point whose maximum is within the band
    of the envelope has its own maximum at or above it, so no interval that may hold it is
    skipped), at the others their own lower bound."""
    floor = lower.max(axis=1, keepdims=True) * _band(samples_per_period)
    return np.where(envelope[None, :], floor, lower)


def _envelope_band(
    value: FloatArray, time: FloatArray, samples_per_period: float, envelope: NDArray[np.bool_]
) -> tuple[FloatArray, FloatArray]:
    """The points of an envelope search whose maxima are as exact as a point-by-point search's:
    those within ``(1 - 1.5 delta) / (1 - delta)`` of the maximum over the points (their best
    sample is within the Newton band of the envelope's) and every point not in `envelope`; NaN
    elsewhere (not searched)."""
    keep = ~envelope[None, :] | (
        value >= value.max(axis=1, keepdims=True) * _band(samples_per_period)
    )
    return np.where(keep, value, np.nan), np.where(keep, time, np.nan)


def peaks(
    sol: ModalSolution,
    phi_obs: FloatArray,
    orders: tuple[int, ...] = (0, 2),
    samples_per_period: float = 8.0,
    tail_periods: float = 20.0,
    newton_steps: int = 5,
    envelope: bool | NDArray[np.bool_] = False,
    compiled: bool | None = None,
) -> dict[int, PeakSearch]:
    """Maxima over time of the deck response derivatives of the given orders.

    Parameters
    ----------
    sol : ModalSolution
    phi_obs : (n_obs, n_m)
        Mode shapes at the output points.
    orders : tuple of int
        0 = displacement, 2 = acceleration.
    samples_per_period : float
        Samples per period of the fastest contributing component in refined intervals.
    tail_periods : float
        Free-vibration length, in periods of the first mode, when the bridge is undamped.
    newton_steps : int
        Newton iterations polishing each candidate maximum.
    envelope : bool or (n_obs,) bool array
        True (all points) or a mask of the points where to search the maximum over the points (the deck envelope, e.g. ``deck_max``) rather
        than the maximum at every point: intervals and Newton candidates are pruned against the
        best value over the points, so a point far below the envelope costs nearly nothing.  The
        maximum over the points is the same as a point-by-point search's; points whose maximum
        is not within ``(1 - 1.5 delta) / (1 - delta)`` (``delta = 1 - cos(pi /
        samples_per_period)``, 0.96 at 8 samples) of it are NaN (not searched).  The points
        outside the mask are searched as without `envelope`.
    compiled : bool, optional
        Evaluate with the compiled kernels (`_compiled.dense_abs` for the dense samples,
        `_compiled.evaluate` for the others; need numba; default: where numba is installed)
        instead of numpy (the reference; both give the same numbers to rounding).

    Notes
    -----
    1. A lower bound ``low`` of max |y| from one exact evaluation per interval, then from
       dense samples of the few most promising intervals per speed.
    2. Every interval whose rigorous upper bound reaches ``low`` is sampled densely; the
       others cannot hold the maximum.  The free vibration is followed until its decaying
       bound falls below ``low``.
    3. Local maxima within ``1.5 (1 - cos(pi / samples_per_period))`` of the best sample are polished
       by Newton's method on the exact derivative.
    """
    if compiled is not None and sol.compiled != compiled:  # every evaluation of the search
        sol = replace(sol, compiled=bool(compiled))
    env = _envelope_mask(envelope, phi_obs.shape[0])
    if env is not None and not env.all():  # the other points searched on their own
        kw: dict[str, Any] = dict(
            orders=orders, samples_per_period=samples_per_period, tail_periods=tail_periods
        )
        kw.update(newton_steps=newton_steps, compiled=compiled)
        parts = (peaks(sol, phi_obs[env], **kw, envelope=True), peaks(sol, phi_obs[~env], **kw))
        return {p: _join_points(env, parts[0][p], parts[1][p]) for p in orders}
    scale = max(float(np.abs(phi_obs).max(initial=0.0)), 1e-300)
    still = ~np.any(np.abs(phi_obs) > 1e-12 * scale, axis=1)  # at a node of every mode
    if np.any(still) and not np.all(still):  # y = 0 there: search only the others (a zero
        # maximum would make every interval's bound reach it and the search sample them all)
        kw = dict(orders=orders, samples_per_period=samples_per_period, tail_periods=tail_periods)
        kw.update(newton_steps=newton_steps, compiled=compiled, envelope=env is not None)
        moving = peaks(sol, phi_obs[~still], **kw)
        zero = np.zeros((sol.s.shape[0], int(still.sum())))
        rest = PeakSearch(value=zero, time=zero.copy())
        return {p: _join_points(~still, moving[p], rest) for p in orders}
    sol, phi_obs = _contributing(sol, phi_obs)
    if sol.s.shape[1] == 0:  # every point at a node of every mode (e.g. a support): y = 0
        zero = np.zeros((sol.s.shape[0], phi_obs.shape[0]))
        return {p: PeakSearch(value=zero, time=zero.copy()) for p in orders}
    grid = _grid(sol, samples_per_period)
    # 1. lower bound: midpoints and free-vibration probe, then the most promising intervals
    lower, score, mids = _coarse_lower_bound(sol, phi_obs, orders, grid)
    bounds = _interval_bounds(sol, phi_obs, orders, grid.dur, mids)  # p -> (n_v, n_ev, n_obs)
    done = _promising_intervals(score, bounds, lower, orders)
    use = _compiled.default() if compiled is None else bool(compiled)
    first = _sample(sol, phi_obs, orders, grid, *_nonzero2(done), compiled=use)
    for p in orders:
        lower[p] = np.maximum(lower[p], _group_max(first.iv, first.ay[p], lower[p].shape[0])[0])
    env = _envelope_mask(envelope, phi_obs.shape[0])
    start = None
    if env is not None:  # prune against the band below the best value over the points
        if env.all():  # samples below any Newton start's threshold are dropped
            start = {
                p: (1 - 1.5 * _delta(samples_per_period)) * lo.max(1) for p, lo in lower.items()
            }
        lower = {p: _envelope_floor(lo, samples_per_period, env) for p, lo in lower.items()}
    # 2. the free vibration's length, then every other interval that may hold the maximum
    grid.dur[:, -1] = _tail_length(bounds, lower, orders, grid, tail_periods)
    select = _nonzero2(_intervals_reaching(bounds, lower, orders, done.shape) & ~done)
    if start is None:
        second = _sample(sol, phi_obs, orders, grid, *select, compiled=use)
    else:
        second = _sample_above(sol, phi_obs, orders, grid, *select, start)
    # 3. maxima of all samples, Newton polish
    out: dict[int, PeakSearch] = {}
    for p in orders:
        stages = [(first, first.ay[p]), (second, second.ay[p])]
        out[p] = _order_peaks(sol, phi_obs, p, stages, grid, samples_per_period, newton_steps, env)
    return out


def free_vibration_history(
    ms: ModeShapes, zeta: FloatArray, q0: FloatArray, qd0: FloatArray, tau: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """The exact modal free vibration from the state (q0, qd0) (n_m,) at the times `tau` after
    it (n_t,): q and q'' (n_m, n_t) (each mode a damped oscillator, as `free_vibration_peaks`)."""
    w = ms.omega
    s = -zeta * w + 1j * w * np.sqrt(1 - zeta**2)
    X = _homogeneous(s, np.asarray(q0, dtype=float), np.asarray(qd0, dtype=float))
    e = X[:, None] * np.exp(s[:, None] * np.asarray(tau, dtype=float)[None, :])
    return e.real, (e * (s**2)[:, None]).real


def free_vibration_peaks(
    ms: ModeShapes,
    zeta: FloatArray,
    q0: FloatArray,
    qd0: FloatArray,
    phi_obs: FloatArray,
    floor: dict[int, FloatArray],
    samples_per_period: float = 16.0,
    max_periods: float = 200.0,
) -> dict[int, tuple[FloatArray, FloatArray]]:
    """Peaks of the exact free vibration from (q0, qd0) (shape (n_v, n_m)) at the points.

    Returns p -> (value (n_v, n_obs), tau (n_v, n_obs)) for p = 0 (displacement) and 2.
    The window ends when the decaying bound sum |phi| |X| omega^p exp(-zeta omega tau) drops
    below `floor` (the forced-phase peak) for every point.
    """
    w = ms.omega
    wd = w * np.sqrt(1 - zeta**2)
    s = -zeta * w + 1j * wd
    X = _homogeneous(s, q0, qd0)  # Re(X e^{s t}) starts at q0 with slope qd0
    out = {}
    sig = (zeta * w).min()
    h = 2 * np.pi / w.max() / samples_per_period
    for p in (0, 2):
        Xp = X * s**p
        bound0 = np.abs(Xp) @ np.abs(phi_obs).T  # (n_v, n_obs)
        with np.errstate(divide="ignore"):
            ratio = np.max(bound0 / np.maximum(floor[p], 1e-300))
        T1 = 2 * np.pi / w.min()
        if sig > 0:
            length = min(max(math.log(max(ratio, 1.0)) / sig, h), max_periods * T1)
        else:
            length = 20 * T1
        tau = np.arange(0.0, length + h, h)
        val = np.zeros(bound0.shape)
        arg = np.zeros(bound0.shape)
        for sl in range(0, tau.size, 2000):
            tt = tau[sl : sl + 2000]
            y = (Xp[:, None, :] * np.exp(s[None, None, :] * tt[None, :, None])).real @ phi_obs.T
            ay = np.abs(y)  # (n_v, n_t, n_obs)
            i = np.argmax(ay, axis=1)
            m = np.take_along_axis(ay, i[:, None, :], axis=1)[:, 0, :]
            upd = m > val
            val = np.where(upd, m, val)
            arg = np.where(upd, tt[i], arg)
        out[p] = _polish_free(Xp, s, phi_obs, val, arg, h)
    return out


def _polish_free(
    Xp: ComplexArray,
    s: ComplexArray,
    phi_obs: FloatArray,
    val: FloatArray,
    tau: FloatArray,
    h: float,
) -> tuple[FloatArray, FloatArray]:
    """Newton's method on the exact free vibration ``Re(sum_m phi_om Xp_vm e^{s_m tau})`` from
    its best samples `tau` (n_v, n_obs), steps limited to the sample spacing `h`: the sampled
    maximum can be ``1 - cos(pi / samples_per_period)`` low (1.9 % at 16 samples)."""
    terms = Xp[:, None, :] * phi_obs[None, :, :]  # (n_v, n_obs, n_m)
    best_v, best_t = val.copy(), tau.copy()
    t = tau.copy()
    sgn = None
    for _ in range(6):
        e = terms * np.exp(s[None, None, :] * t[..., None])
        y0, y1, y2 = ((e * s**k).sum(-1).real for k in (0, 1, 2))
        sgn = np.sign(y0) if sgn is None else sgn
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(sgn * y2 < 0, -y1 / y2, sgn * np.sign(y1) * 0.25 * h)
        t = np.maximum(t + np.clip(np.nan_to_num(step), -h, h), 0.0)
        yv = np.abs((terms * np.exp(s[None, None, :] * t[..., None])).sum(-1).real)
        better = yv > best_v
        best_v, best_t = np.where(better, yv, best_v), np.where(better, t, best_t)
    return best_v, best_t
