"""Monte Carlo over random track profiles: `monte_carlo` (issue 14).

One task per realisation (all speeds batched in one fixed-step sweep) plus one on smooth
track, through the study runner (`runner.run_tasks`: local processes, serial, any executor or
a dask cluster; resumable from a JSON-lines checkpoint whose keys digest every input).

Reproducibility: realisation i draws its phases from ``SeedSequence(seed, spawn_key=(i,))``
(what ``SeedSequence(seed).spawn`` gives as its i-th child), so its profile depends on
(seed, i) only: the same numbers on any number of workers, in any order, resumed or not.

The Eurocode comparison: EN 1991-2 Annex C allows for track irregularities by ``phi''``
(eq. C.4) on top of the static load effect (weighted 1/2 for carefully maintained track, 1 for
standard maintenance).  Its simulated counterpart here is the increase of the deck's peak
displacement over the smooth-track value, at the study's fractile over the profiles, relative
to the static displacement under the train (`MonteCarloResult.irregularity_increase`); the
displacement stands for the deck's load effect (bending moment at midspan follows it for the
first mode).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .._validate import check_int, positive
from ..analysis import sweep
from ..analysis.options import AnalysisOptions, split_options
from ..analysis.setup import check_speeds, setup
from ..bridges import Bridge, SpanSeries, load_bridge
from ..codes import en1991_2 as ec
from ..errors import AccuracyWarning, bad_value
from ..excitation.io import spectrum_function
from ..excitation.profiles import random_profile
from ..excitation.track import DEFAULT_LEAD_IN, Irregularity
from ..modes.approach import DEFAULT_APPROACH_LENGTH
from ..results.monte_carlo import MonteCarloResult
from ..solvers.vehicle_models import get_vehicle_model
from ..trains import Train, TrainSet, load_train
from .runner import data_digest, reissue_warnings, run_tasks, task_key

__all__ = ["ROW_SCHEMA", "MonteCarloOptions", "monte_carlo"]

#: bumped whenever `_task` changes what a row holds (part of every checkpoint key)
ROW_SCHEMA = "monte-carlo/2"

#: steps per period a contact spring needs (`solvers.interaction.contact`: within 0.5 % of
#: solve_ivp at 80 for ICE 2 on the ERRI 10 m beam)
CONTACT_STEPS = 80.0

#: phi'' weight per track maintenance (EN 1991-2 6.4.5.2 and Annex C)
PHI_DOUBLE_PRIME_WEIGHTS = {"careful": 0.5, "standard": 1.0}


@dataclass(frozen=True)
class MonteCarloOptions:
    """The settings of a Monte Carlo study beside the analysis's (`AnalysisOptions`).

    Parameters
    ----------
    wavelengths : (float, float)
        Band of the random profiles [m] (`excitation.profiles.random_profile`).
    n_waves : int
        Cosines per profile.
    fractile, confidence : float
        The fractile reported per speed and the level of every interval (`stats.montecarlo`).
    maintenance : str
        ``"careful"`` (phi''/2) or ``"standard"`` (phi'') for the EN 1991-2 Annex C comparison.
    executor, checkpoint, progress
        As in `runner.run_tasks` (the workers are `AnalysisOptions.workers`): one task per
        realisation and one on smooth track.
    """

    wavelengths: tuple[float, float] = (1.0, 80.0)
    n_waves: int = 1000
    fractile: float = 0.95
    confidence: float = 0.95
    maintenance: str = "careful"
    executor: Any = None
    checkpoint: str | Path | None = None
    progress: bool | None = None

    def __post_init__(self) -> None:
        if self.maintenance not in PHI_DOUBLE_PRIME_WEIGHTS:
            raise bad_value("maintenance", self.maintenance, "use 'careful' or 'standard'")
        for name in ("fractile", "confidence"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not 0 < value < 1:
                raise bad_value(name, value, "give a probability 0 < p < 1, e.g. 0.95")


def _check_options(model: str, spectrum: str, n_realisations: int, seed: int):
    lm = get_vehicle_model(model)
    if not lm.interaction:
        raise bad_value(
            "model", model, "a track profile needs a vehicle: use MM, QC, SIM, RB1, RB2"
        )
    spectrum_function(spectrum)  # a known name
    n = check_int(n_realisations, "n_realisations", 2, 100_000, "give 2 ... 100000 profiles")
    s = check_int(seed, "seed", 0, None, "give a whole number >= 0")
    return lm.name, n, s


def _split(study, options, fields) -> tuple[MonteCarloOptions, AnalysisOptions]:
    """The study's and the analysis's settings, the keyword `fields` routed by name."""
    st, o = split_options(study, MonteCarloOptions, "study", options, fields, "monte_carlo")
    if o.irregularity is not None:
        raise bad_value(
            "irregularity",
            "given",
            "the Monte Carlo study draws its own profiles: leave irregularity unset",
        )
    return st, o


def monte_carlo(
    bridge: Bridge | str | Path,
    train: Train | str | Path,
    speeds: ArrayLike,
    model: str = "SIM",
    spectrum: str = "german-low",
    n_realisations: int = 20,
    seed: int = 0,
    study: MonteCarloOptions | None = None,
    options: AnalysisOptions | None = None,
    **fields: Any,
) -> MonteCarloResult:
    """Peaks of `train` on `bridge` over `n_realisations` random profiles of `spectrum`.

    Parameters
    ----------
    bridge, train, speeds [m/s], model
        As in `sweep` (one train; an interaction model).
    spectrum : str
        ``"german-low"``, ``"german-high"``, ``"fra-1"`` ... ``"fra-6"`` (`excitation.profiles`).
    n_realisations, seed : int
        Number of profiles and the seed they derive from (module docstring).
    study : MonteCarloOptions, optional
        Profile band and density, statistics, Annex C maintenance, runner settings.
    options : AnalysisOptions, optional
        As in `sweep` (its `lead_in` is the profiles' run ahead of the deck, default 100 m;
        `workers` the runner's processes; no `irregularity`: the study draws the profiles).
    **fields
        Fields of `MonteCarloOptions` or `AnalysisOptions` given as keywords.
    """
    st, o = _split(study, options, fields)
    model, n, seed = _check_options(model, spectrum, n_realisations, seed)
    contact_stiffness, rail_bending = o.contact_stiffness, o.rail_bending
    steps_per_period = o.steps_per_period
    lead_in = DEFAULT_LEAD_IN if o.lead_in is None else o.lead_in
    wavelengths, n_waves, points = st.wavelengths, st.n_waves, o.points
    if contact_stiffness is not None and not rail_bending and steps_per_period < CONTACT_STEPS:
        warnings.warn(
            f"steps_per_period={steps_per_period:g} with a contact spring: the deck ends' kink "
            f"rings the wheels and the deck acceleration needs >= {CONTACT_STEPS:g} steps per "
            "period (measured -15 % at 10 on the ERRI beam; the realisations run without the "
            "step check), or use rail_bending=True",
            AccuracyWarning,
            stacklevel=2,
        )
    v = check_speeds(speeds)
    positive("lead_in", lead_in, "m")
    br = load_bridge(bridge) if isinstance(bridge, (str, Path)) else bridge
    tr = load_train(train)
    if isinstance(tr, TrainSet):
        raise bad_value("train", tr.name, "give one train: pick one of " + ", ".join(tr.names))
    random_profile(spectrum_function(spectrum), wavelengths, n_waves, seed=0)  # validates
    common = {
        "schema": ROW_SCHEMA,
        "bridge": data_digest(br),
        "train": data_digest(tr),
        "model": model,
        "speeds": v.tolist(),
        "spectrum": spectrum,
        "seed": seed,
        "wavelengths": [float(w) for w in wavelengths],
        "n_waves": int(n_waves),
        "lead_in": float(lead_in),
        "points": None if points is None else [float(x) for x in points],
        "n_modes": o.n_modes,
        "fmax": o.fmax,
        "delta_zeta": float(o.delta_zeta),
        "steps_per_period": float(steps_per_period),
        "contact_stiffness": None if contact_stiffness is None else float(contact_stiffness),
    }
    if rail_bending:  # only when set: the keys of existing checkpoints stay valid
        common["rail_bending"] = True
    if o.approach_length != DEFAULT_APPROACH_LENGTH:  # likewise
        common["approach_length"] = float(o.approach_length)
    tasks = []
    for i in range(-1, n):  # -1: smooth track
        task = {**common, "index": i}
        task["key"] = task_key(task)
        task["objects"] = (br, tr)  # not part of the key: their digests are
        tasks.append(task)
    rows = run_tasks(
        tasks,
        _task,
        executor=st.executor,
        workers=o.workers,
        checkpoint=st.checkpoint,
        progress=st.progress,
    )
    return _result(br, tr, v, common, rows, n, (st.fractile, st.confidence, st.maintenance))


def _profile(task: dict[str, Any]) -> Irregularity | None:
    """The profile of a task (None: the smooth-track task)."""
    i = int(task["index"])
    if i < 0:
        return None
    rng = np.random.default_rng(np.random.SeedSequence(int(task["seed"]), spawn_key=(i,)))
    prof = random_profile(
        spectrum_function(task["spectrum"]),
        tuple(task["wavelengths"]),
        int(task["n_waves"]),
        seed=rng,
        name=f"{task['spectrum']} #{i}",
    )
    return Irregularity(prof, float(task["lead_in"]))


def _task(task: dict[str, Any]) -> dict[str, Any]:
    """One realisation (or smooth track) over all speeds: the peaks per speed."""
    br, tr = task["objects"]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = _sweep(task, br, tr)
    res = r.results[task["model"]]
    row: dict[str, Any] = {"key": task["key"], "index": task["index"]}
    row["acceleration"] = res.acceleration[0].max(axis=0).tolist()
    row["displacement"] = res.displacement[0].max(axis=0).tolist()
    if res.max_body_acc is not None:
        row["body_acceleration"] = res.max_body_acc[0].tolist()
    row["load_ratio"] = res.max_load_ratio[0].tolist()
    row["min_contact_ratio"] = res.min_contact_ratio[0].tolist()
    row["warnings"] = [[type(w.message).__name__, str(w.message)] for w in caught]
    return row


def _sweep(task: dict[str, Any], br, tr):
    return sweep(
        br,
        tr,
        np.asarray(task["speeds"]),
        models=(task["model"],),
        n_modes=task["n_modes"],
        fmax=task["fmax"],
        delta_zeta=task["delta_zeta"],
        points=task["points"],
        steps_per_period=task["steps_per_period"],
        workers=1,
        step_check=False,
        irregularity=_profile(task),
        contact_stiffness=task["contact_stiffness"],
        rail_bending=bool(task.get("rail_bending", False)),
        approach_length=float(task.get("approach_length", DEFAULT_APPROACH_LENGTH)),
    )


def _static_displacement(br: Bridge, tr: Train, points) -> float:
    """Largest static deflection at the output points as the train crosses [m]: the modal
    static solution sum_n phi_n(x) sum_j P_j phi_n(x_j) / K_n over train positions at 0.05 m,
    with at least 40 modes (twice the EN set if more): the series converges as 1/n^4, the
    three modes of the EN set of a short span would miss 0.23 %."""
    o = AnalysisOptions(points=points, approach_length=0.0)
    n_en = setup(br, o).modes.n_modes
    n_all = np.size(getattr(br, "frequencies", ())) or 10**6  # a mode table has only its own
    s = setup(br, o.replace(n_modes=min(max(40, 2 * n_en), n_all)))
    ms = s.modes
    a, P = tr.axle_positions, tr.axle_loads
    L = ms.span
    pos = np.arange(0.0, a[-1] + L + 0.05, 0.05)
    x = pos[:, None] - a[None, :]
    on = (x >= 0) & (x <= L)
    phi = ms.phi(np.clip(x, 0, L).ravel()).reshape(ms.n_modes, *x.shape)
    gen = np.einsum("mpj,pj,j->pm", phi, on, P) / (ms.modal_mass * ms.omega**2)
    return float(np.abs(gen @ s.phi_obs.T).max())


def _result(br, tr, v, common, rows, n, opts) -> MonteCarloResult:
    fractile, confidence, maintenance = opts
    by_index = {int(r["index"]): r for r in rows}
    names = [q for q in ("acceleration", "displacement", "body_acceleration", "load_ratio")]
    names = [q for q in (*names, "min_contact_ratio") if q in by_index[-1]]
    samples = {q: np.array([by_index[i][q] for i in range(n)]) for q in names}
    smooth = {q: np.asarray(by_index[-1][q], dtype=float) for q in names}
    s = setup(br, AnalysisOptions(points=common["points"]))
    n0 = float(s.modes.f[0])
    if isinstance(br, SpanSeries):  # each deck its own structure: no one L_Phi (as the check)
        L_phi, phi_double_prime = float("nan"), np.full(v.size, np.nan)
    else:
        spans = list(getattr(br, "spans", [br.span]))
        L_phi = ec.determinant_length(spans, continuous=len(spans) > 1)
        phi_double_prime = np.array([ec.irregularity_factor(L_phi, n0, float(x)) for x in v])
    info = {
        k: common[k]
        for k in ("wavelengths", "n_waves", "lead_in", "steps_per_period", "delta_zeta")
    }
    info |= {"fractile": fractile, "confidence": confidence, "maintenance": maintenance}
    info |= {
        "phi_double_prime_weight": PHI_DOUBLE_PRIME_WEIGHTS[maintenance],
        "determinant_length_m": L_phi,
    }
    info |= {
        "n0_hz": n0,
        "n_modes": s.modes.n_modes,
        "warnings": reissue_warnings(
            (r.get("warnings", []) for r in rows), "runs", total=len(rows)
        ),
    }
    return MonteCarloResult(
        bridge=getattr(br, "name", str(br)),
        train=tr.name,
        model=common["model"],
        spectrum=common["spectrum"],
        seed=common["seed"],
        speed=v,
        samples=samples,
        smooth=smooth,
        static_displacement=_static_displacement(br, tr, common["points"]),
        phi_double_prime=phi_double_prime,
        info=info,
    )
