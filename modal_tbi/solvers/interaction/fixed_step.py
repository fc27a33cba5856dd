"""The fast fixed-step path of the coupled train–bridge solver, batched over speeds.

See `modal_tbi.solvers.interaction` for the model.  The moving-force part of the response is
the exact closed form of `modal_tbi.solvers.moving_forces`; only the interaction part
q~ = q - q_MF is stepped, with the bridge modes propagated exactly for an interaction force
linear over the step (first-order hold) and the vehicle units by average-acceleration Newmark.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, NamedTuple, cast

import numpy as np
from numpy.typing import NDArray

from ... import _limits
from ...errors import SolverError
from ...modes import ModeShapes
from ..moving_forces import mf_resources, n_particular_terms, solve_modal
from ..peak_result import PeakResult
from . import _compiled
from ._tracking import ContactTracker, HistoryRecorder, PeakTracker, free_vibration_tail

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


@dataclass(frozen=True, slots=True)
class _StepPlan:
    """Everything `fixed_step` computes once, before its time loop, for all speeds at once.

    Steps are uniform in *train position* (`ds`), so the set of wheels on the span at a step
    (and their mode shapes) is the same for every speed; only the time step ``dt = ds / v``
    and the coefficients that depend on it differ between speeds.
    """

    v: FloatArray  # (n_v,) speeds [m/s]
    ds: float  # step in train position [m]
    n_steps: int
    s_end: float  # train position when the last wheel leaves the span [m]
    dt: FloatArray  # (n_v,) time step per speed [s]
    # exact first-order hold: [q, q']_{k+1} = Phi [q, q']_k + G0 g_k + G1 g_{k+1}
    Phi: FloatArray  # (n_v, n_m, 2, 2)
    G0: FloatArray  # (n_v, n_m, 2), multiplies g_k
    # response of q, q', q'' at k+1 to g_{k+1} (the G1 column and the equation of motion)
    gam_q: FloatArray  # (n_v, n_m)
    gam_v: FloatArray
    gam_a: FloatArray
    w2: FloatArray  # (n_m,) omega^2
    tzw: FloatArray  # (n_m,) 2 zeta omega
    Minv: FloatArray  # (n_m,) 1 / modal mass
    eye: FloatArray  # (1, n_m, n_m)
    conv: float  # 1.0 with the convective terms, 0.0 without
    # Newmark (average acceleration) for the vehicle units
    a0: FloatArray  # (n_v,) 4 / dt^2
    a1: FloatArray  # (n_v,) 2 / dt
    Dinv: FloatArray | None  # (n_v, n_u, b, b) inverted K_u + a0 M_u + a1 C_u; None: no units
    # wheels on the span after step k (CSR-like): rows starts[k]:starts[k+1] of jj (wheel
    # indices) and of the shapes phi, phi', phi'' (n_rows, n_m) at their positions
    jj: NDArray[np.int_]
    ph: FloatArray
    dph: FloatArray
    d2ph: FloatArray
    starts: NDArray[np.int_]
    # step window of each unit (see `_unit_windows`); None: no units
    unit_first: NDArray[np.int_] | None
    unit_last: NDArray[np.int_] | None
    # track profile (`_TrackRows`), None on smooth track
    track: _TrackRows | None = None


@dataclass(frozen=True, slots=True)
class _TrackRows:
    """The profile at the wheels, precomputed for every step (`_track_rows`).

    On the span: r, r', r'' of the rows of `_StepPlan.jj`.  Off the span: the wheels of the
    units in their window that are not on the span (CSR by step like `_StepPlan.starts`),
    which force their unit through its suspension.  ``y0, yd0, ydd0`` (n_v, n_u, b): each
    unit's state when its window opens, after its run over the lead-in (`_lead_in_states`).
    """

    r: FloatArray  # (n_rows,)
    dr: FloatArray
    d2r: FloatArray
    off_starts: NDArray[np.int_]  # (n_steps + 1,)
    off_jj: NDArray[np.int_]
    off_r: FloatArray
    off_dr: FloatArray
    y0: FloatArray | None
    yd0: FloatArray | None
    ydd0: FloatArray | None


def _train_position_step(
    pb: CoupledProblem, v: FloatArray, steps_per_period: float, v_ref: float | None
) -> tuple[float, int, float]:
    """Step in train position ds, number of steps and the exit position s_end.

    ds is the time step bound times the reference speed (the lowest), rounded down so that
    the steps end exactly when the last wheel leaves the span.  Every bound scales with
    1 / steps_per_period (the values below are those of the default 10), so doubling it
    halves the step whichever bound sets it (the step check relies on that).
    """
    ms, vs = pb.ms, pb.vs
    f_hi = pb.highest_frequency()
    refine = steps_per_period / 10.0
    # the interaction force varies at the bridge frequencies: keep >= 40 steps per period
    # of the first mode even when few modes are used
    dt_max = min(1.0 / (steps_per_period * f_hi), 1.0 / (40.0 * refine * float(ms.f[0])))
    ds = float(v.min() if v_ref is None else min(v_ref, v.min())) * dt_max
    # a track approach (`modes.approach.TrackLine`) bends the wheel path over its length l:
    # at least 4 steps per l (measured: peaks within 0.2 % of solve_ivp at 1 step per l)
    ds = min(ds, 0.25 * float(getattr(ms, "path_scale", math.inf)) / refine)
    # a track profile: 2 x steps_per_period steps per shortest wavelength (its v^2 r'' acts
    # on the wheels directly; measured, ICE 2 on the ERRI 10 m beam, German low 1-80 m: peak
    # deck acceleration -0.53 % against solve_ivp at 10 steps per wavelength, -0.13 % at 20,
    # -0.03 % at 40: second order)
    if pb.irregularity is not None:
        ds = min(ds, pb.irregularity.shortest_wavelength / (2.0 * steps_per_period))
    s_end = vs.axle_positions[-1] + pb.L
    n_steps = int(math.ceil(s_end / ds))
    ds = s_end / n_steps
    return ds, n_steps, s_end


#: bytes per (step, axle) of `_wheels_on_span` (positions 8, on-span mask and its two
#: comparisons 3) and per (wheel on the span at a step): indices 16, positions 16, and per mode
#: the three stored shapes (24) and the transient temporaries of their evaluation (~400)
_BYTES_PER_STEP_AXLE = 11.0
_BYTES_PER_ROW = 32.0
_BYTES_PER_ROW_MODE = 424.0
#: bytes per (speed, wheel on the span, mode) of the arrays of one step (`_wheel_motion`,
#: `_wheel_coupling`: du, dud, dudd, dF and their products, ~12 arrays)
_BYTES_PER_SPEED_WHEEL_MODE = 96.0
#: samples of one batch of the moving-force states (`_MFStates`) and bytes per (sample, mode)
#: (the cached q, q', q'' and the homogeneous part of `ModalSolution.evaluate`) and per
#: (sample, mode, term) of its evaluation (mu, B, their powers and products; measured 56 MB for
#: 64 speeds of a 3-car ICE 2 on the ERRI 10 m beam, 362 MB for 201 speeds of ICE 2 on orrvik)
_MF_BATCH = 200_000
_BYTES_PER_SAMPLE_MODE = 96.0
_BYTES_PER_SAMPLE_TERM = 40.0
#: a step's fixed (Python) cost in evaluations: measured ~1 ms per step, ~1 us per
#: speed x mode update
STEP_EVALUATIONS = 1000.0


def fixed_step_resources(
    pb: CoupledProblem,
    v: FloatArray,
    n_obs: int,
    steps_per_period: float,
    *,
    record: bool = False,
    n_processes: int = 1,
    v_ref: float | None = None,
) -> tuple[float, float, int]:
    """Estimated (memory [bytes], evaluations, steps) of `fixed_step` over the speeds `v`,
    split over `n_processes` processes (each builds its own step plan).

    Memory (of the numpy path; the compiled one allocates less, no per-step temporaries):
    the wheel shapes of every step (`_wheels_on_span`), the moving-force amplitudes
    (`moving_forces.mf_resources`), a batch of moving-force states, the per-step arrays, the
    per-speed propagators and, with `record`, the history of the first speed (lists of
    arrays and their stacked copy).  Evaluations: ``steps x (speeds x modes + 1000)``.
    """
    ms, vs = pb.ms, pb.vs
    v = np.asarray(v, dtype=float)
    ds, n_steps, _ = _train_position_step(pb, v, steps_per_period, v_ref)
    n_v, n_m = float(v.size), float(ms.n_modes)
    a = np.asarray(vs.axle_positions, dtype=float)
    n_ax = float(a.size)
    n_on = float(np.max(np.searchsorted(a, a + pb.L, side="right") - np.arange(a.size)))
    n_rows = n_ax * (pb.L / ds + 1.0)
    n_k = float(n_particular_terms(ms))
    plan = float(n_steps) * n_ax * _BYTES_PER_STEP_AXLE + n_rows * (
        _BYTES_PER_ROW + _BYTES_PER_ROW_MODE * n_m
    )
    batch = min(float(n_steps) * n_v, max(_MF_BATCH, n_v / n_processes))
    per_process = plan + batch * n_m * (_BYTES_PER_SAMPLE_MODE + _BYTES_PER_SAMPLE_TERM * n_k)
    mf_mem, _ = mf_resources(ms, int(n_ax), int(n_v), 0)
    per_speed = n_v * (n_on * n_m * _BYTES_PER_SPEED_WHEEL_MODE + 200.0 * n_m + 64.0 * n_obs)
    if vs.n_units:
        per_speed += n_v * vs.n_units * vs.b * vs.b * 8.0 * 4
    memory = n_processes * per_process + mf_mem + per_speed
    if record:
        n_y = float(vs.n_units * vs.b)
        memory += float(n_steps) * (32.0 * (2.0 * n_m + n_ax + n_y) + 500.0)
    evaluations = float(n_steps) * (n_v * n_m + STEP_EVALUATIONS)
    return memory, evaluations, n_steps


def check_fixed_step(
    pb: CoupledProblem,
    v: FloatArray,
    n_obs: int,
    steps_per_period: float,
    *,
    record: bool = False,
    n_processes: int = 1,
    v_ref: float | None = None,
    limits: _limits.Limits | None = None,
) -> None:
    """Refuse a fixed-step run beyond the resource limits (see `fixed_step_resources`)."""
    memory, evaluations, n_steps = fixed_step_resources(
        pb, v, n_obs, steps_per_period, record=record, n_processes=n_processes, v_ref=v_ref
    )
    _limits.check(
        "steps_per_period",
        steps_per_period,
        memory_bytes=memory,
        evaluations=evaluations,
        fix=f"{n_steps} steps x {np.size(v)} speeds x {pb.ms.n_modes} modes is too much, use "
        "fewer steps per period (default 10), fewer speeds or fewer modes",
        limits=limits,
    )


def _wheels_on_span(pb: CoupledProblem, ds: float, n_steps: int):
    """Wheels on the span after each step and their mode shapes, flattened step by step
    (`_StepPlan.jj`, ph, dph, d2ph, starts)."""
    ks = np.arange(1, n_steps + 1)
    xs = ks[:, None] * ds - pb.vs.axle_positions[None, :]
    on = (xs >= 0) & (xs <= pb.L)
    kk, jj = np.nonzero(on)
    ph, dph, d2ph = shapes(pb.ms, np.clip(xs[kk, jj], 0, pb.L))
    starts = np.searchsorted(kk, np.arange(n_steps + 1))
    return jj, ph, dph, d2ph, starts, xs[kk, jj]


def _unit_wheels(vs) -> list[NDArray[np.int_]]:
    """The wheels of each unit."""
    return [np.flatnonzero(vs.unit_of == u) for u in range(vs.n_units)]


def _track_rows(pb: CoupledProblem, ds: float, n_steps: int, x_rows, windows, Dinv, v):
    """The profile at every wheel and step (`_TrackRows`), None on smooth track."""
    if pb.irregularity is None:
        return None
    vs, a_pos = pb.vs, pb.vs.axle_positions
    longest = max((np.ptp(a_pos[w]) for w in _unit_wheels(vs) if w.size), default=0.0)
    track = pb.track(-pb.lead_in - 2 * ds, pb.L + longest + 4 * ds)
    assert track is not None  # an irregularity
    r, dr, d2r = track(x_rows)
    kk_off, jj_off = np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    y0 = yd0 = ydd0 = None
    if vs.n_units:
        unit_first, unit_last = windows
        ks, js = [], []
        for u, wheels in enumerate(_unit_wheels(vs)):
            k = np.arange(max(unit_first[u], 0), min(unit_last[u], n_steps - 1) + 1)
            x = (k[:, None] + 1) * ds - a_pos[wheels][None, :]
            kk, ii = np.nonzero((x < 0) | (x > pb.L))
            ks.append(k[kk])
            js.append(wheels[ii])
        kk_off, jj_off = np.concatenate(ks), np.concatenate(js)
        order = np.argsort(kk_off, kind="stable")
        kk_off, jj_off = kk_off[order], jj_off[order]
        y0, yd0, ydd0 = _lead_in_states(pb, ds, unit_first, Dinv, v, track)
    off_r, off_dr, _ = track((kk_off + 1) * ds - a_pos[jj_off])
    off_starts = np.searchsorted(kk_off, np.arange(n_steps + 1))
    return _TrackRows(r, dr, d2r, off_starts, jj_off, off_r, off_dr, y0, yd0, ydd0)


def _lead_in_states(pb: CoupledProblem, ds: float, unit_first, Dinv, v, track):
    """Each unit's state (y, y', y'') at the step its window opens, after its run over the
    lead-in on rigid ground, by the Newmark rule of the coupled loop.

    The profile is 0 ahead of the lead-in (`excitation.track`), so a unit is at rest until its
    first wheel reaches the lead-in's start: every unit is started at rest `_lead_in_steps`
    before its window opens (all its wheels still ahead of the lead-in) and stepped on its own,
    all units and speeds at once (they are independent on rigid ground).  One step is
    ``z_{k+1} = T z_k + U f_{k+1}`` on z = (y, y', y'') (average acceleration written out).
    """
    vs = pb.vs
    n_v, n_u, b = v.size, vs.n_units, vs.b
    a_pos = vs.axle_positions
    target = np.maximum(unit_first, 0)
    first, _ = vs.unit_extents()
    # the first wheel at x = target ds - first when the window opens: start lead_in before
    lead_steps = int(math.ceil((pb.lead_in + float(np.max(target * ds - first))) / ds)) + 2
    has = vs.unit_of >= 0
    wheels, units = np.flatnonzero(has), vs.unit_of[has]
    kv = np.reshape(vs.kvec, (vs.P.size, b))[wheels]
    cv = np.reshape(vs.cvec, (vs.P.size, b))[wheels]
    S = np.zeros((n_u, wheels.size))  # sums the wheels into their units
    S[units, np.arange(wheels.size)] = 1.0
    # the unit of each wheel reaches its target step after lead_steps steps
    ks = target[units][None, :] - lead_steps + np.arange(1, lead_steps + 1)[:, None]
    r_all, dr_all, _ = track(ks * ds - a_pos[wheels][None, :])  # (n_steps, n_wheels)
    Fr = np.einsum("uw,swb->sub", S, kv[None] * r_all[..., None])  # (n_steps, n_u, b)
    Fd = np.einsum("uw,swb->sub", S, cv[None] * dr_all[..., None])
    T, U = _newmark_step(vs, Dinv, ds / v)
    z = np.zeros((n_v, n_u, 3 * b))
    for i in range(lead_steps):
        f = -(Fr[i][None] + v[:, None, None] * Fd[i][None])
        z = (T @ z[..., None])[..., 0] + (U @ f[..., None])[..., 0]
    return z[..., :b], z[..., b : 2 * b], z[..., 2 * b :]


def _newmark_step(vs, Dinv, dt):
    """T (n_v, n_u, 3b, 3b), U (n_v, n_u, 3b, b) of one average-acceleration step of the units
    on rigid ground, z_{k+1} = T z_k + U f_{k+1} with z = (y, y', y''):
    y' = D^-1 (M (a0 y + 4/dt y' + y'') + C (a1 y + y') + f), then y' and y'' as in
    `_Units.advance` (a0 = 4/dt^2, a1 = 2/dt)."""
    b = vs.b
    a0 = (4.0 / dt**2)[:, None, None, None]
    a1 = (2.0 / dt)[:, None, None, None]
    M, C = vs.M_u[None], vs.C_u[None]
    Ay = Dinv @ (a0 * M + a1 * C)
    Ayd = Dinv @ ((2.0 * a1) * M + C)  # 4 / dt = 2 a1
    Aydd = Dinv @ M
    eye = np.eye(b)
    T = np.concatenate(
        [
            np.concatenate([Ay, Ayd, Aydd], axis=-1),
            np.concatenate([a1 * (Ay - eye), a1 * Ayd - eye, a1 * Aydd], axis=-1),
            np.concatenate(
                [a1 * a1 * (Ay - eye), a1 * (a1 * Ayd - 2 * eye), a1 * a1 * Aydd - eye], axis=-1
            ),
        ],
        axis=-2,
    )
    U = np.concatenate([Dinv, a1 * Dinv, a1 * a1 * Dinv], axis=-2)
    return T, U


def _unit_windows(pb: CoupledProblem, ds: float) -> tuple[NDArray[np.int_], NDArray[np.int_]]:
    """Step window of each unit: from its first wheel's entry to its last wheel's exit.

    Outside its window a unit is at rest (not yet arrived) or gone (no longer coupled), so only
    the units in their window (contiguous, the units being ordered front to rear) are stepped.
    """
    first_a, last_a = pb.vs.unit_extents()
    unit_first = np.floor(first_a / ds).astype(int) - 1  # step k updates to s_{k+1}
    unit_last = np.ceil((last_a + pb.L) / ds).astype(int)
    if np.any(np.diff(unit_first) < 0) or np.any(np.diff(unit_last) < 0):  # pragma: no cover
        raise SolverError("vehicle units must be ordered front to rear")
    return unit_first, unit_last


def _plan(
    pb: CoupledProblem, v: FloatArray, steps_per_period: float, v_ref: float | None
) -> _StepPlan:
    """Precompute the step rule, the propagators and the wheel shapes (`_StepPlan`)."""
    ms, vs = pb.ms, pb.vs
    ds, n_steps, s_end = _train_position_step(pb, v, steps_per_period, v_ref)
    dt = ds / v  # (n_v,)
    # exact first-order-hold propagation of every mode at every speed
    Phi, Ga, Gb = foh_coefficients(ms.omega, pb.zeta, dt)  # (n_v, n_m, 2, 2), (n_v, n_m, 2)
    G0 = Ga - Gb  # multiplies g_k
    G1 = Gb  # multiplies g_{k+1}
    w2 = ms.omega**2
    tzw = 2 * pb.zeta * ms.omega
    gam_q, gam_v = G1[..., 0], G1[..., 1]  # (n_v, n_m)
    gam_a = 1.0 - tzw * gam_v - w2 * gam_q
    a0 = 4.0 / dt**2
    a1 = 2.0 / dt
    Dinv = unit_first = unit_last = None
    if vs.n_units:
        # the constant vehicle blocks are inverted once
        D = (
            vs.K_u[None]
            + a0[:, None, None, None] * vs.M_u[None]
            + a1[:, None, None, None] * vs.C_u[None]
        )
        Dinv = np.linalg.inv(D)  # (n_v, n_u, b, b)
        unit_first, unit_last = _unit_windows(pb, ds)
    jj, ph, dph, d2ph, starts, x_rows = _wheels_on_span(pb, ds, n_steps)
    track = _track_rows(pb, ds, n_steps, x_rows, (unit_first, unit_last), Dinv, v)
    return _StepPlan(
        v=v,
        ds=ds,
        n_steps=n_steps,
        s_end=s_end,
        dt=dt,
        Phi=Phi,
        G0=G0,
        gam_q=gam_q,
        gam_v=gam_v,
        gam_a=gam_a,
        w2=w2,
        tzw=tzw,
        Minv=1.0 / ms.modal_mass,
        eye=np.eye(ms.n_modes)[None],
        conv=1.0 if pb.conv else 0.0,
        a0=a0,
        a1=a1,
        Dinv=cast("FloatArray | None", Dinv),
        jj=jj,
        ph=ph,
        dph=dph,
        d2ph=d2ph,
        starts=starts,
        unit_first=unit_first,
        unit_last=unit_last,
        track=track,
    )


class _MFStates:
    """Exact moving-force states q_MF, q_MF', q_MF'' (n_v, n_m) at the end of each step.

    The closed form is evaluated for the next `chunk` steps and all speeds in one batch (cheap
    per sample when batched, costly one step at a time); `at` must be called for k = 0, 1, ...
    """

    def __init__(self, pb: CoupledProblem, plan: _StepPlan, compiled: bool | None = None) -> None:
        mf = solve_modal(pb.ms, pb.vs.axle_positions, pb.vs.P, plan.v, pb.zeta)
        self.mf = mf if compiled is None else replace(mf, compiled=compiled)
        self.plan = plan
        self.n_m = pb.ms.n_modes
        n_v = plan.v.size
        self.chunk = max(1, min(plan.n_steps, 200_000 // max(n_v, 1)))
        self.cache: list[FloatArray] = []
        self.k_base = 0

    def _fill(self, k: int) -> None:
        plan, pos_ev, v = self.plan, self.mf.events.pos, self.plan.v
        n_v = v.size
        kc = np.arange(k + 1, min(k + self.chunk, plan.n_steps) + 1)
        s_k = kc * plan.ds
        ie_k = np.clip(np.searchsorted(pos_ev, s_k, side="right") - 1, 0, pos_ev.size - 1)
        ivf = np.repeat(np.arange(n_v), kc.size)
        tau = np.tile(s_k - pos_ev[ie_k], n_v) / v[ivf]
        q0_, q1_, q2_ = self.mf.evaluate(ivf, np.tile(ie_k, n_v), tau, (0, 1, 2))
        self.cache = [x.reshape(n_v, kc.size, self.n_m) for x in (q0_, q1_, q2_)]
        self.k_base = k

    def at(self, k: int):
        """(q_MF, q_MF', q_MF'') after step k (views into the chunk)."""
        if k % self.chunk == 0:
            self._fill(k)
        return (c_[:, k - self.k_base] for c_ in self.cache)


def _bridge_predictor(plan: _StepPlan, q: FloatArray, qd: FloatArray, g: FloatArray):
    """Interaction states q~, q~', q~'' at k+1 for g_{k+1} = 0 (exact first-order hold)."""
    Phi, G0 = plan.Phi, plan.G0
    Q0 = Phi[..., 0, 0] * q + Phi[..., 0, 1] * qd + G0[..., 0] * g
    V0 = Phi[..., 1, 0] * q + Phi[..., 1, 1] * qd + G0[..., 1] * g
    A0 = -plan.tzw * V0 - plan.w2 * Q0
    return Q0, V0, A0


class _UnitPrediction(NamedTuple):
    """The units in their window at step k and their Newmark step without wheel forcing."""

    ua: slice  # window of units (contiguous)
    ya: FloatArray  # (n_v, n_ua, b) states at k
    yda: FloatArray
    ydda: FloatArray
    Dia: FloatArray  # (n_v, n_ua, b, b) their inverted blocks
    y_free: FloatArray  # (n_v, n_ua, b) y_{k+1} for zero wheel forcing


class _Units:
    """Vehicle-unit states y, y', y'' (n_v, n_u, b), stepped by average-acceleration Newmark,
    and the peak car-body acceleration (None without units or body DOF)."""

    def __init__(self, pb: CoupledProblem, plan: _StepPlan) -> None:
        vs = pb.vs
        self.vs, self.plan = vs, plan
        n_v = plan.v.size
        self.y = np.zeros((n_v, vs.n_units, vs.b))
        self.yd = np.zeros_like(self.y)
        self.ydd = np.zeros_like(self.y)
        tr = plan.track
        if tr is not None and tr.y0 is not None:  # the units arrive from the lead-in
            yd0, ydd0 = cast(FloatArray, tr.yd0), cast(FloatArray, tr.ydd0)  # with y0
            self.y, self.yd, self.ydd = tr.y0.copy(), yd0.copy(), ydd0.copy()
        if tr is not None and vs.n_units:
            self.kv = np.reshape(vs.kvec, (vs.P.size, vs.b))
            self.cv = np.reshape(vs.cvec, (vs.P.size, vs.b))
        self.body = vs.body_dof
        self.max_body = np.zeros(n_v) if (self.body is not None and vs.n_units) else None

    def predict(self, k: int) -> _UnitPrediction | None:
        """Units in their window at step k and their free Newmark step (None: no units)."""
        plan, vs = self.plan, self.vs
        if not vs.n_units:
            return None
        assert plan.unit_first is not None and plan.unit_last is not None  # with units
        assert plan.Dinv is not None
        # units between their first wheel's entry and last wheel's exit (contiguous);
        # the others are at rest (not yet arrived) or gone (no longer coupled)
        lo = int(np.searchsorted(plan.unit_last, k, side="left"))
        hi = int(np.searchsorted(plan.unit_first, k, side="right"))
        ua = slice(lo, max(hi, lo))
        ya, yda, ydda = self.y[:, ua], self.yd[:, ua], self.ydd[:, ua]
        a0, a1, dt = plan.a0, plan.a1, plan.dt
        rm = a0[:, None, None] * ya + (4.0 / dt)[:, None, None] * yda + ydda
        rc = a1[:, None, None] * ya + yda
        Ry = vs.M_u[ua] @ rm[..., None] + vs.C_u[ua] @ rc[..., None]  # (n_v, n_ua, b, 1)
        tr = plan.track
        if tr is not None and tr.off_starts[k + 1] > tr.off_starts[k]:
            Ry = Ry + self._off_span_forcing(k, lo, ua.stop - lo)[..., None]
        Dia = plan.Dinv[:, ua]
        y_free = (Dia @ Ry)[..., 0]
        return _UnitPrediction(ua, ya, yda, ydda, Dia, y_free)

    def _off_span_forcing(self, k: int, lo: int, n_ua: int) -> FloatArray:
        """Forcing -(kvec r + cvec v r') (n_v, n_ua, b) of the window's units by their wheels
        off the span at k+1 (on the profile, on rigid ground)."""
        tr, vs = self.plan.track, self.vs
        assert tr is not None  # called on a rough track only
        sl = slice(tr.off_starts[k], tr.off_starts[k + 1])
        j = tr.off_jj[sl]
        f = np.zeros((self.plan.v.size, n_ua, vs.b))
        kr = self.kv[j] * tr.off_r[sl, None]
        cr = self.cv[j] * tr.off_dr[sl, None]
        rel = vs.unit_of[j] - lo
        np.add.at(f, (slice(None), rel), -(kr[None] + self.plan.v[:, None, None] * cr[None]))  # type: ignore[arg-type]
        return f

    def advance(self, pred: _UnitPrediction | None, y_new: FloatArray | None) -> None:
        """Store y_{k+1} = `y_new` of the window and its Newmark velocity and acceleration."""
        if pred is None or not cast(FloatArray, y_new).shape[1]:
            return
        assert y_new is not None
        a1 = self.plan.a1
        yd_new = a1[:, None, None] * (y_new - pred.ya) - pred.yda
        ydd_new = a1[:, None, None] * (yd_new - pred.yda) - pred.ydda
        ua = pred.ua
        self.y[:, ua], self.yd[:, ua], self.ydd[:, ua] = y_new, yd_new, ydd_new
        if self.max_body is not None:
            self.max_body = np.maximum(self.max_body, np.abs(ydd_new[:, :, self.body]).max(axis=1))


def _wheel_motion(plan: _StepPlan, pred, mfk, ph, dph, d2ph, track=None):
    """Wheel displacement, velocity and acceleration at k+1 for g_{k+1} = 0 (with `track`
    = (r, r', r'') of the wheels: the profile added).

    Every one is affine in g_{k+1}: u = u0 + du . g per speed and wheel (du over modes),
    likewise u' and u'' (convective terms v phi' and v^2 phi'' from the moving contact point;
    the slopes are `_wheel_slopes`).  Returns (u0, ud0, udd0), each (n_v, n_J).
    """
    Q0, V0, A0 = pred
    qm, qmd, qmdd = mfk
    v, conv = plan.v, plan.conv
    vv = v[:, None]
    qt0, qtd0, qtdd0 = Q0 + qm, V0 + qmd, A0 + qmdd
    u0 = qt0 @ ph.T
    ud0 = qtd0 @ ph.T + conv * vv * (qt0 @ dph.T)
    udd0 = qtdd0 @ ph.T + conv * (2 * vv * (qtd0 @ dph.T) + vv**2 * (qt0 @ d2ph.T))
    if track is not None:  # the wheels follow the profile: w = u + r(x)
        r, dr, d2r = track
        u0 = u0 + r[None]
        ud0 = ud0 + vv * dr[None]
        udd0 = udd0 + vv**2 * d2r[None]
    return u0, ud0, udd0


def _wheel_slopes(
    plan: _StepPlan, ph: FloatArray, dph: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """du/dg and du'/dg (n_v, n_J, n_m) of the wheel motion (`_wheel_motion`)."""
    gq, gv = plan.gam_q[:, None, :], plan.gam_v[:, None, :]
    du = ph[None] * gq
    dud = ph[None] * gv + plan.conv * plan.v[:, None, None] * dph[None] * gq
    return du, dud


def _force_slope(plan: _StepPlan, mJ, cJ, kJ, ph, dph, d2ph) -> FloatArray:
    """dF/dg (n_v, n_J, n_m) of the wheel forces -(m u'' + c u' + k u): with du = phi g_q,
    du' = phi g_v + conv v phi' g_q and du'' = phi g_a + conv (2 v phi' g_v + v^2 phi'' g_q),
    grouped by shape."""
    gq, gv, ga = plan.gam_q[:, None, :], plan.gam_v[:, None, :], plan.gam_a[:, None, :]
    m_, c_, k_ = mJ[None, :, None], cJ[None, :, None], kJ[None, :, None]
    vv, conv = plan.v[:, None, None], plan.conv
    dF = ph[None] * (m_ * ga + c_ * gv + k_ * gq)
    if conv:
        dF += vv * dph[None] * (2 * m_ * gv + c_ * gq) + vv**2 * d2ph[None] * (m_ * gq)
    return -dF


def _coupling_structure(vs, J, ua_start: int, n_ua: int, cache: dict):
    """The wheels of `J` that drive a unit of the window, their coupling rows and the 0/1
    matrix S (n_ua, n_Ja) summing wheels into units; cached per (wheels, window) since they
    change only when a wheel or a unit enters or leaves (None: no wheel of J has a unit)."""
    key = (J.tobytes(), ua_start, n_ua)
    if key not in cache:
        U = vs.unit_of[J]
        act = U >= 0
        if not np.any(act):
            cache[key] = None
        else:
            Ja, inv = np.nonzero(act)[0], U[act] - ua_start  # units relative to the window
            S = np.zeros((n_ua, Ja.size))
            S[inv, np.arange(Ja.size)] = 1.0
            cache[key] = (Ja, inv, vs.kvec[J[act]], vs.cvec[J[act]], S)
    return cache[key]


def _unit_coupling(
    plan: _StepPlan, vs, J, units: _UnitPrediction, u0, ud0, du, dud, F0, dF, cache: dict
):
    """Condense the units with wheels in `J` into the wheel forces (F0, dF updated in place).

    The unit forcing from its wheels, -(kvec u + cvec u'), is affine in g_{k+1}, hence so are
    the units' y_{k+1} and y'_{k+1} and the suspension forces on the wheels.  Returns
    (y_{k+1} at g = 0, dy/dg (n_v, n_ua, b, n_m)), or None if no wheel in J has a unit.
    """
    n_v, n_ua, b = units.y_free.shape
    st = _coupling_structure(vs, J, units.ua.start, n_ua, cache)
    if st is None:
        return None
    Ja, inv, kv, cv, S = st
    n_m = du.shape[2]
    # the forcing of each unit by its wheels (S sums the wheels of a unit)
    f0 = -(S @ (kv[None] * u0[:, Ja, None] + cv[None] * ud0[:, Ja, None]))
    w = kv[None, :, :, None] * du[:, Ja, None, :] + cv[None, :, :, None] * dud[:, Ja, None, :]
    df = -(S @ w.reshape(n_v, Ja.size, b * n_m)).reshape(n_v, n_ua, b, n_m)
    Dia, a1 = units.Dia, plan.a1
    y_new = units.y_free + (Dia @ f0[..., None])[..., 0]
    dyu = Dia @ df
    # average acceleration: y'_{k+1} = a1 (y_{k+1} - y_k) - y'_k
    yd0u = a1[:, None, None] * (y_new - units.ya) - units.yda
    F0[:, Ja] -= (kv[None] * y_new[:, inv] + cv[None] * yd0u[:, inv]).sum(-1)
    # dy'/dg = a1 dy/dg
    dF[:, Ja] -= ((kv[None] + a1[:, None, None] * cv[None])[..., None] * dyu[:, inv]).sum(2)
    return y_new, dyu


def _wheel_coupling(
    plan: _StepPlan, vs, J, sl: slice, pred, mfk, units: _UnitPrediction | None, cache: dict
) -> tuple[FloatArray, FloatArray, FloatArray | None]:
    """Solve the step for the modal interaction force g_{k+1} with the wheels `J` on the span.

    Every state at k+1 is affine in g_{k+1}, so is every wheel force F_j = F0 + dF . g; with
    g_{k+1} = (1/M) sum_j phi_j (F_j - P_j) (the moving-force part carries P_j) this is one
    n_m x n_m solve per speed.  Returns g_{k+1}, the contact forces (n_v, n_J) and y_{k+1} of
    the units' window (None without units).
    """
    P = vs.P
    ph, dph, d2ph = plan.ph[sl], plan.dph[sl], plan.d2ph[sl]
    mJ, cJ, kJ = vs.m[J], vs.c[J], vs.k[J]
    tr = plan.track
    track = None if tr is None else (tr.r[sl], tr.dr[sl], tr.d2r[sl])
    u0, ud0, udd0 = _wheel_motion(plan, pred, mfk, ph, dph, d2ph, track)
    F0 = P[J][None] - (mJ * udd0 + cJ * ud0 + kJ * u0)
    dF = _force_slope(plan, mJ, cJ, kJ, ph, dph, d2ph)
    coupled = None
    if units is not None:
        du, dud = _wheel_slopes(plan, ph, dph)
        coupled = _unit_coupling(plan, vs, J, units, u0, ud0, du, dud, F0, dF, cache)
    # g_{k+1} = (1/M) sum_j phi_j (F_j - P_j) ; MF carries P_j
    Minv = plan.Minv
    g0 = ((F0 - P[J][None]) @ ph) * Minv
    T = (ph.T @ dF) * Minv[None, :, None]  # (n_v, n_m, n_m)
    g_new = np.linalg.solve(plan.eye - T, g0[..., None])[..., 0]
    Fc = F0 + (dF @ g_new[..., None])[..., 0]
    if coupled is not None:
        y_new = coupled[0] + (coupled[1] @ g_new[:, None, :, None])[..., 0]
    else:
        y_new = None if units is None else units.y_free
    return g_new, Fc, y_new


def fixed_step(
    pb: CoupledProblem,
    speeds: FloatArray,
    phi_obs: FloatArray,
    *,
    steps_per_period: float = 10.0,
    record: bool = False,
    v_ref: float | None = None,
    limits: _limits.Limits | None = None,
    compiled: bool | None = None,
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
    limits : modal_tbi.Limits, optional
        Resource limits (default `modal_tbi._limits`): checked before the plan is built.
    compiled : bool, optional
        Run the time loop as the compiled kernel (`_compiled`, needs numba) instead of the
        numpy loop; default: when numba is installed and no history is recorded.  The numpy
        loop is the reference; both give the same numbers to rounding.
    """
    vs = pb.vs
    if pb.unilateral:
        raise SolverError(
            "unilateral contact (lift-off and landing as events) runs on the solve_ivp path: "
            "use method='ivp' (one speed per run)"
        )
    v = np.asarray(speeds, dtype=float)
    check_fixed_step(
        pb, v, phi_obs.shape[0], steps_per_period, record=record, v_ref=v_ref, limits=limits
    )
    plan = _plan(pb, v, steps_per_period, v_ref)
    ds, n_v, n_obs = plan.ds, v.size, phi_obs.shape[0]
    mf = _MFStates(pb, plan, compiled=compiled)  # False: the numpy evaluation too
    units = _Units(pb, plan)
    q = np.zeros((n_v, pb.ms.n_modes))  # interaction part q~ (total = MF + q~)
    qd = np.zeros_like(q)
    qdd = np.zeros_like(q)
    g = np.zeros_like(q)  # interaction modal force per unit modal mass at the current step
    disp, acc = PeakTracker(n_v, n_obs), PeakTracker(n_v, n_obs)
    contact = ContactTracker(n_v, vs.P.size)
    hist = HistoryRecorder(vs.P, vs.n_units) if record else None
    qt = qtd = None
    cache: dict = {}  # coupling structure per (wheels on the span, units' window)
    if _use_compiled(compiled, record):
        qt, qtd = _compiled_loop(pb, plan, mf, units, (q, qd, g), disp, acc, contact, phi_obs)
    for k in range(0 if qt is None else plan.n_steps, plan.n_steps):
        qm, qmd, qmdd = mf.at(k)
        Q0, V0, A0 = _bridge_predictor(plan, q, qd, g)
        sl = slice(plan.starts[k], plan.starts[k + 1])
        J = plan.jj[sl]
        pred = units.predict(k)
        Fc = None
        if J.size:
            g_new, Fc, y_new = _wheel_coupling(
                plan, vs, J, sl, (Q0, V0, A0), (qm, qmd, qmdd), pred, cache
            )
            contact.update(Fc, J, vs.P, (k + 1) * ds, vs.axle_positions)
        else:
            g_new = np.zeros_like(g)
            y_new = None if pred is None else pred.y_free
        q_new = Q0 + plan.gam_q * g_new
        qd_new = V0 + plan.gam_v * g_new
        qdd = A0 + plan.gam_a * g_new
        q, qd, g = q_new, qd_new, g_new
        units.advance(pred, y_new)
        t_now = (k + 1) * ds / v
        qt, qtd, qtdd = q + qm, qd + qmd, qdd + qmdd
        disp.update(np.abs(qt @ phi_obs.T), t_now)
        acc.update(np.abs(qtdd @ phi_obs.T), t_now)
        if hist is not None:
            hist.append(t_now, qt, qtdd, units.y, J, Fc, units.ydd)
    disp.refine(plan.dt)  # parabolic refinement of the sampled maxima
    acc.refine(plan.dt)
    best, best_t = {0: disp.best, 2: acc.best}, {0: disp.best_t, 2: acc.best_t}
    t_exit = plan.s_end / v
    qt, qtd = cast(FloatArray, qt), cast(FloatArray, qtd)  # set by the loop
    free_vibration_tail(pb.ms, pb.zeta, qt, qtd, phi_obs, best, best_t, t_exit[:, None])
    return PeakResult(
        acceleration=best[2],
        displacement=best[0],
        acceleration_time=best_t[2],
        displacement_time=best_t[0],
        min_contact_ratio=contact.min_ratio,
        min_contact_axle=contact.min_axle,
        min_contact_x=contact.min_x,
        max_body_acc=units.max_body,
        max_load_ratio=contact.max_dq,
        n_steps=plan.n_steps,
        dt=plan.dt,
        history=None if hist is None else _with_exit(hist.arrays(), t_exit, qt, qtd),
    )


def _use_compiled(compiled: bool | None, record: bool) -> bool:
    if compiled is None:
        return _compiled.default() and not record
    if compiled and (record or not _compiled.AVAILABLE):
        raise SolverError(
            "compiled=True needs numba (pip install modal-tbi[fast]) and record=False"
        )
    return bool(compiled)


def _c(x, dtype=float):
    return np.ascontiguousarray(x, dtype=dtype)


def _compiled_loop(
    pb, plan: _StepPlan, mf: _MFStates, units: _Units, state, disp, acc, contact, phi_obs
):
    """The whole time loop in `_compiled.run_steps`, chunk by chunk of the moving-force
    states; the trackers are updated in place.  Returns the total (q, q') after the last step."""
    vs, n_v = pb.vs, plan.v.size
    q, qd, g = state
    n_u, b = vs.n_units, vs.b
    empty_i = np.zeros(0, dtype=np.int64)
    tr = plan.track
    if tr is None:
        z = np.zeros(0)
        track = (z, z, z, np.zeros(plan.n_steps + 1, dtype=np.int64), empty_i, z, z)
    else:
        track = (tr.r, tr.dr, tr.d2r, tr.off_starts, tr.off_jj, tr.off_r, tr.off_dr)
    ints = (3, 4)  # the integer arrays of `track`
    args_plan = (
        _c([plan.ds, plan.conv, 0.0 if tr is None else 1.0]),
        _c(plan.v),
        _c(plan.dt),
        _c(plan.Phi),
        _c(plan.G0),
        _c(plan.gam_q),
        _c(plan.gam_v),
        _c(plan.gam_a),
        _c(plan.w2),
        _c(plan.tzw),
        _c(plan.Minv),
        _c(plan.a0),
        _c(plan.a1),
        _c(plan.Dinv if n_u else np.zeros((n_v, 0, 0, 0))),
        _c(plan.starts, np.int64),
        _c(plan.jj, np.int64),
        _c(plan.ph),
        _c(plan.dph),
        _c(plan.d2ph),
        _c(plan.unit_first, np.int64) if n_u else empty_i,
        _c(plan.unit_last, np.int64) if n_u else empty_i,
        *(_c(a, np.int64 if i in ints else float) for i, a in enumerate(track)),
    )
    args_veh = (
        _c(vs.P),
        _c(vs.m),
        _c(vs.c),
        _c(vs.k),
        _c(vs.unit_of, np.int64),
        _c(np.reshape(vs.kvec, (vs.P.size, b))),
        _c(np.reshape(vs.cvec, (vs.P.size, b))),
        _c(np.reshape(vs.M_u, (n_u, b, b))),
        _c(np.reshape(vs.C_u, (n_u, b, b))),
        -1 if units.max_body is None else int(cast(int, units.body)),
        _c(vs.axle_positions),
        _c(phi_obs),
    )
    trk = [(t.best, t.best_t, t.prev, t.nb_prev, t.nb_next, t.pending) for t in (disp, acc)]
    max_body = units.max_body if units.max_body is not None else np.zeros(0)
    state_ = (q, qd, g, units.y, units.yd, units.ydd)
    trackers = (*trk, contact.min_ratio, contact.min_axle, contact.min_x, max_body, contact.max_dq)
    k = 0
    while k < plan.n_steps:
        mf._fill(k)
        k1 = k + mf.cache[0].shape[1]
        mfk = tuple(_c(x) for x in mf.cache)
        _compiled.run_steps(k, k1, args_plan, args_veh, mfk, state_, trackers)
        k = k1
    return q + mf.cache[0][:, -1], qd + mf.cache[1][:, -1]


def _with_exit(history: dict, t_exit: FloatArray, q: FloatArray, qd: FloatArray) -> dict:
    """The history (first speed) with the bridge state when the last wheel leaves the span:
    ``t_exit`` [s], ``q_exit``, ``qd_exit`` (n_m,), from which its free vibration goes on."""
    return {**history, "t_exit": float(t_exit[0]), "q_exit": q[0].copy(), "qd_exit": qd[0].copy()}


def _run_fixed_step(args):
    pb, v, phi_obs, spp, v_ref, limits = args
    return fixed_step(pb, v, phi_obs, steps_per_period=spp, v_ref=v_ref, limits=limits)


def fixed_step_sweep(
    pb: CoupledProblem,
    v: FloatArray,
    phi_obs: FloatArray,
    spp: float,
    n_workers: int,
    limits: _limits.Limits | None = None,
    v_ref: float | None = None,
) -> PeakResult:
    """`fixed_step` over speed chunks in worker processes (the step loop is Python bound).

    The speeds are interleaved so that every chunk has the same lowest speed and therefore the
    same step in train position (`v_ref`): chunked and unchunked sweeps give identical numbers.
    A given `v_ref` (at most the lowest speed) fixes that step for other speed sets too: the
    speed refinement evaluates with its grid's, so that its values and the grid's are those
    of one discretisation.
    Fewer than 16 speeds, one worker or no ``fork`` start method: one process.  The resource
    limits are checked for the whole sweep (all processes) before any starts.
    """
    n = min(n_workers, v.size // 8)
    limits = _limits.resolve(limits)
    check_fixed_step(pb, v, phi_obs.shape[0], spp, n_processes=max(n, 1), limits=limits)
    ref = float(v.min()) if v_ref is None else min(float(v_ref), float(v.min()))
    if n < 2:
        return fixed_step(pb, v, phi_obs, steps_per_period=spp, v_ref=ref, limits=limits)
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    try:
        ctx = mp.get_context("fork")
    except ValueError:  # pragma: no cover - platforms without fork
        return fixed_step(pb, v, phi_obs, steps_per_period=spp, v_ref=ref, limits=limits)
    # interleave the speeds so that every chunk has the same lowest speed (same step count)
    order = np.argsort(v)
    chunks = [np.sort(order[i::n]) for i in range(n)]
    with ProcessPoolExecutor(max_workers=n, mp_context=ctx) as ex:
        jobs = [(pb, v[c], phi_obs, spp, ref, limits) for c in chunks]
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
        max_load_ratio=cat("max_load_ratio"),
        n_steps=max(p_.n_steps for p_ in parts),
        dt=cat("dt"),
    )
