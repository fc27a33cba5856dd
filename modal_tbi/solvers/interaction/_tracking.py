"""What the coupled integrators keep while they step: running peaks, contact ratio, histories.

Private to `fixed_step` and `ivp`; the peak refinement itself is `modal_tbi._numeric`'s
parabola and `modal_tbi.solvers.peaks`' free vibration.
"""

from __future__ import annotations

from typing import cast

import numpy as np
from numpy.typing import NDArray

from ..._numeric import parabolic_peak
from ...modes import ModeShapes
from ..peaks import free_vibration_peaks

FloatArray = NDArray[np.float64]


class PeakTracker:
    """Running maximum of |response| at the output points over the steps, all speeds.

    Besides the maximum and its time it keeps the samples just before and after it, for the
    parabolic refinement once the loop is over (`refine`): a new maximum takes the previous
    sample as its left neighbour and marks its right neighbour as pending until the next step.
    """

    __slots__ = ("best", "best_t", "prev", "nb_prev", "nb_next", "pending")

    def __init__(self, n_v: int, n_obs: int) -> None:
        self.best = np.zeros((n_v, n_obs))
        self.best_t = np.zeros((n_v, n_obs))
        self.prev = np.zeros((n_v, n_obs))
        self.nb_prev = np.zeros((n_v, n_obs))
        self.nb_next = np.zeros((n_v, n_obs))
        self.pending = np.zeros((n_v, n_obs), dtype=bool)

    def update(self, av: FloatArray, t_now: FloatArray) -> None:
        """Take the sample |response| `av` (n_v, n_obs) at times `t_now` (n_v,)."""
        self.nb_next = np.where(self.pending, av, self.nb_next)
        upd = av > self.best
        self.pending = upd
        if np.any(upd):
            self.best = np.where(upd, av, self.best)
            self.best_t = np.where(upd, t_now[:, None], self.best_t)
            self.nb_prev = np.where(upd, self.prev, self.nb_prev)
            self.nb_next = np.where(upd, 0.0, self.nb_next)
        self.prev = av

    def refine(self, dt: FloatArray) -> None:
        """Parabolic refinement of the sampled maxima (steps `dt` (n_v,)); a neighbour of 0
        (maximum at the first or the last sample) leaves the sample as it is."""
        y0_, y1_, y2_ = self.nb_prev, self.best, self.nb_next
        self.best, sh = parabolic_peak(y0_, y1_, y2_, (y0_ > 0) & (y2_ > 0))
        self.best_t = self.best_t + sh * dt[:, None]


def free_vibration_tail(
    ms: ModeShapes,
    zeta: FloatArray,
    q_end: FloatArray,
    qd_end: FloatArray,
    phi_obs: FloatArray,
    best: dict[int, FloatArray],
    best_t: dict[int, FloatArray],
    t_exit: FloatArray | float,
) -> None:
    """Continue the peaks (p = 0 displacement, 2 acceleration; updated in place) on the exact
    modal free vibration from the state (q_end, qd_end) at `t_exit` (the last wheel's exit;
    broadcastable against (n_v, n_obs))."""
    fv = free_vibration_peaks(ms, zeta, q_end, qd_end, phi_obs, best)
    for p in (0, 2):
        val, tau = fv[p]
        upd = val > best[p]
        best[p] = np.where(upd, val, best[p])
        best_t[p] = np.where(upd, t_exit + tau, best_t[p])


class ContactTracker:
    """Minimum over the steps and the on-span wheels of the contact ratio F_j / P_j, per speed,
    with the axle and its position on the span where it occurs; and per speed and axle the
    largest dynamic wheel-load ratio |F_j - P_j| / P_j (Delta Q / Q) while it is on the span."""

    __slots__ = ("min_ratio", "min_axle", "min_x", "max_dq")

    def __init__(self, n_v: int, n_ax: int) -> None:
        self.min_ratio = np.full(n_v, np.inf)
        self.min_axle = np.zeros(n_v, dtype=int)
        self.min_x = np.zeros(n_v)
        self.max_dq = np.zeros((n_v, n_ax))

    def update(
        self, Fc: FloatArray, J: NDArray[np.int_], P: FloatArray, s: float, a_pos: FloatArray
    ) -> None:
        """Contact forces `Fc` (n_v, n_J) of the wheels `J` at train position `s`."""
        ratio = Fc / P[J][None]
        self.max_dq[:, J] = np.maximum(self.max_dq[:, J], np.abs(ratio - 1.0))
        i = np.argmin(ratio, axis=1)
        r = ratio[np.arange(Fc.shape[0]), i]
        upd = r < self.min_ratio
        self.min_ratio = np.where(upd, r, self.min_ratio)
        self.min_axle = np.where(upd, J[i], self.min_axle)
        self.min_x = np.where(upd, s - a_pos[J[i]], self.min_x)


class HistoryRecorder:
    """Time histories of the first speed: t, total q and q'', contact forces (P_j off the
    span), unit DOFs y and their accelerations y'' (car bodies: `VehicleSystem.body_dof` of
    each unit); `arrays` returns them with time along the last axis."""

    def __init__(self, P: FloatArray, n_units: int) -> None:
        self.P = P
        self.n_units = n_units
        self.rows: dict[str, list] = {k: [] for k in ("t", "q", "qdd", "contact", "y", "ydd")}

    def append(
        self,
        t_now: FloatArray,
        qt: FloatArray,
        qtdd: FloatArray,
        y: FloatArray,
        J: NDArray[np.int_],
        Fc: FloatArray | None,
        ydd: FloatArray | None = None,
    ) -> None:
        rows = self.rows
        rows["t"].append(t_now[0])
        rows["q"].append(qt[0].copy())
        rows["qdd"].append(qtdd[0].copy())
        rows["y"].append(y[0].ravel().copy() if self.n_units else np.zeros(0))
        rows["ydd"].append(cast(FloatArray, ydd)[0].ravel().copy() if self.n_units else np.zeros(0))
        cf = self.P.astype(float).copy()
        if J.size:
            cf[J] = cast(FloatArray, Fc)[0]
        rows["contact"].append(cf)

    def arrays(self) -> dict[str, FloatArray]:
        history = {k: np.array(x) for k, x in self.rows.items()}
        for key in ("q", "qdd", "contact", "y", "ydd"):
            history[key] = history[key].T
        return history
