"""`ModeSet`: natural modes in the segment basis of `chain` (exact Euler–Bernoulli segments),
with their frequencies, modal masses and damping, evaluated anywhere on the deck.

On segment ``s`` a shape is ``a cos(beta_s xi) + b sin(beta_s xi) + c exp(-beta_s xi) +
d exp(-beta_s (l_s - xi))`` (``xi = x - x_s``); `modes_of_chain` (module `chain`) and
`modes.table.fit_table` build one.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidModelError

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class ModeSet:
    """Natural modes of a beam, normalised to ``max |phi| = 1`` over the deck.

    Attributes
    ----------
    omega : ndarray, shape (n_modes,)
        Circular natural frequencies [rad/s], ascending.
    modal_mass : ndarray, shape (n_modes,)
        ``int mu phi^2 dx + sum m_p phi(x_p)^2`` [kg] (end masses included).
    damping_ratio : ndarray, shape (n_modes,)
        Modal damping ratio [-] (fraction, 0.01 = 1 %).
    nodes : ndarray, shape (n_seg + 1,)
        Segment boundaries [m]; ``nodes[-1]`` is the span.
    beta : ndarray, shape (n_modes, n_seg)
        Wavenumber of each mode on each segment [1/m].
    coeffs : ndarray, shape (n_modes, n_seg, 4)
        Coefficients of the scaled basis [cos, sin, exp(-beta xi), exp(-beta (l - xi))].
    mass_per_length : ndarray, shape (n_seg,)
        Segment masses per length [kg/m].
    point_masses : tuple of (x, m)
        Lumped masses [m], [kg] included in the modal mass.
    bending_stiffness : ndarray, shape (n_seg,), optional
        EI of each segment [N m^2] (for internal forces; None if not known).
    """

    omega: FloatArray
    modal_mass: FloatArray
    damping_ratio: FloatArray
    nodes: FloatArray
    beta: FloatArray
    coeffs: FloatArray
    mass_per_length: FloatArray
    point_masses: tuple[tuple[float, float], ...] = ()
    label: str = field(default="")
    bending_stiffness: FloatArray | None = None

    @property
    def n_modes(self) -> int:
        return int(self.omega.size)

    @property
    def f(self) -> FloatArray:
        """Natural frequencies [Hz]."""
        return self.omega / (2 * np.pi)

    @property
    def span(self) -> float:
        return float(self.nodes[-1])

    def _positions(self, x: ArrayLike) -> FloatArray:
        """`x` as a 1-D array of points on the deck (NaN and points off the deck raise)."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        if not np.all((x >= -1e-9 * self.span) & (x <= self.span * (1 + 1e-9))):
            raise InvalidModelError(
                f"x={x.min():g}..{x.max():g} m is outside the deck: give points in [0, {self.span:g}] m"
            )
        return x

    def _eval(self, x: ArrayLike, order: int) -> FloatArray:
        x = self._positions(x)
        seg = np.clip(np.searchsorted(self.nodes, x, side="right") - 1, 0, len(self.nodes) - 2)
        xi = x - self.nodes[seg]
        ell = np.diff(self.nodes)[seg]
        b = self.beta[:, seg]  # (n_modes, n_x)
        c = self.coeffs[:, seg, :]  # (n_modes, n_x, 4)
        bx = b * xi
        cs, sn = np.cos(bx), np.sin(bx)
        e1 = np.exp(-bx)
        e2 = np.exp(-b * (ell - xi))
        bo = b**order
        if order == 0:
            terms = (cs, sn, e1, e2)
        elif order == 1:
            terms = (-sn, cs, -e1, e2)
        elif order == 2:
            terms = (-cs, -sn, e1, e2)
        elif order == 3:
            terms = (sn, -cs, -e1, e2)
        else:  # pragma: no cover
            raise ValueError(order)
        val = sum(c[..., k] * terms[k] for k in range(4))
        return bo * val

    def EI(self, x: ArrayLike) -> FloatArray:
        """Bending stiffness at `x` [N m^2]; shape (n_x,)."""
        if self.bending_stiffness is None:
            raise InvalidModelError(
                f"modes {self.label!r}: no bending stiffness is stored: build them from a bridge"
            )
        x = self._positions(x)
        seg = np.clip(np.searchsorted(self.nodes, x, side="right") - 1, 0, len(self.nodes) - 2)
        return np.asarray(self.bending_stiffness, dtype=float)[seg]

    def phi(self, x: ArrayLike) -> FloatArray:
        """Mode shapes at `x` [m]; shape (n_modes, n_x), dimensionless."""
        return self._eval(x, 0)

    def dphi(self, x: ArrayLike) -> FloatArray:
        """First derivative d phi/dx at `x` [1/m]; shape (n_modes, n_x)."""
        return self._eval(x, 1)

    def d2phi(self, x: ArrayLike) -> FloatArray:
        """Second derivative at `x` [1/m^2]; shape (n_modes, n_x)."""
        return self._eval(x, 2)

    def d3phi(self, x: ArrayLike) -> FloatArray:
        """Third derivative at `x` [1/m^3]; shape (n_modes, n_x) (the shear's shape)."""
        return self._eval(x, 3)

    def exp_terms(self) -> tuple[NDArray[np.complex128], NDArray[np.complex128], NDArray[np.bool_]]:
        """Mode shapes as sums of complex exponentials, for the exact moving-force solver.

        On segment ``s`` (``xi = x - x_s``, length ``l_s``)::

            phi_n(x) = Re sum_k C[n, s, k] exp(lam[n, s, k] (xi - r_k)),  r_k = l_s if at_end[k] else 0

        with ``k = 0`` the oscillatory term (``lam = i beta``, ``C = a - i b``), ``k = 1`` the
        decaying ``exp(-beta xi)`` and ``k = 2`` the growing term referenced at the segment end,
        so every term has modulus at most ``|C|`` on its segment.

        Returns
        -------
        lam : complex ndarray (n_modes, n_seg, 3) [1/m]
        C : complex ndarray (n_modes, n_seg, 3) [-]
        at_end : bool ndarray (3,)
        """
        b = self.beta
        lam = np.stack([1j * b, -b + 0j, b + 0j], axis=-1)
        C = np.stack(
            [
                self.coeffs[..., 0] - 1j * self.coeffs[..., 1],
                self.coeffs[..., 2] + 0j,
                self.coeffs[..., 3] + 0j,
            ],
            axis=-1,
        )
        return lam, C, np.array([False, False, True])

    def subset(self, n: int) -> ModeSet:
        """The first `n` modes."""
        return replace(
            self,
            omega=self.omega[:n],
            modal_mass=self.modal_mass[:n],
            damping_ratio=self.damping_ratio[:n],
            beta=self.beta[:n],
            coeffs=self.coeffs[:n],
        )

    def select(self, mask: ArrayLike) -> ModeSet:
        """The modes where `mask` (n_modes,) is True."""
        m = np.asarray(mask, dtype=bool)
        return replace(
            self,
            omega=self.omega[m],
            modal_mass=self.modal_mass[m],
            damping_ratio=self.damping_ratio[m],
            beta=self.beta[m],
            coeffs=self.coeffs[m],
        )

    def with_damping(self, damping_ratio: ArrayLike) -> ModeSet:
        """A copy with other modal damping ratios [-]: one value, or one per mode."""
        try:
            z = np.broadcast_to(np.asarray(damping_ratio, dtype=float), self.omega.shape).copy()
        except ValueError:
            raise InvalidModelError(
                f"damping_ratio has shape {np.shape(damping_ratio)}: give one value or one per "
                f"mode ({self.n_modes})"
            ) from None
        return replace(self, damping_ratio=z)
