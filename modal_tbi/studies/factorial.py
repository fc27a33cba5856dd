"""Factorial screening of train–bridge systems: factors on the bridge, the train, its vehicle
data and the vehicle model; the response is the maximum over a speed range (or the TBI reduction).

The designs, effects and Lenth's method are in `modal_tbi.stats.doe`; this module builds the
variant systems of a design, runs them through `studies.runner.run_tasks` and collects the
responses.
"""

from __future__ import annotations

import csv
import dataclasses as dc
import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _json
from .._toml import is_number, short_repr
from .._validate import boolean
from ..analysis import sweep
from ..analysis.options import MAX_WORKERS
from ..bridges import load_bridge
from ..errors import (
    ContactLossWarning,
    DataFileError,
    InvalidModelError,
    SpeedRangeEdgeWarning,
    bad_value,
    did_you_mean,
)
from ..stats.doe import (
    LETTERS,
    Lenth,
    effect_columns,
    estimate_effects,
    fractional_factorial,
    full_factorial,
    lenth,
    parse_generators,
)
from ..trains import Train, TrainSet, Vehicle, load_train
from ..units import KMH_PER_MS
from .design_file import DESIGN_KEYS as DESIGN_KEYS  # re-exported: the design file's keys
from .design_file import FACTOR_KEYS as FACTOR_KEYS
from .design_file import RESPONSES, Design, Factor, _model_name, load_design
from .runner import run_tasks

FloatArray = NDArray[np.float64]

# --------------------------------------------------------------------------------------------
# screening train-bridge systems
# --------------------------------------------------------------------------------------------

BRIDGE_PARAMETERS = ("EI", "mass_per_length", "damping_ratio", "k_phi", "k_v")
VEHICLE_PARAMETERS = (
    "primary_stiffness",
    "primary_damping",
    "secondary_stiffness",
    "secondary_damping",
    "car_body_mass",
    "bogie_mass",
    "wheelset_mass",
    "suspension_stiffness",
    "suspension_damping",
    "sprung_mass",
)
TRAIN_PARAMETERS = ("axle_load",) + VEHICLE_PARAMETERS
QUALITATIVE = ("model", "train")


def _apply(task: dict) -> dict:
    """One run of a screening design (in a worker): build the variant, sweep, respond.

    The row holds the response (``value``), the speed of the maximum, whether it sits at the
    edge of the range, and the contact record of the run's vehicle model: ``contact_loss`` (a
    tensile wheel-rail force at some speed; always False for MF) and ``min_contact_ratio``
    (minimum contact force / static axle load over the speeds; None for MF)."""
    # (the bridge and train types vary with the settings: replaced field by field below)
    bridge: Any = load_bridge(task["bridge"])
    train: Any = load_train(task["train"])
    model = task["model"]
    for p, val in task["settings"].items():
        if p in ("EI", "mass_per_length", "damping_ratio"):
            bridge = dc.replace(bridge, **{p: float(val)})
        elif p in ("k_phi", "k_v"):
            if not hasattr(bridge, "left"):
                raise bad_value("parameter", p, "k_phi and k_v need a spring-supported bridge")
            bridge = dc.replace(
                bridge,
                left=dc.replace(bridge.left, **{p: float(val)}),
                right=dc.replace(bridge.right, **{p: float(val)}),
            )
        elif p == "model":
            model = str(val)
        elif p == "train":
            train = load_train(str(val))
    scales = {p: float(v) for p, v in task["settings"].items() if p in TRAIN_PARAMETERS}
    if scales:
        vehicles = []
        for v in train.vehicles:
            d = v.data
            if d is not None:
                upd = {
                    p: getattr(d, p) * s
                    for p, s in scales.items()
                    if p in VEHICLE_PARAMETERS and getattr(d, p) is not None
                }
                d = dc.replace(d, **upd)
            vehicles.append(
                Vehicle(v.name, v.axle_positions, v.axle_loads * scales.get("axle_load", 1.0), d)
            )
        train = dc.replace(train, vehicles=tuple(vehicles))
    speeds = np.asarray(task["speeds"], dtype=float)
    models = ("MF", model) if task["response"] == "reduction" and model != "MF" else (model,)
    # contact loss and a maximum at the band's edge are recorded per run below; `screen` says
    # them once for all runs
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactLossWarning)
        warnings.simplefilter("ignore", SpeedRangeEdgeWarning)
        r = sweep(bridge, train, speeds, models=models, workers=1)
    q = "displacement" if task["response"] == "displacement" else "acceleration"
    env = r.envelope(model, q)
    i = int(np.argmax(env))
    edge = env.size > 2 and i in (0, env.size - 1)  # a single speed is a fixed-speed response
    if task["response"] == "reduction":
        value = 1.0 - r.peak(model) / r.peak("MF") if model != "MF" else 0.0
    else:
        value = float(env.max())
    ms = r.results[model]
    cmin = None if ms.min_contact_ratio is None else float(ms.min_contact_ratio.min())
    return {
        "key": task["key"],
        "value": float(value),
        "edge": bool(edge),
        "speed": float(speeds[i]),
        "contact_loss": bool(ms.contact_loss),
        "min_contact_ratio": cmin,
    }


@dataclass(frozen=True, eq=False)
class ScreeningResult:
    """Design, responses and effects of a screening run.

    Attributes
    ----------
    names : tuple of str
        Factor names (A, B, C, ... in this order).
    design : ndarray, shape (n_runs, k)
        Coded levels (-1 low, +1 high), one row per run.
    response : str
        ``"acceleration"``, ``"displacement"`` or ``"reduction"``.
    y : ndarray, shape (n_runs,)
        Response of each run (maximum over the speed range) [m/s^2, m or -].
    effects : dict of str to float
        ``"mean"`` and the effects of the factors and interactions (difference of means).
    lenth : Lenth
        Lenth's PSE, ME and SME of those effects, and the significant ones.
    aliases : dict
        Two-factor aliases of a fractional design (empty for a full one).
    warnings : tuple of str
        Notes made while reading the design and running it.
    critical_speeds : ndarray, shape (n_runs,)
        Speed of each run's maximum [m/s].
    contact_loss : ndarray of bool, shape (n_runs,), or None
        True where the run's vehicle model lost wheel-rail contact (a tensile contact force) at
        some speed: its response there is invalid.  False for MF runs (no contact model);
        None when not recorded.
    min_contact_ratio : ndarray, shape (n_runs,), or None
        Minimum over the speeds of contact force / static axle load [-]; nan for MF runs.
    log : bool
        True when the effects are those of ln(y).
    """

    names: tuple[str, ...]
    design: FloatArray
    response: str
    y: FloatArray
    effects: dict[str, float]
    lenth: Lenth
    aliases: dict[str, list[str]]
    warnings: tuple[str, ...]
    critical_speeds: FloatArray
    contact_loss: NDArray[np.bool_] | None = None
    min_contact_ratio: FloatArray | None = None
    log: bool = False

    @property
    def runs_ok(self) -> NDArray[np.bool_]:
        """True for the runs that kept wheel-rail contact (all runs when not recorded)."""
        if self.contact_loss is None:
            return np.ones(len(self.y), dtype=bool)
        return ~np.asarray(self.contact_loss, dtype=bool)

    @property
    def n_contact_loss(self) -> int:
        """Number of runs that lost wheel-rail contact."""
        return int((~self.runs_ok).sum())

    def effects_without_contact_loss(self) -> dict[str, float]:
        """The effects estimated without the runs that lost wheel-rail contact.

        The same effects as `effects` (same names and interaction order, on ln(y) when `log`),
        fitted by least squares of the +-1 regression model
        ``y = mean + sum(effect / 2) x_i + sum(interaction / 2) x_i x_j + ...`` on the
        remaining runs: with runs missing the design is no longer balanced, so differences of
        means would mix the effects; on the complete design the two coincide (`effects` is
        returned as it is when no run lost contact).  Aliased effects of a fraction (identical
        contrast columns) are fitted once and share the estimate, as in `effects`.  Lenth's
        method assumes independent effects of equal variance, which an unbalanced fit only
        approximates.

        Raises
        ------
        InvalidModelError
            When the remaining runs cannot separate the effects (too few runs, or a factor
            left at one level): screen with lower interaction order (``max_order=1``), other
            levels or more runs.
        """
        ok = self.runs_ok
        if ok.all():
            return dict(self.effects)
        names = [k for k in self.effects if k != "mean"]
        return _least_squares_effects(self.design, self.y, self.names, names, ok, self.log)

    def to_dict(self) -> dict:
        """The `screen --json` document (standard JSON: a non-finite number is ``null``)."""
        doc = {
            "effects": {k: v for k, v in self.effects.items() if k != "mean"},
            "mean": self.effects["mean"],
            "lenth_pse": self.lenth.pse,
            "margin_of_error": self.lenth.me,
            "simultaneous_margin_of_error": self.lenth.sme,
            "significant": list(self.lenth.significant),
            "factors": list(self.names),
            "response": self.response,
            "design": self.design.astype(int).tolist(),
            "y": self.y.tolist(),
            "critical_speeds_kmh": (self.critical_speeds * KMH_PER_MS).tolist(),
            "aliases": self.aliases,
            "warnings": list(self.warnings),
            "contact_loss": None if self.contact_loss is None else self.contact_loss.tolist(),
            "min_contact_ratio": (
                None if self.min_contact_ratio is None else self.min_contact_ratio.tolist()
            ),
            "n_contact_loss": self.n_contact_loss,
        }
        if self.n_contact_loss:
            try:
                doc["effects_without_contact_loss"] = self.effects_without_contact_loss()
            except InvalidModelError:  # said in the warnings
                doc["effects_without_contact_loss"] = None
        return _json.plain(doc)

    def to_csv(self, path: str | Path) -> Path:
        """One row per run: run, the coded level of each factor, y, the critical speed
        [km/h], contact_loss and min_contact_ratio (empty where not recorded)."""
        p = Path(path)
        cl = [None] * len(self.y) if self.contact_loss is None else self.contact_loss.tolist()
        cr: Any = [None] * len(self.y) if self.min_contact_ratio is None else self.min_contact_ratio
        with p.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(
                ["run", *self.names, "y", "critical_speed_kmh", "contact_loss", "min_contact_ratio"]
            )
            for i, row in enumerate(self.design.astype(int)):
                c = "" if cr[i] is None or not math.isfinite(cr[i]) else f"{cr[i]:.6g}"
                w.writerow(
                    [
                        i,
                        *row.tolist(),
                        f"{self.y[i]:.10g}",
                        f"{self.critical_speeds[i] * KMH_PER_MS:.6g}",
                        "" if cl[i] is None else str(bool(cl[i])).lower(),
                        c,
                    ]
                )
        return p

    def plot(self, **kwargs):
        from ..plotting import plot_half_normal

        return plot_half_normal(self.effects, lenth=self.lenth, **kwargs)


def _alias_groups(C: FloatArray) -> tuple[list[int], list[int], FloatArray]:
    """Columns of `C` equal up to sign share one estimate: (representative columns, the
    representative of each column as an index into them, the sign of each column)."""
    reps: list[int] = []
    which, sign = [], []
    for j in range(C.shape[1]):
        for r, i in enumerate(reps):
            if np.array_equal(C[:, j], C[:, i]) or np.array_equal(C[:, j], -C[:, i]):
                which.append(r)
                sign.append(1.0 if np.array_equal(C[:, j], C[:, i]) else -1.0)
                break
        else:
            reps.append(j)
            which.append(len(reps) - 1)
            sign.append(1.0)
    return reps, which, np.array(sign)


def _least_squares_effects(design, y, factors, effect_names, runs, log) -> dict[str, float]:
    """Least-squares fit of the +-1 regression model on the `runs` (mask) of a design:
    ``{"mean", effect: 2 * coefficient}`` (see `ScreeningResult.effects_without_contact_loss`)."""
    X = np.asarray(design, dtype=float)
    Y = np.log(np.asarray(y, dtype=float)) if log else np.asarray(y, dtype=float)
    order = max(len(n.split("*")) for n in effect_names)
    cols = effect_columns(X, list(factors), order)
    C = np.column_stack([cols[n] for n in effect_names])
    reps, which, sign = _alias_groups(C)
    A = np.column_stack([np.ones(len(X)), C[:, reps]])[runs]
    n_ok, n_par = int(np.sum(runs)), A.shape[1]
    if n_ok < n_par or np.linalg.matrix_rank(A) < n_par:
        raise bad_value(
            "effects_without_contact_loss",
            f"{n_ok} of {len(X)} runs",
            f"the runs that kept contact cannot separate the mean and {n_par - 1} effect(s) "
            f"(up to order {order}): screen with max_order=1, other levels or more runs",
        )
    Yok = Y[runs]
    if not np.all(np.isfinite(Yok)):
        raise bad_value(
            "y", short_repr(Yok.tolist()), "a run that kept contact has no finite response"
        )
    beta = np.linalg.lstsq(A, Yok, rcond=None)[0]
    out = {"mean": float(beta[0])}
    for j, n in enumerate(effect_names):
        out[n] = float(2.0 * sign[j] * beta[1 + which[j]])
    return out


def _design(k: int, generators: Mapping[str, str] | str | None) -> tuple[FloatArray, dict]:
    """Design matrix (runs x k, levels -1/+1) and the two-factor aliases (none if full).

    The factors are the letters A, B, C, ... in the order given; with p generators the first
    k - p are the base factors and the generated letters must be the next p letters."""
    if generators is None or (isinstance(generators, str) and not generators.strip()):
        return full_factorial(k), {}
    gens = parse_generators(generators)
    p = len(gens)
    text = ", ".join(f"{g}={w}" for g, w in gens.items())
    hint = (
        f"e.g. {LETTERS[k - 1]}={LETTERS[: k - 1]} (a half fraction)"
        if k >= 3
        else "a fraction needs at least 3 factors: remove generators"
    )
    if p >= k - 1:
        raise bad_value(
            "generators",
            text,
            f"{p} generator(s) for {k} factors leave {k - p} base factor(s): "
            f"a fraction 2^(k-p) needs p <= k - 2; {hint}",
        )
    base, expected = LETTERS[: k - p], LETTERS[k - p : k]
    if sorted(gens) != sorted(expected):
        raise bad_value(
            "generators",
            text,
            f"the {k} factors are {LETTERS[:k]} in [[factor]] order, so the base factors are "
            f"{base} and the generated ones {', '.join(expected)}: {hint}",
        )
    gens = {g: gens[g] for g in expected}  # column order = factor order
    des = fractional_factorial(k - p, gens)
    return des.matrix, des.aliases(2)


def _check_factor(f: object, i: int) -> Factor:
    """Types and names of one factor (the levels are checked by `_levels`)."""
    if not isinstance(f, Factor):
        raise bad_value(f"factors[{i}]", short_repr(f), "give a Factor(name, parameter, ...)")
    if not isinstance(f.name, str) or not f.name.strip() or "*" in f.name:
        raise bad_value(
            f"factor {i + 1} name", f.name, "give a short name without '*' (it names the effect)"
        )
    allowed = BRIDGE_PARAMETERS + TRAIN_PARAMETERS + QUALITATIVE
    if not isinstance(f.parameter, str) or f.parameter not in allowed:
        did = did_you_mean(str(f.parameter), list(allowed))
        raise bad_value(f"factor {f.name}", f.parameter, f"{did}use one of {', '.join(allowed)}")
    return f


def _check_level_pair(f: Factor, low: object, high: object) -> None:
    if low == high or (isinstance(low, str) and str(low).lower() == str(high).lower()):
        raise bad_value(
            f"factor {f.name} low/high",
            low,
            "low and high are equal: give two different levels (a constant factor has no effect)",
        )


def _levels(f: Factor, br) -> tuple[object, object]:
    """(low, high) of one factor, checked: given, or base (1 -/+ relative) with the bridge's
    value as base (a load factor of 1 for train parameters); the two levels differ and are
    valid values of the parameter."""
    if f.parameter in QUALITATIVE:
        if f.relative is not None:
            raise bad_value(
                f"factor {f.name}",
                f.relative,
                f"a {f.parameter} factor takes low and high, not relative",
            )
        if f.low is None or f.high is None:
            raise bad_value(f"factor {f.name}", f.parameter, "give low and high (e.g. MF, SIM)")
        for lv in (f.low, f.high):
            if not isinstance(lv, str) or not lv.strip():
                raise bad_value(f"factor {f.name}", lv, f"give the {f.parameter} levels as text")
        _check_level_pair(f, f.low, f.high)
        return (f.low, f.high)
    if f.relative is not None:
        if f.low is not None or f.high is not None:
            raise bad_value(
                f"factor {f.name}", "levels", "give either low and high, or relative, not both"
            )
        r = f.relative
        if not is_number(r) or not math.isfinite(r) or not 0 < r < 1:
            raise bad_value(
                f"factor {f.name} relative", r, "give a fraction 0 < relative < 1, e.g. 0.2"
            )
        if f.parameter in TRAIN_PARAMETERS:
            base = 1.0
        elif f.parameter in ("k_phi", "k_v"):
            if not hasattr(br, "left"):
                raise bad_value(
                    f"factor {f.name}", f.parameter, "k_phi and k_v need a spring-supported bridge"
                )
            base = getattr(br.left, f.parameter)
            if not math.isfinite(base):
                raise bad_value(
                    f"factor {f.name}",
                    f.parameter,
                    "the support is rigid (infinite stiffness): give low and high instead",
                )
        else:
            base = _scalar_parameter(br, f)
        low, high = base * (1 - r), base * (1 + r)
    else:
        if f.low is None or f.high is None:
            raise bad_value(f"factor {f.name}", "levels", "give low and high, or relative")
        for lv in (f.low, f.high):
            if not is_number(lv) or not math.isfinite(cast(float, lv)):
                raise bad_value(f"factor {f.name} level", lv, "give the levels as finite numbers")
        low, high = float(cast(float, f.low)), float(cast(float, f.high))
    _check_level_pair(f, low, high)
    for lv in (low, high):
        _check_value(f, lv, br)
    return (low, high)


def _scalar_parameter(br, f: Factor) -> float:
    """The bridge's one value of a factor's parameter (a continuous beam with per-span values
    or a series of decks has none: refused with a fix, not varied wrongly)."""
    value = getattr(br, f.parameter, None)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise bad_value(
            f"factor {f.name}",
            f.parameter,
            f"needs one {f.parameter} for the whole bridge ({type(br).__name__} "
            f"{br.name or ''} has {'per-span values' if value is not None else 'none'}): give "
            "a bridge with one value",
        )
    return float(value)


def _check_value(f: Factor, value: float, br) -> None:
    """A quantitative level is a valid value of its parameter (tried on the bridge)."""
    if f.parameter in TRAIN_PARAMETERS:
        if not value > 0:
            raise bad_value(
                f"factor {f.name} level", value, "give a positive factor on the catalogue value"
            )
        return
    try:
        if f.parameter in ("k_phi", "k_v"):
            if not hasattr(br, "left"):
                raise bad_value(
                    f"factor {f.name}", f.parameter, "k_phi and k_v need a spring-supported bridge"
                )
            dc.replace(
                br,
                left=dc.replace(br.left, **{f.parameter: value}),
                right=dc.replace(br.right, **{f.parameter: value}),
            )
        else:
            _scalar_parameter(br, f)
            dc.replace(br, **{f.parameter: value})
    except InvalidModelError as exc:
        raise InvalidModelError(f"factor {f.name} level {value:g}: {exc}") from None


def _check_system(factors: list[Factor], levels: list, train, model: str, response: str) -> None:
    """Factors that cannot act on this system are errors, not effects of exactly zero."""
    models = {_model_name(model, "model")}
    trains = [train]
    for f, lv in zip(factors, levels, strict=True):
        if f.parameter == "model":
            models = {_model_name(x, f"factor {f.name}") for x in lv}
        elif f.parameter == "train":
            trains = list(lv)
    loaded = [load_train(t) for t in trains]
    if response == "reduction" and models == {"MF"}:
        raise bad_value(
            "response",
            response,
            "the reduction 1 - peak_model / peak_MF is 0 for MF: set an interaction model "
            '(model = "SIM") or a model factor',
        )
    for f in factors:
        if f.parameter not in TRAIN_PARAMETERS:
            continue
        for t in loaded:
            if isinstance(t, TrainSet):
                raise bad_value(
                    f"factor {f.name}",
                    f.parameter,
                    f"a train factor needs a single train, not the set {t.name!r}: "
                    "pick one of its trains",
                )
        if f.parameter not in VEHICLE_PARAMETERS:
            continue
        if models == {"MF"}:
            raise bad_value(
                f"factor {f.name}",
                f.parameter,
                "vehicle data do not enter the MF model: set an interaction model "
                '(model = "SIM") or a model factor',
            )
        for t in loaded:
            if not any(
                v.data is not None and getattr(v.data, f.parameter, None) is not None
                for v in cast(Train, t).vehicles  # (train sets refused above)
            ):
                raise bad_value(
                    f"factor {f.name}",
                    f.parameter,
                    f"train {t.name!r} has no {f.parameter} data: use a train with vehicle data",
                )


def _tasks(X, factors, levels, br, train, model, v, response) -> list[dict]:
    """One task per design row (see `_apply`): the factor settings at that row's levels."""
    tasks = []
    for i, row in enumerate(X):
        settings = {f.parameter: levels[j][0 if row[j] < 0 else 1] for j, f in enumerate(factors)}
        tasks.append(
            {
                "key": f"run{i}",
                "bridge": dc.replace(br),
                "train": train,
                "model": model,
                "settings": settings,
                "speeds": v.tolist(),
                "response": response,
            }
        )
    return tasks


def _edge_warnings(rows: list[dict]) -> tuple[str, ...]:
    """One warning for the runs whose maximum sits at the edge of the speed range (which
    runs, and the speeds of the edge)."""
    edge = [(i, r["speed"] * KMH_PER_MS) for i, r in enumerate(rows) if r["edge"]]
    if not edge:
        return ()
    runs = ", ".join(str(i) for i, _ in edge)
    speeds = ", ".join(f"{v:.0f}" for v in sorted({round(v) for _, v in edge}))
    return (
        f"{len(edge)} of {len(rows)} runs have their maximum at the edge of the speed range "
        f"({speeds} km/h; run(s) {runs}): widen the range so it covers the resonance at every "
        "level",
    )


def _contact_record(rows: list[dict], X, y, names, effects: dict, log: bool) -> tuple:
    """Per run (flags, minimum contact ratios); when runs lost contact, one
    `ContactLossWarning` names how many and says whether the effects can be estimated
    without them (the flags are the record: the note is not added to the result's
    ``warnings``, which hold the design and speed-range notes)."""
    flags = np.array([bool(r.get("contact_loss", False)) for r in rows], dtype=bool)
    ratios = np.array(
        [np.nan if r.get("min_contact_ratio") is None else r["min_contact_ratio"] for r in rows],
        dtype=float,
    )
    n = int(flags.sum())
    if not n:
        return flags, ratios
    runs = ", ".join(str(i) for i in np.nonzero(flags)[0])
    try:
        effect_names = [k for k in effects if k != "mean"]
        _least_squares_effects(X, y, names, effect_names, ~flags, log)
        refit = (
            "ScreeningResult.effects_without_contact_loss() estimates the effects without "
            "them (least squares)"
        )
    except InvalidModelError as exc:
        reason = str(exc).split(" is invalid: ", 1)[-1]
        refit = f"the effects cannot be estimated without them: {reason}"
    note = (
        f"{n} of {len(rows)} runs lost wheel-rail contact (run(s) {runs}; min F/P = "
        f"{np.nanmin(ratios):.3f}): their responses are invalid; {refit}"
    )
    warnings.warn(note, ContactLossWarning, stacklevel=3)
    return flags, ratios


def screen(
    bridge,
    train,
    factors: Sequence[Factor],
    speeds: ArrayLike,
    *,
    model: str = "MF",
    response: str = "acceleration",
    generators: Mapping[str, str] | str | None = None,
    log: bool = False,
    max_order: int | None = 2,
    **run_kwargs,
) -> ScreeningResult:
    """Run a two-level (fractional) factorial design on a train-bridge system.

    The response of a run is its maximum over `speeds` (a global effect); a warning is
    recorded when a maximum sits at the edge of the speed range.  Interaction models may lose
    wheel-rail contact: every run records it (`ScreeningResult.contact_loss`,
    ``min_contact_ratio``), one `ContactLossWarning` names how many runs did, and
    `ScreeningResult.effects_without_contact_loss` refits the effects without them.
    """
    if response not in RESPONSES:
        raise bad_value("response", response, f"use one of {', '.join(RESPONSES)}")
    boolean("log", log)
    br = load_bridge(bridge)
    factors = [_check_factor(f, i) for i, f in enumerate(factors)]
    if not 1 <= len(factors) <= 12:
        raise bad_value("factors", len(factors), "give between 1 and 12 factors")
    for kind in ("name", "parameter"):
        seen: dict[str, Factor] = {}
        for f in factors:
            key = getattr(f, kind)
            if key in seen:
                raise bad_value(
                    f"factor {f.name}",
                    key,
                    f"the {kind} {key!r} is already used by factor {seen[key].name!r}: "
                    f"give each factor its own {kind}",
                )
            seen[key] = f
    if len(factors) < 2:
        raise bad_value("factors", len(factors), "give at least 2 factors (Lenth needs 2 effects)")
    X, aliases = _design(len(factors), generators)
    levels = [_levels(f, br) for f in factors]
    _check_system(factors, levels, train, model, response)
    v = np.asarray(speeds, dtype=float)
    if v.ndim != 1 or v.size == 0 or not np.all(np.isfinite(v)) or np.any(v <= 0):
        raise bad_value("speeds", short_repr(v.tolist()), "give positive finite speeds [m/s]")
    workers = run_kwargs.get("workers")
    if workers is not None and (
        not isinstance(workers, int | np.integer)
        or isinstance(workers, bool)
        or not 1 <= workers <= MAX_WORKERS
    ):
        raise bad_value("workers", workers, f"give a whole number of processes, 1 to {MAX_WORKERS}")
    tasks = _tasks(X, factors, levels, br, train, model, v, response)
    run_kwargs.setdefault("progress", False)
    rows = run_tasks(tasks, _apply, **run_kwargs)
    y = np.array([r["value"] for r in rows])
    names = tuple(f.name for f in factors)
    eff = estimate_effects(X, y, names, log=log, max_order=max_order)
    le = lenth(eff)
    notes = _edge_warnings(rows)
    if not le.pse > 0:
        notes += (
            "Lenth's PSE is 0 (more than half the effects are exactly zero): significance "
            "cannot be judged, none is reported significant",
        )
    flags, ratios = _contact_record(rows, X, y, names, eff, log)
    return ScreeningResult(
        names=names,
        design=X,
        response=response,
        y=y,
        effects=eff,
        lenth=le,
        aliases=aliases,
        warnings=notes,
        critical_speeds=np.array([r["speed"] for r in rows]),
        contact_loss=flags,
        min_contact_ratio=ratios,
        log=bool(log),
    )


def run_design(design: Design, **run_kwargs) -> ScreeningResult:
    """Run a checked design (`load_design`); its notes come first in the result's warnings."""
    run_kwargs.setdefault("workers", design.workers)
    run_kwargs.setdefault("executor", design.scheduler)
    try:
        r = screen(
            design.bridge,
            design.train,
            design.factors,
            design.speeds,
            model=design.model,
            response=design.response,
            generators=design.generators,
            log=design.log,
            **run_kwargs,
        )
    except DataFileError:
        raise
    except InvalidModelError as exc:
        raise DataFileError(f"{design.path}: {exc}") from None
    return dc.replace(r, warnings=design.warnings + r.warnings)


def screen_from_toml(path, *, scheduler: str | None = None) -> ScreeningResult:
    """Run the design described by a TOML file (keys in the README; see `load_design`).

    `scheduler`: a dask.distributed address to run on (a ``scheduler`` key in the file is
    used only when the same decision is made here, by the caller)."""
    return run_design(load_design(path, scheduler=scheduler))
