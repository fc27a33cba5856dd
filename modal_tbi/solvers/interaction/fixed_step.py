"""The fast fixed-step path of the coupled train–bridge solver, batched over speeds.

See `modal_tbi.solvers.interaction` for the model.  The moving-force part of the response is
the exact closed form of `modal_tbi.solvers.moving_forces`; only the interaction part
q~ = q - q_MF is stepped, with the bridge modes propagated exactly for an interaction force
linear over the step (first-order hold) and the vehicle units by average-acceleration Newmark.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ...errors import SolverError
from ...modes import ModeShapes
from ..moving_forces import solve_modal
from ..peaks import PeakResult, free_vibration_peaks, parabolic_peak

if TYPE_CHECKING:
    from .problem import CoupledProblem

FloatArray = NDArray[np.float64]


def shapes(ms: ModeShapes, x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """phi, phi', phi'' at positions x: each (n_x, n_m)."""
    if x.size == 0:
        z = np.zeros((0, ms.n_modes))
        return z, z, z
    return ms.phi(x).T, ms.dphi(x).T, ms.d2phi(x).T


def foh_coefficients(omega: FloatArray, zeta: FloatArray, dt: FloatArray):
    """Exact discretisation of q'' + 2 zeta w q' + w^2 q = g(t) for g linear over a step.

    Returns Phi (n_v, n_m, 2, 2), Ga, Gb (n_v, n_m, 2) with
    [q, q']_{k+1} = Phi [q, q']_k + (Ga - Gb) g_k + Gb g_{k+1}, from the closed form
    Phi = exp(A h), Ga = A^-1 (Phi - I) B, Gb = A^-1 (Ga / h - B), B = [0, 1]
    (integration by parts of the convolution with the ramp); checked against `expm` in tests.
    """
    h = np.asarray(dt, dtype=float)[:, None]  # (n_v, 1)
    w = np.asarray(omega, dtype=float)[None, :]
    z = np.asarray(zeta, dtype=float)[None, :]
    wd = w * np.sqrt(1.0 - z**2)
    e = np.exp(-z * w * h)
    c, sn = np.cos(wd * h), np.sin(wd * h)
    r = z * w / wd
    Phi = np.empty(np.broadcast(h, w).shape + (2, 2))
    Phi[..., 0, 0] = e * (c + r * sn)
    Phi[..., 0, 1] = e * sn / wd
    Phi[..., 1, 0] = -e * w**2 * sn / wd
    Phi[..., 1, 1] = e * (c - r * sn)

    # A^-1 = [[-2 zeta / w, -1 / w^2], [1, 0]];  (Phi - I) B = [Phi01, Phi11 - 1]
    def ainv(x0, x1):
        return (-2 * z / w) * x0 - x1 / w**2, x0

    ga0, ga1 = ainv(Phi[..., 0, 1], Phi[..., 1, 1] - 1.0)
    gb0, gb1 = ainv(ga0 / h, ga1 / h - 1.0)
    Ga = np.stack([ga0, ga1], axis=-1)
    Gb = np.stack([gb0, gb1], axis=-1)
    return Phi, Ga, Gb


def fixed_step(
    pb: CoupledProblem,
    speeds: FloatArray,
    phi_obs: FloatArray,
    *,
    steps_per_period: float = 10.0,
    record: bool = False,
    v_ref: float | None = None,
) -> PeakResult:
    """Fixed-step solution batched over all speeds (see the module docstring).

    Parameters
    ----------
    speeds : (n_v,) [m/s]
    phi_obs : (n_obs, n_m) mode shapes at the output points
    steps_per_period : float
        Steps per period of the highest frequency (bridge modes, vehicle units).
    record : bool
        Keep the time histories of the first speed.
    v_ref : float, optional
        Speed that sets the step in train position (default: the lowest of `speeds`); pass
        the same value to split one sweep into chunks with identical steps [m/s].
    """
    ms, vs = pb.ms, pb.vs
    v = np.asarray(speeds, dtype=float)
    n_v, n_m = v.size, ms.n_modes
    n_obs = phi_obs.shape[0]
    f_hi = pb.highest_frequency()
    # the interaction force varies at the bridge frequencies: keep >= 40 steps per period
    # of the first mode even when few modes are used
    dt_max = min(1.0 / (steps_per_period * f_hi), 1.0 / (40.0 * float(ms.f[0])))
    ds = float(v.min() if v_ref is None else min(v_ref, v.min())) * dt_max
    s_end = vs.axle_positions[-1] + pb.L
    n_steps = int(math.ceil(s_end / ds))
    ds = s_end / n_steps
    dt = ds / v  # (n_v,)
    # exact first-order-hold propagation of every mode at every speed
    Phi, Ga, Gb = foh_coefficients(ms.omega, pb.zeta, dt)  # (n_v, n_m, 2, 2), (n_v, n_m, 2)
    G0 = Ga - Gb  # multiplies g_k
    G1 = Gb  # multiplies g_{k+1}
    w2 = ms.omega**2
    tzw = 2 * pb.zeta * ms.omega
    gam_q, gam_v = G1[..., 0], G1[..., 1]  # (n_v, n_m)
    gam_a = 1.0 - tzw * gam_v - w2 * gam_q
    # Newmark (average acceleration) for the vehicle units
    a0 = 4.0 / dt**2
    a1 = 2.0 / dt
    conv = 1.0 if pb.conv else 0.0
    nu, b = vs.n_units, vs.b
    if nu:
        D = (
            vs.K_u[None]
            + a0[:, None, None, None] * vs.M_u[None]
            + a1[:, None, None, None] * vs.C_u[None]
        )
        Dinv = np.linalg.inv(D)  # (n_v, n_u, b, b)
    mf = solve_modal(ms, vs.axle_positions, vs.P, v, pb.zeta)
    pos_ev = mf.events.pos
    chunk = max(1, min(n_steps, 200_000 // max(n_v, 1)))
    q = np.zeros((n_v, n_m))  # interaction part q~ (total = MF + q~)
    qd = np.zeros_like(q)
    qdd = np.zeros_like(q)
    g = np.zeros_like(q)  # interaction modal force per unit modal mass at the current step
    y = np.zeros((n_v, nu, b))
    yd = np.zeros_like(y)
    ydd = np.zeros_like(y)
    a_pos, P = vs.axle_positions, vs.P
    ks = np.arange(1, n_steps + 1)
    xs = ks[:, None] * ds - a_pos[None, :]
    on = (xs >= 0) & (xs <= pb.L)
    kk, jj = np.nonzero(on)
    ph_all, dph_all, d2ph_all = shapes(ms, np.clip(xs[kk, jj], 0, pb.L))
    starts = np.searchsorted(kk, np.arange(n_steps + 1))
    best = {p: np.zeros((n_v, n_obs)) for p in (0, 2)}
    best_t = {p: np.zeros((n_v, n_obs)) for p in (0, 2)}
    prev = {p: np.zeros((n_v, n_obs)) for p in (0, 2)}
    nb_prev = {p: np.zeros((n_v, n_obs)) for p in (0, 2)}
    nb_next = {p: np.zeros((n_v, n_obs)) for p in (0, 2)}
    pending = {p: np.zeros((n_v, n_obs), dtype=bool) for p in (0, 2)}
    min_ratio = np.full(n_v, np.inf)
    min_axle = np.zeros(n_v, dtype=int)
    min_x = np.zeros(n_v)
    body = vs.body_dof
    max_body = np.zeros(n_v) if (body is not None and nu) else None
    hist: dict | None = {k: [] for k in ("t", "q", "qdd", "contact", "y")} if record else None
    Minv = 1.0 / ms.modal_mass
    vv = v[:, None]
    eye = np.eye(n_m)[None]
    if nu:
        # step window of each unit: from its first wheel's entry to its last wheel's exit
        first_a = np.full(nu, np.inf)
        last_a = np.full(nu, -np.inf)
        has = vs.unit_of >= 0
        np.minimum.at(first_a, vs.unit_of[has], a_pos[has])
        np.maximum.at(last_a, vs.unit_of[has], a_pos[has])
        unit_first = np.floor(first_a / ds).astype(int) - 1  # step k updates to s_{k+1}
        unit_last = np.ceil((last_a + pb.L) / ds).astype(int)
        if np.any(np.diff(unit_first) < 0) or np.any(np.diff(unit_last) < 0):  # pragma: no cover
            raise SolverError("vehicle units must be ordered front to rear")
    else:
        lo = 0
    for k in range(n_steps):
        if k % chunk == 0:  # exact MF states at the next `chunk` steps, all speeds
            kc = np.arange(k + 1, min(k + chunk, n_steps) + 1)
            s_k = kc * ds
            ie_k = np.clip(np.searchsorted(pos_ev, s_k, side="right") - 1, 0, pos_ev.size - 1)
            ivf = np.repeat(np.arange(n_v), kc.size)
            tau = np.tile(s_k - pos_ev[ie_k], n_v) / v[ivf]
            q0_, q1_, q2_ = mf.evaluate(ivf, np.tile(ie_k, n_v), tau, (0, 1, 2))
            cache = [x.reshape(n_v, kc.size, n_m) for x in (q0_, q1_, q2_)]
            k_base = k
        qm, qmd, qmdd = (c_[:, k - k_base] for c_ in cache)
        # predictors: bridge states at k+1 for g_{k+1} = 0 (exact FOH), unit rhs
        Q0 = Phi[..., 0, 0] * q + Phi[..., 0, 1] * qd + G0[..., 0] * g
        V0 = Phi[..., 1, 0] * q + Phi[..., 1, 1] * qd + G0[..., 1] * g
        A0 = -tzw * V0 - w2 * Q0
        sl = slice(starts[k], starts[k + 1])
        J = jj[sl]
        ph, dph, d2ph = ph_all[sl], dph_all[sl], d2ph_all[sl]
        if nu:
            # units between their first wheel's entry and last wheel's exit (contiguous);
            # the others are at rest (not yet arrived) or gone (no longer coupled)
            lo = int(np.searchsorted(unit_last, k, side="left"))
            hi = int(np.searchsorted(unit_first, k, side="right"))
            ua = slice(lo, max(hi, lo))
            ya, yda, ydda = y[:, ua], yd[:, ua], ydd[:, ua]
            Ry = np.einsum(
                "uab,vub->vua",
                vs.M_u[ua],
                a0[:, None, None] * ya + (4.0 / dt)[:, None, None] * yda + ydda,
            )
            Ry += np.einsum("uab,vub->vua", vs.C_u[ua], a1[:, None, None] * ya + yda)
            Dia = Dinv[:, ua]
            y_new = np.einsum("vuab,vub->vua", Dia, Ry)
        if J.size:
            mJ, cJ, kJ = vs.m[J], vs.c[J], vs.k[J]
            # wheel motion: u = u0 + du . g (per speed, wheel; du over modes)
            qt0, qtd0, qtdd0 = Q0 + qm, V0 + qmd, A0 + qmdd
            u0 = qt0 @ ph.T
            ud0 = qtd0 @ ph.T + conv * vv * (qt0 @ dph.T)
            udd0 = qtdd0 @ ph.T + conv * (2 * vv * (qtd0 @ dph.T) + vv**2 * (qt0 @ d2ph.T))
            du = ph[None] * gam_q[:, None, :]  # (v, j, m)
            dud = (
                ph[None] * gam_v[:, None, :]
                + conv * v[:, None, None] * dph[None] * gam_q[:, None, :]
            )
            dudd = ph[None] * gam_a[:, None, :] + conv * (
                2 * v[:, None, None] * dph[None] * gam_v[:, None, :]
                + (v**2)[:, None, None] * d2ph[None] * gam_q[:, None, :]
            )
            F0 = P[J][None] - (mJ * udd0 + cJ * ud0 + kJ * u0)
            dF = -(mJ[None, :, None] * dudd + cJ[None, :, None] * dud + kJ[None, :, None] * du)
            U = vs.unit_of[J] if nu else np.full(J.size, -1)
            act = U >= 0
            if np.any(act):
                Ja, inv = np.nonzero(act)[0], U[act] - lo  # units relative to the window
                kv, cv = vs.kvec[J[act]], vs.cvec[J[act]]
                n_ua = y_new.shape[1]
                # unit forcing from its wheels: -(kvec u + cvec u'), affine in g
                f0 = np.zeros((n_v, n_ua, b))
                np.add.at(
                    f0,
                    (slice(None), inv),
                    -(kv[None] * u0[:, Ja, None] + cv[None] * ud0[:, Ja, None]),
                )
                df = np.zeros((n_v, n_ua, b, n_m))
                np.add.at(
                    df,
                    (slice(None), inv),
                    -(
                        kv[None, :, :, None] * du[:, Ja, None, :]
                        + cv[None, :, :, None] * dud[:, Ja, None, :]
                    ),
                )
                y_new = y_new + np.einsum("vuab,vub->vua", Dia, f0)
                dyu = np.einsum("vuab,vubm->vuam", Dia, df)
                # average acceleration: y'_{k+1} = a1 (y_{k+1} - y_k) - y'_k
                yd0u = a1[:, None, None] * (y_new - ya) - yda
                dydu = a1[:, None, None, None] * dyu
                F0[:, Ja] -= np.einsum("jb,vjb->vj", kv, y_new[:, inv]) + np.einsum(
                    "jb,vjb->vj", cv, yd0u[:, inv]
                )
                dF[:, Ja] -= np.einsum("jb,vjbm->vjm", kv, dyu[:, inv]) + np.einsum(
                    "jb,vjbm->vjm", cv, dydu[:, inv]
                )
            # g_{k+1} = (1/M) sum_j phi_j (F_j - P_j) ; MF carries P_j
            g0 = ((F0 - P[J][None]) @ ph) * Minv
            T = np.einsum("jn,vjm->vnm", ph, dF) * Minv[None, :, None]
            g_new = np.linalg.solve(eye - T, g0[..., None])[..., 0]
            Fc = F0 + np.einsum("vjm,vm->vj", dF, g_new)
            ratio = Fc / P[J][None]
            i = np.argmin(ratio, axis=1)
            r = ratio[np.arange(n_v), i]
            upd = r < min_ratio
            min_ratio = np.where(upd, r, min_ratio)
            min_axle = np.where(upd, J[i], min_axle)
            min_x = np.where(upd, (k + 1) * ds - a_pos[J[i]], min_x)
            if nu and np.any(act):
                y_new = y_new + np.einsum("vuam,vm->vua", dyu, g_new)
        else:
            g_new = np.zeros_like(g)
        q_new = Q0 + gam_q * g_new
        qd_new = V0 + gam_v * g_new
        qdd = A0 + gam_a * g_new
        q, qd, g = q_new, qd_new, g_new
        if nu and y_new.shape[1]:
            yd_new = a1[:, None, None] * (y_new - ya) - yda
            ydd_new = a1[:, None, None] * (yd_new - yda) - ydda
            y[:, ua], yd[:, ua], ydd[:, ua] = y_new, yd_new, ydd_new
            if max_body is not None:
                max_body = np.maximum(max_body, np.abs(ydd_new[:, :, body]).max(axis=1))
        t_now = (k + 1) * ds / v
        qt, qtd, qtdd = q + qm, qd + qmd, qdd + qmdd
        for p, val in ((0, qt @ phi_obs.T), (2, qtdd @ phi_obs.T)):
            av = np.abs(val)
            nb_next[p] = np.where(pending[p], av, nb_next[p])
            upd = av > best[p]
            pending[p] = upd
            if np.any(upd):
                best[p] = np.where(upd, av, best[p])
                best_t[p] = np.where(upd, t_now[:, None], best_t[p])
                nb_prev[p] = np.where(upd, prev[p], nb_prev[p])
                nb_next[p] = np.where(upd, 0.0, nb_next[p])
            prev[p] = av
        if hist is not None:
            hist["t"].append(t_now[0])
            hist["q"].append(qt[0].copy())
            hist["qdd"].append(qtdd[0].copy())
            hist["y"].append(y[0].ravel().copy() if nu else np.zeros(0))
            cf = P.astype(float).copy()
            if J.size:
                cf[J] = Fc[0]
            hist["contact"].append(cf)
    for p in (0, 2):  # parabolic refinement of the sampled maxima
        y0_, y1_, y2_ = nb_prev[p], best[p], nb_next[p]
        best[p], sh = parabolic_peak(y0_, y1_, y2_, (y0_ > 0) & (y2_ > 0))
        best_t[p] = best_t[p] + sh * dt[:, None]
    t_exit = s_end / v
    fv = free_vibration_peaks(ms, pb.zeta, qt, qtd, phi_obs, best)
    for p in (0, 2):
        val, tau = fv[p]
        upd = val > best[p]
        best[p] = np.where(upd, val, best[p])
        best_t[p] = np.where(upd, t_exit[:, None] + tau, best_t[p])
    history = None
    if hist is not None:
        history = {k: np.array(x) for k, x in hist.items()}
        for key in ("q", "qdd", "contact", "y"):
            history[key] = history[key].T
    return PeakResult(
        acceleration=best[2],
        displacement=best[0],
        acceleration_time=best_t[2],
        displacement_time=best_t[0],
        min_contact_ratio=min_ratio,
        min_contact_axle=min_axle,
        min_contact_x=min_x,
        max_body_acc=max_body,
        n_steps=n_steps,
        dt=dt,
        history=history,
    )


def _run_fixed_step(args):
    pb, v, phi_obs, spp, v_ref = args
    return fixed_step(pb, v, phi_obs, steps_per_period=spp, v_ref=v_ref)


def fixed_step_sweep(
    pb: CoupledProblem,
    v: FloatArray,
    phi_obs: FloatArray,
    spp: float,
    n_workers: int,
) -> PeakResult:
    """`fixed_step` over speed chunks in worker processes (the step loop is Python bound).

    The speeds are interleaved so that every chunk has the same lowest speed and therefore the
    same step in train position (`v_ref`): chunked and unchunked sweeps give identical numbers.
    Fewer than 16 speeds, one worker or no ``fork`` start method: one process.
    """
    n = min(n_workers, v.size // 8)
    if n < 2:
        return fixed_step(pb, v, phi_obs, steps_per_period=spp)
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    try:
        ctx = mp.get_context("fork")
    except ValueError:  # pragma: no cover - platforms without fork
        return fixed_step(pb, v, phi_obs, steps_per_period=spp)
    # interleave the speeds so that every chunk has the same lowest speed (same step count)
    order = np.argsort(v)
    chunks = [np.sort(order[i::n]) for i in range(n)]
    with ProcessPoolExecutor(max_workers=n, mp_context=ctx) as ex:
        jobs = [(pb, v[c], phi_obs, spp, float(v.min())) for c in chunks]
        parts = list(ex.map(_run_fixed_step, jobs))
    idx = np.concatenate(chunks)
    inv = np.empty_like(idx)
    inv[idx] = np.arange(idx.size)

    def cat(name):
        arrs = [getattr(p_, name) for p_ in parts]
        if arrs[0] is None:
            return None
        return np.concatenate(arrs, axis=0)[inv]

    return PeakResult(
        acceleration=cat("acceleration"),
        displacement=cat("displacement"),
        acceleration_time=cat("acceleration_time"),
        displacement_time=cat("displacement_time"),
        min_contact_ratio=cat("min_contact_ratio"),
        min_contact_axle=cat("min_contact_axle"),
        min_contact_x=cat("min_contact_x"),
        max_body_acc=cat("max_body_acc"),
        n_steps=max(p_.n_steps for p_ in parts),
        dt=cat("dt"),
    )
