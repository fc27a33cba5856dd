"""Bridge modes: the `ModeShapes` protocol the solvers use and its implementations.

- ``base``: the `ModeShapes` protocol (frequencies, modal masses, damping, shapes, EI)
- ``modeset``: `ModeSet`, natural modes in the segment basis (frequencies, masses, shapes)
- ``chain``: exact Euler–Bernoulli segment chains and their modes, Wittrick–Williams root count
- ``table``: tabulated (FE) mode shapes fitted as a `ModeSet` in the segment basis (`fit_table`)
- ``approach``: the track line: shapes continued over the approaches where a deck end moves
- ``rail``: the rail path: the rails' image of each shape over the deck ends and joints
"""

from .base import ModeShapes
from .chain import (
    KRYLOV_Z,
    BeamChain,
    krylov,
    krylov_end_matrix,
    modal_masses,
    modes_of_chain,
    natural_frequencies,
)
from .modeset import ModeSet

__all__ = [
    "KRYLOV_Z",
    "BeamChain",
    "ModeSet",
    "ModeShapes",
    "krylov",
    "krylov_end_matrix",
    "modal_masses",
    "modes_of_chain",
    "natural_frequencies",
]
