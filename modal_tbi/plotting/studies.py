"""Figures of studies: additional-damping fits and curve, factorial effects, span sweeps."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._lazy import lazy_module
from ..codes.en1990_a2 import ACC_LIMIT_BALLASTED, ACC_LIMIT_DIRECT_FASTENED
from ..codes.en1991_2 import additional_damping_percent
from ..stats.doe import half_normal_scores
from ..units import QUANTITIES
from .base import axes as _axes
from .base import label as _label

stats = lazy_module("scipy.stats")  # imported at first use (issue 24: fast import)


def plot_damping_fit(fit, *, ax=None, **line_kwargs: Any):
    """The additional-damping fit: TBI, MF (zeta) and MF (zeta + dzeta) envelopes vs speed.

    Speeds at which the interaction model lost wheel-rail contact (where its peaks, hence
    dzeta, are invalid) are marked with crosses on the TBI curve.  The lines carry the gids
    ``"tbi"``, ``"mf"``, ``"mf_fitted"`` (and ``"contact_loss"`` for the markers).

    Parameters
    ----------
    fit : DampingFit
        Result of `modal_tbi.studies.damping_fit.fit_additional_damping`.
    ax : matplotlib Axes, optional
        Axes to draw in.
    **line_kwargs
        Passed to the three curves.
    """
    ax = _axes(ax)
    vf = QUANTITIES["speed"][3]
    yf = QUANTITIES["acceleration"][3]
    v = np.asarray(fit.speeds) * vf
    dz = fit.delta_zeta_percent
    z = 100.0 * fit.zeta
    fitted = f"MF, ζ + Δζ = {z + dz:.3g} %" if np.isfinite(dz) else "MF, ζ + Δζ (no fit)"
    for key, y, style, lab in (
        ("tbi", fit.envelope_tbi, "-", f"{fit.model} (interaction)"),
        ("mf", fit.envelope_mf, ":", f"MF, ζ = {z:.3g} %"),
        ("mf_fitted", fit.envelope_fitted, "--", fitted),
    ):
        ax.plot(v, np.asarray(y) * yf, style, lw=1.6, label=lab, gid=key, **line_kwargs)
    lost = fit.contact_loss_speeds_kmh()
    if lost:
        sel = np.isin(np.round(np.asarray(fit.speeds) * vf, 9), lost)
        ax.plot(
            v[sel],
            np.asarray(fit.envelope_tbi)[sel] * yf,
            "x",
            color="r",
            ms=7,
            label=f"loss of contact ({len(lost)} speed(s))",
            gid="contact_loss",
        )
    ax.set_xlabel(_label("speed"))
    ax.set_ylabel(_label("acceleration"))
    dz_text = f"Δζ = {dz:.3g} %" if np.isfinite(dz) else "no Δζ (excluded)"
    ax.set_title(
        f"{fit.bridge} / {fit.train}: MF + Δζ vs {fit.model} ({fit.criterion})\n"
        f"ζ = {z:.3g} %, {dz_text}",
        fontsize=10,
    )
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return ax


def plot_damping_curve(curve, *, x: str = "span", ax=None, **kwargs: Any):
    """Fitted additional damping against span (with the EN 1991-2 curve) or against f1.

    Parameters
    ----------
    curve : CurveResult
        Result of `modal_tbi.curve.damping_curve`.
    x : str
        ``"span"`` (with the EN curve and the fitted a L + b L^2) or ``"frequency"`` (with the
        fitted lower bound c f1^p).
    ax : matplotlib Axes, optional
        Axes to draw in.
    """
    ax = _axes(ax)
    dz = curve.column("delta_zeta_percent")
    key = "span_m" if x == "span" else "f1_hz"
    xs = curve.column(key)
    _curve_points(ax, curve, xs, dz, x, kwargs)
    grid = np.linspace(np.nanmin(xs), np.nanmax(xs), 200)
    if x == "span":
        ax.plot(
            grid,
            [additional_damping_percent(v) for v in grid],
            "k-",
            lw=1.5,
            label="EN 1991-2 eq. 6.13",
        )
        f = curve.fits.get("by_span")
        if f:
            ax.plot(grid, f["a"] * grid + f["b"] * grid**2, "r--", lw=1.2, label="fit a L + b L²")
        ax.set_xlabel(_label("x").replace("position along the deck", "span"))
    else:
        f = curve.fits.get("lower_bound_by_frequency")
        if f:
            ax.plot(grid, f["c"] * grid ** f["p"], "r--", lw=1.2, label="lower bound c f1^p")
        ax.set_xlabel("first natural frequency f1 [Hz]")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_ylabel("additional damping Δζ [%]")
    n_fit = int(np.isfinite(dz).sum())
    ax.set_title(f"additional damping ({curve.criterion}): {n_fit} of {dz.size} cases fitted")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return ax


_MASS_MARKERS = "osD^v<>p*h"


def _curve_points(ax, curve, xs, dz, x: str, kwargs) -> None:
    """The fitted cases, coloured by f1 (against span) or by span (against f1), one marker per
    mass per length and one edge colour per train; excluded cases (no Δζ: no resonance peak
    in the band) as grey crosses on the zero line, counted in the legend."""
    other = curve.column("f1_hz" if x == "span" else "span_m")
    masses = curve.column("mass_kg_per_m")
    trains = np.array([r["train"] for r in curve.rows])
    ok = np.isfinite(dz)
    sc = None
    for im, m in enumerate(np.unique(masses[np.isfinite(masses)])):
        for t in sorted(set(trains)):
            sel = ok & (masses == m) & (trains == t)
            if not sel.any():
                continue
            sc = ax.scatter(
                xs[sel],
                dz[sel],
                c=other[sel],
                cmap="viridis",
                vmin=np.nanmin(other),
                vmax=np.nanmax(other),
                marker=_MASS_MARKERS[im % len(_MASS_MARKERS)],
                s=22,
                edgecolors="k" if t == sorted(set(trains))[0] else "r",
                linewidths=0.4,
                label=f"{curve.model} vs MF, {t}, {m / 1e3:g} t/m",
                **kwargs,
            )
    if sc is not None:
        cb = ax.figure.colorbar(sc, ax=ax, pad=0.01)
        cb.set_label("f1 [Hz]" if x == "span" else "span [m]")
    n_ex = int((~ok).sum())
    if n_ex:
        ax.plot(xs[~ok], np.zeros(n_ex), "x", color="0.5", ms=5, label=f"excluded ({n_ex})")


def plot_half_normal(effects, *, lenth=None, ax=None, **kwargs: Any):
    """Half-normal probability plot of the effects with labels (Daniel 1959).

    Parameters
    ----------
    effects : mapping
        Output of `screening.estimate_effects` (``"mean"`` is skipped).
    lenth : screening.Lenth, optional
        Draws the margin of error ME.
    ax : matplotlib Axes, optional
        Axes to draw in.
    """
    ax = _axes(ax)
    names, vals, q = half_normal_scores(effects)
    ax.plot(vals, q, "o", **kwargs)
    for n, xv, yv in zip(names, vals, q, strict=True):
        ax.annotate(n, (xv, yv), textcoords="offset points", xytext=(4, 2), fontsize=8)
    if lenth is not None:
        ax.axvline(lenth.me, color="r", ls="--", lw=1, label=f"Lenth ME = {lenth.me:.3g}")
        ax.legend(fontsize=8)
    ax.set_xlabel("|effect|")
    ax.set_ylabel("half-normal quantile")
    ax.set_title("half-normal plot of effects")
    ax.grid(True, alpha=0.3)
    return ax


def plot_interaction(design, y, names, a: str, b: str, *, ax=None):
    """Two-way interaction diagram: mean response vs factor `a` at both levels of `b`."""
    ax = _axes(ax)
    X = np.asarray(design)
    y = np.asarray(y, dtype=float)
    ia, ib = list(names).index(a), list(names).index(b)
    for lb in (-1, 1):
        means = [y[(X[:, ia] == la) & (X[:, ib] == lb)].mean() for la in (-1, 1)]
        ax.plot([-1, 1], means, "o-", label=f"{b} {'high' if lb > 0 else 'low'}")
    ax.set_xticks([-1, 1], [f"{a} low", f"{a} high"])
    ax.set_ylabel("mean response")
    ax.set_title(f"interaction {a}*{b}")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return ax


def plot_normal(effects, *, ax=None, **kwargs: Any):
    """Normal probability plot of the (signed) effects with labels."""
    ax = _axes(ax)
    items = sorted((v, k) for k, v in effects.items() if k != "mean")
    m = len(items)
    q = stats.norm.ppf((np.arange(1, m + 1) - 0.5) / m)
    vals = np.array([v for v, _ in items])
    ax.plot(vals, q, "o", **kwargs)
    for (v, k), yv in zip(items, q, strict=True):
        ax.annotate(k, (v, yv), textcoords="offset points", xytext=(4, 2), fontsize=8)
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlabel("effect")
    ax.set_ylabel("normal quantile")
    ax.set_title("normal plot of effects")
    ax.grid(True, alpha=0.3)
    return ax


def plot_marginal_means(design, y, names, *, ax=None):
    """Mean response at the low and high level of every factor (main-effect plot)."""
    ax = _axes(ax)
    X = np.asarray(design)
    y = np.asarray(y, dtype=float)
    for j, n in enumerate(names):
        lo, hi = y[X[:, j] < 0].mean(), y[X[:, j] > 0].mean()
        ax.plot([2 * j, 2 * j + 1], [lo, hi], "o-", label=n)
    ax.set_xticks(
        [x for j in range(len(names)) for x in (2 * j, 2 * j + 1)],
        [f"{n}{s}" for n in names for s in ("-", "+")],
        fontsize=8,
    )
    ax.axhline(y.mean(), color="k", lw=0.5, ls="--")
    ax.set_ylabel("mean response")
    ax.set_title("marginal means")
    ax.grid(True, alpha=0.3)
    return ax


def plot_span_sweep(rows: list[dict[str, Any]], *, axs=None):
    """Peak deck acceleration per model against span and against f1 (two panels).

    Parameters
    ----------
    rows : list of dict
        Output of `modal_tbi.studies.span_sweep.span_sweep`.
    axs : pair of matplotlib Axes, optional
        Axes to draw in (default: a new 1 x 2 figure).
    """
    if axs is None:
        import matplotlib.pyplot as plt

        _, axs = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, key, xlabel in (
        (axs[0], "span_m", "span [m]"),
        (axs[1], "f1_hz", "first natural frequency f1 [Hz]"),
    ):
        for k in rows[0]:
            if k.endswith("_peak_acc_ms2"):
                xs = [r[key] for r in rows]
                ax.plot(xs, [r[k] for r in rows], "o-", label=k.split("_")[0])
        ax.axhline(ACC_LIMIT_BALLASTED, color="k", ls="--", lw=1, label="3.5 m/s² ballasted")
        ax.axhline(
            ACC_LIMIT_DIRECT_FASTENED, color="k", ls=":", lw=1, label="5 m/s² direct fastening"
        )
        ax.set_xlabel(xlabel)
        ax.set_ylabel("peak vertical deck acceleration [m/s²]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    train = rows[0].get("train", "")
    axs[0].figure.suptitle(f"peak deck acceleration per span, {train} (f1 mid-band, EN damping)")
    return axs


#: axis labels of the Monte Carlo quantities
_MC_LABELS = {
    "acceleration": "peak deck acceleration [m/s²]",
    "displacement": "peak deck displacement [mm]",
    "body_acceleration": "peak car-body acceleration [m/s²]",
    "load_ratio": "largest ΔQ/Q [-]",
    "min_contact_ratio": "smallest contact force / static load [-]",
}


def plot_monte_carlo(result, quantity: str = "acceleration", *, ax=None):
    """The band of a Monte Carlo result over speed: every realisation (thin), the mean with
    its interval, the fractile, and the smooth-track curve; the EN 1990 A2 deck limits for
    the deck acceleration.

    Parameters
    ----------
    result : MonteCarloResult
        Output of `modal_tbi.studies.monte_carlo.monte_carlo`.
    quantity : str
        One of ``result.samples``.
    ax : matplotlib Axes, optional
    """
    ax = _axes(ax)
    st = result.statistics(quantity)
    scale = 1e3 if quantity == "displacement" else 1.0
    kmh = result.speed * QUANTITIES["speed"][3]
    for row in result.samples[quantity]:
        ax.plot(kmh, scale * row, color="0.75", lw=0.6, gid="realisation")
    ax.fill_between(
        kmh, scale * st.mean_low, scale * st.mean_high, alpha=0.35, label="mean, interval"
    )
    ax.plot(kmh, scale * st.mean, lw=1.5, gid="mean")
    ax.plot(kmh, scale * st.fractile, "--", lw=1.2, label=f"{100 * st.p:g} % fractile")
    ax.plot(kmh, scale * result.smooth[quantity], "k-", lw=1.2, label="smooth track", gid="smooth")
    if quantity == "acceleration":
        ax.axhline(ACC_LIMIT_BALLASTED, color="k", ls=":", lw=1, label="3.5 m/s² ballasted")
    ax.set_xlabel("train speed [km/h]")
    ax.set_ylabel(_MC_LABELS[quantity])
    ax.set_title(
        f"{result.bridge} / {result.train} / {result.model}: {result.n_realisations} "
        f"{result.spectrum} profiles"
    )
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return ax
