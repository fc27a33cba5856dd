"""Solvers on modal coordinates.

- `events`: the speed-independent axle events;
- `moving_forces`: the exact closed-form moving-force solution, vectorised over speeds;
- `peaks`: peak search over time on exact solutions; `PeakResult`, the result type of every
  solver; the exact free-vibration peaks after the train has left;
- `interaction`: the coupled train–bridge problem, its fixed-step and ivp integrators and the
  vehicle systems;
- `load_models`: the one registry of load models (MF, MM, QC, SIM, RB1, RB2).
"""

from .events import Events, build_events
from .load_models import LOAD_MODELS, MODELS, TBI_MODELS, LoadModel, get_load_model
from .moving_forces import ModalSolution, solve_modal, time_history
from .peaks import PeakResult, PeakSearch, free_vibration_peaks, peaks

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
