"""Shared helpers of the figures: axes creation, labels from `units.QUANTITIES`, saving."""

from __future__ import annotations

from ..units import QUANTITIES


def axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(8, 4.5))
    return ax


def label(q: str) -> str:
    long_name, _, disp_unit, _ = QUANTITIES[q]
    return f"{long_name} [{disp_unit}]"


def save(ax, path) -> None:
    """Save the figure holding `ax` (used by the CLI; the library itself never saves)."""
    fig = ax.figure
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    import matplotlib.pyplot as plt

    plt.close(fig)
