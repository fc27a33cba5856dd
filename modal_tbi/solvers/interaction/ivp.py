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
from ..peaks import PeakResult, free_vibration_peaks, parabolic_peak

if TYPE_CHECKING:
    from .problem import CoupledProblem

FloatArray = NDArray[np.float64]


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
    n_m, nu, b = ms.n_modes, vs.n_units, vs.b
    a_pos, P = vs.axle_positions, vs.P
    conv = 1.0 if pb.conv else 0.0
    Minv_u = np.linalg.inv(vs.M_u) if nu else None
    n_y = nu * b

    def batch(t: FloatArray, Y: FloatArray, J: NDArray[np.int_]):
        """State derivative and contact forces for samples t (n_t,), Y (n_state, n_t), with
        the wheels J on the span (fixed within an integration interval)."""
        n_t = t.size
        q, y = Y[:n_m].T, Y[n_m : n_m + n_y].T.reshape(n_t, nu, b)
        qd, yd = Y[n_m + n_y : 2 * n_m + n_y].T, Y[2 * n_m + n_y :].T.reshape(n_t, nu, b)
        x = np.clip(v * t[:, None] - a_pos[J][None, :], 0, pb.L)  # (n_t, n_J)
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
        force = P[J][None] - (mJ * known + cJ * ud + kJ * u)  # without the m_j phi.q'' term
        ydd = np.zeros((n_t, nu, b))
        if nu:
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
            ydd = np.einsum("uab,tub->tua", Minv_u, fy)
        Mqq = np.diag(pb.Mb)[None] + np.einsum("j,tja,tjb->tab", mJ, ph, ph)
        rq = np.einsum("tjm,tj->tm", ph, force) - pb.Cb * qd - pb.Kb * q
        qdd = np.linalg.solve(Mqq, rq[..., None])[..., 0]
        contact = force - mJ * np.einsum("tjm,tm->tj", ph, qdd)
        dY = np.concatenate([qd.T, yd.reshape(n_t, -1).T, qdd.T, ydd.reshape(n_t, -1).T])
        return dY, q, qdd, ydd, contact

    f_hi = pb.highest_frequency()
    t_end = (a_pos[-1] + pb.L) / v
    ev = (a_pos[:, None] + ms.nodes[None, :]).ravel() / v
    breaks = np.unique(np.concatenate([ev[(ev > 0) & (ev < t_end)], [t_end]]))
    keep = np.concatenate([[True], np.diff(breaks) > 1e-9 * t_end])
    breaks = breaks[keep]
    Y = np.zeros(2 * (n_m + n_y))
    t0 = 0.0
    h = 1.0 / (samples_per_period * f_hi)
    ts, qs, qdds, ydds, ys = [], [], [], [], []
    cmin = (np.inf, 0, 0.0)
    nfev = 0
    for tb in breaks:
        tm = 0.5 * (t0 + tb)
        xm = v * tm - a_pos
        J = np.nonzero((xm >= 0) & (xm <= pb.L))[0]

        def rhs(t, Yv, J=J):
            return batch(np.array([t]), Yv[:, None], J)[0][:, 0]

        sol = solve_ivp(
            rhs,
            (t0, tb),
            Y,
            method=method,
            rtol=rtol,
            atol=1e-12 * rtol,
            dense_output=True,
            max_step=0.25 / f_hi,
        )
        if not sol.success:  # pragma: no cover
            raise SolverError(f"solve_ivp failed at t = {t0:.4g} s: {sol.message}")
        nfev += sol.nfev
        n = max(2, int(math.ceil((tb - t0) / h)) + 1)
        tt = np.linspace(t0, tb, n)
        _, q, qdd, ydd, contact = batch(tt, sol.sol(tt), J)
        ts.append(tt)
        qs.append(q)
        qdds.append(qdd)
        ydds.append(ydd)
        ys.append(sol.sol(tt)[n_m : n_m + n_y].T)
        if J.size:
            r = contact / P[J][None]
            i = np.unravel_index(np.argmin(r), r.shape)
            if r[i] < cmin[0]:
                cmin = (float(r[i]), int(J[i[1]]), float(v * tt[i[0]] - a_pos[J[i[1]]]))
        Y = sol.y[:, -1]
        t0 = tb
    t = np.concatenate(ts)
    Q = np.concatenate(qs)
    QDD = np.concatenate(qdds)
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
    q_end, qd_end = Y[:n_m], Y[n_m + n_y : 2 * n_m + n_y]
    fv = free_vibration_peaks(ms, pb.zeta, q_end[None], qd_end[None], phi_obs, best)
    for p in (0, 2):
        val, tau = fv[p]
        upd = val > best[p]
        best[p] = np.where(upd, val, best[p])
        best_t[p] = np.where(upd, t_end + tau, best_t[p])
    body = vs.body_dof
    max_body = None
    if body is not None and nu:
        max_body = np.array([np.abs(np.concatenate(ydds)[:, :, body]).max()])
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
        history={"t": t, "q": Q.T, "qdd": QDD.T, "y": np.concatenate(ys).T},
    )
