"""Additional damping: calibrate a moving-force (MF) model with zeta + dzeta against TBI.

ERRI D214 (1999) replaced train–bridge interaction by a fictitious extra damping dzeta of the
MF model, calibrated so that the MF model's *highest resonance peak in 150–350 km/h* equals the
interaction model's (SIM), and fitted the EN 1991-2 curve dzeta(L) to such results.  This
module does the calibration for any bridge, train and interaction model:

- ``criterion="highest-peak"``: ERRI's definition; the peaks may occur at different speeds.
- ``criterion="per-resonance"``: one dzeta per resonance order k (v_k = d f1 / k in the band,
  d the train's characteristic length), each matching the peak inside a window around v_k.
- ``criterion="envelope"``: least squares between the two envelopes over the band.

dzeta enters every mode (like `delta_zeta`).  Cases without a resonance peak in the band (the
MF maximum at a band edge or not within 5 % of any d f_n / k, n <= 3, k <= 10) are flagged and
get no dzeta (ERRI judged them unrepresentative).  A TBI peak *above* MF gives a negative dzeta,
reported as such (bounded below by -zeta: the total damping stays >= 0).  The inner loop uses
the exact MF solver, so a fit costs little more than the TBI sweep.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _json
from .._lazy import lazy_module
from .._version import __version__
from ..analysis import sweep
from ..analysis.options import AnalysisOptions, resolve_options
from ..analysis.refine import THRESHOLD
from ..analysis.speeds import default_speeds
from ..bridges import Bridge, load_bridge
from ..errors import bad_value
from ..results import SweepResult
from ..solvers.vehicle_models import TBI_MODELS, get_vehicle_model
from ..trains import Train, TrainSet, characteristic_length, load_train
from ..units import KMH_PER_MS
from .runner import gathered_warnings

optimize = lazy_module("scipy.optimize")  # imported at first use (issue 24: fast import)

FloatArray = NDArray[np.float64]
CRITERIA = ("highest-peak", "per-resonance", "envelope")
RESONANCE_TOL = 0.05  # relative distance of a peak to d f1 / k to call it a resonance
MAX_ORDER = 10
#: criterion "per-resonance" refines the maxima that may reach this fraction of the highest
#: (the lower orders' windows need theirs) [-]
PER_RESONANCE_THRESHOLD = 0.2


@dataclass(frozen=True)
class ResonanceFit:
    """Calibration of one resonance order k (criterion ``"per-resonance"``)."""

    k: int
    speed: float  # d f1 / k [m/s]
    delta_zeta: float  # [-]; nan when the window holds no resonance peak
    peak_mf: float
    peak_tbi: float
    peak_mf_fitted: float
    residual: float
    resonance_in_band: bool


@dataclass(frozen=True, eq=False)
class DampingFit:
    """Result of `fit_additional_damping`.

    Attributes
    ----------
    delta_zeta : float
        Additional damping [-] (fraction; nan if the case is excluded).
    model, criterion : str
    zeta : float
        Structural damping of the bridge (first mode) [-].
    peak_mf, peak_tbi, peak_mf_fitted : float
        Highest values in the band [m/s^2]: MF at zeta, TBI, MF at zeta + dzeta (refined
        between the grid speeds when `refined`).
    critical_speed_mf, critical_speed_tbi, critical_speed_fitted : float
        Speeds of those peaks [m/s].
    residual : float
        (peak_mf_fitted - peak_tbi) / peak_tbi for the peak criteria, RMS relative misfit of
        the envelopes for ``"envelope"`` [-].
    resonance_in_band : bool
        False when ERRI would have excluded the case (no resonance peak in the band).
    resonance_order : int or None
        k of v = d f_n / k nearest to the MF critical speed.
    resonance_mode : int or None
        n of that resonance (first three modes tested; 1 for most simply supported spans).
    characteristic_length : float
        d [m].
    per_resonance : tuple of ResonanceFit
    speeds : ndarray
        The band [m/s].
    envelope_mf, envelope_tbi, envelope_fitted : ndarray
        Envelopes over the band [m/s^2].
    message : str
        ``"ok"``, or why the dzeta is missing or doubtful (exclusion, search bound, negative,
        loss of contact).
    contact_loss : bool or None
        True when the interaction sweep had a tensile wheel-deck force (loss of contact) at
        some speed: its peaks there, and so dzeta, are invalid; None when the TBI envelope was
        given (`tbi_envelope`), hence not checked.
    contact_loss_events : tuple of dict
        Those cases (train, speed_kmh, axle, x_m, min_contact_ratio).
    min_contact_ratio : float or None
        Minimum over the band of contact force / static axle load [-] (None if not swept).
    bridge, train : str
        Names of the bridge and the train.
    n_modes : int or None
        Number of modes of the MF and TBI sweeps (None when not recorded).
    f_max_hz : float
        Highest natural frequency included [Hz] (nan when not recorded).
    version : str
        `modal_tbi` version that computed the fit.
    refined : bool
        True when the peaks (and their speeds) were refined between the grid speeds.
    """

    delta_zeta: float
    model: str
    criterion: str
    zeta: float
    peak_mf: float
    peak_tbi: float
    peak_mf_fitted: float
    critical_speed_mf: float
    critical_speed_tbi: float
    critical_speed_fitted: float
    residual: float
    resonance_in_band: bool
    resonance_order: int | None
    resonance_mode: int | None
    characteristic_length: float
    speeds: FloatArray
    envelope_mf: FloatArray
    envelope_tbi: FloatArray
    envelope_fitted: FloatArray
    per_resonance: tuple[ResonanceFit, ...] = ()
    message: str = "ok"
    n_mf_evaluations: int = field(default=0)
    contact_loss: bool | None = None
    contact_loss_events: tuple = ()
    min_contact_ratio: float | None = None
    bridge: str = ""
    train: str = ""
    n_modes: int | None = None
    f_max_hz: float = float("nan")
    version: str = ""
    refined: bool = False

    @property
    def delta_zeta_percent(self) -> float:
        """Additional damping [%]."""
        return 100.0 * self.delta_zeta

    def to_dict(self) -> dict:
        """The `fit-damping --json` document (km/h, m/s^2, %)."""
        doc: dict[str, Any] = {
            "delta_zeta_percent": _json.number(self.delta_zeta_percent),
            "model": self.model,
            "criterion": self.criterion,
            "zeta_percent": 100.0 * self.zeta,
            "peak_mf_ms2": self.peak_mf,
            "peak_tbi_ms2": self.peak_tbi,
            "peak_mf_fitted_ms2": _json.number(self.peak_mf_fitted),
            "critical_speed_kmh": self.critical_speed_mf * KMH_PER_MS,
            "critical_speed_tbi_kmh": self.critical_speed_tbi * KMH_PER_MS,
            "critical_speed_fitted_kmh": _json.number(self.critical_speed_fitted * KMH_PER_MS),
            "residual": _json.number(self.residual),
            "resonance_in_band": self.resonance_in_band,
            "resonance_order": self.resonance_order,
            "resonance_mode": self.resonance_mode,
            "characteristic_length_m": self.characteristic_length,
            "message": self.message,
            "contact_loss": self.contact_loss,
            "contact_loss_events": [dict(e) for e in self.contact_loss_events],
            "min_contact_ratio": _json.number(self.min_contact_ratio),
        }
        doc.update(
            {
                "bridge": self.bridge,
                "train": self.train,
                "speeds_kmh": np.round(self.speeds * KMH_PER_MS, 9).tolist(),
                "envelope_tbi_ms2": _nums(self.envelope_tbi),
                "envelope_mf_ms2": _nums(self.envelope_mf),
                "envelope_fitted_ms2": _nums(self.envelope_fitted),
                "contact_loss_speeds_kmh": self.contact_loss_speeds_kmh(),
                "info": self._info(),
            }
        )
        if self.criterion == "per-resonance":
            doc["per_resonance"] = [
                {
                    "k": r.k,
                    "speed_kmh": r.speed * KMH_PER_MS,
                    "delta_zeta_percent": _json.number(100.0 * r.delta_zeta),
                    "peak_mf_ms2": r.peak_mf,
                    "peak_tbi_ms2": r.peak_tbi,
                    "peak_mf_fitted_ms2": _json.number(r.peak_mf_fitted),
                    "residual": _json.number(r.residual),
                    "resonance_in_band": r.resonance_in_band,
                }
                for r in self.per_resonance
            ]
        return doc

    def _info(self) -> dict:
        """Run metadata (as the ``info`` of the sweep documents)."""
        return {
            "version": self.version,
            "bridge": self.bridge,
            "train": self.train,
            "model": self.model,
            "criterion": self.criterion,
            "n_modes": self.n_modes,
            "f_max_hz": _json.number(round(self.f_max_hz, 6)),
            "zeta_percent": round(100.0 * self.zeta, 9),
            "delta_zeta_percent": _json.number(self.delta_zeta_percent),
            "refined": self.refined,
        }

    def contact_loss_speeds_kmh(self) -> list[float]:
        """The speeds of the band at which the interaction model lost contact [km/h] (the
        grid's; refined maxima at a loss of contact are events marked ``"refined"``)."""
        return sorted(
            {
                round(float(e["speed_kmh"]), 9)
                for e in self.contact_loss_events
                if not e.get("refined")
            }
        )

    def to_csv(self, path: str | Path) -> Path:
        """One row per speed: speed_kmh, the TBI, MF (zeta) and fitted MF (zeta + dzeta) peak
        accelerations [m/s^2] (empty where there is no fit), whether contact was lost at that
        speed, then the run metadata (constant columns: version, bridge, train, model,
        criterion, zeta and dzeta [%], n_modes)."""
        p = Path(path)
        lost = set(self.contact_loss_speeds_kmh())
        info = self._info()
        meta_keys: tuple[str, ...] = ("version", "bridge", "train", "model", "criterion")
        meta_keys += ("zeta_percent", "delta_zeta_percent", "n_modes")
        meta = [
            "" if info[k] is None else f"{info[k]:.6g}" if isinstance(info[k], float) else info[k]
            for k in meta_keys
        ]
        cols = ["speed_kmh", f"{self.model}_max_acc_ms2", "MF_max_acc_ms2"]
        cols += ["MF_fitted_max_acc_ms2", "contact_loss", *meta_keys]
        with p.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(cols)
            for i, v in enumerate(self.speeds):
                kmh = round(float(v) * KMH_PER_MS, 9)
                row = [f"{kmh:.10g}"]
                row += [_fmt(a[i]) for a in (self.envelope_tbi, self.envelope_mf)]
                row += [_fmt(self.envelope_fitted[i])]
                cl = "" if self.contact_loss is None else str(kmh in lost).lower()
                w.writerow([*row, cl, *meta])
        return p

    def write(self, path: str | Path) -> Path:
        """Write by extension: ``.json`` (the `to_dict` document) or ``.csv`` (`to_csv`)."""
        p = Path(path)
        suf = p.suffix.lower()
        if suf == ".json":
            p.write_text(_json.dumps(self.to_dict(), indent=2))
            return p
        if suf == ".csv":
            return self.to_csv(p)
        raise bad_value("out", str(path), "use a .json or .csv file")

    def plot(self, **kwargs):
        """TBI, MF and fitted MF envelopes vs speed (delegates to
        `plotting.plot_damping_fit`)."""
        from ..plotting import plot_damping_fit

        return plot_damping_fit(self, **kwargs)


def _nums(a: FloatArray) -> list[float | None]:
    return [_json.number(x) for x in a]


def _fmt(x: float) -> str:
    """A CSV value: 10 significant digits, empty when not finite."""
    return f"{x:.10g}" if math.isfinite(x) else ""


def _nearest_order(v: float, d: float, f1: float) -> tuple[int, float]:
    k = max(1, int(round(d * f1 / v)))
    ks = [kk for kk in (k - 1, k, k + 1) if 1 <= kk]
    best = min(ks, key=lambda kk: abs(d * f1 / kk - v))
    return best, abs(d * f1 / best - v) / v


def _is_interior_peak(env: FloatArray, i: int) -> bool:
    return 0 < i < env.size - 1 and env[i] >= env[i - 1] and env[i] >= env[i + 1]


class _MF:
    """MF sweeps at zeta + dzeta, cached (the inner loop of every fit): `__call__` gives the
    grid envelope, `peak` the (refined) maximum in a speed window."""

    def __init__(self, bridge, train, speeds, options: AnalysisOptions):
        self.bridge, self.train, self.speeds, self.options = bridge, train, speeds, options
        self.cache: dict[float, SweepResult] = {}

    def result(self, dz: float) -> SweepResult:
        key = round(float(dz), 14)
        if key not in self.cache:
            # negative dzeta lowers every modal damping ratio (kept >= 0)
            self.cache[key] = _mf_sweep(self.bridge, self.train, self.speeds, key, self.options)
        return self.cache[key]

    def __call__(self, dz: float) -> FloatArray:
        return self.result(dz).envelope("MF")

    def peak(self, dz: float, sel: slice | NDArray = slice(None)) -> tuple[float, float]:
        """The largest MF value [m/s^2] over the grid speeds `sel` and the refined maxima
        between them, and its speed [m/s]."""
        return window_peak(self.result(dz), "MF", sel)


def _mf_sweep(bridge, train, speeds, dz, options: AnalysisOptions) -> SweepResult:
    b = bridge if dz >= 0 else bridge.with_damping(max(bridge.damping_ratio + dz, 0.0))
    za = dz if dz >= 0 else 0.0
    return sweep(b, train, speeds, ("MF",), options.replace(delta_zeta=za))


def window_peak(r: SweepResult, model: str, sel: slice | NDArray = slice(None)):
    """The largest value of `model`'s acceleration envelope over the grid speeds `sel` and
    the refined maxima within their range (a refined sweep), and its speed [m/s]."""
    return _window_max(r.envelope(model), r.speed, r.refined_peaks(model), sel)


def _window_max(env: FloatArray, v: FloatArray, refined, sel) -> tuple[float, float]:
    """max of `env` over the speeds `sel` and of the `refined` maxima within their range."""
    idx = np.arange(env.size)[sel]
    i = int(idx[np.argmax(env[idx])])
    value, speed = float(env[i]), float(v[i])
    lo, hi = v[idx].min(), v[idx].max()
    for p in refined:
        if lo <= p.speed <= hi and p.value > value:
            value, speed = p.value, p.speed
    return value, speed


def _solve_peak(mf: _MF, target: float, sel: slice | NDArray, lo: float, hi: float, rtol: float):
    """dzeta in [lo, hi] with max MF envelope over `sel` equal to `target`."""

    def g(dz):
        return mf.peak(dz, sel)[0] - target

    g_lo, g_hi = g(lo), g(hi)
    if g_lo < 0:  # even the least damping gives less than the target
        return lo, g_lo
    if g_hi > 0:
        return hi, g_hi
    dz = optimize.brentq(g, lo, hi, xtol=1e-7, rtol=rtol, maxiter=60)
    return dz, g(dz)


def _band_inputs(bridge, train, speeds, criterion) -> tuple[Bridge, Train, FloatArray]:
    """The checked criterion, bridge, single train and speed band (>= 3 speeds)."""
    if criterion not in CRITERIA:
        raise bad_value("criterion", criterion, f"use one of {', '.join(CRITERIA)}")
    br = load_bridge(bridge)
    tr = load_train(train)
    if isinstance(tr, TrainSet):
        raise bad_value("train", tr.name, "fit one train at a time: " + ", ".join(tr.names))
    v = default_speeds([tr]) if speeds is None else np.asarray(speeds, dtype=float)
    if v.size < 3:
        raise bad_value("speeds", v.size, "give at least 3 speeds spanning the resonance")
    return br, tr, v


def _interaction_model(model) -> str:
    """The checked name of the interaction model (MF is the one being calibrated)."""
    lm = get_vehicle_model(model)
    if not lm.interaction:
        raise bad_value(
            "model",
            model,
            f"{lm.name} is the model being calibrated, not an interaction model: "
            f"use one of {', '.join(TBI_MODELS)} (SIM as ERRI D214)",
        )
    return lm.name


def _tbi_sweep(br, tr, v, model, tbi_envelope, options: AnalysisOptions):
    """The TBI sweep over the band (None when `tbi_envelope` is given) and its envelope:
    swept, or the given one (checked: one per speed), with the contact-loss events (None
    when not swept) and the minimum contact ratio (nan)."""
    if tbi_envelope is None:
        r = sweep(br, tr, v, (model,), options)
        ms = r.results[model]
        cmin = float("nan") if ms.min_contact_ratio is None else float(ms.min_contact_ratio.min())
        for e in ms.contact_loss:  # refined maxima at a loss of contact too
            cmin = e["min_contact_ratio"] if not cmin <= e["min_contact_ratio"] else cmin
        return r, r.envelope(model), tuple(ms.contact_loss), cmin
    env_tbi = np.asarray(tbi_envelope, dtype=float)
    if env_tbi.shape != v.shape:
        raise bad_value("tbi_envelope", env_tbi.shape, f"give one value per speed ({v.size})")
    return None, env_tbi, None, float("nan")


class _TBI:
    """The TBI side of a fit: its (refined) maximum in a speed window."""

    def __init__(self, r: SweepResult | None, env: FloatArray, v: FloatArray, model: str):
        self.r, self.env, self.v, self.model = r, env, v, model

    def peak(self, sel: slice | NDArray = slice(None)) -> tuple[float, float]:
        if self.r is None:  # a given envelope: its grid values
            return _window_max(self.env, self.v, (), sel)
        return window_peak(self.r, self.model, sel)


def _contact_message(message: str, model: str, events: tuple | None) -> str:
    """The message with the loss of contact appended (the dzeta rests on invalid peaks)."""
    if not events:
        return message
    speeds = sorted({round(e["speed_kmh"], 1) for e in events if not e.get("refined")})
    n_refined = sum(bool(e.get("refined")) for e in events)
    worst = min(e["min_contact_ratio"] for e in events)
    if speeds:
        where = (
            f"{speeds[0]:g} km/h" if len(speeds) == 1 else f"{speeds[0]:g} to {speeds[-1]:g} km/h"
        )
        at = f"{len(speeds)} speed(s) ({where})"
    if n_refined:
        refined = f"{n_refined} refined maxim{'um' if n_refined == 1 else 'a'}"
        at = f"{at} and {refined}" if speeds else refined
    note = (
        f"loss of wheel-rail contact in {model} at {at} "
        f"(min F/P = {worst:.3f}): the TBI peaks there and the dzeta are invalid"
    )
    return note if message == "ok" else f"{message}; {note}"


def _resonance_of_peak(
    env_mf: FloatArray, v: FloatArray, d: float, f: FloatArray
) -> tuple[int, int, int, bool]:
    """The MF maximum and its resonance: (index, order k, mode n, in band).

    The resonance is the nearest v = d f_n / k of the first three modes; the case is in band
    (as ERRI D214 kept it) when the maximum is an interior peak within `RESONANCE_TOL` of it
    and k <= `MAX_ORDER`.
    """
    i_mf = int(np.argmax(env_mf))
    cands = [(*_nearest_order(v[i_mf], d, float(fn)), n + 1) for n, fn in enumerate(f[:3])]
    k_mf, dist, mode_mf = min(cands, key=lambda c: c[1])
    in_band = _is_interior_peak(env_mf, i_mf) and dist <= RESONANCE_TOL and k_mf <= MAX_ORDER
    return i_mf, k_mf, mode_mf, in_band


def _fit_highest_peak(
    mf: _MF, tbi: _TBI, lo: float, hi: float, in_band: bool
) -> tuple[float, float, str]:
    """ERRI's criterion: the highest MF peak in the band equals the highest TBI peak.

    Returns (dzeta, residual, message); nan dzeta when the case is excluded.
    """
    if not in_band:
        message = (
            "no resonance peak in the band (MF maximum at a band edge or not near d f_n/k): "
            "excluded, as in ERRI D214"
        )
        return float("nan"), float("nan"), message
    target = tbi.peak()[0]
    dz, _ = _solve_peak(mf, target, slice(None), lo, hi, 1e-6)
    residual = mf.peak(dz)[0] / target - 1.0
    return dz, residual, "ok"


def _fit_envelope(
    mf: _MF, env_tbi: FloatArray, lo: float, hi: float, in_band: bool
) -> tuple[float, float, str]:
    """Least squares between the envelopes: (dzeta, RMS relative misfit, message)."""

    def misfit(x):
        return float(np.sqrt(np.mean((mf(x) / env_tbi - 1.0) ** 2)))

    res = optimize.minimize_scalar(
        misfit, bounds=(lo, hi), method="bounded", options={"xatol": 1e-6}
    )
    message = "ok"
    if not in_band:
        message = (
            "no resonance peak in the band: the envelope fit is dominated by off-resonance speeds"
        )
    return float(res.x), float(res.fun), message


def _fit_window(
    mf: _MF,
    env_mf: FloatArray,
    tbi: _TBI,
    v: FloatArray,
    d: float,
    f1: float,
    k: int,
    lo: float,
    hi: float,
) -> ResonanceFit | None:
    """The fit of resonance order k in its window (halfway to the neighbouring orders).

    None when the window holds fewer than 3 speeds; no dzeta (nan) when its MF maximum is not
    an interior peak of the window.
    """
    vk = d * f1 / k
    w_lo = 0.5 * (vk + d * f1 / (k + 1))
    w_hi = 0.5 * (vk + d * f1 / (k - 1)) if k > 1 else v[-1]
    sel = np.nonzero((v >= w_lo) & (v <= w_hi))[0]
    if sel.size < 3:
        return None
    j = int(sel[np.argmax(env_mf[sel])])
    ok = _is_interior_peak(env_mf, j) and sel[0] < j < sel[-1]
    peak_mf, peak_tbi = mf.peak(0.0, sel)[0], tbi.peak(sel)[0]
    if not ok:
        nan = float("nan")
        return ResonanceFit(k, vk, nan, peak_mf, peak_tbi, nan, nan, False)
    dzk, _ = _solve_peak(mf, peak_tbi, sel, lo, hi, 1e-6)
    fitted = mf.peak(dzk, sel)[0]
    return ResonanceFit(k, vk, dzk, peak_mf, peak_tbi, fitted, fitted / peak_tbi - 1.0, True)


def _fit_per_resonance(
    mf: _MF,
    env_mf: FloatArray,
    tbi: _TBI,
    v: FloatArray,
    d: float,
    f1: float,
    lo: float,
    hi: float,
) -> tuple[float, float, str, list[ResonanceFit]]:
    """One dzeta per order k with d f1 / k in the band; the order holding the highest MF peak
    stands for the case.  Returns (dzeta, residual, message, fits per order)."""
    ks = [k for k in range(1, MAX_ORDER + 1) if v[0] <= d * f1 / k <= v[-1]]
    fits = [_fit_window(mf, env_mf, tbi, v, d, f1, k, lo, hi) for k in ks]
    per = [r for r in fits if r is not None]
    good = [r for r in per if r.resonance_in_band]
    if not good:
        nan = float("nan")
        return nan, nan, "no resonance peak inside any window d f1/k: excluded", per
    top = max(good, key=lambda r: r.peak_mf)
    return top.delta_zeta, top.residual, "ok", per


def _final_message(message: str, dz: float, lo: float, hi: float) -> str:
    """The message, overridden when dzeta is at a search bound (or, else, negative)."""
    if math.isfinite(dz) and (dz <= lo + 1e-9 or dz >= hi - 1e-9):
        message = f"dzeta at the search bound ({100 * dz:.3g} %): the TBI peak is out of reach"
    if math.isfinite(dz) and dz < 0 and message == "ok":
        message = "TBI peak above MF: negative additional damping"
    return message


def _fit(br, tr, v, o: AnalysisOptions, what: tuple, bridge: tuple) -> tuple:
    """The MF and TBI sweeps of a fit and the Delta zeta by the criterion (see
    `fit_additional_damping`)."""
    model, criterion, tbi_envelope, max_delta_zeta = what
    zeta, d, ms = bridge
    f1 = float(ms.f[0])
    mf = _MF(br, tr, v, o)
    env_mf = mf(0.0)
    i_mf, k_mf, mode_mf, in_band = _resonance_of_peak(env_mf, v, d, ms.f)
    # an excluded case gets no dzeta: its TBI peaks need no refinement
    o_tbi = o if in_band or criterion != "highest-peak" else o.replace(refine=False)
    r_tbi, env_tbi, events, cmin = _tbi_sweep(br, tr, v, model, tbi_envelope, o_tbi)
    tbi = _TBI(r_tbi, env_tbi, v, model)
    lo, hi = -zeta, float(max_delta_zeta)
    per: list[ResonanceFit] = []
    if criterion == "highest-peak":
        dz, residual, message = _fit_highest_peak(mf, tbi, lo, hi, in_band)
    elif criterion == "envelope":
        dz, residual, message = _fit_envelope(mf, env_tbi, lo, hi, in_band)
    else:  # per-resonance
        dz, residual, message, per = _fit_per_resonance(mf, env_mf, tbi, v, d, f1, lo, hi)
    env_fit = mf(dz) if math.isfinite(dz) else np.full_like(v, np.nan)
    k = (i_mf, k_mf, mode_mf, in_band)
    return dz, residual, message, per, mf, tbi, env_mf, env_tbi, env_fit, events, cmin, k


def fit_additional_damping(
    bridge: Bridge | str,
    train: Train | str,
    model: str = "SIM",
    speeds: ArrayLike | None = None,
    criterion: str = "highest-peak",
    options: AnalysisOptions | None = None,
    *,
    tbi_envelope: ArrayLike | None = None,
    max_delta_zeta: float = 0.2,
    refine: bool = True,
    **option_fields: Any,
) -> DampingFit:
    """The additional damping dzeta for which MF with zeta + dzeta reproduces `model`.

    Parameters
    ----------
    bridge : bridge, name or TOML path
        The bridge (its damping is the structural zeta).
    train : Train, name or path
        One train with the vehicle data `model` needs.
    model : str
        Interaction model (``"SIM"`` as ERRI D214, or ``"RB2"``, ...); not ``"MF"``.
    speeds : array_like, optional
        Speed band [m/s]; default 150:350:1 km/h (ERRI D214), 40:160:1 km/h for a freight
        train.
    criterion : str
        ``"highest-peak"``, ``"per-resonance"`` or ``"envelope"`` (see module docstring).
    tbi_envelope : array_like, optional
        A precomputed TBI envelope over `speeds` [m/s^2] (skips the TBI sweep; used by the
        curve regeneration and the tests).
    max_delta_zeta : float
        Upper bound of the search [-].
    refine : bool
        Refine the peaks in speed (`sweep`'s ``refine``; default): the peaks matched, and
        those reported, are located between the grid speeds, for MF at every dzeta tried and
        for the TBI model (with a given `tbi_envelope`, both on its grid).  The envelopes (and the
        ``"envelope"`` criterion, and the resonance classification) stay on the grid.
    options : AnalysisOptions, optional
        The settings of the sweeps (``n_modes``, ``fmax``, ``points``, ``deck_max``, ...);
        its `delta_zeta` is the fit's to set, and its `refine` this function's `refine`
        (the fit's own refinement threshold applies unless ``refine_threshold`` is given as a
        keyword).
    **option_fields
        Fields of `AnalysisOptions` given as keywords.

    Returns
    -------
    DampingFit
    """
    o = resolve_options(options, option_fields, "fit_additional_damping")
    model = _interaction_model(model)
    br, tr, v = _band_inputs(bridge, train, speeds, criterion)
    ms = br.modes(o.n_modes, o.fmax)
    zeta = float(br.damping_ratio)
    d = characteristic_length(tr)
    if refine and tbi_envelope is None:  # a given envelope: both sides on its grid
        # per resonance: the lower orders' maxima too
        threshold = PER_RESONANCE_THRESHOLD if criterion == "per-resonance" else THRESHOLD
        threshold = option_fields.get("refine_threshold", threshold)
        o = o.replace(refine=True, refine_threshold=threshold)
    with gathered_warnings("trial sweeps of the fit"):  # one line per kind, not per sweep
        fitted = _fit(br, tr, v, o, (model, criterion, tbi_envelope, max_delta_zeta), (zeta, d, ms))
    dz, residual, message, per, mf, tbi, env_mf, env_tbi, env_fit, events, cmin, k = fitted
    i_mf, k_mf, mode_mf, in_band = k
    lo, hi = -zeta, float(max_delta_zeta)
    (p_mf, v_mf), (p_tbi, v_tbi) = mf.peak(0.0), tbi.peak()
    p_fit, v_fit = mf.peak(dz) if math.isfinite(dz) else (float("nan"), float("nan"))
    return DampingFit(
        delta_zeta=dz,
        model=model.upper(),
        criterion=criterion,
        zeta=zeta,
        peak_mf=p_mf,
        peak_tbi=p_tbi,
        peak_mf_fitted=p_fit,
        critical_speed_mf=v_mf,
        critical_speed_tbi=v_tbi,
        critical_speed_fitted=v_fit,
        residual=residual,
        resonance_in_band=bool(in_band),
        resonance_order=int(k_mf),
        resonance_mode=int(mode_mf),
        characteristic_length=d,
        speeds=v,
        envelope_mf=env_mf,
        envelope_tbi=env_tbi,
        envelope_fitted=env_fit,
        per_resonance=tuple(per),
        message=_contact_message(_final_message(message, dz, lo, hi), model, events),
        n_mf_evaluations=len(mf.cache),
        contact_loss=None if events is None else bool(events),
        contact_loss_events=() if events is None else events,
        min_contact_ratio=None if not math.isfinite(cmin) else cmin,
        bridge=br.name,
        train=tr.name,
        n_modes=int(ms.n_modes),
        f_max_hz=float(ms.f.max()),
        version=__version__,
        refined=bool(o.refine),
    )
