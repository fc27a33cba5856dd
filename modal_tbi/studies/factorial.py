"""Factorial screening of train–bridge systems: factors on the bridge, the train, its vehicle
data and the load model; the response is the maximum over a speed range (or the TBI reduction).

The designs, effects and Lenth's method are in `modal_tbi.stats.doe`; this module builds the
variant systems of a design, runs them through `studies.runner.run_tasks` and collects the
responses.
"""

from __future__ import annotations

import dataclasses as dc
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._toml import read_toml
from ..analysis import sweep
from ..analysis.speeds import parse_speeds
from ..bridges import load_bridge
from ..codes.erri_d214 import SPEED_BAND_KMH
from ..errors import DataFileError, bad_value
from ..stats.doe import (
    Lenth,
    estimate_effects,
    fractional_factorial,
    full_factorial,
    lenth,
)
from ..trains import Train, Vehicle, load_train
from ..units import KMH_PER_MS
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
)
TRAIN_PARAMETERS = ("axle_load",) + VEHICLE_PARAMETERS
QUALITATIVE = ("model", "train")
RESPONSES = ("acceleration", "displacement", "reduction")


@dataclass(frozen=True)
class Factor:
    """A two-level factor: a parameter with its low and high values.

    Quantitative parameters: bridge ``EI``, ``mass_per_length``, ``damping_ratio``, ``k_phi``,
    ``k_v`` (both supports of a spring-supported beam), train ``axle_load`` (load factor) and
    vehicle data fields (``primary_stiffness`` ...; factors on the catalogue values).  Give
    ``low``/``high`` or ``relative`` (low = base (1 - r), high = base (1 + r)).  Qualitative:
    ``model`` (e.g. "MF"/"SIM") and ``train`` (two catalogue names).
    """

    name: str
    parameter: str
    low: object = None
    high: object = None
    relative: float | None = None


def _apply(task: dict) -> float:
    """One run of a screening design (in a worker): build the variant, sweep, respond."""
    bridge = load_bridge(task["bridge"])
    train = load_train(task["train"])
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
        train = Train(train.name, tuple(vehicles), train.source)
    speeds = np.asarray(task["speeds"], dtype=float)
    models = ("MF", model) if task["response"] == "reduction" and model != "MF" else (model,)
    r = sweep(bridge, train, speeds, models=models, workers=1)
    q = "displacement" if task["response"] == "displacement" else "acceleration"
    env = r.envelope(model, q)
    i = int(np.argmax(env))
    edge = env.size > 2 and i in (0, env.size - 1)  # a single speed is a fixed-speed response
    if task["response"] == "reduction":
        value = 1.0 - r.peak(model) / r.peak("MF") if model != "MF" else 0.0
    else:
        value = float(env.max())
    return {
        "key": task["key"],
        "value": float(value),
        "edge": bool(edge),
        "speed": float(speeds[i]),
    }


@dataclass(frozen=True, eq=False)
class ScreeningResult:
    """Design, responses and effects of a screening run."""

    names: tuple[str, ...]
    design: FloatArray
    response: str
    y: FloatArray
    effects: dict[str, float]
    lenth: Lenth
    aliases: dict[str, list[str]]
    warnings: tuple[str, ...]
    critical_speeds: FloatArray

    def to_dict(self) -> dict:
        """The `screen --json` document."""
        return {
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
        }

    def plot(self, **kwargs):
        from ..plotting import plot_half_normal

        return plot_half_normal(self.effects, lenth=self.lenth, **kwargs)


def _design(k: int, generators: Mapping[str, str] | str | None) -> tuple[FloatArray, dict]:
    """Design matrix (runs x k, levels -1/+1) and the two-factor aliases (none if full)."""
    if not generators:
        return full_factorial(k), {}
    if isinstance(generators, str):
        n_gen = len([g for g in generators.split(",") if g.strip()])
    else:
        n_gen = len(generators)
    des = fractional_factorial(k - n_gen, generators)
    return des.matrix, des.aliases(2)


def _levels(f: Factor, br) -> tuple[object, object]:
    """(low, high) of one factor: given, or base (1 -/+ relative) with the bridge's value as
    base (a load factor of 1 for train parameters)."""
    if f.parameter in QUALITATIVE:
        if f.low is None or f.high is None:
            raise bad_value(f"factor {f.name}", f.parameter, "give low and high (e.g. MF, SIM)")
        return (f.low, f.high)
    if f.parameter not in BRIDGE_PARAMETERS + TRAIN_PARAMETERS:
        allowed = ", ".join(BRIDGE_PARAMETERS + TRAIN_PARAMETERS + QUALITATIVE)
        raise bad_value(f"factor {f.name}", f.parameter, f"use one of {allowed}")
    if f.relative is None:
        if f.low is None or f.high is None:
            raise bad_value(f"factor {f.name}", "levels", "give low and high, or relative")
        return (float(f.low), float(f.high))
    if f.parameter in TRAIN_PARAMETERS:
        base = 1.0
    elif f.parameter in ("k_phi", "k_v"):
        if not hasattr(br, "left"):
            raise bad_value(
                f"factor {f.name}", f.parameter, "k_phi and k_v need a spring-supported bridge"
            )
        base = getattr(br.left, f.parameter)
    else:
        base = getattr(br, f.parameter)
    return (base * (1 - f.relative), base * (1 + f.relative))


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
    """A warning for every run whose maximum sits at the edge of the speed range."""
    return tuple(
        f"run {i}: the maximum is at the edge of the speed range ({r['speed'] * KMH_PER_MS:.0f} km/h): "
        "widen the range so it covers the resonance at every level"
        for i, r in enumerate(rows)
        if r["edge"]
    )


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
    recorded when a maximum sits at the edge of the speed range.
    """
    if response not in RESPONSES:
        raise bad_value("response", response, f"use one of {', '.join(RESPONSES)}")
    br = load_bridge(bridge)
    factors = list(factors)
    if not 1 <= len(factors) <= 12:
        raise bad_value("factors", len(factors), "give between 1 and 12 factors")
    X, aliases = _design(len(factors), generators)
    levels = [_levels(f, br) for f in factors]
    v = np.asarray(speeds, dtype=float)
    tasks = _tasks(X, factors, levels, br, train, model, v, response)
    run_kwargs.setdefault("progress", False)
    rows = run_tasks(tasks, _apply, **run_kwargs)
    y = np.array([r["value"] for r in rows])
    names = tuple(f.name for f in factors)
    eff = estimate_effects(X, y, names, log=log, max_order=max_order)
    return ScreeningResult(
        names=names,
        design=X,
        response=response,
        y=y,
        effects=eff,
        lenth=lenth(eff),
        aliases=aliases,
        warnings=_edge_warnings(rows),
        critical_speeds=np.array([r["speed"] for r in rows]),
    )


def screen_from_toml(path) -> ScreeningResult:
    """Run the design described by a TOML file (keys in the README)."""
    p = Path(path)
    data = read_toml(p)
    for key in ("bridge", "train", "factor"):
        if key not in data:
            raise DataFileError(f"{p}: field {key!r} is missing: add it (see README)")
    speeds = data.get("speeds_kmh", "{:g}:{:g}:1".format(*SPEED_BAND_KMH))
    v = parse_speeds(speeds if isinstance(speeds, str) else ",".join(str(x) for x in speeds))
    facs = []
    for i, t in enumerate(data["factor"]):
        if "name" not in t or "parameter" not in t:
            raise DataFileError(f"{p}: [[factor]] {i + 1} needs 'name' and 'parameter'")
        facs.append(
            Factor(t["name"], t["parameter"], t.get("low"), t.get("high"), t.get("relative"))
        )
    return screen(
        data["bridge"],
        data["train"],
        facs,
        v,
        model=data.get("model", "MF"),
        response=data.get("response", "acceleration"),
        generators=data.get("generators"),
        log=bool(data.get("log", False)),
        workers=data.get("workers"),
        executor=data.get("scheduler"),
    )
