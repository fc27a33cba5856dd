"""What every set of bridge modes provides to the solvers: the `ModeShapes` protocol.

The solvers (moving forces, interaction) see a bridge only through its modes: circular
frequencies, modal masses and damping ratios, the shapes and their first two derivatives along
the track line (the convective terms of the wheel motion need phi' and phi''), the segment
nodes where a shape's closed form changes, and the bending stiffness for internal forces.
The exact moving-force solver also needs each shape as a sum of exponentials on every segment
(`exp_terms`).  `modal_tbi.modes.chain.ModeSet` (closed-form segment chains) implements it;
tabulated shapes imported from an FE program will implement the same protocol.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


@runtime_checkable
class ModeShapes(Protocol):
    """Modes of a bridge along the track line, x in [0, span] [m].

    Attributes
    ----------
    omega : ndarray (n_modes,)
        Circular natural frequencies [rad/s], ascending.
    modal_mass : ndarray (n_modes,)
        Modal masses [kg] for the shapes as given (normalised to max |phi| = 1).
    damping_ratio : ndarray (n_modes,)
        Modal damping ratios [-].
    nodes : ndarray (n_seg + 1,)
        Points where the shapes' closed form changes (supports, segment ends) [m].
    """

    # read-only properties (not plain attributes): the track line's and rail path's modes
    # (`modes.approach.LineModes`) give them as properties
    @property
    def omega(self) -> FloatArray: ...

    @property
    def modal_mass(self) -> FloatArray: ...

    @property
    def damping_ratio(self) -> FloatArray: ...

    @property
    def nodes(self) -> FloatArray: ...

    @property
    def n_modes(self) -> int: ...

    @property
    def f(self) -> FloatArray: ...

    @property
    def span(self) -> float: ...

    def phi(self, x: ArrayLike) -> FloatArray:
        """Shapes at x: (n_modes, n_x) [-]."""

    def dphi(self, x: ArrayLike) -> FloatArray:
        """First derivatives at x: (n_modes, n_x) [1/m]."""

    def d2phi(self, x: ArrayLike) -> FloatArray:
        """Second derivatives at x: (n_modes, n_x) [1/m^2]."""

    def EI(self, x: ArrayLike) -> FloatArray:
        """Bending stiffness at x: (n_x,) [N m^2]."""

    def exp_terms(self):
        """Shapes as exponential sums per segment (see `ModeSet.exp_terms`)."""

    def subset(self, n: int) -> ModeShapes:
        """The first n modes."""

    def with_damping(self, damping_ratio: ArrayLike) -> ModeShapes:
        """A copy with other damping ratios."""
