"""Compatibility path: `modal_tbi.moving_forces` moved to `modal_tbi.solvers.moving_forces`, `.events` and `.peaks` (this name stays importable).

New code should import from the new place; nothing inside the package imports this module
(an import-linter contract keeps it so).
"""

from modal_tbi.solvers.events import (  # noqa: F401
    Events,
    build_events,
)
from modal_tbi.solvers.moving_forces import (  # noqa: F401
    MAX_SAMPLES,
    ComplexArray,
    ModalSolution,
    solve_modal,
    time_history,
)
from modal_tbi.solvers.peaks import (  # noqa: F401
    PeakResult,
    PeakSearch,
    TBIPeaks,
    free_vibration_peaks,
    parabolic_peak,
    peaks,
)

__all__ = [
    "ComplexArray",
    "Events",
    "MAX_SAMPLES",
    "ModalSolution",
    "PeakResult",
    "PeakSearch",
    "TBIPeaks",
    "build_events",
    "free_vibration_peaks",
    "parabolic_peak",
    "peaks",
    "solve_modal",
    "time_history",
]
