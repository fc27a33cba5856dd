"""The fixed-step time loop of `fixed_step` as one compiled kernel (numba, optional).

The kernel does, per step and per speed, exactly what the numpy path of `fixed_step` does
batched over speeds (`_bridge_predictor`, `_Units.predict`, `_wheel_coupling` with
`_unit_coupling`, `_Units.advance`, `PeakTracker.update`, `ContactTracker.update`); the numpy
path stays the reference it is tested against (same numbers to rounding).  Only the order of
the sums differs.  The speeds are independent, so the loop runs speed by speed inside a chunk
of steps whose moving-force states the numpy side has evaluated (`_MFStates`).

``numba`` is an optional extra (``pip install modal-tbi[fast]``): without it `AVAILABLE` is
False and `fixed_step` runs the numpy loop (`jit` is shared with `solvers._compiled`).
"""

from __future__ import annotations

import numpy as np

from .._compiled import AVAILABLE, default, jit

__all__ = ["AVAILABLE", "default", "run_steps"]
_jit = jit


@_jit
def _solve(A, b, n):  # pragma: no cover - compiled
    """Solve A x = b (n x n, partial pivoting) in place: b becomes x, A is destroyed."""
    for c in range(n):
        p = c
        big = abs(A[c, c])
        for r in range(c + 1, n):
            if abs(A[r, c]) > big:
                big = abs(A[r, c])
                p = r
        if p != c:
            for j in range(n):
                A[c, j], A[p, j] = A[p, j], A[c, j]
            b[c], b[p] = b[p], b[c]
        inv = 1.0 / A[c, c]
        for r in range(c + 1, n):
            f = A[r, c] * inv
            if f != 0.0:
                for j in range(c + 1, n):
                    A[r, j] -= f * A[c, j]
                b[r] -= f * b[c]
    for c in range(n - 1, -1, -1):
        s = b[c]
        for j in range(c + 1, n):
            s -= A[c, j] * b[j]
        b[c] = s / A[c, c]


@_jit
def _track(av, t, iv, o, best, best_t, prev, nb_prev, nb_next, pending):  # pragma: no cover
    """`PeakTracker.update` for one speed and output point."""
    if pending[iv, o]:
        nb_next[iv, o] = av
    if av > best[iv, o]:
        pending[iv, o] = True
        best[iv, o] = av
        best_t[iv, o] = t
        nb_prev[iv, o] = prev[iv, o]
        nb_next[iv, o] = 0.0
    else:
        pending[iv, o] = False
    prev[iv, o] = av


# The parts of one step mirror the numpy functions named in the module docstring.
# long function: one loop nest, kept in one piece so that numba compiles it as one
@_jit
def run_steps(k0, k1, plan, veh, mf, state, trackers):  # pragma: no cover - compiled
    """Steps k0 <= k < k1 for every speed, updating the state arrays in place.

    ``plan`` = (ds_conv, v, dt, Phi, G0, gam_q, gam_v, gam_a, w2, tzw, Minv, a0, a1, Dinv,
    starts, jj, ph, dph, d2ph, unit_first, unit_last, tr_r, tr_dr, tr_d2r, off_starts, off_jj,
    off_r, off_dr) as in `_StepPlan` and `_TrackRows` (``ds_conv`` = [ds, conv, has_track];
    the track arrays are empty on smooth track); ``veh`` = (P, m, c, k, unit_of, kvec, cvec, M_u, C_u, body, a_pos, phi_obs)
    (`VehicleSystem`, ``body`` -1 for none, the output points' shapes); ``mf`` = (qm, qmd,
    qmdd), each (n_v, k1 - k0, n_m), the moving-force states after each step; ``state`` =
    (q, qd, g, y, yd, ydd); ``trackers`` = (disp, acc, cmin, caxle, cx, max_body,
    max_dq) with ``disp``/``acc`` = (best, best_t, prev, nb_prev, nb_next, pending) of the peak
    trackers, ``cmin, caxle, cx, max_dq`` the contact tracker and ``max_body`` (n_v,) or empty.
    """
    (ds_conv, v, dt, Phi, G0, gam_q, gam_v, gam_a, w2, tzw, Minv, a0, a1, Dinv) = plan[:14]
    (starts, jj, ph, dph, d2ph, unit_first, unit_last) = plan[14:21]
    (tr_r, tr_dr, tr_d2r, off_starts, off_jj, off_r, off_dr) = plan[21:]
    P, m, c, kw, unit_of, kvec, cvec, M_u, C_u, body, a_pos, phi_obs = veh
    qm, qmd, qmdd = mf
    q, qd, g, y, yd, ydd = state
    disp, acc, cmin, caxle, cx, max_body, max_dq = trackers
    ds, conv, has_track = ds_conv[0], ds_conv[1], ds_conv[2] != 0.0
    n_v, n_m = q.shape
    n_u = y.shape[1]
    b = y.shape[2] if n_u else 0
    n_obs = phi_obs.shape[0]
    n_jmax = 0
    for k in range(k0, k1):
        n_jmax = max(n_jmax, starts[k + 1] - starts[k])
    Q0 = np.empty(n_m)
    V0 = np.empty(n_m)
    A0 = np.empty(n_m)
    gn = np.empty(n_m)
    T = np.empty((n_m, n_m))
    F0 = np.empty(max(n_jmax, 1))
    u0 = np.empty(max(n_jmax, 1))
    ud0 = np.empty(max(n_jmax, 1))
    dF = np.empty((max(n_jmax, 1), n_m))
    yfree = np.empty((max(n_u, 1), max(b, 1)))
    f0u = np.empty((max(n_u, 1), max(b, 1)))
    dfu = np.empty((max(n_u, 1), max(b, 1), n_m))
    ynew = np.empty((max(n_u, 1), max(b, 1)))
    yd0 = np.empty((max(n_u, 1), max(b, 1)))
    dyu = np.empty((max(n_u, 1), max(b, 1), n_m))
    rm = np.empty(max(b, 1))
    rc = np.empty(max(b, 1))
    ry = np.empty(max(b, 1))
    for k in range(k0, k1):
        kc = k - k0
        r0 = starts[k]
        nJ = starts[k + 1] - r0
        lo = 0
        hi = 0
        if n_u:
            lo = np.searchsorted(unit_last, k, side="left")
            hi = max(np.searchsorted(unit_first, k, side="right"), lo)
        s_now = (k + 1) * ds
        for iv in range(n_v):
            vv = v[iv]
            # bridge predictor (g_{k+1} = 0), exact first-order hold
            for n in range(n_m):
                Q0[n] = (
                    Phi[iv, n, 0, 0] * q[iv, n]
                    + Phi[iv, n, 0, 1] * qd[iv, n]
                    + G0[iv, n, 0] * g[iv, n]
                )
                V0[n] = (
                    Phi[iv, n, 1, 0] * q[iv, n]
                    + Phi[iv, n, 1, 1] * qd[iv, n]
                    + G0[iv, n, 1] * g[iv, n]
                )
                A0[n] = -tzw[n] * V0[n] - w2[n] * Q0[n]
                gn[n] = 0.0
            # the units' free Newmark step
            for u in range(lo, hi):
                for i in range(b):
                    rm[i] = a0[iv] * y[iv, u, i] + (4.0 / dt[iv]) * yd[iv, u, i] + ydd[iv, u, i]
                    rc[i] = a1[iv] * y[iv, u, i] + yd[iv, u, i]
                for i in range(b):
                    s = 0.0
                    for j in range(b):
                        s += M_u[u, i, j] * rm[j] + C_u[u, i, j] * rc[j]
                    ry[i] = s
                for i in range(b):
                    s = 0.0
                    for j in range(b):
                        s += Dinv[iv, u, i, j] * ry[j]
                    yfree[u, i] = s
                    ynew[u, i] = s
                    f0u[u, i] = 0.0
                    for n in range(n_m):
                        dfu[u, i, n] = 0.0
                        dyu[u, i, n] = 0.0
            # wheels of the window's units off the span ride the profile on rigid ground
            if has_track and n_u:
                for row in range(off_starts[k], off_starts[k + 1]):
                    j = off_jj[row]
                    u = unit_of[j]
                    for i in range(b):
                        rm[i] = -(kvec[j, i] * off_r[row] + vv * cvec[j, i] * off_dr[row])
                    for i in range(b):
                        s = 0.0
                        for jb in range(b):
                            s += Dinv[iv, u, i, jb] * rm[jb]
                        yfree[u, i] += s
                        ynew[u, i] = yfree[u, i]
            if nJ:
                # wheel motion at g = 0 and the slopes of the wheel forces
                for r in range(nJ):
                    row = r0 + r
                    j = jj[row]
                    a_ = 0.0
                    ad = 0.0
                    add = 0.0
                    s1 = 0.0
                    s1d = 0.0
                    s2 = 0.0
                    for n in range(n_m):
                        qt = Q0[n] + qm[iv, kc, n]
                        qtd = V0[n] + qmd[iv, kc, n]
                        qtdd = A0[n] + qmdd[iv, kc, n]
                        a_ += qt * ph[row, n]
                        ad += qtd * ph[row, n]
                        add += qtdd * ph[row, n]
                        s1 += qt * dph[row, n]
                        s1d += qtd * dph[row, n]
                        s2 += qt * d2ph[row, n]
                    u0[r] = a_
                    ud0[r] = ad + conv * vv * s1
                    udd = add + conv * (2.0 * vv * s1d + vv * vv * s2)
                    if has_track:  # the wheel follows the profile: w = u + r(x)
                        u0[r] += tr_r[row]
                        ud0[r] += vv * tr_dr[row]
                        udd += vv * vv * tr_d2r[row]
                    mj, cj, kj = m[j], c[j], kw[j]
                    F0[r] = P[j] - (mj * udd + cj * ud0[r] + kj * u0[r])
                    for n in range(n_m):
                        gq, gv, ga = gam_q[iv, n], gam_v[iv, n], gam_a[iv, n]
                        x = ph[row, n] * (mj * ga + cj * gv + kj * gq)
                        if conv != 0.0:
                            x += vv * dph[row, n] * (2.0 * mj * gv + cj * gq)
                            x += vv * vv * d2ph[row, n] * (mj * gq)
                        dF[r, n] = -x
                    # the forcing of the wheel's unit, affine in g_{k+1}
                    u = unit_of[j]
                    if u >= 0:
                        for i in range(b):
                            f0u[u, i] -= kvec[j, i] * u0[r] + cvec[j, i] * ud0[r]
                            for n in range(n_m):
                                du = ph[row, n] * gam_q[iv, n]
                                dud = (
                                    ph[row, n] * gam_v[iv, n]
                                    + conv * vv * dph[row, n] * gam_q[iv, n]
                                )
                                dfu[u, i, n] -= kvec[j, i] * du + cvec[j, i] * dud
                # condense the units: y_{k+1} = y_free + Dinv f0 + (Dinv df) g
                for u in range(lo, hi):
                    for i in range(b):
                        s = 0.0
                        for jb in range(b):
                            s += Dinv[iv, u, i, jb] * f0u[u, jb]
                        ynew[u, i] = yfree[u, i] + s
                        yd0[u, i] = a1[iv] * (ynew[u, i] - y[iv, u, i]) - yd[iv, u, i]
                        for n in range(n_m):
                            s = 0.0
                            for jb in range(b):
                                s += Dinv[iv, u, i, jb] * dfu[u, jb, n]
                            dyu[u, i, n] = s
                for r in range(nJ):
                    j = jj[r0 + r]
                    u = unit_of[j]
                    if u >= 0:
                        s = 0.0
                        for i in range(b):
                            s += kvec[j, i] * ynew[u, i] + cvec[j, i] * yd0[u, i]
                        F0[r] -= s
                        for n in range(n_m):
                            s = 0.0
                            for i in range(b):
                                s += (kvec[j, i] + a1[iv] * cvec[j, i]) * dyu[u, i, n]
                            dF[r, n] -= s
                # (I - T) g = g0 with g0 = (1/M) sum phi (F0 - P), T = (1/M) sum phi dF
                for n in range(n_m):
                    s = 0.0
                    for r in range(nJ):
                        s += ph[r0 + r, n] * (F0[r] - P[jj[r0 + r]])
                    gn[n] = s * Minv[n]
                    for n2 in range(n_m):
                        s = 0.0
                        for r in range(nJ):
                            s += ph[r0 + r, n] * dF[r, n2]
                        T[n, n2] = (1.0 if n == n2 else 0.0) - s * Minv[n]
                _solve(T, gn, n_m)
                # contact forces and their running minimum (first wheel of the minimum)
                rmin = np.inf
                imin = 0
                for r in range(nJ):
                    s = F0[r]
                    for n in range(n_m):
                        s += dF[r, n] * gn[n]
                    ratio = s / P[jj[r0 + r]]
                    j = jj[r0 + r]
                    max_dq[iv, j] = max(max_dq[iv, j], abs(ratio - 1.0))
                    if ratio < rmin:
                        rmin = ratio
                        imin = r
                if rmin < cmin[iv]:
                    j = jj[r0 + imin]
                    cmin[iv] = rmin
                    caxle[iv] = j
                    cx[iv] = s_now - a_pos[j]
                for u in range(lo, hi):
                    for i in range(b):
                        s = 0.0
                        for n in range(n_m):
                            s += dyu[u, i, n] * gn[n]
                        ynew[u, i] += s
            # the bridge at k+1
            for n in range(n_m):
                q[iv, n] = Q0[n] + gam_q[iv, n] * gn[n]
                qd[iv, n] = V0[n] + gam_v[iv, n] * gn[n]
                A0[n] = A0[n] + gam_a[iv, n] * gn[n]  # q~'' at k+1
                g[iv, n] = gn[n]
            # the units at k+1 (average acceleration)
            for u in range(lo, hi):
                for i in range(b):
                    ydn = a1[iv] * (ynew[u, i] - y[iv, u, i]) - yd[iv, u, i]
                    yddn = a1[iv] * (ydn - yd[iv, u, i]) - ydd[iv, u, i]
                    y[iv, u, i] = ynew[u, i]
                    yd[iv, u, i] = ydn
                    ydd[iv, u, i] = yddn
            if body >= 0 and hi > lo:
                mb = 0.0
                for u in range(lo, hi):
                    mb = max(mb, abs(ydd[iv, u, body]))
                max_body[iv] = max(max_body[iv], mb)
            # the output points
            t_now = s_now / vv
            for o in range(n_obs):
                sd = 0.0
                sa = 0.0
                for n in range(n_m):
                    sd += (q[iv, n] + qm[iv, kc, n]) * phi_obs[o, n]
                    sa += (A0[n] + qmdd[iv, kc, n]) * phi_obs[o, n]
                _track(abs(sd), t_now, iv, o, disp[0], disp[1], disp[2], disp[3], disp[4], disp[5])
                _track(abs(sa), t_now, iv, o, acc[0], acc[1], acc[2], acc[3], acc[4], acc[5])
