"""Batches over bridge families: regenerate the additional-damping curve.

A *bridge family* is a set of bridges of one kind: simply supported beams (the EN curve's
own family), continuous beams of ``n_spans`` equal spans on rigid pinned supports, or series of
``n_spans`` identical simply supported decks; spans, first frequencies spread between the EN
1991-2 lower and upper limits for the span, masses per length over a range, damping from the
EN lower-bound table for a bridge type.  n equal pinned spans have the single span's first
frequency (the first mode is every span's sine, alternating), so one EI formula gives f1 for
every kind.  Each (bridge, train) pair is one task; tasks run on a
`concurrent.futures` executor through `studies.runner.run_tasks` (local processes by default;
any executor, e.g. the one of a dask.distributed client, works unchanged), finished rows are
appended to a JSON-lines checkpoint so an interrupted run resumes without redoing them.

The refined definitions of dzeta use the dimensionless parameters of the problem:
bogie-bridge frequency ratio f_b / f1 (bogie bounce sqrt((2 k_p + k_s)/m_b)/2pi of the train's
most common vehicle), vehicle-bridge mass ratio (vehicle mass per length / bridge mass per
length) and span / characteristic length L / d.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike

from .. import _json
from .._validate import check_int, positive
from ..analysis.speeds import default_speeds
from ..bridges import ContinuousBeam, SimplySupportedBeam, SpanSeries
from ..codes import en1991_2 as ec
from ..errors import InvalidModelError, MissingDependencyError, bad_value
from ..solvers.vehicle_models import get_vehicle_model
from ..trains import Train, characteristic_length, load_train
from .damping_fit import CRITERIA, _interaction_model, fit_additional_damping
from .runner import data_digest, run_tasks, task_key

FIELDS = (
    "bridge",
    "train",
    "model",
    "span_m",
    "f1_hz",
    "mass_kg_per_m",
    "zeta_percent",
    "delta_zeta_percent",
    "peak_mf_ms2",
    "peak_tbi_ms2",
    "peak_mf_fitted_ms2",
    "critical_speed_kmh",
    "critical_speed_tbi_kmh",
    "resonance_in_band",
    "resonance_order",
    "freq_ratio",
    "mass_ratio",
    "length_ratio",
    "en_delta_zeta_percent",
    "message",
    "contact_loss",
    "min_contact_ratio",
    "kind",
    "n_spans",
)
#: bumped whenever `_curve_task` changes what a row holds (part of every checkpoint key)
ROW_SCHEMA = "damping-curve/4"


#: the largest bridge family `bridge_family` builds (a study of that many bridges x trains
#: takes hours on a workstation: split it)
MAX_FAMILY = 100_000
#: the bridge kinds of a family and the prefix of their names
KINDS = {"simply-supported": "SS", "continuous": "CB", "series": "SER"}


def bridge_family(
    spans: Sequence[float] | np.ndarray,
    n_frequencies: int = 3,
    masses: Sequence[float] = (10_000.0, 20_000.0),
    bridge_type: str = "prestressed-concrete",
    *,
    kind: str = "simply-supported",
    n_spans: int = 3,
) -> list[dict[str, Any]]:
    """Bridges of one kind: every span x frequencies between the EN limits x masses.

    Parameters
    ----------
    spans : sequence of float
        Spans [m] (4 to 100 m, the range of the EN frequency limits).
    n_frequencies : int
        First frequencies per span, log-spaced between the EN lower and upper limits
        (limits excluded: at 1/(2n) ... of the log interval).
    masses : sequence of float
        Masses per length [kg/m].
    bridge_type : str
        For the lower-bound damping of EN 1991-2 Table 6.6.
    kind : str
        ``"simply-supported"`` (default), ``"continuous"`` (`n_spans` equal spans, rigid
        pinned supports) or ``"series"`` (`n_spans` identical simply supported decks).
    n_spans : int
        Spans of a continuous beam or decks of a series (ignored for simply supported).

    Returns
    -------
    list of dict
        Bridge specifications (``name``, ``kind``, ``n_spans``, ``span_m`` (each span),
        ``EI_Nm2``, ``mass_kg_per_m``, ``damping_percent``, ``f1_hz``), picklable and JSON-able.
    """
    if kind not in KINDS:
        raise bad_value("kind", kind, f"use one of {', '.join(KINDS)}")
    n_spans = (
        1
        if kind == "simply-supported"
        else check_int(n_spans, "n_spans", 1, 100, "give a whole number of spans, 1 ... 100")
    )
    prefix = KINDS[kind] + (str(n_spans) if n_spans > 1 else "")
    spans = [positive("spans", L, "m") for L in spans]
    masses = [positive("masses", m, "kg/m") for m in masses]
    n_frequencies = check_int(
        n_frequencies, "frequencies", 1, None, "give a whole number of frequencies >= 1"
    )
    size = len(spans) * n_frequencies * len(masses)
    if size > MAX_FAMILY:
        raise bad_value(
            "frequencies",
            n_frequencies,
            f"{len(spans)} spans x {n_frequencies} frequencies x {len(masses)} masses = {size:g} "
            f"bridges is more than the {MAX_FAMILY:g} a family may hold: split the study",
        )
    out = []
    for L in spans:
        lo, up = ec.first_frequency_limits_hz(L)
        zeta = ec.lower_bound_damping_percent(L, bridge_type)
        x = (np.arange(n_frequencies) + 0.5) / n_frequencies
        for f1 in np.exp(np.log(lo) + x * (np.log(up) - np.log(lo))):
            for m in masses:
                # f1 = (pi / L)^2 sqrt(EI / m) / (2 pi)  ->  EI
                EI = m * (2 * math.pi * f1 * L**2 / math.pi**2) ** 2
                out.append(
                    {
                        "name": f"{prefix} L={L:g} f1={f1:.3g} m={m:g}",
                        "kind": kind,
                        "n_spans": n_spans,
                        "span_m": float(L),
                        "EI_Nm2": float(EI),
                        "mass_kg_per_m": float(m),
                        "damping_percent": float(zeta),
                        "f1_hz": float(f1),
                    }
                )
    return out


def _beam(spec: dict[str, Any]) -> SimplySupportedBeam | ContinuousBeam | SpanSeries:
    """The bridge of a family specification (no ``kind``: simply supported)."""
    kind, n = spec.get("kind", "simply-supported"), int(spec.get("n_spans", 1))
    args = (spec["EI_Nm2"], spec["mass_kg_per_m"], spec["damping_percent"] / 100.0)
    if kind == "continuous":
        return ContinuousBeam(cast(Any, [spec["span_m"]] * n), *args, name=spec["name"])
    deck = SimplySupportedBeam(spec["span_m"], *args, name=spec["name"])
    if kind == "series":
        return SpanSeries(cast(Any, [deck] * n), name=spec["name"])
    return deck


def dimensionless(spec: dict[str, Any], train: Train) -> dict[str, float]:
    """f_b / f1, vehicle/bridge mass per length, L / d for a bridge spec and a train."""
    d = characteristic_length(train)
    kinds: dict[str, list] = {}
    for v in train.vehicles:
        kinds.setdefault(v.name, []).append(v)
    veh = max(kinds.values(), key=len)[0]
    dd = veh.data
    fr = mr = float("nan")
    if dd is not None and None not in (dd.primary_stiffness, dd.bogie_mass):
        ks = dd.secondary_stiffness or 0.0
        fb = math.sqrt((2 * dd.primary_stiffness + ks) / dd.bogie_mass) / (2 * math.pi)
        fr = fb / spec["f1_hz"]
    if dd is not None and None not in (dd.car_body_mass, dd.bogie_mass, dd.wheelset_mass):
        n_b = 2 if veh.n_axles >= 4 else 1
        mass = dd.car_body_mass + n_b * dd.bogie_mass + veh.n_axles * dd.wheelset_mass
        mr = mass / d / spec["mass_kg_per_m"]
    return {"freq_ratio": fr, "mass_ratio": mr, "length_ratio": spec["span_m"] / d}


def erri_mode_count(bridge, n_spans: int = 1) -> int:
    """ERRI D214's mode set: every mode up to 30 Hz (at least the first), at most 3 per span."""
    return min(3 * n_spans, max(1, bridge.frequencies_below(30.0)))


def _curve_task(task: dict[str, Any]) -> dict[str, Any]:
    """One (bridge, train) calibration; runs in a worker."""
    spec, train_name = task["bridge"], task["train"]
    train = cast(Train, load_train(train_name))  # single trains (the calibration's)
    speeds = np.asarray(task["speeds"], dtype=float)
    beam = _beam(spec)
    n_modes = task.get("n_modes")
    if n_modes is None:
        n_modes = erri_mode_count(beam, int(spec.get("n_spans", 1)))
    try:
        fit = fit_additional_damping(
            beam,
            train,
            model=task["model"],
            speeds=speeds,
            criterion=task["criterion"],
            refine=task.get("refine", False),
            workers=1,
            n_modes=n_modes,
        )
    except InvalidModelError as exc:  # e.g. RB2 on an articulated train: record, go on
        row: dict[str, Any] = {k: None for k in FIELDS}
        row.update(
            key=task["key"],
            bridge=spec["name"],
            train=train.name,
            model=task["model"].upper(),
            kind=spec.get("kind", "simply-supported"),
            n_spans=int(spec.get("n_spans", 1)),
            span_m=spec["span_m"],
            f1_hz=spec["f1_hz"],
            mass_kg_per_m=spec["mass_kg_per_m"],
            zeta_percent=spec["damping_percent"],
            resonance_in_band=False,
            en_delta_zeta_percent=ec.additional_damping_percent(spec["span_m"]),
            message=f"error: {exc}",
            n_modes=int(n_modes),
            contact_loss=None,
            min_contact_ratio=None,
            contact_loss_events=[],
        )
        row.update(dimensionless(spec, train))
        return row
    d = fit.to_dict()
    row = {
        "key": task["key"],
        "bridge": spec["name"],
        "train": train.name,
        "model": fit.model,
        "kind": spec.get("kind", "simply-supported"),
        "n_spans": int(spec.get("n_spans", 1)),
        "span_m": spec["span_m"],
        "f1_hz": spec["f1_hz"],
        "mass_kg_per_m": spec["mass_kg_per_m"],
        "zeta_percent": spec["damping_percent"],
        "delta_zeta_percent": d["delta_zeta_percent"],
        "peak_mf_ms2": d["peak_mf_ms2"],
        "peak_tbi_ms2": d["peak_tbi_ms2"],
        "peak_mf_fitted_ms2": d["peak_mf_fitted_ms2"],
        "critical_speed_kmh": d["critical_speed_kmh"],
        "critical_speed_tbi_kmh": d["critical_speed_tbi_kmh"],
        "resonance_in_band": d["resonance_in_band"],
        "resonance_order": d["resonance_order"],
        "en_delta_zeta_percent": ec.additional_damping_percent(spec["span_m"]),
        "message": d["message"],
        "n_modes": int(n_modes),
        "contact_loss": d["contact_loss"],
        "min_contact_ratio": d["min_contact_ratio"],
        "contact_loss_events": d["contact_loss_events"],
    }
    row.update(dimensionless(spec, train))
    return row


@dataclass(frozen=True, eq=False)
class CurveResult:
    """Tidy table of a damping-curve run (one row per bridge and train) and its fits."""

    rows: tuple[dict[str, Any], ...]
    model: str
    criterion: str
    fits: dict[str, Any] = field(default_factory=dict)

    def column(self, name: str) -> np.ndarray:
        return np.array(
            [np.nan if r.get(name) is None else r[name] for r in self.rows], dtype=float
        )

    def to_csv(self, path: str | Path) -> Path:
        import csv

        p = Path(path)
        with p.open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(FIELDS), extrasaction="ignore")
            w.writeheader()
            for r in self.rows:
                w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in FIELDS})
        return p

    def to_xarray(self):
        try:
            import xarray as xr
        except ImportError:  # pragma: no cover
            raise MissingDependencyError(
                "to_xarray needs xarray: pip install 'modal-tbi[xarray]'"
            ) from None
        data = {}
        for k in FIELDS:
            vals = [r.get(k) for r in self.rows]
            if all(isinstance(v, str) for v in vals):
                data[k] = ("row", np.array(vals, dtype=str))
            else:
                data[k] = ("row", np.array([np.nan if v is None else float(v) for v in vals]))
        return xr.Dataset(data, attrs={"model": self.model, "criterion": self.criterion})

    def write(self, path: str | Path) -> Path:
        p = Path(path)
        suf = p.suffix.lower()
        if suf == ".csv":
            return self.to_csv(p)
        if suf == ".nc":
            self.to_xarray().to_netcdf(p)
            return p
        if suf == ".json":
            p.write_text(_json.dumps({"rows": list(self.rows), "fits": self.fits}, indent=1))
            return p
        raise bad_value("out", str(path), "use a .csv, .json or .nc file")

    def plot(self, **kwargs):
        from ..plotting import plot_damping_curve

        return plot_damping_curve(self, **kwargs)


def damping_curve(
    bridges: Sequence[dict[str, Any]],
    trains: Sequence[str] = ("ICE2",),
    model: str = "SIM",
    speeds: ArrayLike | None = None,
    criterion: str = "highest-peak",
    n_modes: int | None = None,
    refine: bool = True,
    **run_kwargs,
) -> CurveResult:
    """Calibrate dzeta for every bridge of a family and every train; fit refined definitions.

    Parameters
    ----------
    bridges : list of dict
        Bridge specifications (see `bridge_family`).
    trains : sequence of str
        Catalogue trains with vehicle data (ICE2, Eurostar, ...).
    model : str
        Interaction model (SIM by default, RB2 on request; not MF).
    speeds : sequence of float, optional
        Band [m/s]; default 150:350:1 km/h (ERRI D214), 40:160:1 km/h when every train is a
        freight train.
    criterion : str
        As in `fit_additional_damping`.
    n_modes : int, optional
        Modes per analysis; default as ERRI D214: every mode up to 30 Hz (at least one), at
        most 3.
    refine : bool
        Refine the peaks in speed (default; `fit_additional_damping`).
    **run_kwargs
        `run_tasks` options (executor, workers, checkpoint, progress).  The checkpoint key of
        a row is the digest of all its inputs (`runner.task_key`): a run resumed with other
        options recomputes.  Rows carry ``contact_loss`` (True when the interaction model lost
        wheel-rail contact at some speed: that dzeta is invalid; the events are in
        ``contact_loss_events``) and ``min_contact_ratio``.
    """
    v = default_speeds(trains) if speeds is None else np.asarray(speeds, dtype=float)
    if not bridges:
        raise bad_value("bridges", [], "give at least one bridge (see bridge_family)")
    # what every row needs, checked once (not recorded as an error in every row)
    model = _interaction_model(model)
    if criterion not in CRITERIA:
        raise bad_value("criterion", criterion, f"use one of {', '.join(CRITERIA)}")
    trains = list(trains)
    if not trains:
        raise bad_value("trains", [], "give at least one train, e.g. ICE2")
    # unknown names: one error with a suggestion, before any work; the data (not only the
    # name or path) of every train goes into the checkpoint key
    loaded = [load_train(t) for t in trains]
    for name, tr in zip(trains, loaded, strict=True):
        if not isinstance(tr, Train):
            raise bad_value("trains", name, "give single trains (list the trains of a set)")
        get_vehicle_model(model).build(tr)  # a train the model cannot represent: one error now
    train_data = {i: data_digest(tr) for i, tr in enumerate(loaded)}
    tasks = []
    for b in bridges:
        for i, t in enumerate(trains):
            task = {
                "study": ROW_SCHEMA,
                "bridge": dict(b),
                "train": t,
                "train_data": train_data[i],
                "model": model,
                "criterion": criterion,
                "speeds": v.tolist(),
                "n_modes": n_modes,
                "refine": bool(refine),
            }
            # every input of the row, and the package version: other options, other key
            task["key"] = task_key(task)
            tasks.append(task)
    rows = run_tasks(tasks, _curve_task, **run_kwargs)
    res = CurveResult(rows=tuple(rows), model=model.upper(), criterion=criterion)
    return CurveResult(
        rows=res.rows, model=res.model, criterion=criterion, fits=fit_definitions(res)
    )


def fit_definitions(res: CurveResult) -> dict[str, Any]:
    """Refined definitions fitted to a curve: by span, lower bound by f1, on the ratios.

    - ``by_span``: least-squares ``dz = a L + b L^2`` (the numerator form of EN eq. 6.13) and
      the RMS scatter about it, plus the RMS difference to the EN curve [%].
    - ``lower_bound_by_frequency``: power law ``dz = c f1^p`` through the lower envelope (the
      minimum per frequency bin), and the fraction of cases below it.
    - ``ratios``: ``ln dz = c0 + c1 ln(f_b/f1) + c2 ln(mass ratio) + c3 ln(L/d)`` on positive
      dzeta, with R^2 and the residual standard deviation.
    """
    dz = res.column("delta_zeta_percent")
    L = res.column("span_m")
    f1 = res.column("f1_hz")
    ok = np.isfinite(dz)
    out: dict[str, Any] = {"n_cases": int(len(res.rows)), "n_fitted": int(ok.sum())}
    if ok.sum() >= 2:
        A = np.column_stack([L[ok], L[ok] ** 2])
        coef, *_ = np.linalg.lstsq(A, dz[ok], rcond=None)
        fitted = A @ coef
        en = np.array([ec.additional_damping_percent(x) for x in L[ok]])
        out["by_span"] = {
            "a": float(coef[0]),
            "b": float(coef[1]),
            "rms_scatter_percent": float(np.sqrt(np.mean((dz[ok] - fitted) ** 2))),
            "rms_vs_en_percent": float(np.sqrt(np.mean((dz[ok] - en) ** 2))),
            "fraction_below_en": float(np.mean(dz[ok] < en)),
        }
    pos = ok & (dz > 0)
    if pos.sum() >= 3:
        edges = np.unique(np.quantile(f1[pos], np.linspace(0, 1, min(8, pos.sum()) + 1)))
        xs, ys = [], []
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            sel = pos & (f1 >= a) & (f1 <= b)
            if sel.any():
                i = np.argmin(np.where(sel, dz, np.inf))
                xs.append(f1[i])
                ys.append(dz[i])
        if len(xs) >= 2:
            # slope from the bin minima, level lowered until no positive case lies below
            p, _ = np.polyfit(np.log(xs), np.log(ys), 1)
            c_lb = float(np.min(dz[pos] / f1[pos] ** p))
            bound = c_lb * f1[ok] ** p
            out["lower_bound_by_frequency"] = {
                "c": c_lb,
                "p": float(p),
                "fraction_below": float(np.mean(dz[ok] < bound * (1 - 1e-9))),
            }
        X = np.column_stack(
            [
                np.ones(pos.sum()),
                np.log(res.column("freq_ratio")[pos]),
                np.log(res.column("mass_ratio")[pos]),
                np.log(res.column("length_ratio")[pos]),
            ]
        )
        y = np.log(dz[pos])
        good = np.all(np.isfinite(X), axis=1)
        if good.sum() > 4:
            c, *_ = np.linalg.lstsq(X[good], y[good], rcond=None)
            r = y[good] - X[good] @ c
            ss = float(np.sum((y[good] - y[good].mean()) ** 2))
            out["ratios"] = {
                "c": [float(x) for x in c],
                "r2": float(1 - np.sum(r**2) / ss) if ss > 0 else float("nan"),
                "residual_std_log": float(np.std(r)),
            }
    return out
