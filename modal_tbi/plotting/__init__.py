"""Figures: the only subpackage that imports matplotlib (lazily, inside the functions).

Every function accepts an optional `ax`, returns the Axes, never calls ``plt.show()`` and never
writes files (`save` is for the command line); units for display come from `units.QUANTITIES`.

- ``base``: shared helpers: axes creation, labels from `units.QUANTITIES`, `save`
- ``responses``: sweep envelopes with the EN limits, time histories, passages, mode shapes
- ``studies``: damping fit and curve, factorial effects, span sweeps, Monte Carlo
- ``report``: the design check's self-contained HTML report and its figures
"""

from .base import save
from .report import check_report_html, plot_check_acceleration, plot_check_dynamic_factors
from .responses import plot_modes, plot_passage, plot_sweep, plot_time_response
from .studies import (
    plot_damping_curve,
    plot_damping_fit,
    plot_half_normal,
    plot_interaction,
    plot_marginal_means,
    plot_monte_carlo,
    plot_normal,
    plot_span_sweep,
)

__all__ = [
    "check_report_html",
    "plot_check_acceleration",
    "plot_check_dynamic_factors",
    "plot_damping_curve",
    "plot_damping_fit",
    "plot_half_normal",
    "plot_interaction",
    "plot_marginal_means",
    "plot_modes",
    "plot_monte_carlo",
    "plot_normal",
    "plot_passage",
    "plot_span_sweep",
    "plot_sweep",
    "plot_time_response",
    "save",
]
