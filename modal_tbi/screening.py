"""Compatibility path: `modal_tbi.screening` moved to `modal_tbi.stats.doe` (designs, effects, Lenth) and `modal_tbi.studies.factorial` (screening) (this name stays importable).

New code should import from the new place; nothing inside the package imports this module
(an import-linter contract keeps it so).
"""

from modal_tbi.stats.doe import (  # noqa: F401
    LETTERS,
    FractionalDesign,
    Lenth,
    effect_columns,
    estimate_effects,
    fractional_factorial,
    full_factorial,
    half_normal_scores,
    lenth,
    predict,
)
from modal_tbi.studies.factorial import (  # noqa: F401
    BRIDGE_PARAMETERS,
    QUALITATIVE,
    RESPONSES,
    TRAIN_PARAMETERS,
    VEHICLE_PARAMETERS,
    Factor,
    ScreeningResult,
    screen,
    screen_from_toml,
)

__all__ = [
    "BRIDGE_PARAMETERS",
    "Factor",
    "FractionalDesign",
    "LETTERS",
    "Lenth",
    "QUALITATIVE",
    "RESPONSES",
    "ScreeningResult",
    "TRAIN_PARAMETERS",
    "VEHICLE_PARAMETERS",
    "effect_columns",
    "estimate_effects",
    "fractional_factorial",
    "full_factorial",
    "half_normal_scores",
    "lenth",
    "predict",
    "screen",
    "screen_from_toml",
]
