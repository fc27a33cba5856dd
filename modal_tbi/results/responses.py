"""Result objects: one passage (`TimeResponse`) and a speed sweep (`SweepResult`).

Typed attributes in SI units; conversions (km/h, mm) happen only in `to_dict`/CSV writers
(whose keys carry the unit) and in `plotting`.
"""

from __future__ import annotations

import csv
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import _json
from ..errors import InvalidModelError, MissingDependencyError
from ..solvers.vehicle_models import VEHICLE_MODELS
from ..units import KMH_PER_MS, QUANTITIES

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Peak:
    """Maximum of ``|y|``: value [m or m/s^2], position x [m], time t [s] (t = 0 at entry)."""

    value: float
    x: float
    t: float


@dataclass(frozen=True)
class RefinedPeak:
    """A local maximum over speed of one train's peak response, located by the adaptive
    refinement of a sweep (`modal_tbi.analysis.refine`).

    Attributes
    ----------
    train : str
    quantity : str
        ``"acceleration"`` [m/s^2] or ``"displacement"`` [m].
    point_m : float
        Where on the deck [m]: the output point, or where the deck grid's maximum is.
    deck : bool
        True for the maximum over the deck grid (``deck_max``), False for one output point.
    speed, value : float
        The located maximum: speed [m/s] and value (a computed one, never below the grid's).
    grid_speed, grid_value : float
        The grid speed and value it was bracketed from.
    converged : bool
        False when the search stopped at its iteration limit (the value is still a computed
        lower bound of the maximum).
    min_contact_ratio : float or None
        Interaction models: the minimum contact force / static axle load at that speed [-]
        (negative: loss of contact, the value is invalid); None for moving forces.
    """

    train: str
    quantity: str
    point_m: float
    deck: bool
    speed: float
    value: float
    grid_speed: float
    grid_value: float
    converged: bool = True
    min_contact_ratio: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """The ``refined_peaks`` entry: ``train, point_m, speed_kmh, acc_ms2`` (``disp_m`` for
        displacement), the grid values it started from, ``deck`` and ``converged``."""
        key = "acc_ms2" if self.quantity == "acceleration" else "disp_m"
        extra = (
            {} if self.min_contact_ratio is None else {"min_contact_ratio": self.min_contact_ratio}
        )
        return {
            "train": self.train,
            "point_m": round(self.point_m, 9),
            "speed_kmh": _kmh(self.speed),
            key: self.value,
            f"grid_{key}": self.grid_value,
            "grid_speed_kmh": _kmh(self.grid_speed),
            "deck": self.deck,
            "converged": self.converged,
            **extra,
        }


@dataclass(frozen=True)
class RunInfo:
    """How a result was computed.

    Attributes
    ----------
    method : str
        Solution method (``"exact-modal"`` for moving forces).
    n_modes : int
        Number of modes used.
    f_max_hz : float
        Highest natural frequency included [Hz].
    damping_ratio : tuple of float
        Modal damping ratios used, additional damping included [-].
    delta_zeta : float
        Additional damping added to every mode [-].
    success : bool
        False if the result is outside the model's assumptions.
    message : str
        Human-readable status.
    version : str
        `modal_tbi` version.
    """

    method: str
    n_modes: int
    f_max_hz: float
    damping_ratio: tuple[float, ...]
    delta_zeta: float
    success: bool = True
    message: str = "ok"
    version: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _check_suffix(path: Path, allowed: tuple[str, ...], what: str) -> str:
    suf = path.suffix.lower()
    if suf not in allowed:
        raise InvalidModelError(
            f"out={str(path)!r}: unknown extension for {what}: use one of {', '.join(allowed)}"
        )
    return suf


@dataclass(frozen=True, eq=False)
class TimeResponse:
    """One train passage at one speed.

    Attributes
    ----------
    bridge, train, model : str
        Names.
    speed : float
        Train speed [m/s].
    t : ndarray, shape (n_t,)
        Time [s]; t = 0 when the first axle enters the span.
    q : ndarray, shape (n_modes, n_t)
        Modal coordinates [m] (mode shapes normalised to unit maximum).
    x_obs : ndarray, shape (n_obs,)
        Observation points [m] from the left support.
    displacement, acceleration : ndarray, shape (n_obs, n_t)
        Deck response at `x_obs` [m], [m/s^2] (downward positive, with the loads).
    peak_displacement_obs, peak_acceleration_obs : tuple of Peak
        Exact maxima of ``|y|`` at each observation point (found on the closed-form solution,
        not on the samples ``t``).
    info : RunInfo
    contact_forces : ndarray or None, shape (n_axles, n_t)
        Wheel-deck forces [N], compression positive (interaction models; static load off the span).
    min_contact_ratio : float or None
        Minimum over time and on-span wheels of contact force / static axle load [-].
    max_body_acc : float or None
        Peak car-body (sprung mass) vertical acceleration [m/s^2] (QC, RB1, RB2).
    vehicle_dofs : ndarray or None, shape (n_vdof, n_t)
        Vehicle unit coordinates from static equilibrium [m or rad], unit by unit (SIM/QC: one
        per axle; RB1: bounce, pitch per car; RB2: body bounce, pitch, then each bogie's).
    vehicle_accelerations : ndarray or None, shape (n_vdof, n_t)
        Their accelerations [m/s^2 or rad/s^2] (the car bodies' for comfort: the first DOF of
        each unit for QC, RB1, RB2).
    max_load_ratio : ndarray or None, shape (n_axles,)
        Largest dynamic wheel-load ratio |F_j - P_j| / P_j (Delta Q / Q) of every axle while it
        is on the deck [-] (interaction models).
    separations : tuple of dict or None
        Unilateral contact: every lift-off, {"axle", "t_start", "t_end" (None: still in the
        air at the end), "duration_s", "x_start_m"} (times from the integration's origin).
    """

    bridge: str
    train: str
    model: str
    speed: float
    t: FloatArray
    q: FloatArray
    x_obs: FloatArray
    displacement: FloatArray
    acceleration: FloatArray
    peak_displacement_obs: tuple[Peak, ...]
    peak_acceleration_obs: tuple[Peak, ...]
    info: RunInfo
    contact_forces: FloatArray | None = None
    min_contact_ratio: float | None = None
    max_body_acc: float | None = None
    vehicle_dofs: FloatArray | None = None
    vehicle_accelerations: FloatArray | None = None
    max_load_ratio: FloatArray | None = None
    separations: tuple[dict, ...] | None = None

    def __repr__(self) -> str:
        pa, pd = self.peak_acceleration, self.peak_displacement
        return (
            f"TimeResponse(bridge={self.bridge!r}, train={self.train!r}, model={self.model!r}, "
            f"{_kmh(self.speed):g} km/h, {self.t.size} samples, {self.x_obs.size} point(s); "
            f"max |a| {pa.value:.4g} m/s^2 at x = {pa.x:g} m, max |w| {pd.value * 1e3:.4g} mm)"
        )

    @property
    def peak_acceleration(self) -> Peak:
        """Largest ``|a|`` over the observation points [m/s^2]."""
        return max(self.peak_acceleration_obs, key=lambda p: p.value)

    @property
    def peak_displacement(self) -> Peak:
        """Largest ``|w|`` over the observation points [m]."""
        return max(self.peak_displacement_obs, key=lambda p: p.value)

    def to_dict(self) -> dict[str, Any]:
        """The `run --json` document (km/h for speed)."""
        doc = {
            "bridge": self.bridge,
            "train": self.train,
            "speed_kmh": _kmh(self.speed),
            "model": self.model,
            "max_acc_ms2": self.peak_acceleration.value,
            "max_disp_m": self.peak_displacement.value,
        }
        if _is_interaction(self.model):
            doc["min_contact_ratio"] = self.min_contact_ratio
            if self.max_body_acc is not None:
                doc["max_body_acc_ms2"] = self.max_body_acc
            if self.max_load_ratio is not None:
                doc["max_load_ratio"] = float(np.max(self.max_load_ratio))
            if self.separations is not None:
                doc["separations"] = [dict(x) for x in self.separations]
        doc["info"] = _info_doc(self.info)
        return doc

    def to_pandas(self):
        """The time history as a `pandas.DataFrame`: ``t_s`` and, per output point,
        ``disp_m@x=...`` and ``acc_ms2@x=...`` (the CSV's columns); run metadata in ``attrs``."""
        pd = _pandas()
        cols = {"t_s": self.t}
        for i, x in enumerate(self.x_obs):
            cols[f"disp_m@x={x:g}"] = self.displacement[i]
        for i, x in enumerate(self.x_obs):
            cols[f"acc_ms2@x={x:g}"] = self.acceleration[i]
        df = pd.DataFrame(cols)
        df.attrs.update(bridge=self.bridge, train=self.train, model=self.model)
        df.attrs.update(speed_kmh=_kmh(self.speed), info=_info_doc(self.info))
        return df

    def to_csv(self, path: str | Path) -> Path:
        """Write the time history: t_s, then disp_m and acc_ms2 at each point, then the run
        metadata as constant columns (`META_COLUMNS`, the JSON ``info``)."""
        p = Path(path)
        meta_head, meta = _meta_columns(self.bridge, self.train, self.info, self.model, self.speed)
        with p.open("w", newline="") as fh:
            w = csv.writer(fh)
            head = ["t_s"]
            head += [f"disp_m@x={x:g}" for x in self.x_obs]
            head += [f"acc_ms2@x={x:g}" for x in self.x_obs]
            w.writerow(head + meta_head)
            data = np.vstack([self.t[None], self.displacement, self.acceleration]).T
            for row in data:
                w.writerow([f"{v:.10g}" for v in row] + meta)
        return p

    def to_npz(self, path: str | Path) -> Path:
        """Arrays plus a JSON-encoded header; round-trips with `from_npz`."""
        p = Path(path)
        meta = {
            "bridge": self.bridge,
            "train": self.train,
            "model": self.model,
            "speed": self.speed,
            "peak_displacement_obs": [asdict(k) for k in self.peak_displacement_obs],
            "peak_acceleration_obs": [asdict(k) for k in self.peak_acceleration_obs],
            "info": self.info.to_dict(),
            "min_contact_ratio": self.min_contact_ratio,
            "max_body_acc": self.max_body_acc,
        }
        extra = {
            k: getattr(self, k)
            for k in ("contact_forces", "vehicle_dofs", "vehicle_accelerations", "max_load_ratio")
            if getattr(self, k) is not None
        }
        np.savez(
            p,
            t=self.t,
            q=self.q,
            x_obs=self.x_obs,
            displacement=self.displacement,
            acceleration=self.acceleration,
            meta=np.array(_json.dumps(meta)),
            **extra,
        )
        return p

    @classmethod
    def from_npz(cls, path: str | Path) -> TimeResponse:
        """Read a file written by `to_npz`."""
        with np.load(path) as z:
            meta = json.loads(str(z["meta"]))
            info = meta["info"]
            info["damping_ratio"] = tuple(info["damping_ratio"])
            return cls(
                bridge=meta["bridge"],
                train=meta["train"],
                model=meta["model"],
                speed=meta["speed"],
                t=z["t"],
                q=z["q"],
                x_obs=z["x_obs"],
                displacement=z["displacement"],
                acceleration=z["acceleration"],
                peak_displacement_obs=tuple(Peak(**k) for k in meta["peak_displacement_obs"]),
                peak_acceleration_obs=tuple(Peak(**k) for k in meta["peak_acceleration_obs"]),
                info=RunInfo(**info),
                contact_forces=z["contact_forces"] if "contact_forces" in z else None,
                min_contact_ratio=meta.get("min_contact_ratio"),
                max_body_acc=meta.get("max_body_acc"),
                vehicle_dofs=z["vehicle_dofs"] if "vehicle_dofs" in z else None,
                **{
                    k: z[k]
                    for k in ("vehicle_accelerations", "max_load_ratio")
                    if k in z  # absent in files of earlier versions
                },
            )

    def write(self, path: str | Path) -> Path:
        """Write by extension: .csv (time history), .json (summary), .npz."""
        p = Path(path)
        suf = _check_suffix(p, (".csv", ".json", ".npz"), "a time response")
        if suf == ".csv":
            return self.to_csv(p)
        if suf == ".npz":
            return self.to_npz(p)
        p.write_text(_json.dumps(self.to_dict(), indent=2))
        return p

    def plot(self, **kwargs: Any):
        """Time histories (delegates to `modal_tbi.plotting.plot_time_response`)."""
        from ..plotting import plot_time_response

        return plot_time_response(self, **kwargs)


@dataclass(frozen=True, eq=False)
class ModelSweep:
    """Peaks of one vehicle model over a speed sweep.

    Attributes
    ----------
    acceleration, displacement : ndarray, shape (n_trains, n_obs, n_speeds)
        Maximum over time of ``|a|`` [m/s^2] and ``|w|`` [m] per train, point and speed.
    acceleration_time, displacement_time : ndarray, same shape
        Time of that maximum [s].
    min_contact_ratio : ndarray (n_trains, n_speeds) or None
        Interaction models: minimum contact force / static axle load over the passage [-].
    max_body_acc : ndarray (n_trains, n_speeds) or None
        Peak car-body acceleration [m/s^2] (QC, RB1, RB2).
    max_load_ratio : ndarray (n_trains, n_speeds) or None
        Interaction models: the largest dynamic wheel-load ratio |F_j - P_j| / P_j
        (Delta Q / Q) over the axles on the deck [-].
    contact_loss : tuple of dict
        Cases with a tensile contact force: train, speed_kmh, axle, x_m, min_contact_ratio
        (at the grid speeds and, with ``refine``, at the speeds the refinement evaluated).
    refined : tuple of RefinedPeak
        ``sweep(..., refine=True)``: every located local maximum over speed (both quantities);
        empty without refinement.
    """

    acceleration: FloatArray
    displacement: FloatArray
    acceleration_time: FloatArray
    displacement_time: FloatArray
    min_contact_ratio: FloatArray | None = None
    max_body_acc: FloatArray | None = None
    max_load_ratio: FloatArray | None = None
    contact_loss: tuple = ()
    refined: tuple[RefinedPeak, ...] = ()


@dataclass(frozen=True, eq=False)
class SweepResult:
    """Peak deck response over a range of speeds, for one or several trains (an envelope).

    Attributes
    ----------
    bridge, train : str
        Names (`train` is the set's name for an envelope such as ``HSLM-A``).
    train_names : tuple of str
        The trains analysed (one for a single train).
    speed : ndarray, shape (n_speeds,)
        Speeds [m/s].
    x_obs : ndarray, shape (n_obs,)
        Output points [m].
    results : dict of str to ModelSweep
        Per vehicle model.
    info : RunInfo
    """

    bridge: str
    train: str
    train_names: tuple[str, ...]
    speed: FloatArray
    x_obs: FloatArray
    results: dict[str, ModelSweep]
    info: RunInfo

    @property
    def models(self) -> tuple[str, ...]:
        return tuple(self.results)

    def _model(self, model: str | None) -> str:
        """`model`, or by default MF when the sweep has it, else its first model."""
        if model is None:
            return "MF" if "MF" in self.results else next(iter(self.results))
        if model not in self.results:
            raise InvalidModelError(
                f"model={model!r} is not in this sweep: it has {', '.join(self.results)}"
            )
        return model

    def _get(self, model: str | None, quantity: str) -> FloatArray:
        model = self._model(model)
        if quantity not in ("acceleration", "displacement"):
            raise InvalidModelError(
                f"quantity={quantity!r} is invalid: use 'acceleration' or 'displacement'"
            )
        return getattr(self.results[model], quantity)

    def envelope(
        self, model: str | None = None, quantity: str = "acceleration", train: str | None = None
    ) -> FloatArray:
        """Maximum over trains (or one `train`) and output points, per speed: (n_speeds,).

        `model` defaults to MF when the sweep has it, else to its first model."""
        y = self._get(model, quantity)
        if train is not None:
            if train not in self.train_names:
                raise InvalidModelError(
                    f"train={train!r} is not in this sweep: it has {', '.join(self.train_names)}"
                )
            y = y[[self.train_names.index(train)]]
        return np.fmax.reduce(y, axis=(0, 1))  # NaN: a point not searched (deck_max="envelope")

    def envelope_x(
        self, model: str | None = None, quantity: str = "acceleration", train: str | None = None
    ) -> FloatArray:
        """Position on the deck [m] of the `envelope` value, per speed: (n_speeds,)."""
        y = self._get(model, quantity)
        if train is not None:
            self.envelope(model, quantity, train)  # checks the name
            y = y[[self.train_names.index(train)]]
        per_point = np.fmax.reduce(y, axis=0)  # (n_obs, n_speeds)
        return self.x_obs[np.argmax(np.nan_to_num(per_point, nan=-np.inf), axis=0)]

    @property
    def refined(self) -> bool:
        """True when the sweep's local maxima were refined in speed (``refine=True``)."""
        return "refine" in self.info.extra

    def refined_peaks(
        self, model: str | None = None, quantity: str = "acceleration", train: str | None = None
    ) -> tuple[RefinedPeak, ...]:
        """The located local maxima over speed of `quantity` (of one `train`), by train and
        speed; empty for a sweep without refinement."""
        self.envelope(model, quantity, train)  # checks the names
        return tuple(
            p
            for p in self.results[self._model(model)].refined
            if p.quantity == quantity and (train is None or p.train == train)
        )

    def best(
        self,
        model: str | None = None,
        quantity: str = "acceleration",
        train: str | None = None,
        grid: bool = False,
    ) -> tuple[float, float, float]:
        """The largest value over speeds, trains (or one `train`) and points, its speed [m/s]
        and position [m]: the refined maximum when the sweep was refined, unless `grid`."""
        env = self.envelope(model, quantity, train)
        i = int(np.argmax(np.nan_to_num(env, nan=-np.inf)))
        x = self.envelope_x(model, quantity, train)[i]
        value, speed = float(env[i]), float(self.speed[i])
        if not grid:
            for p in self.refined_peaks(model, quantity, train):
                if p.value > value:
                    value, speed, x = p.value, p.speed, p.point_m
        return value, speed, float(x)

    def peak(
        self, model: str | None = None, quantity: str = "acceleration", grid: bool = False
    ) -> float:
        """Largest value over speeds, trains and points [m/s^2 or m] (model as in `envelope`):
        the refined one when the sweep was refined, unless `grid`."""
        return self.best(model, quantity, grid=grid)[0]

    def critical_speed(
        self,
        model: str | None = None,
        quantity: str = "acceleration",
        train: str | None = None,
        grid: bool = False,
    ) -> float:
        """Speed of the largest value [m/s]: refined (to `analysis.refine.SPEED_TOL_KMH`) when
        the sweep was refined, else the grid speed (resolution: the speed step)."""
        return self.best(model, quantity, train, grid)[1]

    def __repr__(self) -> str:
        v = self.speed * KMH_PER_MS
        peaks = ", ".join(f"{m} {self.peak(m):.4g} m/s^2" for m in self.results)
        return (
            f"SweepResult(bridge={self.bridge!r}, train={self.train!r}, "
            f"{self.speed.size} speeds {v.min():g}-{v.max():g} km/h, {self.x_obs.size} point(s), "
            f"{self.info.n_modes} modes; peak {peaks})"
        )

    def to_dict(self) -> dict[str, Any]:
        """The `sweep --json` document (km/h, m/s^2, m)."""
        res: dict[str, Any] = {}
        for m in self.results:
            acc = self.envelope(m, "acceleration")
            disp = self.envelope(m, "displacement")
            pa, va, xpa = self.best(m, "acceleration")
            pd_, _, xpd = self.best(m, "displacement")
            entry: dict[str, Any] = {
                "max_acc_ms2": acc.tolist(),
                "max_disp_m": disp.tolist(),
                "peak_acc_ms2": pa,
                "peak_disp_m": pd_,
                "critical_speed_kmh": _kmh(va),
            }
            if self.x_obs.size > 1:  # where on the deck
                xa, xd = self.envelope_x(m, "acceleration"), self.envelope_x(m, "displacement")
                entry["x_max_acc_m"] = np.round(xa, 9).tolist()
                entry["x_max_disp_m"] = np.round(xd, 9).tolist()
                entry["x_peak_acc_m"] = round(xpa, 9)
                entry["x_peak_disp_m"] = round(xpd, 9)
            if self.refined:  # the grid's values beside the refined ones
                ga, gva, _ = self.best(m, "acceleration", grid=True)
                entry["grid_peak_acc_ms2"] = ga
                entry["grid_peak_disp_m"] = self.best(m, "displacement", grid=True)[0]
                entry["grid_critical_speed_kmh"] = _kmh(gva)
                entry["refined_peaks"] = [p.to_dict() for p in self.refined_peaks(m)]
                entry["refined_peaks_disp"] = [
                    p.to_dict() for p in self.refined_peaks(m, "displacement")
                ]
            r = self.results[m]
            if r.min_contact_ratio is not None:
                entry["min_contact_ratio"] = float(r.min_contact_ratio.min())
                entry["contact_loss"] = list(r.contact_loss)
            if r.max_body_acc is not None:
                entry["max_body_acc_ms2"] = float(r.max_body_acc.max())
            if r.max_load_ratio is not None:
                entry["max_load_ratio"] = float(r.max_load_ratio.max())
            if _is_interaction(m) and "MF" in self.results:
                entry["reduction_vs_mf"] = 1.0 - pa / self.peak("MF")
            if len(self.train_names) > 1:
                per = {}
                for name in self.train_names:
                    a = self.envelope(m, "acceleration", name)
                    d = self.envelope(m, "displacement", name)
                    pa_t, va_t, _ = self.best(m, "acceleration", name)
                    per[name] = {
                        "peak_acc_ms2": pa_t,
                        "critical_speed_kmh": _kmh(va_t),
                        "peak_disp_m": self.best(m, "displacement", name)[0],
                        "max_acc_ms2": a.tolist(),
                        "max_disp_m": d.tolist(),
                    }
                entry["per_train"] = per
            res[m] = entry
        return {
            "bridge": self.bridge,
            "train": self.train,
            "speeds_kmh": np.round(self.speed * KMH_PER_MS, 9).tolist(),
            "points_m": self.x_obs.tolist(),
            "results": res,
            "info": _info_doc(self.info),
        }

    def to_pandas(self):
        """The sweep as a tidy `pandas.DataFrame`: one row per model, train, output point and
        speed, with ``max_acc_ms2``, ``max_disp_m`` and the times of those maxima; run metadata
        in ``attrs``."""
        pd = _pandas()
        frames = []
        for m, r in self.results.items():
            n_tr, n_x, n_v = r.acceleration.shape
            idx = np.indices((n_tr, n_x, n_v)).reshape(3, -1)
            frames.append(
                pd.DataFrame(
                    {
                        "model": m,
                        "train": np.asarray(self.train_names)[idx[0]],
                        "x_m": self.x_obs[idx[1]],
                        "speed_kmh": np.round(self.speed[idx[2]] * KMH_PER_MS, 9),
                        "max_acc_ms2": r.acceleration.ravel(),
                        "max_disp_m": r.displacement.ravel(),
                        "t_max_acc_s": r.acceleration_time.ravel(),
                        "t_max_disp_s": r.displacement_time.ravel(),
                    }
                )
            )
        df = pd.concat(frames, ignore_index=True)
        df.attrs.update(bridge=self.bridge, train=self.train, info=_info_doc(self.info))
        return df

    def to_csv(self, path: str | Path) -> Path:
        """One row per speed: speed_kmh, then per model the envelope and per train peaks, then
        the run metadata as constant columns (`META_COLUMNS`)."""
        p = Path(path)
        cols = ["speed_kmh"]
        data = [self.speed * KMH_PER_MS]
        for m in self.results:
            cols += [f"{m}_max_acc_ms2", f"{m}_max_disp_m"]
            data += [self.envelope(m, "acceleration"), self.envelope(m, "displacement")]
            if len(self.train_names) > 1:
                for name in self.train_names:
                    cols.append(f"{m}_{name}_max_acc_ms2")
                    data.append(self.envelope(m, "acceleration", name))
        meta_head, meta = _meta_columns(self.bridge, self.train, self.info, ",".join(self.models))
        with p.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(cols + meta_head)
            for row in np.array(data).T:
                w.writerow([f"{v:.10g}" for v in row] + meta)
        return p

    def to_xarray(self):
        """An `xarray.Dataset` with dims (model, train, x, speed) and unit attributes; the speeds
        also in km/h (coordinate ``speed_kmh``), the run metadata as attributes (``info_json``:
        the JSON ``info``, warnings included).  ``deck_max="envelope"`` leaves NaN at pruned
        points."""
        try:
            import xarray as xr
        except ImportError:  # pragma: no cover - depends on the environment
            raise MissingDependencyError(
                "to_xarray needs xarray: pip install 'modal-tbi[xarray]'"
            ) from None
        models = list(self.results)
        ds = xr.Dataset(
            coords={
                "model": models,
                "train": list(self.train_names),
                "x": ("x", self.x_obs, _attrs("x")),
                "speed": ("speed", self.speed, _attrs("speed")),
                "speed_kmh": (
                    "speed",
                    np.round(self.speed * KMH_PER_MS, 9),
                    {"long_name": "train speed", "units": "km/h"},
                ),
            },
            attrs={
                "bridge": self.bridge,
                "train_set": self.train,
                "trains": ",".join(self.train_names),
                **_flat(self.info),
                "info_json": _json.dumps(_info_doc(self.info)),
                **({"refined_peaks_json": self._refined_json()} if self.refined else {}),
            },
        )
        for q in ("acceleration", "displacement"):
            arr = np.stack([getattr(self.results[m], q) for m in models])
            ds[f"max_{q}"] = (("model", "train", "x", "speed"), arr, _attrs(q))
        return ds

    def _refined_doc(self) -> dict[str, dict[str, list]]:
        """Per model, the refined maxima of both quantities (the JSON ``refined_peaks`` and
        ``refined_peaks_disp``)."""
        return {
            m: {
                "refined_peaks": [p.to_dict() for p in self.refined_peaks(m)],
                "refined_peaks_disp": [p.to_dict() for p in self.refined_peaks(m, "displacement")],
            }
            for m in self.results
        }

    def _refined_json(self) -> str:
        return _json.dumps(self._refined_doc())

    def write(self, path: str | Path) -> Path:
        """Write by extension: .json, .csv, .nc (needs xarray), .npz (a refined sweep's
        maxima go into the NetCDF attribute ``refined_peaks_json`` and the NPZ metadata)."""
        p = Path(path)
        suf = _check_suffix(p, (".json", ".csv", ".nc", ".npz"), "a sweep")
        if suf == ".json":
            p.write_text(_json.dumps(self.to_dict(), indent=2))
        elif suf == ".csv":
            self.to_csv(p)
        elif suf == ".nc":
            self.to_xarray().to_netcdf(p)
        else:
            arrays: dict[str, Any] = {}
            for m, r in self.results.items():
                arrays[f"{m}_acceleration"] = r.acceleration
                arrays[f"{m}_displacement"] = r.displacement
            np.savez(
                p,
                speed=self.speed,
                x_obs=self.x_obs,
                meta=np.array(
                    _json.dumps(
                        {
                            "bridge": self.bridge,
                            "train": self.train,
                            "train_names": list(self.train_names),
                            "info": self.info.to_dict(),
                            **({"refined_peaks": self._refined_doc()} if self.refined else {}),
                        }
                    )
                ),
                **arrays,
            )
        return p

    def plot(self, **kwargs: Any):
        """Envelope vs speed with the EN limits (delegates to `plotting.plot_sweep`)."""
        from ..plotting import plot_sweep

        return plot_sweep(self, **kwargs)


def _pandas():
    try:
        import pandas as pd
    except ImportError:  # pragma: no cover - depends on the environment
        raise MissingDependencyError(
            "to_pandas needs pandas: pip install 'modal-tbi[pandas]'"
        ) from None
    return pd


def _info_doc(info: RunInfo) -> dict[str, Any]:
    """The run metadata every JSON document carries: package version, method, mode set,
    damping (with the additional part), status and the warnings raised."""
    doc = {
        "version": info.version,
        "method": info.method,
        "n_modes": info.n_modes,
        "f_max_hz": round(info.f_max_hz, 6),
        "damping_percent": [round(100 * z, 9) for z in info.damping_ratio],
        "delta_zeta_percent": round(100 * info.delta_zeta, 9),
        "success": info.success,
        "message": info.message,
        "warnings": list(info.extra.get("warnings", [])),
    }
    if "deck_max" in info.extra:  # how the output points were searched
        doc["deck_max"] = info.extra["deck_max"]
    if "refine" in info.extra:  # the speed refinement's tolerances and cost
        doc["refine"] = dict(info.extra["refine"])
    if "step_check" in info.extra:  # the interaction models' step-halving check
        doc["step_check"] = info.extra["step_check"]
    if "approach_length_m" in info.extra:  # the track approach onto a deck whose ends move
        doc["approach_length_m"] = info.extra["approach_length_m"]
    if info.extra.get("rail_bending"):  # the wheels on the rail images (`modes.rail`)
        doc["rail_bending"] = True
    if "series_coupling" in info.extra:  # springs between the deck ends of a series
        doc["series_coupling"] = dict(info.extra["series_coupling"])
    if "irregularity" in info.extra:  # the track profile of the interaction models
        doc["irregularity"] = dict(info.extra["irregularity"])
    if "contact_stiffness_N_per_m" in info.extra:  # a wheel-rail contact spring
        doc["contact_stiffness_N_per_m"] = info.extra["contact_stiffness_N_per_m"]
    return doc


#: the run metadata columns at the end of every CSV row (constant over the rows)
META_COLUMNS = (
    "bridge",
    "train",
    "model",
    "speed_kmh_run",
    "version",
    "method",
    "n_modes",
    "f_max_hz",
    "damping_percent",
    "delta_zeta_percent",
    "success",
    "message",
    "warnings",
)


def _meta_columns(
    bridge: str, train: str, info: RunInfo, model: str, speed: float | None = None
) -> tuple[list[str], list[str]]:
    """The `META_COLUMNS` and their values for a CSV: the JSON ``info`` (lists joined by
    ``;``, warnings by `` | ``) with names, model and, for one passage, its speed."""
    doc = _info_doc(info)
    values = [
        bridge,
        train,
        model,
        "" if speed is None else f"{_kmh(speed):.10g}",
        doc["version"],
        doc["method"],
        str(doc["n_modes"]),
        f"{doc['f_max_hz']:.6g}",
        ";".join(f"{z:.6g}" for z in doc["damping_percent"]),
        f"{doc['delta_zeta_percent']:.6g}",
        str(doc["success"]).lower(),
        doc["message"],
        " | ".join(
            w.get("message", str(w)) if isinstance(w, dict) else str(w) for w in doc["warnings"]
        ),
    ]
    return list(META_COLUMNS), values


def _kmh(speed: float) -> float:
    """A speed [m/s] in km/h for documents, rounded to 1e-9 km/h as the speed lists are (no
    ``307.00000000000006``)."""
    return round(float(speed) * KMH_PER_MS, 9)


def _is_interaction(model: str) -> bool:
    """True for the interaction models of the load-model registry (they report contact)."""
    lm = VEHICLE_MODELS.get(model)
    return lm is not None and lm.interaction


def _attrs(q: str) -> dict[str, str]:
    long_name, si, _, _ = QUANTITIES[q]
    return {"long_name": long_name, "units": si}


def _flat(info: RunInfo) -> dict[str, Any]:
    d = info.to_dict()
    out: dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, bool):
            out[k] = int(v)
        elif isinstance(v, int | float | str):
            out[k] = v
        elif isinstance(v, list | tuple):
            out[k] = np.asarray(v, dtype=float)
    return out
