"""The reference path of the coupled train–bridge solver: `scipy.integrate.solve_ivp`.

One speed per call, DOP853 with tight tolerances, restarted at every wheel entry and exit (the
set of wheels on the span is constant within an integration interval).  With a track profile
the integration starts with the first axle `CoupledProblem.lead_in` ahead of the line and every
wheel, on the span or off it, follows the profile.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, cast

import numpy as np
from numpy.typing import NDArray

from ..._lazy import lazy_module
from ..._numeric import sampled_maximum
from ...errors import SolverError
from ..peak_result import PeakResult
from ._tracking import free_vibration_tail

integrate = lazy_module("scipy.integrate")  # imported at first use (issue 24: fast import)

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
        a = vs.axle_positions
        self.track = pb.track(-pb.lead_in - 1.0, pb.L + float(a[-1] - a[0]) + 1.0)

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
        x_all = v * t[:, None] - vs.axle_positions[None, :]  # (n_t, n_w)
        x = np.clip(x_all[:, J], 0, pb.L)  # (n_t, n_J)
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
        # every wheel's displacement and velocity (off the span: the rigid ground's profile)
        w, wd = np.zeros_like(x_all), np.zeros_like(x_all)
        if self.track is not None:
            r, dr, d2r = self.track(x_all)
            w, wd = r, v * dr
            u, ud = u + r[:, J], ud + v * dr[:, J]
            known = known + v * v * d2r[:, J]
        w[:, J], wd[:, J] = u, ud
        force = vs.P[J][None] - (mJ * known + cJ * ud + kJ * u)  # without the m_j phi.q'' term
        ydd = np.zeros((n_t, nu, b))
        if nu:
            ydd = self._units(J, y, yd, w, wd, force)
        Mqq = np.diag(pb.Mb)[None] + np.einsum("j,tja,tjb->tab", mJ, ph, ph)
        rq = np.einsum("tjm,tj->tm", ph, force) - pb.Cb * qd - pb.Kb * q
        qdd = np.linalg.solve(Mqq, rq[..., None])[..., 0]
        contact = force - mJ * np.einsum("tjm,tm->tj", ph, qdd)
        dY = np.concatenate([qd.T, yd.reshape(n_t, -1).T, qdd.T, ydd.reshape(n_t, -1).T])
        return dY, q, qdd, ydd, contact

    def _units(self, J, y, yd, w, wd, force) -> FloatArray:
        """Unit accelerations y'' (n_t, n_u, b) driven by the displacements and velocities
        `w`, `wd` (n_t, n_w) of all wheels; subtracts the suspension forces of the wheels of `J`
        with units from `force` (in place)."""
        vs = self.pb.vs
        U = vs.unit_of[J]
        act = U >= 0
        kv, cv = vs.kvec[J[act]], vs.cvec[J[act]]
        force[:, act] -= np.einsum("jb,tjb->tj", kv, y[:, U[act]]) + np.einsum(
            "jb,tjb->tj", cv, yd[:, U[act]]
        )
        fy = -np.einsum("uab,tub->tua", vs.C_u, yd) - np.einsum("uab,tub->tua", vs.K_u, y)
        allw = np.flatnonzero(vs.unit_of >= 0)
        kva, cva = vs.kvec[allw], vs.cvec[allw]
        np.add.at(
            fy,
            (slice(None), vs.unit_of[allw]),  # type: ignore[arg-type]  # numpy stubs
            -(kva[None] * w[:, allw, None] + cva[None] * wd[:, allw, None]),
        )
        if self.pb.unilateral:
            self._unilateral(J, y, w, force, fy)
        return np.einsum("uab,tub->tua", cast(FloatArray, self.Minv_u), fy)  # units: set

    def _unilateral(self, J, y, w, force, fy) -> None:
        """Contact springs that cannot pull: where ``F = P + k_H (z - w)`` < 0 the wheel is in
        the air, F = 0 (`force` of the wheels J and the wheel DOFs' forcing `fy` corrected in
        place)."""
        vs = self.pb.vs
        assert vs.contact_dof is not None  # unilateral: contact springs
        F_lin, F = self.contact_forces(y, w)
        with_spring = np.flatnonzero(vs.contact_dof >= 0)
        dof = vs.contact_dof[with_spring]
        fy_flat = fy.reshape(fy.shape[0], -1)  # a view: (n_t, n_u b)
        fy_flat[:, dof] += F_lin - F
        pos = np.searchsorted(with_spring, J)
        on = (pos < with_spring.size) & (with_spring[np.minimum(pos, with_spring.size - 1)] == J)
        force[:, on] = F[:, pos[on]]

    def contact_forces(self, y, w) -> tuple[FloatArray, FloatArray]:
        """(linear, clamped at 0) forces of the contact springs, (n_t, n_springs), from the
        unit DOFs y (n_t, n_u, b) and the rail under every wheel w (n_t, n_w)."""
        vs = self.pb.vs
        assert vs.contact_dof is not None and vs.contact_stiffness is not None  # springs
        with_spring = np.flatnonzero(vs.contact_dof >= 0)
        z = y.reshape(y.shape[0], -1)[:, vs.contact_dof[with_spring]]
        F_lin = vs.P[with_spring][None] + vs.contact_stiffness * (z - w[:, with_spring])
        return F_lin, np.maximum(F_lin, 0.0)


def _highest_frequency(pb: CoupledProblem, v: float) -> float:
    """The bridge's and the vehicles' highest frequency, or the shortest wave of the profile
    passed at `v`, whichever is higher [Hz]."""
    irr = pb.irregularity
    f_track = 0.0 if irr is None else v / irr.shortest_wavelength
    return max(pb.highest_frequency(), f_track)


def _breaks(pb: CoupledProblem, v: float) -> tuple[float, FloatArray]:
    """Exit time and the integration interval ends: every wheel entry and exit (and passage
    over an segment boundary of the mode shapes), merged when closer than 1e-9 t_end."""
    a_pos = pb.vs.axle_positions
    t_end = (a_pos[-1] + pb.L) / v
    ev = (a_pos[:, None] + pb.ms.nodes[None, :]).ravel() / v
    breaks = np.unique(np.concatenate([ev[(ev > 0) & (ev < t_end)], [t_end]]))
    keep = np.concatenate([[True], np.diff(breaks) > 1e-9 * t_end])
    return t_end, breaks[keep]


def _max_load_ratio(max_dq, contact, J, P) -> None:
    """Update (in place) the largest |F_j - P_j| / P_j per axle with an interval's samples."""
    if J.size:
        max_dq[J] = np.maximum(max_dq[J], np.abs(contact / P[J][None] - 1.0).max(axis=0))


def _body_window(vs, L: float, v: float, tt: FloatArray) -> FloatArray:
    """(n_t, n_u) True while a unit has a wheel on the span (its first wheel entered, its last
    not yet left): where the car-body acceleration is reported, as on the fixed-step path."""
    first, last = vs.unit_extents()
    s = v * tt[:, None]
    return (s >= first[None]) & (s <= last[None] + L)


def _min_contact(cmin, contact, J, P, v, tt, a_pos):
    """Update (ratio, axle, position on the span) of the lowest F_j / P_j with an interval."""
    if J.size:
        r = contact / P[J][None]
        i = np.unravel_index(np.argmin(r), r.shape)
        if r[i] < cmin[0]:
            cmin = (float(r[i]), int(J[i[1]]), float(v * tt[i[0]] - a_pos[J[i[1]]]))
    return cmin


class _Separations:
    """Unilateral contact: the event functions of the contact springs and the separations
    found (axle, lift-off time, landing time or None while still in the air)."""

    def __init__(self, rhs: _CoupledRHS) -> None:
        vs = rhs.pb.vs
        self.rhs = rhs
        self.wheels = (
            np.flatnonzero(cast(NDArray[np.int_], vs.contact_dof) >= 0)
            if rhs.pb.unilateral
            else np.zeros(0, dtype=int)
        )
        self._last: tuple | None = None
        self.in_air: set[int] = set()
        self.found: list[list] = []

    def _forces(self, t: float, Y: FloatArray) -> FloatArray:
        """F_lin = P + k_H (z - w) of every spring (w the rail under the wheel), computed once
        per state: solve_ivp calls the wheels' event functions one after the other with the
        same (t, Y), so the last evaluation is kept."""
        key = (t, Y.tobytes())
        if self._last is not None and self._last[0] == key:
            return self._last[1]
        rhs = self.rhs
        pb, v = rhs.pb, rhs.v
        n_m = pb.ms.n_modes
        j = self.wheels
        x = v * t - pb.vs.axle_positions[j]
        on = (x >= 0.0) & (x <= pb.L)
        w = np.zeros(j.size)
        if np.any(on):
            w[on] = pb.ms.phi(x[on]).T @ Y[:n_m]
        if rhs.track is not None:
            w += rhs.track(x)[0]
        assert pb.vs.contact_dof is not None and pb.vs.contact_stiffness is not None  # springs
        z = Y[n_m + pb.vs.contact_dof[j]]
        F = pb.vs.P[j] + pb.vs.contact_stiffness * (z - w)
        self._last = (key, F)
        return F

    def events(self) -> list | None:
        """Terminal events: lift-off (F falls through 0) of a wheel on the rail, landing (F
        rises through 0) of a wheel in the air."""
        out = []
        for i, j in enumerate(self.wheels):

            def ev(t, Y, *args, i=i):
                return float(self._forces(t, Y)[i])

            ev.terminal = True  # type: ignore[attr-defined]  # solve_ivp's event attributes
            ev.direction = 1.0 if int(j) in self.in_air else -1.0  # type: ignore[attr-defined]
            out.append(ev)
        return out or None

    def switch(self, sol) -> None:
        """Record the event that stopped `sol` and switch that wheel's state."""
        for i, te in enumerate(sol.t_events or []):
            if te.size:
                j = int(self.wheels[i])
                if j in self.in_air:
                    self.in_air.discard(j)
                    for rec in self.found:
                        if rec[0] == j and rec[2] is None:
                            rec[2] = float(te[0])
                else:
                    self.in_air.add(j)
                    self.found.append([j, float(te[0]), None])
                return

    def as_dicts(self, v: float, a_pos: FloatArray) -> list[dict]:
        return [
            {
                "axle": j,
                "t_start": t0,
                "t_end": t1,
                "duration_s": None if t1 is None else t1 - t0,
                "x_start_m": v * t0 - float(a_pos[j]),
            }
            for j, t0, t1 in self.found
        ]


def _integrate(rhs: _CoupledRHS, breaks: FloatArray, h: float, rtol: float, method: str):
    """Integrate interval by interval (the set of wheels on the span is constant within one;
    unilateral contact: also from event to event) and sample every piece at step <= h (both
    ends included).

    Returns the samples {"t", "q", "qdd", "ydd", "y", "body", "contact"} (lists, one entry per
    piece; "body": the car-body acceleration where `_body_window`, else 0; "contact": the
    contact forces, P_j off the span), the contact minimum (ratio, axle, x), the largest
    Delta Q / Q per axle, the number of right-hand-side evaluations, the final state and the
    separations (`_Separations`).  With a profile the run starts at
    ``-CoupledProblem.lead_in / v``.
    """
    pb, v = rhs.pb, rhs.v
    a_pos, P = pb.vs.axle_positions, pb.vs.P
    f_hi = _highest_frequency(pb, v)
    Y = np.zeros(2 * (pb.ms.n_modes + rhs.n_y))
    t0 = -pb.lead_in / v
    if t0 < 0:
        breaks = np.concatenate([[0.0], breaks])
    samples: dict[str, list] = {k: [] for k in ("t", "q", "qdd", "ydd", "y", "body", "contact")}
    acc = {"cmin": (np.inf, 0, 0.0), "max_dq": np.zeros(P.size), "nfev": 0}
    seps = _Separations(rhs)
    for tb in breaks:
        xm = v * 0.5 * (t0 + tb) - a_pos
        J = np.nonzero((xm >= 0) & (xm <= pb.L))[0]
        while t0 < tb:
            sol = integrate.solve_ivp(
                rhs.at,
                (t0, tb),
                Y,
                method=method,
                rtol=rtol,
                atol=1e-12 * rtol,
                dense_output=True,
                max_step=0.25 / f_hi,
                events=seps.events(),
                args=(J,),
            )
            if not sol.success:  # pragma: no cover
                raise SolverError(f"solve_ivp failed at t = {t0:.4g} s: {sol.message}")
            t1 = float(sol.t[-1]) if sol.status == 1 else tb
            _sample(rhs, sol, (t0, t1), J, h, samples, acc)
            Y = sol.y[:, -1]
            if sol.status == 1:
                seps.switch(sol)
            t0 = t1
    return samples, acc["cmin"], acc["max_dq"], acc["nfev"], Y, seps


def _sample(rhs: _CoupledRHS, sol, span: tuple[float, float], J, h: float, samples, acc) -> None:
    """Sample one integrated piece at step <= h into `samples` and update the contact
    minimum, the Delta Q / Q maxima and the evaluation count in `acc`."""
    pb, v = rhs.pb, rhs.v
    a_pos, P = pb.vs.axle_positions, pb.vs.P
    n_m, n_y = pb.ms.n_modes, rhs.n_y
    t0, t1 = span
    acc["nfev"] += sol.nfev
    n = max(2, int(math.ceil((t1 - t0) / h)) + 1)
    tt = np.linspace(t0, t1, n)
    Ys = sol.sol(tt)
    _, q, qdd, ydd, contact = rhs.batch(tt, Ys, J)
    samples["t"].append(tt)
    samples["q"].append(q)
    samples["qdd"].append(qdd)
    samples["ydd"].append(ydd)
    samples["y"].append(Ys[n_m : n_m + n_y].T)
    cf = np.repeat(P[None].astype(float), tt.size, axis=0)
    cf[:, J] = contact
    samples["contact"].append(cf)
    body = pb.vs.body_dof
    if body is not None and pb.vs.n_units:
        inside = _body_window(pb.vs, pb.L, v, tt)
        samples["body"].append(np.where(inside, np.abs(ydd[:, :, body]), 0.0))
    acc["cmin"] = _min_contact(acc["cmin"], contact, J, P, v, tt, a_pos)
    _max_load_ratio(acc["max_dq"], contact, J, P)


def _sampled_peaks(t: FloatArray, Q: FloatArray, QDD: FloatArray, phi_obs: FloatArray, h: float):
    """Peaks of |displacement| (p = 0) and |acceleration| (2) at the points over the samples,
    refined by the parabola through the neighbouring samples (inner maxima only)."""
    best, best_t = {}, {}
    for p, arr in ((0, Q), (2, QDD)):
        i, val, sh = sampled_maximum(np.abs(arr @ phi_obs.T), axis=0)  # over (n_t, n_obs)
        best[p] = val[None]
        best_t[p] = (t[i] + sh * h)[None]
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
    h = 1.0 / (samples_per_period * _highest_frequency(pb, v))
    samples, cmin, max_dq, nfev, Y, seps = _integrate(rhs, breaks, h, rtol, method)
    t = np.concatenate(samples["t"])
    Q = np.concatenate(samples["q"])
    QDD = np.concatenate(samples["qdd"])
    best, best_t = _sampled_peaks(t, Q, QDD, phi_obs, h)
    q_end, qd_end = Y[:n_m], Y[n_m + n_y : 2 * n_m + n_y]
    free_vibration_tail(ms, pb.zeta, q_end[None], qd_end[None], phi_obs, best, best_t, t_end)
    max_body = None
    if vs.body_dof is not None and vs.n_units:
        max_body = np.array([np.concatenate(samples["body"]).max()])
    return PeakResult(
        acceleration=best[2],
        displacement=best[0],
        acceleration_time=best_t[2],
        displacement_time=best_t[0],
        min_contact_ratio=np.array([cmin[0]]),
        min_contact_axle=np.array([cmin[1]]),
        min_contact_x=np.array([cmin[2]]),
        max_body_acc=max_body,
        max_load_ratio=max_dq[None],
        n_steps=nfev,
        dt=np.array([h]),
        separations=tuple(seps.as_dicts(v, vs.axle_positions)) if pb.unilateral else None,
        history={
            "t": t,
            "q": Q.T,
            "qdd": QDD.T,
            "y": np.concatenate(samples["y"]).T,
            "ydd": np.concatenate(samples["ydd"]).reshape(t.size, -1).T,
            "contact": np.concatenate(samples["contact"]).T,
            "t_exit": float(t_end),
            "q_exit": np.array(q_end, dtype=float),
            "qd_exit": np.array(qd_end, dtype=float),
        },
    )
