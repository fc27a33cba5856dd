"""Speed sweeps: `sweep` (peak deck response per speed, train and vehicle model)."""

from __future__ import annotations

import os
import warnings
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace
from functools import partial
from pathlib import Path
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _limits
from ..bridges import Bridge
from ..errors import AccuracyWarning, ContactLossWarning, SpeedRangeEdgeWarning, bad_value
from ..excitation.track import NO_VEHICLE, Irregularity, as_irregularity, describe
from ..results import ModelSweep, RunInfo, SweepResult
from ..solvers import _compiled as compiled_kernels
from ..solvers.interaction.fixed_step import fixed_step_resources
from ..solvers.moving_forces import mf_resources
from ..solvers.peak_result import PeakResult
from ..solvers.vehicle_models import VehicleModel, get_vehicle_model
from ..trains import Train, TrainSet
from ..units import KMH_PER_MS
from . import refine as refine_
from .options import AnalysisOptions, resolve_options
from .setup import (
    Setup,
    check_speeds,
    contact_loss,
    input_warnings,
    record_warning,
    run_info,
    setup,
    train_list,
)
from .solve import coupled_problem, mf_speed_chunks, sweep_peaks

FloatArray = NDArray[np.float64]


def sweep(
    bridge: Bridge | str | Path,
    train: Train | TrainSet | str | Path,
    speeds: ArrayLike,
    models: Sequence[str] = ("MF",),
    options: AnalysisOptions | None = None,
    **option_fields: Any,
) -> SweepResult:
    """Peak deck acceleration and displacement per speed (and per train for a set).

    Parameters
    ----------
    bridge : bridge object, catalogue name or TOML path
        The bridge.
    train : Train, TrainSet, name or path
        One train, or a set (e.g. ``"HSLM-A"``) analysed as an envelope.
    speeds : array_like
        Speeds [m/s].
    models : sequence of str
        Vehicle models (``"MF"``, ``"MM"``, ``"QC"``, ``"SIM"``, ``"RB1"``, ``"RB2"``).
    options : AnalysisOptions, optional
        Modes, damping, output points, interaction, track, refinement, step-check, worker and
        resource settings (`modal_tbi.AnalysisOptions`; defaults there).  A sweep runs the
        interaction models on the fixed-step path (`method` is not used), batched over the
        speeds; ``deck_max=True`` searches every point of the deck grid (about as costly as
        that many single-point sweeps), ``"envelope"`` only what can be the deck maximum.
        With `refine`, `SweepResult.peak`, `critical_speed` and the JSON peaks are the refined
        values; the grid arrays are unchanged.  With `step_check` (default: on with the
        compiled kernel) the relative changes of the peaks when the step is halved are in
        ``info.extra["step_check"]``, and an `AccuracyWarning` is issued when one exceeds
        `STEP_CHECK_RTOL` (0.5 %).  Moving forces beside interaction models stay the
        smooth-track baseline of an `irregularity` (MF alone with a profile is an error).
    **option_fields
        Fields of `AnalysisOptions` given as keywords (``sweep(b, t, v, refine=True)``): they
        replace those of `options`.

    Returns
    -------
    SweepResult
        Warnings (`AccuracyWarning`, `PlausibilityWarning`, `SpeedRangeEdgeWarning`) are
        also recorded in ``info.extra["warnings"]``.
    """
    o = resolve_options(options, option_fields, "sweep")
    lms, irr = _models_and_profile(models, o.irregularity, o.lead_in, o.contact_stiffness)
    limits = _limits.resolve(o.limits)
    s = setup(bridge, o, limits=limits)
    name, trains = train_list(train)
    v = check_speeds(speeds)
    step_check, skipped_check = _resolve_step_check(o.step_check)
    n_workers = o.workers or min(4, os.cpu_count() or 1)
    tbi = (o.convective, o.sim_wheel_mass, irr, o.contact_stiffness)
    _check_resources(s, lms, trains, v, n_workers, o.steps_per_period, limits, tbi)
    records = input_warnings(s, trains, v, o, fixed_steps=any(lm.interaction for lm in lms))
    job_options = dict(
        samples_per_period=o.samples_per_period,
        convective=o.convective,
        sim_wheel_mass=o.sim_wheel_mass,
        steps_per_period=o.steps_per_period,
        n_workers=n_workers,
        limits=limits,
        irregularity=irr,
        contact_stiffness=o.contact_stiffness,
    )
    threshold = o.refine_threshold if o.refine else None
    one = partial(_job, s, v, job_options, threshold, bool(step_check))
    jobs = [(lm, tr) for lm in lms for tr in trains]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ContactLossWarning)
        # MF sweeps share threads (numpy releases the GIL); interaction sweeps use processes
        if n_workers > 1 and len(jobs) > 1 and not any(lm.interaction for lm in lms):
            with ThreadPoolExecutor(max_workers=n_workers) as ex:
                out = list(ex.map(one, jobs))
        else:
            out = [one(j) for j in jobs]
    for w in caught:  # re-issue in the caller's thread
        warnings.warn(w.message, w.category, stacklevel=2)
    results, messages = {}, []
    for mi, lm in enumerate(lms):
        part = out[mi * len(trains) : (mi + 1) * len(trains)]
        results[lm.name], message = _model_sweep(lm, part)
        if message:
            messages.append(message)
    _edge_warnings(records, results, v)
    checks = _step_check_info(lms, out, len(trains), o.steps_per_period, records)
    if skipped_check and any(lm.interaction for lm in lms):
        checks = {"skipped": _SKIPPED_CHECK}
    info = run_info(
        s,
        o.delta_zeta,
        samples_per_period=o.samples_per_period,
        steps_per_period=o.steps_per_period,
        convective=o.convective,
        warnings=records,
        **({"deck_max": "envelope"} if s.envelope is not None else {}),
        **({"refine": _refine_info(out, o.refine_threshold)} if o.refine else {}),
        **({"step_check": checks} if checks else {}),
        **({"irregularity": describe(irr)} if irr is not None else {}),
        **({"contact_stiffness_N_per_m": o.contact_stiffness} if o.contact_stiffness else {}),
    )
    if messages:
        info = RunInfo(**{**info.to_dict(), "success": False, "message": "; ".join(messages)})
    return SweepResult(
        bridge=s.bridge.name,
        train=name,
        train_names=tuple(t.name for t in trains),
        speed=v,
        x_obs=s.x_obs,
        results=results,
        info=info,
    )


def _models_and_profile(
    models, irregularity, lead_in, contact_stiffness=None
) -> tuple[list[VehicleModel], Irregularity | None]:
    """The vehicle models and the track profile of a sweep (a profile or a contact spring needs
    a vehicle)."""
    if isinstance(models, str):
        raise bad_value("models", models, f"give a sequence of model names, e.g. [{models!r}]")
    lms = [get_vehicle_model(m) for m in models]
    irr = as_irregularity(irregularity, lead_in)
    vehicle = irr is not None or contact_stiffness is not None
    if vehicle and not any(lm.interaction for lm in lms):
        raise bad_value("models", list(models), NO_VEHICLE)
    if not lms:
        raise bad_value("models", list(models), "give at least one model, e.g. MF")
    return lms, irr


_SKIPPED_CHECK = (
    "numba not installed: the check would double the sweep's cost on the numpy loop; "
    "pass step_check=True to run it"
)


def _resolve_step_check(step_check: bool | None) -> tuple[bool, bool]:
    """(run the step check, skipped by default): the default runs it with the compiled
    kernel and skips it on the numpy loop."""
    if step_check is None:
        run = compiled_kernels.default()
        return run, not run
    return bool(step_check), False


def _job(
    s: Setup,
    v,
    options: dict,
    threshold: float | None,
    step_check: bool,
    job: tuple[VehicleModel, Train],
) -> tuple[PeakResult, list, list, int, dict | None]:
    """One train under one vehicle model: the grid's peaks, the contact-loss events, (when
    `threshold` is given) the refined maxima and the number of speeds that cost, and (an
    interaction model with `step_check`) the step-halving check (`_step_check`)."""
    lm, tr = job
    pk = sweep_peaks(s, tr, lm, v, **options)
    _, _, events = contact_loss(lm.name, tr.name, v, pk)
    found: list = []
    n_eval = 0
    if threshold is not None:
        found, evaluations = _refine(s, lm, tr, v, pk, options, threshold)
        n_eval = sum(speeds.size for speeds, _ in evaluations)
        if pk.min_contact_ratio is not None:
            found = _with_contact(lm.name, tr.name, found, [(v, pk), *evaluations], events)
    check = _step_check(s, lm, tr, v, pk, options) if step_check and lm.interaction else None
    return pk, events, found, n_eval, check


#: the step-halving change of a peak above which a sweep warns that its step is not converged
#: (the accuracy the fixed step is held to against the ``ivp`` reference)
STEP_CHECK_RTOL = 5e-3


def _step_check(s: Setup, lm: VehicleModel, tr: Train, v, pk: PeakResult, options: dict) -> dict:
    """A posteriori step error: the lowest speed (the coarsest step in time, the step in
    train position being the same at every speed) and the speeds of the largest peaks rerun
    with half the step (in train position, hence in time); per speed the largest change of
    the peaks over the output points relative to the train's largest peak of the sweep (the
    error of the envelope: a small peak at a speed far from resonance, whose relative change
    may be larger, does not dominate; NaN-safe: the deck grid's pruned points)."""
    acc, disp = np.nan_to_num(pk.acceleration), np.nan_to_num(pk.displacement)
    idx = np.unique([int(np.argmin(v)), int(np.argmax(acc.max(1))), int(np.argmax(disp.max(1)))])
    # half the step in train position, whichever bound sets it (every bound of
    # `fixed_step._train_position_step` scales with 1 / steps_per_period)
    finer = {**options, "steps_per_period": 2.0 * options["steps_per_period"]}
    fine = sweep_peaks(s, tr, lm, v[idx], v_ref=float(np.min(v)), **finer)

    def change(coarse, f):
        scale = max(float(np.abs(coarse).max()), 1e-300)
        return (np.abs(coarse[idx] - np.nan_to_num(f)).max(1) / scale).tolist()

    return {
        "train": tr.name,
        "speeds_kmh": np.round(v[idx] * KMH_PER_MS, 9).tolist(),
        "acc_rel_change": change(acc, fine.acceleration),
        "disp_rel_change": change(disp, fine.displacement),
    }


def _step_check_info(
    lms: list[VehicleModel], out: list, n_trains: int, spp: float, records: list[dict]
) -> dict:
    """``info.extra["step_check"]`` from the per-job checks, warning where a peak changes by
    more than `STEP_CHECK_RTOL` when the step is halved."""
    by_model = {}
    for mi, lm in enumerate(lms):
        checks = [o[4] for o in out[mi * n_trains : (mi + 1) * n_trains] if o[4] is not None]
        if not checks:
            continue
        worst = max(
            (
                (c, q, i)
                for c in checks
                for q in ("acc", "disp")
                for i in range(len(c["speeds_kmh"]))
            ),
            key=lambda t: t[0][f"{t[1]}_rel_change"][t[2]],
        )
        c, q, i = worst
        by_model[lm.name] = {
            "max_acc_rel_change": max(max(c_["acc_rel_change"]) for c_ in checks),
            "max_disp_rel_change": max(max(c_["disp_rel_change"]) for c_ in checks),
            "per_train": checks,
        }
        value = c[f"{q}_rel_change"][i]
        if value > STEP_CHECK_RTOL:
            what = "acceleration" if q == "acc" else "displacement"
            record_warning(
                records,
                AccuracyWarning,
                f"{lm.name}: halving the time step changes the peak deck {what} by "
                f"{100 * value:.2g} % (train {c['train']} at {c['speeds_kmh'][i]:.1f} km/h): "
                f"the step is not converged; use steps_per_period={2 * spp:g} or more (or fewer modes)",
            )
    if not by_model:
        return {}
    return {
        "steps_per_period": spp,
        "step_factor": 0.5,
        "rtol": STEP_CHECK_RTOL,
        "by_model": by_model,
    }


def _with_contact(model: str, train: str, found: list, evaluations: list, events: list) -> list:
    """The refined maxima with the minimum contact ratio at their speed; a maximum at a
    tensile contact force is a contact-loss case (warned and appended to `events`, marked
    ``"refined": True``)."""
    ratio, axle, where = {}, {}, {}
    for speeds, pk in evaluations:
        for i, sp in enumerate(speeds):
            ratio[float(sp)] = float(pk.min_contact_ratio[i])
            axle[float(sp)], where[float(sp)] = (
                int(pk.min_contact_axle[i]),
                float(pk.min_contact_x[i]),
            )
    out = []
    for p in found:
        p = replace(p, min_contact_ratio=ratio[p.speed])
        if p.min_contact_ratio < 0:
            e = {
                "train": train,
                "speed_kmh": float(p.speed * KMH_PER_MS),
                "axle": axle[p.speed],
                "x_m": where[p.speed],
                "min_contact_ratio": p.min_contact_ratio,
                "refined": True,
            }
            if not any(abs(x["speed_kmh"] - e["speed_kmh"]) < 1e-9 for x in events):
                events.append(e)
                warnings.warn(
                    f"{model}: tensile wheel-deck contact force (loss of contact) for train "
                    f"{train} at the refined maximum at {e['speed_kmh']:.2f} km/h (F/P = "
                    f"{p.min_contact_ratio:.3f}); results there are invalid",
                    ContactLossWarning,
                    stacklevel=3,
                )
        out.append(p)
    return out


def _refine(
    s: Setup, lm: VehicleModel, tr: Train, v, pk: PeakResult, options: dict, threshold: float
):
    """The refined local maxima of one train and vehicle model (`refine.refine`) and the
    evaluations made, on the sweep's speeds sorted ascending."""
    vs, first = np.unique(v, return_index=True)  # ascending; a repeated speed counts once
    grid = PeakResult(*(getattr(pk, q)[first] for q in _PEAK_FIELDS))
    candidates = refine_.resonance_speeds(tr, s.modes, vs[0], vs[-1])
    return refine_.refine(
        lambda sp: sweep_peaks(s, tr, lm, sp, v_ref=float(vs[0]), **options),
        vs,
        grid,
        refine_.curves(s.x_obs, s.deck),
        s.x_obs,
        tr.name,
        candidates,
        threshold=threshold,
    )


_PEAK_FIELDS = ("acceleration", "displacement", "acceleration_time", "displacement_time")


def _refine_info(out: list, threshold: float) -> dict:
    """The refinement's tolerances and cost for ``info.extra["refine"]``."""
    found = [p for _, _, f, *_ in out for p in f]
    return {
        "speed_tol_kmh": refine_.SPEED_TOL_KMH,
        "peak_rtol": refine_.PEAK_RTOL,
        "threshold": threshold,
        "n_evaluations": int(sum(o[3] for o in out)),
        "n_peaks": len(found),
        "n_not_converged": sum(not p.converged for p in found),
    }


def _model_sweep(
    lm: VehicleModel, part: list[tuple[PeakResult, list, list, int, dict | None]]
) -> tuple[ModelSweep, str]:
    """Stack the per-train results of one vehicle model: arrays (n_trains, n_obs, n_speeds)."""
    events = [e for _, ev, *_ in part for e in ev]
    pks = [pk for pk, *_ in part]

    def stack(name: str, transpose: bool = True):
        arrs = [getattr(pk, name) for pk in pks]
        if arrs[0] is None:
            return None
        return np.stack([a.T for a in arrs] if transpose else arrs)

    sweep_ = ModelSweep(
        acceleration=stack("acceleration"),
        displacement=stack("displacement"),
        acceleration_time=stack("acceleration_time"),
        displacement_time=stack("displacement_time"),
        min_contact_ratio=stack("min_contact_ratio", transpose=False),
        max_body_acc=stack("max_body_acc", transpose=False),
        max_load_ratio=_max_over_axles(pks),
        contact_loss=tuple(events),
        refined=tuple(p for _, _, found, *_ in part for p in found),
    )
    message = f"{lm.name}: loss of contact at {len(events)} train/speed case(s)" if events else ""
    return sweep_, message


def _max_over_axles(pks: list[PeakResult]) -> FloatArray | None:
    """Delta Q / Q per train and speed: the largest over the axles (n_trains, n_speeds)."""
    if pks[0].max_load_ratio is None:
        return None
    return np.stack([cast(FloatArray, pk.max_load_ratio).max(axis=1) for pk in pks])


def _check_resources(
    s: Setup,
    lms: list[VehicleModel],
    trains: list[Train],
    v,
    n_workers: int,
    steps_per_period: float,
    limits: _limits.Limits,
    options_tbi: tuple,
) -> None:  # options_tbi: (convective, sim_wheel_mass[, irregularity, contact_stiffness])
    """Refuse the sweep before it starts if its estimated memory or work is beyond `limits`.

    Moving forces run the trains in up to `n_workers` threads (the memory of the largest
    `n_workers` jobs adds up; `moving_forces.mf_resources`); interaction models one train
    after the other, each over up to `n_workers` processes (`fixed_step_resources`).  The work
    of all jobs adds up.
    """
    n_obs = s.x_obs.size
    convective, sim_wheel_mass, irr, k_contact = cast(
        "tuple[Any, ...]", (*options_tbi, None, None)[:4]
    )
    n_proc = max(1, min(n_workers, v.size // 8))
    mf_mem, mf_ev, tbi_mem, tbi_ev = [], 0.0, [0.0], 0.0
    for lm in lms:
        for tr in trains:
            if lm.interaction:
                pb = coupled_problem(s, tr, lm, convective, sim_wheel_mass, irr, k_contact)
                mem, ev, n_steps = fixed_step_resources(
                    pb, v, n_obs, steps_per_period, n_processes=n_proc
                )
                tbi_mem.append(mem)
                tbi_ev += ev
            else:
                mem, ev = mf_resources(s.solver_modes, tr.axle_positions.size, v.size, n_obs)
                chunk = max(c.stop - c.start for c in mf_speed_chunks(s, tr, v.size))
                mf_mem.append(mem * chunk / v.size)  # solved in chunks of speeds
                mf_ev += ev
    if tbi_ev:
        _limits.check(
            "steps_per_period",
            steps_per_period,
            memory_bytes=max(tbi_mem),
            evaluations=tbi_ev,
            fix=f"{n_steps} steps x {v.size} speeds x {s.modes.n_modes} modes x "
            f"{len(trains)} train(s) is too much, use fewer steps per period (default 10), "
            "fewer speeds or fewer modes",
            limits=limits,
        )
    threads = n_workers if (n_workers > 1 and not tbi_ev) else 1
    memory = max(sum(sorted(mf_mem, reverse=True)[:threads]), max(tbi_mem))
    largest = max(t.axle_positions.size for t in trains)
    _limits.check(
        "n_speeds",
        v.size,
        memory_bytes=memory,
        evaluations=mf_ev + tbi_ev,
        fix=f"{v.size} speeds x {s.modes.n_modes} modes x {len(trains)} train(s) of up to "
        f"{largest} axles is too much, use a coarser speed step, fewer speeds per call or "
        "fewer modes",
        limits=limits,
    )


def _edge_warnings(records: list[dict], results: dict[str, ModelSweep], v) -> None:
    """A `SpeedRangeEdgeWarning` for every model whose maximum deck acceleration (over trains
    and output points) sits at the first or the last speed (more than two speeds)."""
    if v.size <= 2:
        return
    for model, ms in results.items():
        env = np.fmax.reduce(ms.acceleration, axis=(0, 1))
        i = int(np.argmax(env))
        if i in (0, v.size - 1):
            where = "first" if i == 0 else "last"
            record_warning(
                records,
                SpeedRangeEdgeWarning,
                f"{model}: the maximum deck acceleration of the sweep is at its {where} speed "
                f"({v[i] * KMH_PER_MS:.1f} km/h, {env[i]:.3g} m/s^2): the peak may lie outside "
                "the range; widen the speed range",
            )
