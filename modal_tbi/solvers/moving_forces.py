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
coefficients, evaluable at *any* time.  There is no time step and no discretisation error:
accelerations are the closed-form second derivatives (never differenced displacements).

Peaks over time are found on this exact solution by `modal_tbi.solvers.peaks`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..errors import InvalidModelError
from ..modes import ModeShapes
from .events import Events, build_events

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

_EXP_CLIP = 700.0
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
    term_seg : (n_k,) int   segment of each particular term
    """

    speeds: FloatArray
    events: Events
    s: ComplexArray
    mu: ComplexArray
    A: ComplexArray
    B: ComplexArray
    term_seg: NDArray[np.int_]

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
        )

    def event_times(self) -> FloatArray:
        """(n_v, n_ev) event times [s]."""
        return self.events.pos[None, :] / self.speeds[:, None]

    def __post_init__(self) -> None:
        object.__setattr__(self, "_has_growth", bool(np.any(self.mu.real != 0)))
        # occupancy pattern of every interval: which particular terms can be non-zero
        active = self.events.occupied[:, self.term_seg]  # (n_ev, n_k)
        codes, inverse = np.unique(active, axis=0, return_inverse=True)
        object.__setattr__(self, "_patterns", codes)
        object.__setattr__(self, "_pattern_of", inverse.ravel())

    def evaluate(
        self, iv: NDArray[np.int_], ie: NDArray[np.int_], tau: FloatArray, orders: tuple[int, ...]
    ) -> list[FloatArray]:
        """Modal derivatives of the given orders at (speed iv, interval ie, local time tau).

        Returns a list (one per order) of arrays (N, n_m) [m/s^p].
        """
        tau = np.asarray(tau, dtype=float)
        s0 = self.s[0]  # (n_m,) the homogeneous exponents do not depend on speed
        t1 = tau[:, None]
        decay = np.exp(s0.real * t1)
        ph = s0.imag * t1
        hc, hs = decay * np.cos(ph), decay * np.sin(ph)  # (N, n_m)
        A = self.A[ie, iv]
        out = []
        for p in orders:
            Ap = A if p == 0 else A * s0**p
            out.append(Ap.real * hc - Ap.imag * hs)
        # particular terms: only those of occupied segments (the others are exactly zero)
        pat = self._pattern_of[ie]  # type: ignore[attr-defined]
        patterns = self._patterns  # type: ignore[attr-defined]
        single = patterns.shape[0] == 1 or np.unique(self.term_seg).size == 1
        groups = (
            [(None, slice(None))]
            if single
            else [(k, np.nonzero(pat == k)[0]) for k in range(patterns.shape[0])]
        )
        for k, rows in groups:
            terms = np.arange(self.term_seg.size) if k is None else np.nonzero(patterns[k])[0]
            if terms.size == 0:
                continue
            ivr, ier = iv[rows], ie[rows]
            if k is not None and ivr.size == 0:
                continue
            mu = self.mu[ivr][:, :, terms]  # (n, n_m, n_t)
            t2 = tau[rows][:, None, None]
            pc = np.cos(mu.imag * t2)
            ps = np.sin(mu.imag * t2)
            if self._has_growth:  # type: ignore[attr-defined]
                g = np.exp(np.minimum(mu.real * t2, _EXP_CLIP))
                pc *= g
                ps *= g
            B = self.B[ier, ivr][:, :, terms]
            for j, p in enumerate(orders):
                Bp = B if p == 0 else B * mu**p
                out[j][rows] += (Bp.real * pc - Bp.imag * ps).sum(axis=-1)
        return out


def _homogeneous(s: ComplexArray, d0: FloatArray, v0: FloatArray) -> ComplexArray:
    """K with Re K = d0 and Re(s K) = v0 (so Re(K e^{s t}) starts at d0 with slope v0)."""
    return d0 + 1j * (s.real * d0 - v0) / s.imag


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


def _state_jump(
    s: ComplexArray, CH: ComplexArray, mu: ComplexArray, z: ComplexArray, idx: NDArray[np.int_]
) -> ComplexArray:
    """Homogeneous amplitude matching the particular state of terms `idx` with values z."""
    chz = CH[:, :, idx] * z[None]
    d0 = chz.real.sum(-1)
    v0 = (chz * mu[:, :, idx]).real.sum(-1)
    return _homogeneous(s, d0, v0)


def _particular_amplitudes(
    terms: _Terms, on_seg: list[set[int]], x_front: float, a: FloatArray, P: FloatArray
) -> ComplexArray:
    """Y_k = sum_{j on segment} P_j exp(lam_k (x_j - r_k)), x_j = x_front - a_j: (n_m, n_k).

    Straight from the axle positions (speed-independent) and afresh at every event (no
    recursion), so no rounding residue can grow with the exp(+beta x) terms while a long span
    is never empty.
    """
    lam = terms.lam
    Y = np.zeros(lam.shape, dtype=complex)
    for sg, on in enumerate(on_seg):
        if on:
            idx = terms.of_seg[sg]
            js = np.fromiter(on, dtype=int)
            xj = x_front - a[js]  # (n_on,)
            Y[:, idx] = np.einsum(
                "j,mkj->mk",
                P[js],
                np.exp(lam[:, idx, None] * (xj[None, None, :] - terms.ref[idx][None, :, None])),
            )
    return Y


def _event_amplitudes(
    ev: Events,
    terms: _Terms,
    a: FloatArray,
    P: FloatArray,
    v: FloatArray,
    s: ComplexArray,
    mu: ComplexArray,
    CH: ComplexArray,
) -> tuple[ComplexArray, ComplexArray]:
    """One pass over the events: amplitudes A (n_ev, n_v, n_m) and B (n_ev, n_v, n_m, n_k).

    The homogeneous amplitude X is carried from event to event (phase and decay); when axle j
    enters (leaves) a segment it absorbs minus (plus) the particular state of its terms there.
    """
    n_ev = ev.pos.size
    n_m, n_k = terms.lam.shape
    A = np.empty((n_ev, v.size, n_m), dtype=complex)
    X = np.zeros((v.size, n_m), dtype=complex)
    Bs = np.empty((n_ev, v.size, n_m, n_k), dtype=complex)
    on_seg: list[set[int]] = [set() for _ in terms.of_seg]
    prev = ev.pos[0]
    for e in range(n_ev):
        dpos = ev.pos[e] - prev
        if dpos > 0:
            X *= np.exp(s * (dpos / v)[:, None])
        prev = ev.pos[e]
        j = ev.axle[e]
        Pj = P[j]
        so, si = ev.seg_out[e], ev.seg_in[e]
        if so >= 0:
            idx = terms.of_seg[so]
            X += _state_jump(s, CH, mu, Pj * terms.z_out[:, idx], idx)
            on_seg[so].discard(int(j))
        if si >= 0:
            idx = terms.of_seg[si]
            X -= _state_jump(s, CH, mu, Pj * terms.z_in[:, idx], idx)
            on_seg[si].add(int(j))
        A[e] = X
        Bs[e] = CH * _particular_amplitudes(terms, on_seg, ev.pos[e], a, P)[None]
    return A, Bs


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
    A, Bs = _event_amplitudes(ev, terms, a, P, v, s, mu, CH)
    return ModalSolution(speeds=v, events=ev, s=s, mu=mu, A=A, B=Bs, term_seg=terms.seg)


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
    n_k = float(_active_terms(modes).seg.size)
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
