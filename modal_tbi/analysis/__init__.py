"""Public analyses: one passage (`simulate`) and speed sweeps (`sweep`).

Vehicle models: ``"MF"`` (moving forces, exact closed form) and the interaction models
``"MM"``, ``"QC"``, ``"SIM"``, ``"RB1"``, ``"RB2"`` (see `modal_tbi.solvers.vehicle_models`).  Both analyses
take a track ``irregularity`` for the interaction models (`modal_tbi.excitation`).

- ``options``: `AnalysisOptions`, the settings every analysis shares (one default each)
- ``setup``: bridge, modes, damping and output points shared by every analysis; input checks
- ``solve``: the one dispatch from a vehicle model (`solvers.vehicle_models`) to its solver
- ``simulate``: one passage at one speed: time history and exact peaks
- ``sweep``: speed sweeps: peaks per speed, train and vehicle model; the time-step check
- ``refine``: adaptive refinement in speed of every local maximum of a sweep (``refine=True``)
- ``load_effects``: bending moments, shears and deflections by the mode-acceleration method
- ``speeds``: ``START:STOP:STEP`` / ``V1,V2,...`` speed text in km/h -> m/s; default speed bands
"""

from .._limits import Limits
from ..errors import AccuracyWarning, ContactLossWarning, PlausibilityWarning, SpeedRangeEdgeWarning
from ..solvers.vehicle_models import MODELS
from .load_effects import load_effects
from .options import TBI_METHODS, AnalysisOptions
from .setup import DECK_POINTS, Setup, setup
from .simulate import simulate
from .speeds import parse_range, parse_speeds
from .sweep import sweep

__all__ = [
    "AnalysisOptions",
    "load_effects",
    "DECK_POINTS",
    "MODELS",
    "TBI_METHODS",
    "AccuracyWarning",
    "ContactLossWarning",
    "Limits",
    "PlausibilityWarning",
    "SpeedRangeEdgeWarning",
    "Setup",
    "parse_range",
    "parse_speeds",
    "setup",
    "simulate",
    "sweep",
]
