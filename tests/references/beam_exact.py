"""Non-FE references for Euler-Bernoulli beam modes, written independently of ``modal_tbi``.

* `mp_transfer`, `mp_frequency_determinant`, `mp_frequencies`: a transfer-matrix solution in
  ``mpmath`` arithmetic (Krylov-Duncan functions per uniform segment, 2 x 2 boundary
  determinant, secant iteration) for a beam on end springs with end masses (point or spread
  over an end segment), the `fe.End` support description;
* `clamped_roots`, `clamped_shape`: the classical clamped-clamped and clamped-free solutions
  (Blevins, *Formulas for Natural Frequency and Mode Shape*, table 8-1).
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
from scipy import optimize

from .fe import End


def mp_transfer(beta, ell):
    """Exact transfer matrix of y = (w, w', w'', w''') over a uniform segment with
    w'''' = beta^4 w (Krylov-Duncan functions), in mpmath arithmetic."""
    z = beta * ell
    ch, sh, c, s = mpmath.cosh(z), mpmath.sinh(z), mpmath.cos(z), mpmath.sin(z)
    k1, k2, k3, k4 = (ch + c) / 2, (sh + s) / 2, (ch - c) / 2, (sh - s) / 2
    b = beta
    return mpmath.matrix(
        [
            [k1, k2 / b, k3 / b**2, k4 / b**3],
            [b * k4, k1, k2 / b, k3 / b**2],
            [b**2 * k3, b * k4, k1, k2 / b],
            [b**3 * k2, b**2 * k3, b * k4, k1],
        ]
    )


def _end_point_mass(end: End) -> float:
    return end.mass if end.mass_length == 0 else 0.0


def mp_frequency_determinant(span: float, EI: float, mu: float, left: End, right: End, omega):
    """Frequency determinant of the beam by transfer matrices (mpmath, current precision).

    Boundary conditions (variation of the energy with springs and end point masses m_p):
    x = 0: EI w'' = k_phi w', EI w''' = -(k_v - m_p omega^2) w;
    x = L: EI w'' = -k_phi w', EI w''' = (k_v - m_p omega^2) w;
    a rigid DOF replaces its condition by w = 0 or w' = 0. A spread end mass is extra mass per
    length on its end segment.
    """
    EI, omega = mpmath.mpf(EI), mpmath.mpf(omega)
    a, b = left.mass_length, right.mass_length
    segments = [(span - a - b, mu)]
    if a > 0:
        segments.insert(0, (a, mu + left.mass / a))
    if b > 0:
        segments.append((b, mu + right.mass / b))
    T = mpmath.eye(4)
    for ell, m in segments:
        T = mp_transfer((m * omega**2 / EI) ** mpmath.mpf(0.25), mpmath.mpf(ell)) * T
    rows = []
    for u0, u1 in ((1, 0), (0, 1)):  # two independent states satisfying the left conditions
        if math.isinf(left.k_v):
            w, w3 = 0, u0
        else:
            w, w3 = u0, -(left.k_v - _end_point_mass(left) * omega**2) * u0 / EI
        if math.isinf(left.k_phi):
            w1, w2 = 0, u1
        else:
            w1, w2 = u1, left.k_phi * u1 / EI
        y = T * mpmath.matrix([w, w1, w2, w3])
        if math.isinf(right.k_v):
            r_v = y[0]
        else:
            r_v = EI * y[3] - (right.k_v - _end_point_mass(right) * omega**2) * y[0]
        r_phi = y[1] if math.isinf(right.k_phi) else EI * y[2] + right.k_phi * y[1]
        rows.append((r_v, r_phi))
    return rows[0][0] * rows[1][1] - rows[0][1] * rows[1][0]


def mp_frequencies(
    span: float, EI: float, mu: float, left: End, right: End, starts, dps: int = 50
) -> np.ndarray:
    """Natural frequencies [rad/s] by the secant method on the `dps`-digit transfer-matrix
    determinant, one root per start value (started at it and 1e-6 above it); converged to
    |d omega| < 1e-30 omega. Good starts (e.g. FE frequencies) are the caller's business."""
    out = []
    with mpmath.workdps(dps):

        def det(w):
            return mp_frequency_determinant(span, EI, mu, left, right, w)

        for w_start in starts:
            w0, w1 = mpmath.mpf(w_start), mpmath.mpf(w_start) * (1 + mpmath.mpf(1e-6))
            f0, f1 = det(w0), det(w1)
            for _ in range(60):
                if f1 == f0:
                    break
                w0, w1 = w1, w1 - f1 * (w1 - w0) / (f1 - f0)
                f0, f1 = f1, det(w1)
                if abs(w1 - w0) < mpmath.mpf(10) ** -30 * abs(w1):
                    break
            else:  # pragma: no cover
                raise RuntimeError(f"secant did not converge near {w_start} rad/s")
            out.append(float(w1))
    return np.array(out)


def clamped_roots(sign: float, count: int) -> np.ndarray:
    """Roots beta L of cos(z) cosh(z) = sign (+1 clamped-clamped, -1 clamped-free)."""
    roots = []
    for k in range(count):
        guess = (k + 1.5) * np.pi if sign > 0 else (k + 0.5) * np.pi
        roots.append(
            optimize.brentq(
                lambda z: np.cos(z) - sign / np.cosh(z), guess - 1.2, guess + 1.2, xtol=1e-15
            )
        )
    return np.array(roots)


def clamped_shape(z: float, s: np.ndarray, sign: float) -> tuple[np.ndarray, np.ndarray]:
    """Classical shape phi = cosh zs - cos zs - sigma (sinh zs - sin zs) and d phi / ds for
    clamped-clamped (sign = +1) or clamped-free (sign = -1), s = x / L, z = beta L.

    Normalised so that int_0^1 phi^2 ds = 1. Written with e^{z(s-1)} and e^{-zs} (bounded)
    instead of cosh - sigma sinh, which cancels catastrophically for z > 20.
    """
    e1, e2 = np.exp(-z), np.exp(-2 * z)
    if sign > 0:  # sigma = (cosh z - cos z) / (sinh z - sin z)
        sigma = (1 - 2 * e1 * np.cos(z) + e2) / (1 - 2 * e1 * np.sin(z) - e2)
        grow = (np.cos(z) - np.sin(z) - e1) / (1 - e2 - 2 * np.sin(z) * e1)
    else:  # sigma = (cosh z + cos z) / (sinh z + sin z)
        sigma = (1 + 2 * e1 * np.cos(z) + e2) / (1 + 2 * e1 * np.sin(z) - e2)
        grow = (np.sin(z) - np.cos(z) - e1) / (1 - e2 + 2 * np.sin(z) * e1)
    # cosh zs - sigma sinh zs = grow e^{z(s-1)} + (1 + sigma)/2 e^{-zs}, grow = (1-sigma) e^z / 2
    up, down = grow * np.exp(z * (s - 1)), 0.5 * (1 + sigma) * np.exp(-z * s)
    phi = up + down - np.cos(z * s) + sigma * np.sin(z * s)
    dphi = z * (up - down + np.sin(z * s) + sigma * np.cos(z * s))
    return phi, dphi
