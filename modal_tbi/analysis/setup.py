"""The common set-up of every analysis: bridge, modes, damping, output points, validated inputs.

`Setup` holds what `simulate` and `sweep` share (modes by the EN 1991-2 rule or a count /
cut-off, damping including `delta_zeta`, output points and the shapes there); the checks here
give the one-line messages of bad input.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _limits
from .._version import __version__
from ..bridges import Bridge, load_bridge
from ..bridges.beams import en_mode_rule, plausibility
from ..errors import AccuracyWarning, ContactLossWarning, PlausibilityWarning, bad_value
from ..modes import ModeSet, ModeShapes
from ..modes.approach import DEFAULT_APPROACH_LENGTH, track_line
from ..modes.rail import rail_path
from ..results import RunInfo
from ..solvers.peak_result import PeakResult
from ..trains import Train, TrainSet, load_train
from ..units import KMH_PER_MS, KN, G
from .options import AnalysisOptions

FloatArray = NDArray[np.float64]

#: points of the output grid along the deck for ``deck_max``
DECK_POINTS = 51
#: the coarsest fixed step known to be accurate [steps per period of the highest frequency]:
#: tests/verification/test_tbi.py measured the peak acceleration within 1.1e-3 of solve_ivp at
#: 5 steps per period and 2.4e-4 at 10 (second order); with 6 modes on the ERRI 10 m beam a
#: peak moves by 1.2 % at 2 steps and 0.5 % at 3 (tests/unit/test_warnings.py)
MIN_ACCURATE_STEPS = 5.0
#: plausibility bounds: speeds above this are most likely km/h given as m/s [m/s]
MAX_PLAUSIBLE_SPEED = 150.0
#: axle loads above this are most likely N given where kN were meant (40 t) [N]
MAX_PLAUSIBLE_AXLE_LOAD = 40e3 * G


@dataclass(frozen=True)
class Setup:
    """Bridge, modes, damping per mode (additional damping included) and output points."""

    bridge: Bridge
    modes: ModeSet
    zeta: FloatArray
    x_obs: FloatArray
    phi_obs: FloatArray
    #: deck_max="envelope": the grid points where only the maximum over the points is searched
    #: (the user's `points` are searched in full); None otherwise
    envelope: NDArray[np.bool_] | None = None
    #: deck_max (True or "envelope"): the deck grid's points that are not the user's `points`
    #: (the speed refinement treats their maximum as one curve); None otherwise
    deck: NDArray[np.bool_] | None = None
    #: the modes continued over the track approaches (`modes.approach.TrackLine`) where a
    #: deck end moves, or their rail images (`modes.rail.RailPath`, ``rail_bending``); None:
    #: the solvers run on the deck modes (wheel path jumps or no end moves)
    track: ModeShapes | None = None
    #: where the deck starts on the solvers' line [m] (the approach length; 0 without track)
    lead: float = 0.0
    #: the approach model's characteristic length [m] (0: the wheel path jumps onto the deck)
    approach_length: float = DEFAULT_APPROACH_LENGTH
    #: the wheels run on the rail images of the shapes (`modes.rail`; `track` is a RailPath)
    rail_bending: bool = False

    @property
    def solver_modes(self) -> ModeShapes:
        """The modes the solvers run on: the track line if there is one, else the deck's."""
        return self.modes if self.track is None else self.track


#: speeds above this are refused [m/s] (36 000 km/h: a unit error, not a train)
MAX_SPEED = 1e4


def check_speeds(speeds: ArrayLike) -> FloatArray:
    """Speeds [m/s] as a non-empty 1-D array of positive finite values."""
    v = np.atleast_1d(np.asarray(speeds, dtype=float))
    if v.size == 0:
        raise bad_value("speeds", [], "the speed range is empty: check START:STOP:STEP")
    if np.any(~np.isfinite(v)) or np.any(v <= 0):
        bad = v[~np.isfinite(v) | (v <= 0)][0]
        raise bad_value("speed", float(bad), "speeds must be positive (m/s in the API)")
    if np.any(v > MAX_SPEED):
        bad = float(v[v > MAX_SPEED][0])
        raise bad_value(
            "speed",
            f"{bad:.4g} m/s ({bad * KMH_PER_MS:.4g} km/h)",
            f"speeds above {MAX_SPEED:g} m/s are not train speeds: check the unit (km/h at the "
            "command line, m/s in the API)",
        )
    return v


def check_positions(parameter: str, x: ArrayLike, L: float) -> FloatArray:
    """Positions on the deck [m]: a non-empty 1-D array of finite values, 0 <= x <= `L`."""
    x = np.atleast_1d(np.asarray(x, dtype=float))
    if x.size == 0 or np.any(~np.isfinite(x)) or np.any(x < 0) or np.any(x > L):
        raise bad_value(
            parameter, x.tolist(), f"give positions in m on the deck, 0 <= x <= {L:g} m"
        )
    return x


def default_points(bridge) -> FloatArray:
    """The default output points: midspan, or every span's midspan of a continuous beam."""
    if hasattr(bridge, "support_positions"):
        x = bridge.support_positions
        return 0.5 * (x[1:] + x[:-1])
    return np.array([0.5 * bridge.span])


def _output_points(
    L: float, points: ArrayLike | None, deck_max: bool, n_deck: int, default=None
) -> FloatArray:
    if deck_max:
        x = np.linspace(0.0, L, int(n_deck))
        if points is not None:
            x = np.union1d(x, np.atleast_1d(np.asarray(points, dtype=float)))
    elif points is None:
        x = np.array([0.5 * L]) if default is None else default
    else:
        x = np.atleast_1d(np.asarray(points, dtype=float))
    return check_positions("points", x, L)


def setup(
    bridge: Bridge | str | Path,
    options: AnalysisOptions,
    *,
    limits: _limits.Limits | None = None,
    deck_points: int = DECK_POINTS,
) -> Setup:
    """Load the bridge, compute its modes and the output points of `options` (see
    `AnalysisOptions`); `limits` replaces ``options.limits`` (already resolved)."""
    o = options
    br = load_bridge(bridge)
    ms = br.modes(n_modes=o.n_modes, fmax=o.fmax, limits=o.limits if limits is None else limits)
    points, mode = o.points, o.deck_max
    x = _output_points(br.span, points, bool(mode), deck_points, default_points(br))
    track: ModeShapes
    if o.rail_bending:
        track = rail_path(ms, o.approach_length)
        lead = track.lead
    else:
        track, lead = track_line(ms, o.approach_length)
    return Setup(
        bridge=br,
        modes=ms,
        zeta=ms.damping_ratio + o.delta_zeta,
        x_obs=x,
        phi_obs=ms.phi(x).T,
        envelope=_envelope_points(x, points) if mode == "envelope" else None,
        deck=_envelope_points(x, points) if mode else None,
        track=None if track is ms else track,
        lead=lead,
        approach_length=float(o.approach_length),
        rail_bending=o.rail_bending,
    )


def _envelope_points(x: FloatArray, points: ArrayLike | None) -> NDArray[np.bool_] | None:
    """The grid points of `x` that are not among the user's `points`, or None if none is."""
    mask = np.ones(x.size, dtype=bool)
    if points is not None:
        mask &= ~np.isin(x, np.atleast_1d(np.asarray(points, dtype=float)))
    return mask if mask.sum() > 1 else None


def run_info(s: Setup, delta_zeta: float, **extra) -> RunInfo:
    """The `RunInfo` of an analysis on `s` (method set by the caller where not exact-modal)."""
    return RunInfo(
        method="exact-modal",
        n_modes=s.modes.n_modes,
        f_max_hz=float(s.modes.f.max()),
        damping_ratio=tuple(float(z) for z in s.zeta),
        delta_zeta=float(delta_zeta),
        version=__version__,
        extra={**_track_info(s), **_coupling_info(s), **extra},
    )


def _coupling_info(s: Setup) -> dict:
    """The springs between the deck ends of a coupled series (none otherwise)."""
    if not getattr(s.bridge, "coupled", False):
        return {}
    b: Any = s.bridge  # a coupled SpanSeries
    return {
        "series_coupling": {"k_v_N_per_m": b.coupling_k_v, "k_phi_Nm_per_rad": b.coupling_k_phi}
    }


def _track_info(s: Setup) -> dict:
    """The info keys of the wheels' line: the approach length, and the rail bending (none
    when the solvers run on the deck modes)."""
    if s.track is None:
        return {}
    info: dict = {"approach_length_m": s.approach_length}
    if s.rail_bending:
        info["rail_bending"] = True
    return info


def train_list(train: Train | TrainSet | str | Path | Sequence) -> tuple[str, list[Train]]:
    """A name and the list of single trains (sets and lists of names flattened)."""
    if isinstance(train, list | tuple):
        trains = [load_train(t) for t in train]
        flat: list[Train] = []
        for t in trains:
            flat.extend(t.trains if isinstance(t, TrainSet) else [t])
        return "+".join(t.name for t in flat), flat
    tr = load_train(cast("Train | TrainSet | str | Path", train))
    if isinstance(tr, TrainSet):
        return tr.name, list(tr.trains)
    return tr.name, [tr]


def contact_loss(
    model: str, train: str, speeds: FloatArray, pk: PeakResult
) -> tuple[bool, str, list]:
    """Cases of tensile contact force: (ok, message, events); warns `ContactLossWarning`."""
    if pk.min_contact_ratio is None:
        return True, "ok", []
    bad = np.nonzero(pk.min_contact_ratio < 0)[0]
    if bad.size == 0:
        return True, "ok", []
    assert pk.min_contact_axle is not None and pk.min_contact_x is not None  # with the ratio
    events = [
        {
            "train": train,
            "speed_kmh": float(speeds[i] * KMH_PER_MS),
            "axle": int(pk.min_contact_axle[i]),
            "x_m": float(pk.min_contact_x[i]),
            "min_contact_ratio": float(pk.min_contact_ratio[i]),
        }
        for i in bad
    ]
    e = events[0]
    msg = (
        f"{model}: tensile wheel-deck contact force (loss of contact) for train {train} at "
        f"{len(events)} speed(s), first at {e['speed_kmh']:.1f} km/h, axle {e['axle']}, "
        f"x = {e['x_m']:.2f} m (F/P = {e['min_contact_ratio']:.3f}); results there are invalid"
    )
    warnings.warn(msg, ContactLossWarning, stacklevel=3)
    return False, msg, events


def record_warning(records: list[dict], category: type[Warning], message: str) -> None:
    """Warn `message` (to the caller of the public analysis) and record it for `RunInfo.extra`
    (``{"category": class name, "message": text}``)."""
    warnings.warn(message, category, stacklevel=4)
    records.append({"category": category.__name__, "message": message})


def input_warnings(
    s: Setup,
    trains: Sequence[Train],
    v: FloatArray,
    options: AnalysisOptions,
    *,
    fixed_steps: bool,
) -> list[dict]:
    """Warn (and return the records of) settings below known accuracy and implausible inputs.

    - `AccuracyWarning`: fewer modes than the EN 1991-2 rule max(30 Hz, 1.5 f1, f3) asks
      (only when `n_modes` or `fmax` is given); with a fixed-step solver (`fixed_steps`), a
      step coarser than `MIN_ACCURATE_STEPS` per period;
    - `PlausibilityWarning`: the bridge checks of `bridges.beams.plausibility` (f1 band,
      static deflection), an axle load above 40 t, a speed above 150 m/s.
    """
    records: list[dict] = []
    n_modes, fmax = options.n_modes, options.fmax
    if n_modes is not None or fmax is not None:
        n_en, cutoff = en_mode_rule(s.bridge)
        if s.modes.n_modes < n_en:
            asked = f"n_modes={n_modes!r}" if n_modes is not None else f"fmax={fmax!r}"
            record_warning(
                records,
                AccuracyWarning,
                f"{asked} gives {s.modes.n_modes} mode(s), fewer than the {n_en} of the "
                f"EN 1991-2 rule (f <= max(30 Hz, 1.5 f1, f3) = {cutoff:.4g} Hz): the peaks may "
                "be underestimated; use the default mode set or more modes",
            )
    top = getattr(s.bridge, "highest_frequency", None)  # a modal table ends somewhere
    if top is not None and n_modes is None and fmax is None:
        n_en, cutoff = en_mode_rule(s.bridge)
        if cutoff > top:
            record_warning(
                records,
                AccuracyWarning,
                f"bridge {s.bridge.name or '(unnamed)'}: its table ends at {top:.4g} Hz, below "
                f"the EN 1991-2 cut-off max(30 Hz, 1.5 f1, f3) = {cutoff:.4g} Hz: modes above "
                "the table are missing; export more modes from the FE model",
            )
    if fixed_steps and float(options.steps_per_period) < MIN_ACCURATE_STEPS:
        record_warning(
            records,
            AccuracyWarning,
            f"steps_per_period={options.steps_per_period!r} is below {MIN_ACCURATE_STEPS:g}, the coarsest "
            "step verified accurate (peak acceleration within 0.11 % of the solve_ivp reference "
            "at 5, 0.02 % at 10; 1.2 % off at 2 with 6 modes): use the default 10",
        )
    for message in plausibility(s.bridge, s.modes):
        record_warning(records, PlausibilityWarning, message)
    for tr in trains:
        p = float(np.max(tr.axle_loads))
        if p > MAX_PLAUSIBLE_AXLE_LOAD:
            record_warning(
                records,
                PlausibilityWarning,
                f"train {tr.name}: axle load {p / KN:.4g} kN ({p / (1e3 * G):.3g} t) is above "
                f"{MAX_PLAUSIBLE_AXLE_LOAD / (1e3 * G):g} t: axle loads are in N in the API and "
                "in kN in the data files; check the units",
            )
    fast = float(np.max(v))
    if fast > MAX_PLAUSIBLE_SPEED:
        record_warning(
            records,
            PlausibilityWarning,
            f"speed={fast:.4g} m/s ({fast * KMH_PER_MS:.4g} km/h) is above "
            f"{MAX_PLAUSIBLE_SPEED:g} m/s ({MAX_PLAUSIBLE_SPEED * KMH_PER_MS:g} km/h), implausible for "
            "rail traffic: check the unit (the command line takes km/h; the API takes m/s, pass "
            "speed_kmh * modal_tbi.units.KMH)",
        )
    return records
