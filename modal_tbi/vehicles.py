"""Compatibility path: `modal_tbi.vehicles` moved to `modal_tbi.solvers.interaction.vehicles` (builders) and `modal_tbi.solvers.load_models` (registry) (this name stays importable).

New code should import from the new place; nothing inside the package imports this module
(an import-linter contract keeps it so).
"""

from modal_tbi.solvers.interaction.vehicles import (  # noqa: F401
    TWO_LAYER_FIELDS,
    VehicleSystem,
    assemble,
    rb2_car_frequencies,
)
from modal_tbi.solvers.load_models import (  # noqa: F401
    TBI_MODELS,
    build_vehicle_system,
)

__all__ = [
    "TBI_MODELS",
    "TWO_LAYER_FIELDS",
    "VehicleSystem",
    "assemble",
    "build_vehicle_system",
    "rb2_car_frequencies",
]
