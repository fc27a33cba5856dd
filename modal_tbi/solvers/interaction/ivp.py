"""The reference path of the coupled train–bridge solver: `scipy.integrate.solve_ivp`.

One speed per call, DOP853 with tight tolerances, restarted at every wheel entry and exit (the
set of wheels on the span is constant within an integration interval).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from ...errors import SolverError
from ..peaks import PeakResult, parabolic_peak
from ._tracking import free_vibration_tail

if TYPE_CHECKING:
    from .problem import CoupledProblem

FloatArray = NDArray[np.float64]


class _CoupledRHS:
    """State derivative of the coupled system for one speed, batched over sample times.

    The state is Y = [q, y, q', y'] (bridge modes, unit DOFs flattened); the wheels on the span
    are passed in (fixed within an integration interval).
    """

    def __init__(self, pb: CoupledProblem, v: float) -> None:
        vs = pb.vs
        self.pb, self.v = pb, v
        self.conv = 1.0 if pb.conv else 0.0
        self.Minv_u = np.linalg.inv(vs.M_u) if vs.n_units else None
        self.n_y = vs.n_units * vs.b

    def at(self, t: float, Yv: FloatArray, J: NDArray[np.int_]) -> FloatArray:
        """dY/dt at one time (the `solve_ivp` right-hand side)."""
        return self.batch(np.array([t]), Yv[:, None], J)[0][:, 0]

    def batch(self, t: FloatArray, Y: FloatArray, J: NDArray[np.int_]):
        """State derivative and contact forces for samples t (n_t,), Y (n_state, n_t), with
        the wheels J on the span (fixed within an integration interval).

        Returns dY (n_state, n_t) and q, q'' (n_t, n_m), y'' (n_t, n_u, b), contact (n_t, n_J).
        """
        pb, v, conv = self.pb, self.v, self.conv
        ms, vs = pb.ms, pb.vs
        n_m, nu, b, n_y = ms.n_modes, vs.n_units, vs.b, self.n_y
        n_t = t.size
        q, y = Y[:n_m].T, Y[n_m : n_m + n_y].T.reshape(n_t, nu, b)
        qd, yd = Y[n_m + n_y : 2 * n_m + n_y].T, Y[2 * n_m + n_y :].T.reshape(n_t, nu, b)
        x = np.clip(v * t[:, None] - vs.axle_positions[J][None, :], 0, pb.L)  # (n_t, n_J)
        ph, dph, d2ph = (
            (f(x.ravel()).T.reshape(n_t, J.size, n_m) for f in (ms.phi, ms.dphi, ms.d2phi))
            if J.size
            else (np.zeros((n_t, 0, n_m)),) * 3
        )
        mJ, cJ, kJ = vs.m[J], vs.c[J], vs.k[J]
        u = np.einsum("tjm,tm->tj", ph, q)
        ud = np.einsum("tjm,tm->tj", ph, qd) + conv * v * np.einsum("tjm,tm->tj", dph, q)
        known = conv * (
            2 * v * np.einsum("tjm,tm->tj", dph, qd) + v * v * np.einsum("tjm,tm->tj", d2ph, q)
        )
        force = vs.P[J][None] - (mJ * known + cJ * ud + kJ * u)  # without the m_j phi.q'' term
        ydd = np.zeros((n_t, nu, b))
        if nu:
            ydd = self._units(J, y, yd, u, ud, force)
        Mqq = np.diag(pb.Mb)[None] + np.einsum("j,tja,tjb->tab", mJ, ph, ph)
        rq = np.einsum("tjm,tj->tm", ph, force) - pb.Cb * qd - pb.Kb * q
        qdd = np.linalg.solve(Mqq, rq[..., None])[..., 0]
        contact = force - mJ * np.einsum("tjm,tm->tj", ph, qdd)
        dY = np.concatenate([qd.T, yd.reshape(n_t, -1).T, qdd.T, ydd.reshape(n_t, -1).T])
        return dY, q, qdd, ydd, contact

    def _units(self, J, y, yd, u, ud, force) -> FloatArray:
        """Unit accelerations y'' (n_t, n_u, b); subtracts the suspension forces of the wheels
        with units from `force` (in place)."""
        vs = self.pb.vs
        U = vs.unit_of[J]
        act = U >= 0
        kv, cv = vs.kvec[J[act]], vs.cvec[J[act]]
        force[:, act] -= np.einsum("jb,tjb->tj", kv, y[:, U[act]]) + np.einsum(
            "jb,tjb->tj", cv, yd[:, U[act]]
        )
        fy = -np.einsum("uab,tub->tua", vs.C_u, yd) - np.einsum("uab,tub->tua", vs.K_u, y)
        np.add.at(
            fy,
            (slice(None), U[act]),
            -(kv[None] * u[:, act, None] + cv[None] * ud[:, act, None]),
        )
        return np.einsum("uab,tub->tua", self.Minv_u, fy)


def _breaks(pb: CoupledProblem, v: float) -> tuple[float, FloatArray]:
    """Exit time and the integration interval ends: every wheel entry and exit (and passage
    over an segment boundary of the mode shapes), merged when closer than 1e-9 t_end."""
    a_pos = pb.vs.axle_positions
    t_end = (a_pos[-1] + pb.L) / v
    ev = (a_pos[:, None] + pb.ms.nodes[None, :]).ravel() / v
    breaks = np.unique(np.concatenate([ev[(ev > 0) & (ev < t_end)], [t_end]]))
    keep = np.concatenate([[True], np.diff(breaks) > 1e-9 * t_end])
    return t_end, breaks[keep]


def _min_contact(cmin, contact, J, P, v, tt, a_pos):
    """Update (ratio, axle, position on the span) of the lowest F_j / P_j with an interval."""
    if J.size:
        r = contact / P[J][None]
        i = np.unravel_index(np.argmin(r), r.shape)
        if r[i] < cmin[0]:
            cmin = (float(r[i]), int(J[i[1]]), float(v * tt[i[0]] - a_pos[J[i[1]]]))
    return cmin


def _integrate(rhs: _CoupledRHS, breaks: FloatArray, h: float, rtol: float, method: str):
    """Integrate interval by interval (the set of wheels on the span is constant within one)
    and sample every interval at step <= h (both ends included).

    Returns the samples {"t", "q", "qdd", "ydd", "y"} (lists, one entry per interval), the
    contact minimum (ratio, axle, x), the number of right-hand-side evaluations and the final
    state.
    """
    pb, v = rhs.pb, rhs.v
    a_pos, P = pb.vs.axle_positions, pb.vs.P
    n_m, n_y = pb.ms.n_modes, rhs.n_y
    f_hi = pb.highest_frequency()
    Y = np.zeros(2 * (n_m + n_y))
    t0 = 0.0
    samples: dict[str, list] = {k: [] for k in ("t", "q", "qdd", "ydd", "y")}
    cmin = (np.inf, 0, 0.0)
    nfev = 0
    for tb in breaks:
        tm = 0.5 * (t0 + tb)
        xm = v * tm - a_pos
        J = np.nonzero((xm >= 0) & (xm <= pb.L))[0]
        sol = solve_ivp(
            rhs.at,
            (t0, tb),
            Y,
            method=method,
            rtol=rtol,
            atol=1e-12 * rtol,
            dense_output=True,
            max_step=0.25 / f_hi,
            args=(J,),
        )
        if not sol.success:  # pragma: no cover
            raise SolverError(f"solve_ivp failed at t = {t0:.4g} s: {sol.message}")
        nfev += sol.nfev
        n = max(2, int(math.ceil((tb - t0) / h)) + 1)
        tt = np.linspace(t0, tb, n)
        _, q, qdd, ydd, contact = rhs.batch(tt, sol.sol(tt), J)
        samples["t"].append(tt)
        samples["q"].append(q)
        samples["qdd"].append(qdd)
        samples["ydd"].append(ydd)
        samples["y"].append(sol.sol(tt)[n_m : n_m + n_y].T)
        cmin = _min_contact(cmin, contact, J, P, v, tt, a_pos)
        Y = sol.y[:, -1]
        t0 = tb
    return samples, cmin, nfev, Y


def _sampled_peaks(t: FloatArray, Q: FloatArray, QDD: FloatArray, phi_obs: FloatArray, h: float):
    """Peaks of |displacement| (p = 0) and |acceleration| (2) at the points over the samples,
    refined by the parabola through the neighbouring samples (inner maxima only)."""
    best, best_t = {}, {}
    for p, arr in ((0, Q), (2, QDD)):
        yv = np.abs(arr @ phi_obs.T)  # (n_t, n_obs)
        i = np.argmax(yv, axis=0)
        cols = np.arange(yv.shape[1])
        val, tm = yv[i, cols], t[i]
        inner = (i > 0) & (i < t.size - 1)
        i0 = np.clip(i, 1, t.size - 2)
        y0_, y1_, y2_ = yv[i0 - 1, cols], yv[i0, cols], yv[i0 + 1, cols]
        refined, sh = parabolic_peak(y0_, y1_, y2_, inner)
        val = np.where(inner, refined, val)
        best[p] = val[None]
        best_t[p] = (tm + sh * h)[None]
    return best, best_t


def ivp(
    pb: CoupledProblem,
    speed: float,
    phi_obs: FloatArray,
    *,
    rtol: float = 1e-9,
    samples_per_period: float = 60.0,
    method: str = "DOP853",
) -> PeakResult:
    """Reference solution for one speed with `scipy.integrate.solve_ivp`."""
    ms, vs = pb.ms, pb.vs
    v = float(speed)
    n_m, n_y = ms.n_modes, vs.n_units * vs.b
    rhs = _CoupledRHS(pb, v)
    t_end, breaks = _breaks(pb, v)
    h = 1.0 / (samples_per_period * pb.highest_frequency())
    samples, cmin, nfev, Y = _integrate(rhs, breaks, h, rtol, method)
    t = np.concatenate(samples["t"])
    Q = np.concatenate(samples["q"])
    QDD = np.concatenate(samples["qdd"])
    best, best_t = _sampled_peaks(t, Q, QDD, phi_obs, h)
    q_end, qd_end = Y[:n_m], Y[n_m + n_y : 2 * n_m + n_y]
    free_vibration_tail(ms, pb.zeta, q_end[None], qd_end[None], phi_obs, best, best_t, t_end)
    max_body = None
    if vs.body_dof is not None and vs.n_units:
        max_body = np.array([np.abs(np.concatenate(samples["ydd"])[:, :, vs.body_dof]).max()])
    return PeakResult(
        acceleration=best[2],
        displacement=best[0],
        acceleration_time=best_t[2],
        displacement_time=best_t[0],
        min_contact_ratio=np.array([cmin[0]]),
        min_contact_axle=np.array([cmin[1]]),
        min_contact_x=np.array([cmin[2]]),
        max_body_acc=max_body,
        n_steps=nfev,
        dt=np.array([h]),
        history={
            "t": t,
            "q": Q.T,
            "qdd": QDD.T,
            "y": np.concatenate(samples["y"]).T,
            "t_exit": float(t_end),
            "q_exit": np.array(q_end, dtype=float),
            "qd_exit": np.array(qd_end, dtype=float),
        },
    )
