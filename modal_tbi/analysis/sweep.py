"""Speed sweeps: `sweep` (peak deck response per speed, train and load model)."""

from __future__ import annotations

import os
import warnings
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from ..bridges import Bridge
from ..errors import ContactLossWarning, bad_value
from ..results import ModelSweep, RunInfo, SweepResult
from ..solvers.load_models import LoadModel, get_load_model
from ..solvers.peaks import PeakResult
from ..trains import Train, TrainSet
from .setup import check_speeds, check_steps, contact_loss, run_info, setup, train_list
from .solve import sweep_peaks


def sweep(
    bridge: Bridge | str | Path,
    train: Train | TrainSet | str | Path,
    speeds: ArrayLike,
    models: Sequence[str] = ("MF",),
    *,
    n_modes: int | None = None,
    fmax: float | None = None,
    zeta_add: float = 0.0,
    points: ArrayLike | None = None,
    deck_max: bool = False,
    samples_per_period: float = 8.0,
    workers: int | None = None,
    convective: bool = True,
    sim_wheel_mass: bool = True,
    steps_per_period: float = 10.0,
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
        Load models (``"MF"``).
    n_modes, fmax, zeta_add, points, deck_max
        As in `simulate`.
    samples_per_period : float
        Sampling of the refined intervals of the peak search (see `moving_forces.peaks`).
    workers : int, optional
        Threads over trains (default: up to the number of CPUs, at most 4).
    convective, sim_wheel_mass, steps_per_period
        Interaction models, as in `simulate` (the fixed-step path is used for sweeps).

    Returns
    -------
    SweepResult
    """
    lms = [get_load_model(m) for m in models]
    if not lms:
        raise bad_value("models", list(models), "give at least one model, e.g. MF")
    s = setup(bridge, n_modes, fmax, zeta_add, points, deck_max)
    name, trains = train_list(train)
    v = check_speeds(speeds)
    check_steps(steps_per_period)
    if samples_per_period < 4:
        raise bad_value("samples_per_period", samples_per_period, "use at least 4")
    n_workers = workers or min(4, os.cpu_count() or 1)
    options = dict(
        samples_per_period=samples_per_period,
        convective=convective,
        sim_wheel_mass=sim_wheel_mass,
        steps_per_period=steps_per_period,
        n_workers=n_workers,
    )

    def one(job: tuple[LoadModel, Train]) -> tuple[PeakResult, list]:
        lm, tr = job
        pk = sweep_peaks(s, tr, lm, v, **options)
        _, _, events = contact_loss(lm.name, tr.name, v, pk)
        return pk, events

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
    info = run_info(
        s,
        zeta_add,
        samples_per_period=samples_per_period,
        steps_per_period=steps_per_period,
        convective=convective,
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


def _model_sweep(lm: LoadModel, part: list[tuple[PeakResult, list]]) -> tuple[ModelSweep, str]:
    """Stack the per-train results of one load model: arrays (n_trains, n_obs, n_speeds)."""
    events = [e for _, ev in part for e in ev]
    pks = [pk for pk, _ in part]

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
        contact_loss=tuple(events),
    )
    message = f"{lm.name}: loss of contact at {len(events)} train/speed case(s)" if events else ""
    return sweep_, message
