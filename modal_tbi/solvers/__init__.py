"""Solvers on modal coordinates.

- ``events``: the speed-independent axle events
- ``moving_forces``: the exact closed-form moving-force solution, vectorised over speeds
- ``peaks``: exact peak search in time; free-vibration peaks
- ``peak_result``: `PeakResult`, the one result type of every solver
- ``vehicle_models``: the one registry of vehicle models (MF, MM, QC, SIM, RB1, RB2)
- ``_compiled``: optional numba kernels of the exact moving-force path (numpy stays reference)
- ``interaction/``: the coupled train–bridge problem, its integrators and the vehicle systems
"""

from .events import Events, build_events
from .moving_forces import ModalSolution, solve_modal, time_history
from .peak_result import PeakResult
from .peaks import PeakSearch, free_vibration_peaks, peaks
from .vehicle_models import MODELS, TBI_MODELS, VEHICLE_MODELS, VehicleModel, get_vehicle_model

__all__ = [
    "VEHICLE_MODELS",
    "MODELS",
    "TBI_MODELS",
    "Events",
    "VehicleModel",
    "ModalSolution",
    "PeakResult",
    "PeakSearch",
    "build_events",
    "free_vibration_peaks",
    "get_vehicle_model",
    "peaks",
    "solve_modal",
    "time_history",
]
