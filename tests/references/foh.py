"""Reference for the exact first-order-hold propagation of a damped mode: the matrix
exponential of the augmented system (Van Loan's construction), by `scipy.linalg.expm`."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import expm

FloatArray = NDArray[np.float64]


def foh_coefficients_expm(omega: FloatArray, zeta: FloatArray, dt: FloatArray):
    """Reference for `modal_tbi.solvers.interaction.foh_coefficients` by the matrix exponential of the augmented system."""
    n_v, n_m = dt.size, omega.size
    Phi = np.empty((n_v, n_m, 2, 2))
    Ga = np.empty((n_v, n_m, 2))
    Gb = np.empty((n_v, n_m, 2))
    for m in range(n_m):
        A = np.array([[0.0, 1.0], [-(omega[m] ** 2), -2 * zeta[m] * omega[m]]])
        for i, hh in enumerate(dt):
            E = np.zeros((4, 4))
            E[:2, :2] = A * hh
            E[:2, 2] = [0.0, hh]
            E[2, 3] = 1.0
            X = expm(E)
            Phi[i, m] = X[:2, :2]
            Ga[i, m] = X[:2, 2]
            Gb[i, m] = X[:2, 3]
    return Phi, Ga, Gb
