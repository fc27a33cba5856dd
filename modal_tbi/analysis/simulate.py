"""One passage of a train at one speed: `simulate` (time history and exact peaks)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import _limits
from ..bridges import Bridge
from ..errors import bad_value
from ..excitation.track import NO_VEHICLE, as_irregularity, describe
from ..results import Peak, RunInfo, TimeResponse
from ..solvers.moving_forces import MAX_SAMPLES, solve_modal, time_history
from ..solvers.peak_result import PeakResult
from ..solvers.peaks import free_vibration_history, peaks
from ..solvers.vehicle_models import VehicleModel, get_vehicle_model
from ..trains import Train, TrainSet, load_train
from ..units import KMH_PER_MS
from .options import AnalysisOptions, resolve_options
from .setup import (
    Setup,
    check_speeds,
    contact_loss,
    input_warnings,
    run_info,
    setup,
)
from .solve import coupled_problem, on_deck

FloatArray = NDArray[np.float64]


def simulate(
    bridge: Bridge | str | Path,
    train: Train | str | Path,
    speed: float,
    model: str = "MF",
    options: AnalysisOptions | None = None,
    *,
    dt: float | None = None,
    t_end: float | None = None,
    **option_fields: Any,
) -> TimeResponse:
    """Deck response to one passage of `train` at `speed`.

    Parameters
    ----------
    bridge : bridge object, catalogue name or TOML path
        The bridge.
    train : Train, catalogue name or file path
        A single train (not a set).
    speed : float
        Train speed [m/s].
    model : str
        Vehicle model: ``"MF"`` (moving forces) or an interaction model ``"MM"``, ``"QC"``,
        ``"SIM"``, ``"RB1"``, ``"RB2"`` (needs vehicle data in the train).
    options : AnalysisOptions, optional
        Modes, damping, output points, interaction and track settings
        (`modal_tbi.AnalysisOptions`; defaults there).  Here ``deck_max="envelope"`` is the
        same as True (every point's maximum is searched at one speed), `method` chooses the
        fixed-step path or the ``ivp`` reference, and `unilateral_contact` (with
        `contact_stiffness` and ``method="ivp"``) lets the wheels lift off and land
        (`TimeResponse.separations`).
    dt : float, optional
        Moving forces: output sampling [s]; default 1/20 of the shortest period.  The peaks are
        found on the exact solution, not on these samples.  (Interaction models sample at their
        time step.)
    t_end : float, optional
        End of the output [s]; default: last axle leaves plus 3 periods of f1 (at least 0.5 s).
        Interaction models: after the last wheel leaves, the bridge's exact free vibration
        (vehicle DOFs NaN, contact forces the static loads); a `t_end` before the exit cuts the
        history.  The peaks always cover the whole passage and its free vibration.
    **option_fields
        Fields of `AnalysisOptions` given as keywords (``simulate(b, t, v, n_modes=5)``):
        they replace those of `options`.

    Notes
    -----
    With an approach onto a deck whose ends move, the history starts with the first axle on
    it, at t = -(approach length) / speed < 0 (t = 0: the first axle reaches the deck); with
    `rail_bending`, with the first axle on the rail line, `modes.rail.REACH` x
    `approach_length` ahead of the deck.  With an irregularity the fixed-step history starts
    when the first axle reaches the solvers' line (the vehicles' run over the lead-in is not
    part of it); the ``ivp`` history includes the lead-in (t < 0, the deck at rest).

    Returns
    -------
    TimeResponse
        Warnings (`AccuracyWarning`, `PlausibilityWarning`) are also recorded in
        ``info.extra["warnings"]``.
    """
    o = resolve_options(options, option_fields, "simulate")
    lm = get_vehicle_model(model)
    irr = as_irregularity(o.irregularity, o.lead_in)
    if (irr is not None or o.contact_stiffness is not None) and not lm.interaction:
        raise bad_value("model", model, NO_VEHICLE)
    if o.unilateral_contact and (o.method != "ivp" or o.contact_stiffness is None):
        raise bad_value(
            "unilateral_contact",
            True,
            "lift-off and landing are events of the ivp path: give contact_stiffness and "
            "method='ivp'",
        )
    limits = _limits.resolve(o.limits)
    s = setup(bridge, o, limits=limits)
    tr = load_train(train)
    if isinstance(tr, TrainSet):
        raise bad_value(
            "train", tr.name, "simulate takes one train: pick one of " + ", ".join(tr.names)
        )
    v = check_speeds([speed])
    if lm.interaction and dt is not None:
        raise bad_value(
            "dt",
            dt,
            f"{lm.name} histories are sampled at its time step: set steps_per_period instead",
        )
    t_stop = _end_time(t_end, (tr.length + s.bridge.span) / v[0], float(s.modes.f[0]))
    fixed = lm.interaction and o.method == "fixed-step"
    records = input_warnings(s, [tr], v, o, fixed_steps=fixed)
    if lm.interaction:
        return _simulate_tbi(s, tr, lm, v, o, (irr, limits, records, t_stop))
    return _simulate_mf(s, tr, v, o.delta_zeta, dt, t_stop, records)


def _end_time(t_end: float | None, t_pass: float, f1: float) -> float:
    """The end of the output [s]: `t_end`, or by default the last axle's exit `t_pass` plus 3
    periods of f1 (at least 0.5 s)."""
    if t_end is None:
        return t_pass + max(3.0 / f1, 0.5)
    t_end = float(t_end)
    if not (t_end > 0 and math.isfinite(t_end)):
        raise bad_value("t_end", t_end, "give a positive end time in s")
    return t_end


def _check_dt(dt: float | None, f_hi: float) -> float:
    """The output sampling [s]: default 1/20 of the shortest period, at most 1/4 of it."""
    if dt is None:
        return 1.0 / (20.0 * f_hi)
    dt = float(dt)
    if not (dt > 0 and math.isfinite(dt)):
        raise bad_value("dt", dt, "give a positive time step in s")
    if dt > 1.0 / (4.0 * f_hi):
        raise bad_value(
            "dt",
            dt,
            f"it cannot resolve the highest component at {f_hi:.4g} Hz: use "
            f"dt <= {1.0 / (4.0 * f_hi):.3g} s (or fewer modes)",
        )
    return dt


def _check_samples(dt: float | None, t_end: float, f_hi: float, n_m: int, v: float) -> None:
    """Refuse an output history too long to hold before it is allocated; with the default
    sampling (1/20 of the fastest component, which grows with the speed) name the speed."""
    step = 1.0 / (20.0 * f_hi) if dt is None else float(dt)
    if not (step > 0 and math.isfinite(step)):
        return  # `_check_dt` says what is wrong with it
    n_t = t_end / step + 1
    if n_t * n_m <= MAX_SAMPLES:
        return
    if dt is None:
        raise bad_value(
            "speed",
            f"{v * KMH_PER_MS:.4g} km/h",
            f"the output history would need {n_t:.3g} samples x {n_m} modes (sampled at 1/20 "
            f"of its fastest component, {f_hi:.3g} Hz at this speed): check the speed and its "
            "unit (km/h at the command line, m/s in the API), or give dt / t_end in the API",
        )
    raise bad_value(
        "dt",
        dt,
        f"{n_t:.3g} output samples x {n_m} modes is too many: give a larger dt, a shorter "
        "t_end or fewer modes (the peaks do not depend on the output sampling)",
    )


def _point_peaks(value: FloatArray, time: FloatArray, x_obs: FloatArray) -> tuple[Peak, ...]:
    """One `Peak` per output point from (1, n_obs) arrays of the single speed."""
    return tuple(Peak(float(value[0, i]), float(x), float(time[0, i])) for i, x in enumerate(x_obs))


def _simulate_mf(
    s: Setup,
    tr: Train,
    v: FloatArray,
    delta_zeta: float,
    dt: float | None,
    t_end: float,
    records: list[dict],
) -> TimeResponse:
    """Moving forces: exact closed-form history sampled at `dt` up to `t_end`, peaks on the
    exact solution."""
    sol = solve_modal(s.solver_modes, tr.axle_positions, tr.axle_loads, v, s.zeta)
    f_hi = max(float(s.modes.f.max()), float(np.abs(sol.mu.imag).max()) / (2 * np.pi))
    lead_t = s.lead / float(v[0])  # the train on the entry approach before t = 0
    _check_samples(dt, t_end + lead_t, f_hi, s.modes.n_modes, v[0])
    dt = _check_dt(dt, f_hi)
    t_pass = (tr.length + s.bridge.span) / v[0]
    t = np.arange(0.0, t_end + lead_t + 0.5 * dt, dt)
    q, qdd = time_history(sol, 0, t, (0, 2))
    t = t - lead_t
    pk = on_deck(PeakResult.from_search(peaks(sol, s.phi_obs)), v, s.lead)
    return TimeResponse(
        bridge=s.bridge.name,
        train=tr.name,
        model="MF",
        speed=float(v[0]),
        t=t,
        q=q,
        x_obs=s.x_obs,
        displacement=s.phi_obs @ q,
        acceleration=s.phi_obs @ qdd,
        peak_displacement_obs=_point_peaks(pk.displacement, pk.displacement_time, s.x_obs),
        peak_acceleration_obs=_point_peaks(pk.acceleration, pk.acceleration_time, s.x_obs),
        info=run_info(s, delta_zeta, dt=dt, t_pass=t_pass, warnings=records),
    )


def _history_until(h: dict, s: Setup, P: FloatArray, dt: float, t_end: float) -> dict:
    """The coupled history cut at `t_end`, or continued to it at the spacing `dt` by the
    bridge's exact modal free vibration from its state when the last wheel left (the train is
    off the span: contact forces are the static loads, vehicle DOFs NaN, not computed)."""
    t = np.asarray(h["t"])
    n_more = int(math.floor((t_end - h["t_exit"]) / dt + 1e-9))
    if n_more <= 0:
        keep = t <= t_end * (1 + 1e-12)
        return {**h, "t": t[keep], **{k: np.asarray(h[k])[:, keep] for k in _TIME_ROWS if k in h}}
    tau = dt * np.arange(1, n_more + 1, dtype=float)
    q, qdd = free_vibration_history(s.modes, s.zeta, h["q_exit"], h["qd_exit"], tau)
    out = {**h, "t": np.concatenate([t, h["t_exit"] + tau])}
    out["q"] = np.hstack([h["q"], q])
    out["qdd"] = np.hstack([h["qdd"], qdd])
    if "contact" in h:
        static = np.repeat(np.asarray(P, dtype=float)[:, None], n_more, axis=1)
        out["contact"] = np.hstack([h["contact"], static])
    for key in ("y", "ydd"):
        if key in h:
            y = np.asarray(h[key])
            out[key] = np.hstack([y, np.full((y.shape[0], n_more), np.nan)])
    return out


#: the history rows with time along their last axis
_TIME_ROWS = ("q", "qdd", "contact", "y", "ydd")


def _simulate_tbi(
    s: Setup, tr: Train, lm: VehicleModel, v: FloatArray, o: AnalysisOptions, run: tuple
) -> TimeResponse:
    """Interaction models: the coupled history (fixed-step or ivp) up to `t_end` (the bridge's
    exact free vibration after the last wheel leaves) and its peaks; `run` is (irregularity,
    limits, warning records, t_end)."""
    irr, limits, records, t_end = run
    k_contact, method = o.contact_stiffness, o.method
    pb = coupled_problem(
        s, tr, lm, o.convective, o.sim_wheel_mass, irr, k_contact, o.unilateral_contact
    )
    if method == "ivp":
        pk = pb.ivp(float(v[0]), s.phi_obs, samples_per_period=o.ivp_samples_per_period)
    else:
        pk = pb.fixed_step(
            v, s.phi_obs, steps_per_period=o.steps_per_period, record=True, limits=limits
        )
    pk = on_deck(pk, v, s.lead)
    # recorded by both integrators
    assert pk.history is not None and pk.dt is not None and pk.min_contact_ratio is not None
    h = (
        pk.history
        if t_end is None
        else _history_until(pk.history, s, pb.vs.P, float(pk.dt[0]), t_end)
    )
    ok, msg, events = contact_loss(lm.name, tr.name, v, pk)
    info = run_info(
        s,
        o.delta_zeta,
        method=method,
        steps=int(pk.n_steps),
        dt=float(pk.dt[0]),
        convective=o.convective,
        vehicle_notes=pb.vs.notes,
        contact_loss=events,
        warnings=records,
        **({"irregularity": describe(irr)} if irr is not None else {}),
        **({"contact_stiffness_N_per_m": k_contact} if k_contact else {}),
    )
    info = RunInfo(**{**info.to_dict(), "method": method, "success": ok, "message": msg})
    return TimeResponse(
        bridge=s.bridge.name,
        train=tr.name,
        model=lm.name,
        speed=float(v[0]),
        t=np.asarray(h["t"]),
        q=np.asarray(h["q"]),
        x_obs=s.x_obs,
        displacement=s.phi_obs @ h["q"],
        acceleration=s.phi_obs @ h["qdd"],
        peak_displacement_obs=_point_peaks(pk.displacement, pk.displacement_time, s.x_obs),
        peak_acceleration_obs=_point_peaks(pk.acceleration, pk.acceleration_time, s.x_obs),
        info=info,
        contact_forces=h.get("contact"),
        vehicle_dofs=h.get("y"),
        vehicle_accelerations=h.get("ydd"),
        max_load_ratio=None if pk.max_load_ratio is None else pk.max_load_ratio[0],
        separations=pk.separations,
        min_contact_ratio=float(pk.min_contact_ratio[0]),
        max_body_acc=None if pk.max_body_acc is None else float(pk.max_body_acc[0]),
    )
