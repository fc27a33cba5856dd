"""Statistics for studies: two-level factorial designs, effects and Lenth's method (`doe`).

Monte Carlo statistics of random track irregularities join here.
"""

from .doe import (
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

__all__ = [
    "FractionalDesign",
    "Lenth",
    "effect_columns",
    "estimate_effects",
    "fractional_factorial",
    "full_factorial",
    "half_normal_scores",
    "lenth",
    "predict",
]
