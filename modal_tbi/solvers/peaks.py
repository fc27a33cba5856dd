"""Peak search over time on exact modal solutions, and the result type of every solver.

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

`PeakResult` is the one result type of every solver (moving forces, fixed-step and ivp
interaction): peaks and their times per speed and output point, plus the interaction outputs
(contact ratio, car-body acceleration) where the load model has them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..errors import InvalidModelError
from ..modes import ModeShapes
from .moving_forces import _EXP_CLIP, MAX_SAMPLES, ModalSolution, _chunks, _homogeneous

FloatArray = NDArray[np.float64]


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
    sol: ModalSolution, phi_obs: FloatArray, orders: tuple[int, ...], dur: FloatArray
) -> dict[int, FloatArray]:
    """Upper bounds of |y^(p)| on every interval: p -> (n_v, n_ev, n_obs).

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
    out: dict[int, list[FloatArray]] = {p: [] for p in orders}
    for sl in _chunks(iv.size, n_m):
        vals = sol.evaluate(iv[sl], ie[sl], tau[sl], orders)
        for p, q in zip(orders, vals, strict=True):
            out[p].append(np.abs(q @ phi_obs.T))
    n_obs = phi_obs.shape[0]
    return {p: (np.concatenate(v, axis=0) if v else np.zeros((0, n_obs))) for p, v in out.items()}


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


def _contributing(sol: ModalSolution, phi_obs: FloatArray) -> tuple[ModalSolution, FloatArray]:
    """Drop the modes that vanish at every output point (e.g. antisymmetric ones at midspan)."""
    contributing = np.any(np.abs(phi_obs) > 1e-12 * np.abs(phi_obs).max(), axis=0)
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
) -> tuple[dict[int, FloatArray], FloatArray]:
    """Step 1a: one exact evaluation per interval (its midpoint) and a probe of the free vibration.

    Returns the lower bound ``low`` of max |y^(p)| (p -> (n_v, n_obs)) and a score of every
    forced interval (n_v, n_ev - 1): its midpoint value relative to ``low``, over the orders
    and output points.
    """
    n_v = sol.s.shape[0]
    n_ev = sol.events.pos.size
    n_obs = phi_obs.shape[0]
    iv_m, ie_m = np.meshgrid(np.arange(n_v), np.arange(n_ev - 1), indexing="ij")
    iv_m, ie_m = iv_m.ravel(), ie_m.ravel()
    tau_m = 0.5 * grid.dur[iv_m, ie_m]
    probe = np.linspace(0.0, grid.T1, 9)
    iv0 = np.concatenate([iv_m, np.repeat(np.arange(n_v), probe.size)])
    ie0 = np.concatenate([ie_m, np.full(n_v * probe.size, n_ev - 1)])
    tau0 = np.concatenate([tau_m, np.tile(probe, n_v)])
    y0 = _abs_response(sol, phi_obs, iv0, ie0, tau0, orders)
    lower = {}
    score = np.zeros((n_v, n_ev - 1))
    for p in orders:
        lower[p] = np.zeros((n_v, n_obs))
        np.maximum.at(lower[p], iv0, y0[p])
        mid = y0[p][: iv_m.size].reshape(n_v, n_ev - 1, n_obs)
        score = np.maximum(score, (mid / np.maximum(lower[p][:, None, :], 1e-300)).max(-1))
    return lower, score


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
) -> _Samples:
    """Dense samples of the intervals (iv_s, ie_s) and |y^(p)| at them."""
    iv_f, ie_f, tau_f, blk = _dense_samples(iv_s, ie_s, grid.dur, grid.h)
    ay = _abs_response(sol, phi_obs, iv_f, ie_f, tau_f, orders)
    return _Samples(iv=iv_f, ie=ie_f, tau=tau_f, block=blk, ay=ay)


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


def _merge(first: _Samples, second: _Samples) -> _Samples:
    """The index set of both sample stages, blocks renumbered (values stay per stage)."""
    blk = np.concatenate(
        [first.block, second.block + (first.block.max() + 1 if first.block.size else 0)]
    )
    return _Samples(
        iv=np.concatenate([first.iv, second.iv]),
        ie=np.concatenate([first.ie, second.ie]),
        tau=np.concatenate([first.tau, second.tau]),
        block=blk,
        ay={},
    )


def _best_samples(
    smp: _Samples, ay: FloatArray, n_v: int, t_ev: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Step 3a: the largest sample per speed and point, and the time of its first occurrence."""
    n_obs = ay.shape[1]
    total = smp.iv.size
    value = np.full((n_v, n_obs), -1.0)
    obs_idx = np.broadcast_to(np.arange(n_obs), ay.shape)
    rows = np.broadcast_to(smp.iv[:, None], ay.shape)
    np.maximum.at(value, (rows, obs_idx), ay)
    first = np.full((n_v, n_obs), total)
    hit = ay == value[smp.iv]
    np.minimum.at(
        first, (rows[hit], obs_idx[hit]), np.broadcast_to(np.arange(total)[:, None], ay.shape)[hit]
    )
    time = t_ev[smp.iv[first], smp.ie[first]] + smp.tau[first]
    return value, time


def _newton_candidates(
    smp: _Samples, ay: FloatArray, value: FloatArray, samples_per_period: float
) -> tuple[NDArray[np.int_], NDArray[np.int_]]:
    """Step 3b: local maxima (within one block) within ``1.5 (1 - cos(pi / samples_per_period))``
    of the best sample: (sample index, output point) of every Newton start."""
    blk = smp.block
    same = np.zeros(smp.iv.size, dtype=bool)
    same[1:] = blk[1:] == blk[:-1]
    loc = np.ones_like(ay, dtype=bool)
    loc[1:] &= ~same[1:, None] | (ay[1:] >= ay[:-1])
    loc[:-1] &= ~same[1:, None] | (ay[:-1] >= ay[1:])
    delta = 1.0 - np.cos(np.pi / samples_per_period)
    loc &= ay >= (1.0 - 1.5 * delta) * value[smp.iv]
    return np.nonzero(loc)


def _locate(pos: FloatArray, t: FloatArray, v: FloatArray) -> tuple[NDArray[np.int_], FloatArray]:
    """Interval and local time of absolute times `t` at speeds `v`."""
    ie = np.clip(np.searchsorted(pos, t * v, side="right") - 1, 0, pos.size - 1)
    return ie, t - pos[ie] / v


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
    vc = sol.speeds[civ]
    y_start = np.einsum("nm,nm->n", sol.evaluate(civ, cie, tau, (p,))[0], phi_c)
    sgn = np.sign(y_start)
    bestv = np.abs(y_start)
    bestt = t_c.copy()
    for _ in range(newton_steps):
        ie_c, tau_c = _locate(pos, t_c, vc)
        d1, d2 = sol.evaluate(civ, ie_c, tau_c, (p + 1, p + 2))
        g1 = np.einsum("nm,nm->n", d1, phi_c) * sgn
        g2 = np.einsum("nm,nm->n", d2, phi_c) * sgn
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(g2 < 0, -g1 / g2, np.sign(g1) * 0.25 * h)
        step = np.clip(np.nan_to_num(step), -h, h)
        t_c = np.maximum(t_c + step, 0.0)
        ie_c, tau_c = _locate(pos, t_c, vc)
        yv = np.abs(np.einsum("nm,nm->n", sol.evaluate(civ, ie_c, tau_c, (p,))[0], phi_c))
        better = yv > bestv
        bestv = np.where(better, yv, bestv)
        bestt = np.where(better, t_c, bestt)
    return bestv, bestt


def _order_peaks(
    sol: ModalSolution,
    phi_obs: FloatArray,
    p: int,
    smp: _Samples,
    ay: FloatArray,
    grid: _Grid,
    samples_per_period: float,
    newton_steps: int,
) -> PeakSearch:
    """Step 3: maxima of |y^(p)| from the samples, polished by Newton where it finds more."""
    n_v = sol.s.shape[0]
    value, time = _best_samples(smp, ay, n_v, grid.t_ev)
    gidx, gobs = _newton_candidates(smp, ay, value, samples_per_period)
    if gidx.size:
        civ, cie = smp.iv[gidx], smp.ie[gidx]
        t_c = grid.t_ev[civ, cie] + smp.tau[gidx]
        bestv, bestt = _newton_polish(
            sol, phi_obs[gobs], p, civ, cie, smp.tau[gidx], t_c, grid.h, newton_steps
        )
        cur = np.full(value.shape, -1.0)
        np.maximum.at(cur, (civ, gobs), bestv)
        upd = cur > value
        if np.any(upd):
            win = np.nonzero(upd[civ, gobs] & (bestv == cur[civ, gobs]))[0]
            time[civ[win], gobs[win]] = bestt[win]
            value = np.where(upd, cur, value)
    return PeakSearch(value=value, time=time)


def peaks(
    sol: ModalSolution,
    phi_obs: FloatArray,
    orders: tuple[int, ...] = (0, 2),
    samples_per_period: float = 8.0,
    tail_periods: float = 20.0,
    newton_steps: int = 5,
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
    sol, phi_obs = _contributing(sol, phi_obs)
    grid = _grid(sol, samples_per_period)
    bounds = _interval_bounds(sol, phi_obs, orders, grid.dur)  # p -> (n_v, n_ev, n_obs)
    # 1. lower bound: midpoints and free-vibration probe, then the most promising intervals
    lower, score = _coarse_lower_bound(sol, phi_obs, orders, grid)
    done = _promising_intervals(score, bounds, lower, orders)
    first = _sample(sol, phi_obs, orders, grid, *np.nonzero(done))
    for p in orders:
        np.maximum.at(lower[p], first.iv, first.ay[p])
    # 2. the free vibration's length, then every other interval that may hold the maximum
    grid.dur[:, -1] = _tail_length(bounds, lower, orders, grid, tail_periods)
    select = _intervals_reaching(bounds, lower, orders, done.shape) & ~done
    second = _sample(sol, phi_obs, orders, grid, *np.nonzero(select))
    # 3. maxima of all samples, Newton polish
    smp = _merge(first, second)
    out: dict[int, PeakSearch] = {}
    for p in orders:
        ay = np.concatenate([first.ay[p], second.ay[p]], axis=0)  # (N, n_obs)
        out[p] = _order_peaks(sol, phi_obs, p, smp, ay, grid, samples_per_period, newton_steps)
    return out


@dataclass(frozen=True, eq=False)
class PeakResult:
    """Peaks of one load model over a set of speeds: the result type of every solver.

    Attributes
    ----------
    acceleration, displacement : (n_v, n_obs)   max |a| [m/s^2], max |w| [m] at the points
    acceleration_time, displacement_time : (n_v, n_obs)   time of the maxima [s]
    min_contact_ratio : (n_v,) or None   min over time and on-span wheels of F_j / P_j [-]
        (interaction models; None for moving forces)
    min_contact_axle : (n_v,) int or None   axle index of that minimum
    min_contact_x : (n_v,) or None   its position on the span [m]
    max_body_acc : (n_v,) or None   peak car-body (sprung mass) acceleration [m/s^2]
    n_steps : int   time steps (fixed-step), right-hand-side evaluations (ivp), 0 (exact MF)
    dt : (n_v,) or None   time step per speed [s] (None for the exact MF solution)
    history : dict or None   time histories (single-speed runs): "t", "q", "qdd", "y", "ydd",
        "contact" (n_w, n_t)
    """

    acceleration: FloatArray
    displacement: FloatArray
    acceleration_time: FloatArray
    displacement_time: FloatArray
    min_contact_ratio: FloatArray | None = None
    min_contact_axle: NDArray[np.int_] | None = None
    min_contact_x: FloatArray | None = None
    max_body_acc: FloatArray | None = None
    n_steps: int = 0
    dt: FloatArray | None = None
    history: dict | None = field(default=None)

    @classmethod
    def from_search(cls, found: dict[int, PeakSearch]) -> PeakResult:
        """The moving-force result from `peaks` (orders 0 and 2)."""
        return cls(
            acceleration=found[2].value,
            displacement=found[0].value,
            acceleration_time=found[2].time,
            displacement_time=found[0].time,
        )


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


#: the name the interaction solvers used for `PeakResult`
TBIPeaks = PeakResult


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
        out[p] = (val, arg)
    return out
