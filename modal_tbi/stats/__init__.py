"""Statistics for studies.

- ``doe``: two-level full and fractional factorial designs, effects, aliases, Lenth's method
- ``montecarlo``: Monte Carlo sample statistics: mean, deviation, fractile, their intervals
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
