"""Solvers on modal coordinates.

- ``events``: the speed-independent axle events
- ``moving_forces``: the exact closed-form moving-force solution, vectorised over speeds
- ``peaks``: exact peak search in time; free-vibration peaks
- ``peak_result``: `PeakResult`, the one result type of every solver
- ``load_models``: the one registry of load models (MF, MM, QC, SIM, RB1, RB2)
- ``_compiled``: optional numba kernels of the exact moving-force path (numpy stays reference)
- ``interaction/``: the coupled train–bridge problem, its integrators and the vehicle systems
"""

from .events import Events, build_events
from .load_models import LOAD_MODELS, MODELS, TBI_MODELS, LoadModel, get_load_model
from .moving_forces import ModalSolution, solve_modal, time_history
from .peak_result import PeakResult
from .peaks import PeakSearch, free_vibration_peaks, peaks

__all__ = [
    "LOAD_MODELS",
    "MODELS",
    "TBI_MODELS",
    "Events",
    "LoadModel",
    "ModalSolution",
    "PeakResult",
    "PeakSearch",
    "build_events",
    "free_vibration_peaks",
    "get_load_model",
    "peaks",
    "solve_modal",
    "time_history",
]
