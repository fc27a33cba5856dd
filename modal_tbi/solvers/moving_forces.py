"""Exact moving-force (MF) response by modal superposition, vectorised over speeds.

Model
-----
Mode n of the bridge obeys ``q_n'' + 2 zeta_n omega_n q_n' + omega_n^2 q_n = F_n(t) / M_n`` with
``F_n(t) = sum_j P_j phi_n(v t - a_j)`` over the axles on the span (``0 <= v t - a_j <= L``).

On each beam segment a mode shape is a sum of exponentials, ``phi_n = Re sum_k C_k exp(lam_k
(x - r_k))`` (``ModeSet.exp_terms``), so while axle j is on a segment its force is a sum of
terms ``P_j Re(C exp(mu (t - t_r)))`` with ``mu = lam v``.  The response to such a term is
known in closed form: the particular solution ``Re(C H(mu) exp(mu (t - t_r)))``,
``H(mu) = 1/(mu^2 + 2 zeta omega mu + omega^2)``, plus a homogeneous solution
``Re(K exp(s (t - t_0)))``, ``s = -zeta omega + i omega_d``, that cancels the particular state
when the term starts (axle enters the segment) or stops (axle leaves it).  Because the event
sequence (axle j reaching node x_b at train position ``a_j + x_b``) is the same at every speed,
one pass over the events, vectorised over speeds and modes, accumulates the amplitudes:
between two events the modal response is an exact finite sum of exponentials with known
coefficients, evaluable at *any* time.  Terms of different segments with the same exponent
for every mode (a uniform continuous beam: the same beta on every span; identical decks of a
series) are summed into one after the particular amplitudes are formed, so the evaluation
costs three terms per distinct section rather than per segment.  There is no time step and no discretisation error:
accelerations are the closed-form second derivatives (never differenced displacements).

Peaks over time are found on this exact solution by `modal_tbi.solvers.peaks`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import InvalidModelError
from ..modes import ModeShapes
from . import _compiled
from ._compiled import _EXP_CLIP
from .events import Events, build_events

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

MAX_SAMPLES = 40_000_000  # guard against runaway peak searches (memory)


@dataclass(frozen=True, eq=False)
class ModalSolution:
    """Closed-form modal response of one train at several speeds.

    Between events ``e`` and ``e + 1`` (train positions ``pos[e]``, ``pos[e+1]``) and for
    ``tau = t - pos[e]/v``::

        q_n^(p)(t) = Re( s_n^p A[e, v, n] exp(s_n tau) + sum_k mu_k^p B[e, v, n, k] exp(mu_k tau) )

    Attributes
    ----------
    speeds : (n_v,) [m/s]
    events : Events
    s : (n_v, n_m) complex [1/s]    homogeneous exponents -zeta omega + i omega_d
    mu : (n_v, n_m, n_k) complex [1/s]   particular exponents lam v
    A : (n_ev, n_v, n_m) complex [m]
    B : (n_ev, n_v, n_m, n_k) complex [m]
    term_seg : (n_k, n_seg) bool   the segments whose terms particular term k sums
    force_jump : (n_ev,) bool or None   the modal forces jump at event e (an axle reaching a
        node where some shape is discontinuous: a deck end with phi != 0, the joint of two
        spring-supported decks), so the accelerations jump there; None: assume they may
    """

    speeds: FloatArray
    events: Events
    s: ComplexArray
    mu: ComplexArray
    A: ComplexArray
    B: ComplexArray
    term_seg: NDArray[np.int_]
    compiled: bool | None = None  # evaluate with the compiled kernel (None: where available)
    force_jump: NDArray[np.bool_] | None = None

    def select_modes(self, mask: NDArray[np.bool_]) -> ModalSolution:
        """The solution restricted to the modes in `mask`."""
        return ModalSolution(
            speeds=self.speeds,
            events=self.events,
            s=self.s[:, mask],
            mu=self.mu[:, mask],
            A=self.A[:, :, mask],
            B=self.B[:, :, mask],
            term_seg=self.term_seg,
            compiled=self.compiled,
            force_jump=self.force_jump,
        )

    def event_times(self) -> FloatArray:
        """(n_v, n_ev) event times [s]."""
        return self.events.pos[None, :] / self.speeds[:, None]

    def __post_init__(self) -> None:
        object.__setattr__(self, "_has_growth", bool(np.any(self.mu.real != 0)))
        # occupancy pattern of every interval: which particular terms can be non-zero
        members = np.asarray(self.term_seg, dtype=np.int64)  # (n_k, n_seg)
        active = (self.events.occupied.astype(np.int64) @ members.T) > 0  # (n_ev, n_k)
        object.__setattr__(self, "_active", np.ascontiguousarray(active))
        # contiguous copies for the compiled kernels (made once, not per call)
        for name in ("A", "B", "mu"):
            object.__setattr__(self, f"_c{name}", np.ascontiguousarray(getattr(self, name)))
        object.__setattr__(self, "_cs0", np.ascontiguousarray(self.s[0]))
        codes, inverse = np.unique(active, axis=0, return_inverse=True)
        object.__setattr__(self, "_patterns", codes)
        object.__setattr__(self, "_pattern_of", inverse.ravel())

    def evaluate(
        self,
        iv: NDArray[np.int_],
        ie: NDArray[np.int_],
        tau: FloatArray,
        orders: tuple[int, ...],
        compiled: bool | None = None,
    ) -> list[FloatArray]:
        """Modal derivatives of the given orders at (speed iv, interval ie, local time tau).

        Returns a list (one per order) of arrays (N, n_m) [m/s^p].  `compiled` (default: the
        solution's `compiled`, else where numba is installed) evaluates with
        `_compiled.evaluate`, else with numpy (the reference; the same numbers to rounding).
        """
        tau = np.asarray(tau, dtype=float)
        if compiled is None:
            compiled = _compiled.default() if self.compiled is None else self.compiled
        if compiled:
            out = _compiled.evaluate(
                np.ascontiguousarray(iv, dtype=np.int64),
                np.ascontiguousarray(ie, dtype=np.int64),
                np.ascontiguousarray(tau),
                self._cA,  # type: ignore[attr-defined]
                self._cB,  # type: ignore[attr-defined]
                self._cs0,  # type: ignore[attr-defined]
                self._cmu,  # type: ignore[attr-defined]
                self._active,  # type: ignore[attr-defined]
                np.asarray(orders, dtype=np.int64),
            )
            return list(out)
        s0 = self.s[0]  # (n_m,) the homogeneous exponents do not depend on speed
        # Re(A s^p e^{s tau}): one complex exponential per sample and mode
        Ah = self.A[ie, iv] * np.exp(tau[:, None] * s0[None, :])
        out = [(Ah if p == 0 else Ah * s0**p).real.copy() for p in orders]
        # particular terms: only those of occupied segments (the others are exactly zero)
        pat = self._pattern_of[ie]  # type: ignore[attr-defined]
        patterns = self._patterns  # type: ignore[attr-defined]
        single = patterns.shape[0] == 1
        groups: list[tuple[int | None, Any]] = (
            [(None, slice(None))]
            if single
            else [(k, np.nonzero(pat == k)[0]) for k in range(patterns.shape[0])]
        )
        for k, rows in groups:
            terms: Any = slice(None) if k is None else np.nonzero(patterns[k])[0]
            if k is not None and (terms.size == 0 or rows.size == 0):
                continue
            ivr, ier = iv[rows], ie[rows]
            mu = self.mu[ivr] if k is None else self.mu[ivr][:, :, terms]  # (n, n_m, n_t)
            B = self.B[ier, ivr] if k is None else self.B[ier, ivr][:, :, terms]
            z = mu * tau[rows][:, None, None]
            if self._has_growth:  # type: ignore[attr-defined]
                np.minimum(z.real, _EXP_CLIP, out=z.real)
            BE = B * np.exp(z)
            for j, p in enumerate(orders):
                Bp = BE if p == 0 else BE * mu**p
                out[j][rows] += Bp.real.sum(axis=-1)
        return out


def _homogeneous(s: ComplexArray, d0: FloatArray, v0: FloatArray) -> ComplexArray:
    """K with Re K = d0 and Re(s K) = v0 (so Re(K e^{s t}) starts at d0 with slope v0)."""
    return d0 + 1j * (s.real * d0 - v0) / s.imag  # type: ignore[return-value]  # numpy stubs


@dataclass(frozen=True, eq=False)
class _Terms:
    """The exponential terms of the mode shapes that are non-zero for some mode.

    Term k lives on segment ``seg[k]`` with exponent ``lam[:, k]``, coefficient ``C[:, k]``
    and reference point ``ref[k]`` (absolute: segment start, or segment end for growing terms,
    so that ``|exp(lam (x - r))| <= 1`` on the segment).
    """

    seg: NDArray[np.int_]  # (n_k,)
    lam: ComplexArray  # (n_m, n_k)
    C: ComplexArray  # (n_m, n_k)
    z_in: ComplexArray  # (n_m, n_k) exp(lam (x_s - r)): the term where an axle enters
    z_out: ComplexArray  # (n_m, n_k) exp(lam (x_{s+1} - r)): where it leaves
    ref: FloatArray  # (n_k,) [m]
    of_seg: list[NDArray[np.int_]]  # terms of each segment


def _active_terms(modes: ModeShapes) -> _Terms:
    """Terms of `ModeSet.exp_terms`, without those that vanish for every mode (e.g. the
    exponential terms of sine modes)."""
    lam3, C3, at_end = modes.exp_terms()  # (n_m, n_seg, 3)
    n_seg = lam3.shape[1]
    lengths = np.diff(modes.nodes)
    active = np.any(C3 != 0, axis=0)  # (n_seg, 3)
    seg_of, k_of = np.nonzero(active)
    lam = lam3[:, seg_of, k_of]  # (n_m, n_k)
    ell_k = lengths[seg_of]
    off_in = np.where(at_end[k_of], -ell_k, 0.0)  # x_s - r_k
    off_out = np.where(at_end[k_of], 0.0, ell_k)  # x_{s+1} - r_k
    return _Terms(
        seg=seg_of,
        lam=lam,
        C=C3[:, seg_of, k_of],
        z_in=np.exp(lam * off_in),  # bounded by 1
        z_out=np.exp(lam * off_out),
        ref=modes.nodes[seg_of] + np.where(at_end[k_of], lengths[seg_of], 0.0),
        of_seg=[np.nonzero(seg_of == s)[0] for s in range(n_seg)],
    )


#: the amplitudes are accumulated in blocks of events over which the homogeneous decay
#: exp(zeta omega t) stays below exp(_BLOCK_DECAY) (no overflow for long trains)
_BLOCK_DECAY = 50.0


def _jumps(
    ev: Events, terms: _Terms, P: FloatArray, s: ComplexArray, mu: ComplexArray, CH: ComplexArray
) -> ComplexArray:
    """(n_ev, n_v, n_m) change of the homogeneous amplitude at each event: axle j leaving
    (entering) a segment adds (subtracts) the particular state of its terms there, matched by
    ``K`` with ``Re K = d0`` and ``Re(s K) = v0`` (`_homogeneous`).

    The state is linear in the axle load, so the unit-load jump of every segment and side
    (``G``, a sum over the segment's terms) is formed once and each event gathers
    ``P_j (G_out[seg_out] - G_in[seg_in])``: n_seg sums over the terms instead of n_ev."""
    n_v, n_m = s.shape
    n_seg = len(terms.of_seg)
    # row n_seg stays zero: the "no segment" (-1) of an axle off the structure
    G = np.zeros((2, n_seg + 1, n_v, n_m), dtype=complex)
    for sg, idx in enumerate(terms.of_seg):
        if idx.size == 0:
            continue
        for side, z in enumerate((terms.z_out, terms.z_in)):
            chz = CH[..., idx] * z[None][..., idx]  # (n_v, n_m, n_t)
            G[side, sg] = _homogeneous(s, chz.real.sum(-1), (chz * mu[..., idx]).real.sum(-1))
    out = np.where(ev.seg_out >= 0, ev.seg_out, n_seg)
    inn = np.where(ev.seg_in >= 0, ev.seg_in, n_seg)
    J = G[0, out]
    J -= G[1, inn]
    J *= P[ev.axle][:, None, None]
    return J


def _accumulate(J: ComplexArray, pos: FloatArray, v: FloatArray, s: ComplexArray) -> ComplexArray:
    """A[e] = sum over e' <= e of J[e'] exp(s (t_e - t_e')), t = pos / v: the homogeneous
    amplitude carried from event to event, as a cumulative sum in blocks (`_BLOCK_DECAY`)."""
    t = (pos - pos[0])[:, None] / v[None, :]  # (n_ev, n_v)
    rate = float(np.max(-s.real)) if s.size else 0.0
    block = np.floor(t[:, 0 if v.size == 0 else int(np.argmin(v))] * rate / _BLOCK_DECAY)
    starts = np.flatnonzero(np.r_[True, np.diff(block) > 0])
    A = np.empty_like(J)
    carry = np.zeros(J.shape[1:], dtype=complex)
    t_prev = t[0]
    for b0, b1 in zip(starts, [*starts[1:], pos.size], strict=True):
        tb = t[b0]
        dt = (t[b0:b1] - tb)[:, :, None]  # (n_e, n_v, 1)
        carry = carry * np.exp(s * (tb - t_prev)[:, None])
        C = np.cumsum(J[b0:b1] * np.exp(-s[None] * dt), axis=0) + carry[None]
        A[b0:b1] = C * np.exp(s[None] * dt)
        carry, t_prev = A[b1 - 1], t[b1 - 1]
    return A


def _particular(ev: Events, terms: _Terms, a: FloatArray, P: FloatArray) -> ComplexArray:
    """Y[e] (n_ev, n_m, n_k) = sum over the axles j on term k's segment after event e of
    P_j exp(lam_k (x_j - r_k)), x_j = pos_e - a_j: straight from the axle positions at every
    event (no recursion, so no rounding residue grows with the exp(+beta x) terms while a long
    span is never empty)."""
    n_ev = ev.pos.size
    n_m, n_k = terms.lam.shape
    Y = np.zeros((n_ev, n_m, n_k), dtype=complex)
    e_all = np.arange(n_ev)
    for sg, idx in enumerate(terms.of_seg):
        if idx.size == 0:
            continue
        e_in = np.full(a.size, -1)
        e_out = np.full(a.size, n_ev)
        m_in, m_out = ev.seg_in == sg, ev.seg_out == sg
        e_in[ev.axle[m_in]] = e_all[m_in]
        e_out[ev.axle[m_out]] = e_all[m_out]
        length = np.where(e_in >= 0, e_out - e_in, 0)  # events after which axle j is on sg
        total = int(length.sum())
        if total == 0:
            continue
        j = np.repeat(np.arange(a.size), length)
        first = np.cumsum(length) - length
        e = np.repeat(e_in, length) + np.arange(total) - np.repeat(first, length)
        order = np.argsort(e, kind="stable")
        e, j = e[order], j[order]
        x = (ev.pos[e] - a[j])[:, None, None] - terms.ref[idx][None, None, :]
        vals = P[j][:, None, None] * np.exp(terms.lam[None][:, :, idx] * x)  # (n_p, n_m, n_idx)
        heads = np.flatnonzero(np.r_[True, np.diff(e) > 0])
        Y[np.ix_(e[heads], np.arange(n_m), idx)] = np.add.reduceat(vals, heads, axis=0)
    return Y


def _term_groups(terms: _Terms) -> tuple[NDArray[np.int_], NDArray[np.int_]]:
    """Group of every term (terms with the same exponent for every mode share one) and the
    first term of each group: (n_k,), (n_g,)."""
    _, first, group = np.unique(terms.lam.T, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)  # groups in the order of their first term
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    return rank[group.ravel()], first[order]


def n_particular_terms(modes: ModeShapes) -> int:
    """Number of particular terms of the solution (`solve_modal`, after merging)."""
    return int(_term_groups(_active_terms(modes))[1].size)


def solve_modal(
    modes: ModeShapes,
    axle_positions: FloatArray,
    axle_loads: FloatArray,
    speeds: FloatArray,
    damping_ratio: FloatArray,
) -> ModalSolution:
    """Accumulate the closed-form modal response over the event sequence (all speeds at once).

    Parameters
    ----------
    modes : ModeShapes
        Bridge modes (frequencies, shapes, modal masses).
    axle_positions : (n_ax,) [m]
        Distance of each axle behind the first one, ascending.
    axle_loads : (n_ax,) [N]
        Static axle loads.
    speeds : (n_v,) [m/s]
        Train speeds, > 0.
    damping_ratio : (n_m,) [-]
        Modal damping ratios including any additional damping, < 1.
    """
    v = np.asarray(speeds, dtype=float)
    P = np.asarray(axle_loads, dtype=float)
    zeta = np.asarray(damping_ratio, dtype=float)
    if np.any(zeta >= 1):
        raise InvalidModelError(f"damping_ratio={zeta.max():g} is invalid: give a fraction < 1")
    omega = modes.omega
    terms = _active_terms(modes)
    n_m = terms.lam.shape[0]
    wd = omega * np.sqrt(1.0 - zeta**2)
    s = np.broadcast_to(-zeta * omega + 1j * wd, (v.size, n_m)).copy()
    mu = terms.lam[None, :, :] * v[:, None, None]  # (n_v, n_m, n_k)
    H = 1.0 / (mu**2 + (2 * zeta * omega)[None, :, None] * mu + (omega**2)[None, :, None])
    CH = terms.C[None] * H / modes.modal_mass[None, :, None]  # (n_v, n_m, n_k)
    ev = build_events(axle_positions, modes.nodes)
    a = np.asarray(axle_positions, dtype=float)
    J = _jumps(ev, terms, P, s, mu, CH)
    if _compiled.default():
        t = np.ascontiguousarray((ev.pos - ev.pos[0])[:, None] / v[None, :])
        A = _compiled.accumulate(J, t, np.ascontiguousarray(s))
    else:
        A = _accumulate(J, ev.pos, v, s)
    # particular amplitudes: C Y per term, summed over the terms of one exponent, times H
    group, first = _term_groups(terms)
    CY = terms.C[None] * _particular(ev, terms, a, P)  # (n_ev, n_m, n_k)
    CYg = np.zeros(CY.shape[:2] + (first.size,), dtype=complex)
    np.add.at(CYg, (slice(None), slice(None), group), CY)  # type: ignore[arg-type]
    Hg = H[:, :, first] / modes.modal_mass[None, :, None]  # (n_v, n_m, n_g)
    members = np.zeros((first.size, modes.nodes.size - 1), dtype=bool)
    members[group, terms.seg] = True
    return ModalSolution(
        speeds=v,
        events=ev,
        s=s,
        mu=mu[:, :, first],
        A=A,
        B=Hg[None] * CYg[:, None],
        term_seg=members,
        force_jump=_node_jumps(terms, modes.nodes.size)[_event_nodes(ev)],
    )


def _event_nodes(ev: Events) -> NDArray[np.int_]:
    """Node reached at every event (an axle entering segment b reaches node b; leaving the
    last segment, the end node)."""
    n_seg = ev.occupied.shape[1]
    return np.where(ev.seg_in >= 0, ev.seg_in, n_seg)


def _node_jumps(terms: _Terms, n_nodes: int) -> NDArray[np.bool_]:
    """(n_nodes,) whether some shape is discontinuous at the node (phi = 0 off the deck): its
    values just left and right of the node from the exponential terms, compared to 1e-9 of
    the largest."""
    n_m = terms.lam.shape[0]
    left = np.zeros((n_m, n_nodes))
    right = np.zeros((n_m, n_nodes))
    for sg, idx in enumerate(terms.of_seg):
        right[:, sg] = (terms.C[:, idx] * terms.z_in[:, idx]).real.sum(-1)
        left[:, sg + 1] = (terms.C[:, idx] * terms.z_out[:, idx]).real.sum(-1)
    return np.any(np.abs(left - right) > 1e-9, axis=0)


#: bytes per (event, speed, mode): A (complex 16), |A| (8), the bound sum (8) and the
#: homogeneous bound (8); and per particular term: B (complex 16), |B|, |B| |mu|^p, growth (8 each)
_BYTES_PER_EVENT_MODE = 32.0
_BYTES_PER_EVENT_TERM = 40.0
#: bytes per (event, speed, output point): the interval bounds of two orders and the
#: midpoint samples of the coarse lower bound (chunks and their concatenation)
_BYTES_PER_EVENT_POINT = 48.0


def mf_resources(
    modes: ModeShapes, n_axles: int, n_speeds: int, n_obs: int = 1
) -> tuple[float, float]:
    """Estimated (memory [bytes], evaluations) of `solve_modal` and of the peak search's
    bounds for one train of `n_axles` axles at `n_speeds` speeds, `n_obs` output points.

    The arrays A (n_ev, n_v, n_m), B (n_ev, n_v, n_m, n_k) and their moduli, with
    ``n_ev = n_axles x n_nodes`` events and n_k particular terms; the bounds and midpoint
    samples (n_v, n_ev, n_obs).  Evaluations: ``3 n_ev n_v n_m (1 + n_k)`` (amplitudes,
    bounds, midpoints).  The dense samples of the peak search are not included: their number
    depends on the response and is bounded by `MAX_SAMPLES`.
    """
    n_ev = float(n_axles) * modes.nodes.size
    n_m = float(modes.n_modes)
    n_k = float(n_particular_terms(modes))
    cells = n_ev * float(n_speeds)
    memory = cells * (
        n_m * (_BYTES_PER_EVENT_MODE + _BYTES_PER_EVENT_TERM * n_k)
        + _BYTES_PER_EVENT_POINT * float(n_obs)
    )
    return memory, 3.0 * cells * n_m * (1.0 + n_k)


def _chunks(total: int, n_m: int, budget: int = 50000):
    """Slices of a flat sample list so that one chunk holds about `budget` mode-samples."""
    step = max(1024, budget // max(n_m, 1))
    for i in range(0, total, step):
        yield slice(i, min(total, i + step))


def time_history(
    sol: ModalSolution, iv: int, t: FloatArray, orders: tuple[int, ...]
) -> list[FloatArray]:
    """Modal derivatives at times `t` [s] for speed index `iv`: list of (n_m, n_t)."""
    t = np.asarray(t, dtype=float)
    n_m = sol.s.shape[1]
    if t.size * n_m > MAX_SAMPLES:
        raise InvalidModelError(
            f"dt: {t.size} output samples x {n_m} modes is too many: give a larger dt, a "
            "shorter t_end or fewer modes (the peaks do not depend on the output sampling)"
        )
    t_ev = sol.events.pos / sol.speeds[iv]
    ie = np.searchsorted(t_ev, t, side="right") - 1
    before = ie < 0
    ie = np.clip(ie, 0, t_ev.size - 1)
    tau = t - t_ev[ie]
    res = [np.empty((n_m, t.size)) for _ in orders]
    for sl in _chunks(t.size, n_m):
        vals = sol.evaluate(np.full(sl.stop - sl.start, iv), ie[sl], tau[sl], orders)
        for r, q in zip(res, vals, strict=True):
            r[:, sl] = q.T
    for r in res:
        r[:, before] = 0.0
    return res
