"""Compatibility path: `modal_tbi.interaction` moved to `modal_tbi.solvers.interaction` (this name stays importable).

New code should import from the new place; nothing inside the package imports this module
(an import-linter contract keeps it so).
"""

from modal_tbi.solvers.interaction import (  # noqa: F401
    CoupledProblem,
    PeakResult,
    TBIPeaks,
    VehicleSystem,
    fixed_step,
    fixed_step_sweep,
    foh_coefficients,
    ivp,
)

__all__ = [
    "CoupledProblem",
    "PeakResult",
    "TBIPeaks",
    "VehicleSystem",
    "fixed_step",
    "fixed_step_sweep",
    "foh_coefficients",
    "ivp",
]
