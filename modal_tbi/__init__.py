"""modal_tbi: railway bridge dynamics under trains by modal superposition.

SI units throughout the API (m, s, kg, N; speeds in m/s; damping as fractions).

Subpackages by layer, lowest first (a module imports only from layers below it; the
import-linter contract in ``pyproject.toml`` enforces it): ``units``, ``errors``,
``_validate``, ``_toml``, ``_generated``, ``codes``, ``stats`` · ``modes`` · ``bridges``,
``trains`` · ``excitation`` · ``solvers`` · ``results`` · ``analysis`` · ``studies`` ·
``plotting`` · ``cli``.
"""

from ._version import __version__
from .analysis import AnalysisOptions, load_effects, simulate, sweep
from .bridges import (
    ContinuousBeam,
    ModalTable,
    SimplySupportedBeam,
    SpanSeries,
    SpringSupportedBeam,
    Support,
    list_bridges,
    load_bridge,
)
from .errors import (
    DataFileError,
    InvalidModelError,
    ModalTBIError,
    SolverError,
    UnknownNameError,
)
from .modes import ModeSet
from .results import Peak, RunInfo, SweepResult, TimeResponse
from .results.design import CheckResult
from .studies.check import check
from .studies.damping_fit import DampingFit, fit_additional_damping
from .trains import (
    Train,
    TrainSet,
    Vehicle,
    VehicleData,
    freight_train,
    hslm_a,
    hslm_a_set,
    ice2,
    list_trains,
    load_train,
    regular_train,
)

__all__ = [
    "AnalysisOptions",
    "CheckResult",
    "ContinuousBeam",
    "check",
    "DampingFit",
    "fit_additional_damping",
    "DataFileError",
    "InvalidModelError",
    "ModalTBIError",
    "ModeSet",
    "Peak",
    "RunInfo",
    "SimplySupportedBeam",
    "SpanSeries",
    "ModalTable",
    "SolverError",
    "SpringSupportedBeam",
    "Support",
    "SweepResult",
    "TimeResponse",
    "Train",
    "TrainSet",
    "UnknownNameError",
    "Vehicle",
    "VehicleData",
    "__version__",
    "freight_train",
    "hslm_a",
    "hslm_a_set",
    "ice2",
    "list_bridges",
    "list_trains",
    "load_bridge",
    "load_train",
    "regular_train",
    "load_effects",
    "simulate",
    "sweep",
]
