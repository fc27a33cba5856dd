"""Result objects: typed attributes in SI units; unit conversion only in their writers.

`.plot()` delegates lazily to `modal_tbi.plotting` (the declared upward imports of this layer,
in `responses` and `monte_carlo`).

- ``responses``: `TimeResponse`, `SweepResult`, `ModelSweep`, `Peak`, `RefinedPeak`, `RunInfo`
- ``load_effects``: `LoadEffects`: moments, shears, deflections and dynamic factors over speeds
- ``design``: `CheckResult` of the EN 1991-2 / EN 1990 A2 design check, its JSON contract
- ``monte_carlo``: `MonteCarloResult` of a Monte Carlo study over random track profiles
"""

from .load_effects import LoadEffects
from .responses import ModelSweep, Peak, RefinedPeak, RunInfo, SweepResult, TimeResponse

__all__ = [
    "LoadEffects",
    "ModelSweep",
    "Peak",
    "RefinedPeak",
    "RunInfo",
    "SweepResult",
    "TimeResponse",
]
