"""ERRI-style span sweeps: one bridge per span (simply supported, or a continuous beam or a
series of `n_spans` such spans), peaks per vehicle model.

f1 of each span is the geometric mean of the EN 1991-2 first-frequency limits and the damping
the EN lower bound of the bridge type; the rows hold the peaks over the speed band and the
reduction of every interaction model against MF.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .. import _json
from .._validate import check_int, positive
from ..analysis import sweep
from ..analysis.speeds import default_speeds
from ..codes import en1991_2 as ec
from ..errors import bad_value
from ..solvers.vehicle_models import get_vehicle_model
from ..trains import load_train
from ..units import KMH_PER_MS
from .damping_curve import KINDS, _beam
from .runner import data_digest, run_tasks, task_key

__all__ = ["span_sweep", "write_span_rows"]

#: bumped whenever `_span_task` changes what a row holds (part of every checkpoint key)
ROW_SCHEMA = "span-sweep/3"


def span_sweep(
    spans: Sequence[float] | np.ndarray,
    train: str = "ICE2",
    models: Sequence[str] = ("MF", "SIM"),
    speeds: ArrayLike | None = None,
    bridge_type: str = "prestressed-concrete",
    mass_per_length: float = 15_000.0,
    *,
    kind: str = "simply-supported",
    n_spans: int = 3,
    **run_kwargs,
) -> list[dict[str, Any]]:
    """ERRI-style span sweep: one bridge per span (f1 at the geometric mean of the EN limits).

    Returns one row per span: span, f1, peak acceleration and displacement per model over the
    band, and the reduction of each TBI model against MF.  `run_kwargs` go to `run_tasks`
    (executor, workers, checkpoint, progress); a checkpoint key is the digest of every input
    of the row (`runner.task_key`), so a resumed run with other options recomputes.
    `kind` and `n_spans` as in `damping_curve.bridge_family` (equal spans: the same f1).
    """
    if kind not in KINDS:
        raise bad_value("kind", kind, f"use one of {', '.join(KINDS)}")
    n = (
        1
        if kind == "simply-supported"
        else check_int(n_spans, "n_spans", 1, 100, "give a whole number of spans, 1 ... 100")
    )
    mass_per_length = positive("mass", mass_per_length, "kg/m")
    bridges = []
    for L in spans:
        lo, up = ec.first_frequency_limits_hz(positive("spans", L, "m"))
        f1 = math.sqrt(lo * up)
        EI = mass_per_length * (2 * math.pi * f1 * L**2 / math.pi**2) ** 2
        bridges.append(
            {
                "name": f"{KINDS[kind]}{n if n > 1 else ''} L={L:g}",
                "kind": kind,
                "n_spans": n,
                "span_m": float(L),
                "EI_Nm2": EI,
                "mass_kg_per_m": mass_per_length,
                "damping_percent": ec.lower_bound_damping_percent(L, bridge_type),
                "f1_hz": f1,
            }
        )
    v = default_speeds([train]) if speeds is None else np.asarray(speeds, dtype=float)
    models = [get_vehicle_model(m).name for m in models]  # unknown names: before any work
    if not models:
        raise bad_value("models", [], "give at least one model, e.g. MF,SIM")
    train_data = data_digest(load_train(train))  # the train's data, not only its name
    tasks = []
    for b in bridges:
        task = {
            "study": ROW_SCHEMA,
            "bridge": b,
            "train": train,
            "train_data": train_data,
            "models": list(models),
            "speeds": v.tolist(),
        }
        task["key"] = task_key(task)  # every input and the package version (resume-safe)
        tasks.append(task)
    return run_tasks(tasks, _span_task, **run_kwargs)


def _span_task(task: dict[str, Any]) -> dict[str, Any]:
    b = task["bridge"]
    r = sweep(
        _beam(b), task["train"], np.asarray(task["speeds"]), models=tuple(task["models"]), workers=1
    )
    row = {
        "key": task["key"],
        "kind": b.get("kind", "simply-supported"),
        "n_spans": int(b.get("n_spans", 1)),
        "span_m": b["span_m"],
        "f1_hz": b["f1_hz"],
        "train": task["train"],
    }
    for m in r.models:
        row[f"{m}_peak_acc_ms2"] = r.peak(m)
        row[f"{m}_peak_disp_m"] = r.peak(m, "displacement")
        row[f"{m}_critical_speed_kmh"] = r.critical_speed(m) * KMH_PER_MS
        if m != "MF" and "MF" in r.models:
            row[f"{m}_reduction_vs_mf"] = 1 - r.peak(m) / r.peak("MF")
    return row


def write_span_rows(rows: list[dict[str, Any]], path: str | Path) -> Path:
    """Write span-sweep rows by extension: ``.csv`` (one row per span) or ``.json``."""
    out = Path(path)
    if out.suffix.lower() == ".csv":
        with out.open("w", newline="") as fh:
            w = csv.DictWriter(
                fh, fieldnames=[k for k in rows[0] if k != "key"], extrasaction="ignore"
            )
            w.writeheader()
            w.writerows(rows)
    elif out.suffix.lower() == ".json":
        out.write_text(_json.dumps(rows, indent=1))
    else:
        raise bad_value("--out", str(out), "use a .csv or .json file")
    return out
