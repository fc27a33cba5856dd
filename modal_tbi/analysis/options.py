"""`AnalysisOptions`: the one place of the settings every analysis shares.

`simulate`, `sweep`, `load_effects`, `monte_carlo`, `check` and the studies take the bridge,
the train(s), the speeds and one `AnalysisOptions` (plus the few arguments that are really
theirs).  Each setting has its default written once, here, and is validated once, when the
object is made, with the one-line message of bad input (``parameter=value is invalid: fix``).
Keyword arguments of the public functions are a thin convenience that builds the object
(`resolve_options`): ``sweep(b, t, v, refine=True)`` is ``sweep(b, t, v,
options=AnalysisOptions(refine=True))``; an unknown keyword is an error naming the closest
field.  The command line builds the same object from one shared argument group
(`modal_tbi.cli.parser`).

Units are SI, as everywhere in the API: speeds in m/s, lengths in m, damping as fractions
(``delta_zeta=0.005`` is 0.5 %).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._limits import Limits
from .._validate import at_least, boolean, check_int, fraction, positive
from ..errors import InvalidModelError, bad_value, did_you_mean
from ..modes.approach import DEFAULT_APPROACH_LENGTH, check_approach_length

if TYPE_CHECKING:
    from ..excitation.profiles import Profile
    from ..excitation.track import Irregularity

__all__ = [
    "AnalysisOptions",
    "TBI_METHODS",
    "check_mode_selection",
    "refuse_unused",
    "resolve_options",
    "split_options",
]

#: methods of the interaction models: the fast fixed-step path and the solve_ivp reference
TBI_METHODS = ("fixed-step", "ivp")
#: the densest fixed step accepted [steps per period]: far beyond any accuracy need (the
#: error at 10 steps is 2.4e-4, second order), and the step count must stay countable
MAX_STEPS_PER_PERIOD = 1e9
#: the most local worker threads or processes one call starts (beyond: a dask scheduler)
MAX_WORKERS = 256
#: the default share of a curve's grid maximum a local maximum may reach to be refined
#: (`analysis.refine`)
REFINE_THRESHOLD = 0.9


@dataclass(frozen=True)
class AnalysisOptions:
    """The settings shared by the analyses (every default written once, every value checked).

    Parameters
    ----------
    n_modes : int, optional
        Number of modes; default (with `fmax` None) the EN 1991-2 rule, every mode up to
        max(30 Hz, 1.5 f1, f3).
    fmax : float, optional
        Mode cut-off [Hz] instead of `n_modes`.
    delta_zeta : float
        Additional damping Delta zeta added to every mode [-] (fraction: 0.005 = 0.5 %).
    points : sequence of float, optional
        Output points [m] from the left support; default midspan (every span's midspan of a
        continuous beam).
    deck_max : bool or "envelope"
        Also output a grid of `analysis.setup.DECK_POINTS` points along the deck: True searches
        every grid point; ``"envelope"`` the maximum over the grid and where it is, for the
        cost of a few points (moving-force grid points far below the deck maximum are pruned
        and hold NaN).
    method : str
        Interaction models in `simulate`: ``"fixed-step"`` (fast path) or ``"ivp"``
        (solve_ivp reference).  Sweeps use the fixed-step path.
    convective : bool
        Keep the convective terms v phi', v^2 phi'' of the wheel motion (interaction models).
    sim_wheel_mass : bool
        Include the wheelset mass in the SIM model (ERRI D214 neglected it).
    steps_per_period : float
        Fixed-step path: steps per period of the highest bridge or vehicle frequency (and at
        least 40 per period of f1).
    ivp_samples_per_period : float
        ``method="ivp"``: output samples per period of the highest frequency (the peak is
        refined by a parabola through the best samples).
    samples_per_period : float
        Moving forces in sweeps: sampling of the refined intervals of the exact peak search
        (`solvers.peaks`).
    contact_stiffness : float, optional
        Interaction models: a linear wheel–rail spring [N/m per axle] under every wheel
        instead of wheels kept on the rail (`solvers.interaction.contact`); bilateral unless
        `unilateral_contact`.  Use it with `rail_bending`.
    unilateral_contact : bool
        With `contact_stiffness` and ``method="ivp"`` in `simulate`: the springs cannot pull;
        a wheel lifts off and lands, each switch an event of the integration.
    rail_bending : bool
        Run the wheels (and the moving forces) on the rails bending as a beam of
        characteristic length `approach_length` on an elastic layer over the deck and the
        embankments (`modes.rail`) instead of on the deck.
    approach_length : float
        Where a mode moves a deck end: characteristic length [m] of the track approach that
        carries the wheels onto the deck (`modes.approach`; default 0.845 m, two 60E1 rails on
        an assumed 100 MN/m^2); 0: the wheel path jumps onto the deck.  With `rail_bending`
        the rails' characteristic length (> 0).
    irregularity : Irregularity, Profile or profile file, optional
        Track profile r(x) the wheels of the interaction models follow (`excitation`);
        default smooth track.
    lead_in : float, optional
        Track run over the profile ahead of the deck [m] (default
        `excitation.track.DEFAULT_LEAD_IN`, 100 m; the Monte Carlo study's profiles too).
    refine : bool
        Sweeps: locate every local maximum over speed between the grid speeds
        (`analysis.refine`, to 0.01 km/h or a relative 1e-4).
    refine_threshold : float
        The local maxima refined: those that may reach this fraction of their curve's grid
        maximum (default 0.9); 0 refines every local maximum.
    step_check : bool, optional
        Interaction sweeps: estimate the time-step error a posteriori by rerunning a few
        speeds with half the step (default: on with the compiled kernel, off without).
    workers : int, optional
        Threads (moving forces) or processes (interaction models, studies) of one call
        (default: up to the number of CPUs, at most 4).
    limits : Limits, optional
        Resource limits (default `modal_tbi._limits`, or the environment variables
        ``MODAL_TBI_MAX_MEMORY_GIB`` / ``MODAL_TBI_MAX_EVALUATIONS``): a request estimated to
        need more memory or work is refused before it starts.
    """

    n_modes: int | None = None
    fmax: float | None = None
    delta_zeta: float = 0.0
    points: tuple[float, ...] | None = None
    deck_max: bool | str = False
    method: str = "fixed-step"
    convective: bool = True
    sim_wheel_mass: bool = True
    steps_per_period: float = 10.0
    ivp_samples_per_period: float = 60.0
    samples_per_period: float = 8.0
    contact_stiffness: float | None = None
    unilateral_contact: bool = False
    rail_bending: bool = False
    approach_length: float = DEFAULT_APPROACH_LENGTH
    irregularity: Irregularity | Profile | str | Path | None = field(default=None, compare=False)
    lead_in: float | None = None
    refine: bool = False
    refine_threshold: float = REFINE_THRESHOLD
    step_check: bool | None = None
    workers: int | None = None
    limits: Limits | None = None

    def __post_init__(self) -> None:
        check_mode_selection(self.n_modes, self.fmax)
        dz = fraction("delta_zeta", self.delta_zeta, "0.005 for 0.5 %", "0.005 = 0.5 %")
        _set(self, "delta_zeta", dz)
        if self.points is not None:
            _set(self, "points", _points(self.points))
        _set(self, "deck_max", check_deck_max(self.deck_max))
        if self.method not in TBI_METHODS:
            raise bad_value("method", self.method, f"use one of {', '.join(TBI_METHODS)}")
        for name in ("convective", "sim_wheel_mass", "unilateral_contact", "rail_bending"):
            _set(self, name, boolean(name, getattr(self, name)))
        check_steps(self.steps_per_period)
        at_least(
            "ivp_samples_per_period",
            self.ivp_samples_per_period,
            4.0,
            "use at least 4 (default 60)",
        )
        if _number(self.samples_per_period) < 4:
            raise bad_value("samples_per_period", self.samples_per_period, "use at least 4")
        if self.contact_stiffness is not None:
            positive("contact_stiffness", self.contact_stiffness, "N/m")
        _set(self, "approach_length", check_approach_length(self.approach_length))
        if self.lead_in is not None:
            positive("lead_in", self.lead_in, "m")
        _set(self, "refine", boolean("refine", self.refine))
        check_refine_threshold(self.refine_threshold)
        if self.step_check is not None:
            if not isinstance(self.step_check, bool | np.bool_):
                raise bad_value(
                    "step_check", self.step_check, "use True or False (default: automatic)"
                )
            _set(self, "step_check", bool(self.step_check))
        if self.workers is not None:
            check_int(self.workers, "workers", 1, MAX_WORKERS, f"give 1 ... {MAX_WORKERS} workers")
        if self.limits is not None and not isinstance(self.limits, Limits):
            raise bad_value(
                "limits", self.limits, "give a modal_tbi.analysis.Limits(memory_gib=, evaluations=)"
            )

    def replace(self, **changes: Any) -> AnalysisOptions:
        """A copy with `changes` (checked like the constructor's arguments)."""
        return resolve_options(self, changes, "AnalysisOptions.replace")

    def to_dict(self) -> dict[str, Any]:
        """The settings as plain values (the irregularity by its name or type)."""
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        if out["irregularity"] is not None and not isinstance(out["irregularity"], str | Path):
            out["irregularity"] = (
                getattr(out["irregularity"], "name", None) or type(out["irregularity"]).__name__
            )
        elif isinstance(out["irregularity"], Path):
            out["irregularity"] = str(out["irregularity"])
        if out["limits"] is not None:
            out["limits"] = dataclasses.asdict(out["limits"])
        if out["points"] is not None:
            out["points"] = list(out["points"])
        return out


FIELDS = tuple(f.name for f in dataclasses.fields(AnalysisOptions))


def resolve_options(
    options: AnalysisOptions | None, overrides: Mapping[str, Any], where: str
) -> AnalysisOptions:
    """`options` (default `AnalysisOptions()`) with the keyword `overrides` of a public
    function `where`; an unknown keyword is an error naming the closest option."""
    if options is not None and not isinstance(options, AnalysisOptions):
        raise bad_value(
            "options", type(options).__name__, "give a modal_tbi.AnalysisOptions(...) or None"
        )
    for key in overrides:
        if key not in FIELDS:
            raise InvalidModelError(
                f"{where}: unknown option {key!r}: {did_you_mean(key, list(FIELDS))}the options "
                "are the fields of modal_tbi.AnalysisOptions"
            )
    if not overrides:
        return options if options is not None else AnalysisOptions()
    if options is None:
        return AnalysisOptions(**overrides)
    return dataclasses.replace(options, **overrides)


def split_options(
    own: Any,
    own_class: type[Any],
    parameter: str,
    options: AnalysisOptions | None,
    fields: Mapping[str, Any],
    where: str,
    default: AnalysisOptions | None = None,
) -> tuple[Any, AnalysisOptions]:
    """A study's own settings (`own`, the `parameter` of function `where`: an `own_class`
    dataclass or None) and its `AnalysisOptions` (`options`, or `default`), each with the
    keyword `fields` routed to it by name (`check`'s `CheckOptions`, `monte_carlo`'s
    `MonteCarloOptions`)."""
    names = {f.name for f in dataclasses.fields(own_class)}
    mine = {k: v for k, v in fields.items() if k in names}
    rest = {k: v for k, v in fields.items() if k not in names}
    obj: Any = own if own is not None else own_class()
    if not isinstance(obj, own_class):
        raise bad_value(parameter, type(obj).__name__, f"give a {own_class.__name__}(...) or None")
    obj = dataclasses.replace(obj, **mine) if mine else obj
    return obj, resolve_options(default if options is None else options, rest, where)


def refuse_unused(
    options: AnalysisOptions,
    used: tuple[str, ...],
    where: str,
    why: str,
    default: AnalysisOptions | None = None,
) -> None:
    """Refuse a field of `options` that function `where` does not use (set away from
    `default`) instead of ignoring it; `why` says what sets it there."""
    base = AnalysisOptions() if default is None else default
    for f in dataclasses.fields(AnalysisOptions):
        value = getattr(options, f.name)
        if f.name not in used and value != getattr(base, f.name):
            raise bad_value(
                f.name, value, f"{where} {why}: it takes only {', '.join(used)} of AnalysisOptions"
            )


def check_mode_selection(n_modes: Any, fmax: Any) -> None:
    """`n_modes` a whole number >= 1 or `fmax` a positive frequency [Hz], not both."""
    if n_modes is not None and fmax is not None:
        raise InvalidModelError("n_modes and fmax: give one of them, not both")
    if n_modes is not None:
        if isinstance(n_modes, bool) or not isinstance(
            n_modes, int | float | np.integer | np.floating
        ):
            raise bad_value("n_modes", n_modes, "give a whole number >= 1")
        if not math.isfinite(n_modes) or int(n_modes) != n_modes or n_modes < 1:
            raise bad_value("n_modes", n_modes, "give a whole number >= 1")
    if fmax is not None:
        positive("fmax", fmax, "Hz")


def check_deck_max(deck_max: Any) -> bool | str:
    """``deck_max``: False (the given points), True (every grid point searched) or
    ``"envelope"`` (the maximum over the grid and where it is; `solvers.peaks.peaks`)."""
    if isinstance(deck_max, bool | np.bool_):
        return bool(deck_max)
    if isinstance(deck_max, str) and deck_max == "envelope":
        return deck_max
    raise bad_value(
        "deck_max",
        deck_max,
        "use False, True (every grid point) or 'envelope' (the maximum over the deck)",
    )


def check_steps(steps_per_period: Any) -> None:
    """The fixed-step density: at least 2 steps per period, at most `MAX_STEPS_PER_PERIOD`."""
    n = at_least(
        "steps_per_period", steps_per_period, 2.0, "use at least 2 steps per period (default 10)"
    )
    if n > MAX_STEPS_PER_PERIOD:
        raise bad_value(
            "steps_per_period",
            steps_per_period,
            f"use at most {MAX_STEPS_PER_PERIOD:g} steps per period (default 10; 10 is accurate "
            "to 2.4e-4)",
        )


def check_refine_threshold(threshold: Any) -> None:
    """The refinement threshold: a fraction 0 ... 1."""
    if isinstance(threshold, bool) or not (
        isinstance(threshold, int | float) and 0 <= threshold <= 1
    ):
        raise bad_value("refine_threshold", threshold, "give a fraction 0 ... 1 (default 0.9)")


def _number(value: Any) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def _points(points: Any) -> tuple[float, ...]:
    """Output points as a tuple of floats (their range is checked against the span later)."""
    if isinstance(points, str):
        raise bad_value("points", points, "give a sequence of positions in m, e.g. [2.5, 5.0]")
    try:
        x = np.atleast_1d(np.asarray(points, dtype=float))
    except (TypeError, ValueError):
        raise bad_value(
            "points", points, "give a sequence of positions in m, e.g. [2.5, 5.0]"
        ) from None
    if x.ndim != 1:
        raise bad_value("points", x.tolist(), "give a flat sequence of positions in m")
    return tuple(float(v) for v in x)  # the span checks the range (`setup`)


def _set(obj: AnalysisOptions, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)
