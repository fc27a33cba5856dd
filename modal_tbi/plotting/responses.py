"""Figures of analysis results: sweep envelopes with the EN limits, time histories, mode shapes."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..codes.en1990_a2 import ACC_LIMIT_BALLASTED, ACC_LIMIT_DIRECT_FASTENED
from ..units import KMH_PER_MS, QUANTITIES
from .base import axes as _axes
from .base import label as _label


def plot_sweep(
    result,
    *,
    quantity: str = "acceleration",
    models: tuple[str, ...] | None = None,
    per_train: bool = False,
    limits: bool = True,
    ax=None,
    **line_kwargs: Any,
):
    """Envelope of the peak response vs speed, with the EN 1990 deck acceleration limits.

    Parameters
    ----------
    result : SweepResult
        The sweep.
    quantity : str
        ``"acceleration"`` or ``"displacement"``.
    models : tuple of str, optional
        Models to draw (default all).
    per_train : bool
        Also draw each train of a set (thin lines).
    limits : bool
        Draw 3.5 m/s^2 (ballasted) and 5 m/s^2 (direct fastening) for accelerations.
    ax : matplotlib Axes, optional
        Axes to draw in.
    """
    ax = _axes(ax)
    vf = QUANTITIES["speed"][3]
    yf = QUANTITIES[quantity][3]
    speed = result.speed * vf
    for m in models or result.models:
        if per_train and len(result.train_names) > 1:
            _per_train_lines(ax, result, m, quantity, speed, yf)
        env = result.envelope(m, quantity) * yf
        (line,) = ax.plot(speed, env, lw=1.8, label=f"{m} {result.train}", **line_kwargs)
        refined = result.refined_peaks(m, quantity)
        if refined:  # the maxima located between the grid speeds
            ax.plot(
                [p.speed * vf for p in refined],
                [p.value * yf for p in refined],
                "x",
                color=line.get_color(),
                ms=6,
                gid="refined_peaks",
                label=f"{m} refined maxima",
            )
        peak, at, _ = result.best(m, quantity)
        xp, yp = at * vf, peak * yf
        ax.plot(xp, yp, "o", color=line.get_color(), ms=5)
        ax.annotate(
            f"{yp:.3g} at {xp:.0f} km/h",
            (xp, yp),
            textcoords="offset points",
            xytext=(4, 4),
            fontsize=8,
        )
    if limits and quantity == "acceleration":
        ax.axhline(ACC_LIMIT_BALLASTED, color="k", ls="--", lw=1, label="3.5 m/s² ballasted")
        ax.axhline(
            ACC_LIMIT_DIRECT_FASTENED, color="k", ls=":", lw=1, label="5 m/s² direct fastening"
        )
    ax.set_xlabel(_label("speed"))
    ax.set_ylabel(_label(quantity))
    ax.set_title(
        f"{result.bridge}: peak {QUANTITIES[quantity][0]}\n{_run_summary(result.info)}",
        fontsize=10,
    )
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return ax


def _run_summary(info) -> str:
    """Damping (with the additional part) and the mode set of a run, for titles."""
    z = 100 * info.damping_ratio[0] if info.damping_ratio else float("nan")
    za = 100 * info.delta_zeta
    damping = f"ζ = {z:.3g} %" + (f" (incl. Δζ = {za:.3g} %)" if za > 0 else "")
    return f"{damping}, {info.n_modes} modes up to {info.f_max_hz:.1f} Hz"


def _per_train_lines(ax, result, model: str, quantity: str, speed, yf: float) -> None:
    """Thin lines for the trains of a set; the governing train (largest peak) is labelled."""
    peaks = [result.envelope(model, quantity, n).max() for n in result.train_names]
    governing = result.train_names[int(np.argmax(peaks))]
    for name in result.train_names:
        env = result.envelope(model, quantity, name) * yf
        if name == governing:
            ax.plot(speed, env, lw=1.0, alpha=0.9, ls="--", label=f"{model} {name} (governing)")
        else:
            ax.plot(speed, env, lw=0.6, alpha=0.5, color="0.6")


def plot_time_response(
    response,
    *,
    quantity: str = "acceleration",
    limits: bool = True,
    ax=None,
    **line_kwargs: Any,
):
    """Time history at each output point.

    Parameters
    ----------
    response : TimeResponse
        One passage.
    quantity : str
        ``"acceleration"`` or ``"displacement"``.
    limits : bool
        Draw the EN 1990 A2 deck-acceleration limits (±3.5 and ±5 m/s²) for accelerations.
    ax : matplotlib Axes, optional
        Axes to draw in.
    """
    ax = _axes(ax)
    y = getattr(response, quantity) * QUANTITIES[quantity][3]
    for i, x in enumerate(response.x_obs):
        ax.plot(response.t, y[i], lw=0.8, label=f"x = {x:g} m", **line_kwargs)
    if limits and quantity == "acceleration":
        for sign in (1, -1):
            ax.axhline(sign * ACC_LIMIT_BALLASTED, color="k", ls="--", lw=0.8)
            ax.axhline(sign * ACC_LIMIT_DIRECT_FASTENED, color="k", ls=":", lw=0.8)
    ax.set_xlabel(_label("time"))
    ax.set_ylabel(_label(quantity))
    ax.set_title(
        f"{response.bridge}, {response.train}, {response.model} at "
        f"{response.speed * KMH_PER_MS:.1f} km/h\n{_run_summary(response.info)}",
        fontsize=10,
    )
    ax.grid(True, alpha=0.3)
    if len(response.x_obs) <= 8:
        ax.legend(fontsize=8)
    return ax


def plot_modes(modes, *, n: int | None = None, ax=None, n_points: int = 401):
    """Mode shapes with their frequencies.

    Parameters
    ----------
    modes : ModeSet
        The modes.
    n : int, optional
        Number of modes to draw (default all).
    ax : matplotlib Axes, optional
        Axes to draw in.
    n_points : int
        Points along the deck.
    """
    ax = _axes(ax)
    x = np.linspace(0.0, modes.span, n_points)
    ph = modes.phi(x)
    for i in range(min(n or modes.n_modes, modes.n_modes)):
        ax.plot(x, ph[i], label=f"mode {i + 1}: {modes.f[i]:.2f} Hz")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel(_label("x"))
    ax.set_ylabel("mode shape [-]")
    ax.set_title(f"{modes.label or 'bridge'}: mode shapes")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return ax


def plot_passage(response, *, axs=None):
    """Displacement and acceleration histories of one passage, one panel each (with limits).

    Parameters
    ----------
    response : TimeResponse
        One passage.
    axs : pair of matplotlib Axes, optional
        Axes to draw in (default: a new figure with two panels sharing the time axis).
    """
    if axs is None:
        import matplotlib.pyplot as plt

        _, axs = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    plot_time_response(response, quantity="displacement", ax=axs[0])
    plot_time_response(response, quantity="acceleration", ax=axs[1])
    axs[1].set_title("")
    return axs
