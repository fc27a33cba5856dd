"""Bridge modes: the `ModeShapes` protocol the solvers use (`base`) and its closed-form
segment-chain implementation (`chain`: exact Euler–Bernoulli segments, Wittrick–Williams
root count).  Tabulated FE shapes join here as another implementation.
"""

from .base import ModeShapes
from .chain import (
    KRYLOV_Z,
    BeamChain,
    ModeSet,
    krylov,
    krylov_end_matrix,
    modal_masses,
    modes_of_chain,
    natural_frequencies,
)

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
