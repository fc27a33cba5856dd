"""Closed-form response of a simply supported Euler-Bernoulli beam to moving forces.

Written independently of the package (no `modal_tbi` import).  Reference: L. Frýba, Vibration
of Solids and Structures under Moving Loads, 3rd ed., Thomas Telford 1999, ch. 1 (single moving
force on a simply supported beam), generalised to modal damping; a train is the sum of its
axles' single-force responses (linearity), delayed by a_j / v.
"""

from __future__ import annotations

import numpy as np

L, EI, MU = 10.0, 3.80312e9, 1.0e4  # ERRI D214 10 m beam


def single_force_closed_form(t, n, P, v, zeta, L=L, EI=EI, mu=MU):
    """Modal coordinate q_n, its velocity and acceleration for one force P entering at t = 0.

    Damped generalisation of Frýba's solution, written independently of the package: forced
    phase (0 <= t <= L/v) = particular solution of the sinusoidal modal force plus the
    homogeneous solution cancelling it at t = 0; free phase from the state at exit.
    """
    w = (n * np.pi / L) ** 2 * np.sqrt(EI / mu)
    Om = n * np.pi * v / L
    F0 = 2 * P / (mu * L)
    wd = w * np.sqrt(1 - zeta**2)
    D = (w**2 - Om**2) ** 2 + (2 * zeta * w * Om) ** 2
    a = F0 * (w**2 - Om**2) / D  # particular: a sin + b cos
    b = -F0 * 2 * zeta * w * Om / D
    C1 = -b
    C2 = (zeta * w * C1 - a * Om) / wd

    def forced(tt):
        e = np.exp(-zeta * w * tt)
        q = (
            a * np.sin(Om * tt)
            + b * np.cos(Om * tt)
            + e * (C1 * np.cos(wd * tt) + C2 * np.sin(wd * tt))
        )
        qd = (
            a * Om * np.cos(Om * tt)
            - b * Om * np.sin(Om * tt)
            + e * (-zeta * w) * (C1 * np.cos(wd * tt) + C2 * np.sin(wd * tt))
            + e * wd * (-C1 * np.sin(wd * tt) + C2 * np.cos(wd * tt))
        )
        return q, qd

    T = L / v
    t = np.asarray(t, dtype=float)
    q, qd = forced(np.minimum(t, T))
    qT, qdT = forced(np.array(T))
    tau = t - T
    e = np.exp(-zeta * w * tau)
    B = (qdT + zeta * w * qT) / wd
    qf = e * (qT * np.cos(wd * tau) + B * np.sin(wd * tau))
    qdf = e * (
        -zeta * w * (qT * np.cos(wd * tau) + B * np.sin(wd * tau))
        + wd * (-qT * np.sin(wd * tau) + B * np.cos(wd * tau))
    )
    free = t > T
    q = np.where(free, qf, q)
    qd = np.where(free, qdf, qd)
    force = np.where(free, 0.0, F0 * np.sin(Om * np.minimum(t, T)))
    qdd = force - 2 * zeta * w * qd - w**2 * q
    return q, qd, qdd


def train_acceleration(t, x, axles, P, v, zeta, n_modes, L=L, EI=EI, mu=MU):
    """Deck acceleration [m/s^2] at x [m] and times t [s] (t = 0: first axle enters) for
    equal axle loads P [N] at distances `axles` [m] behind the first, n_modes sine modes."""
    t = np.asarray(t, dtype=float)
    acc = np.zeros_like(t)
    for n in range(1, n_modes + 1):
        shape = np.sin(n * np.pi * x / L)
        for a in axles:
            tj = t - a / v
            on = tj >= 0
            qdd = np.zeros_like(t)
            qdd[on] = single_force_closed_form(tj[on], n, P, v, zeta, L, EI, mu)[2]
            acc += shape * qdd
    return acc
