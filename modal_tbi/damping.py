"""Compatibility path: `modal_tbi.damping` moved to `modal_tbi.studies.damping_fit` (this name stays importable).

New code should import from the new place; nothing inside the package imports this module
(an import-linter contract keeps it so).
"""

from modal_tbi.studies.damping_fit import (  # noqa: F401
    CRITERIA,
    MAX_ORDER,
    RESONANCE_TOL,
    DampingFit,
    ResonanceFit,
    fit_additional_damping,
)
from modal_tbi.trains import (  # noqa: F401
    characteristic_length,
)

__all__ = [
    "CRITERIA",
    "DampingFit",
    "MAX_ORDER",
    "RESONANCE_TOL",
    "ResonanceFit",
    "characteristic_length",
    "fit_additional_damping",
]
