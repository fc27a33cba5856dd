"""Finite-element references for the tests: Euler-Bernoulli beams by Hermite cubic elements.

Written independently of ``modal_tbi`` (no package code is imported) and shared by every test
that needs an FE beam:

* `HERMITE_K`, `HERMITE_M`, `assemble`: Hermite cubic beam elements with the consistent mass
  matrix, the exact integrals of the cubic shape functions for a uniform element (e.g.
  Przemieniecki, *Theory of Matrix Structural Analysis*, 1968; Cook et al., *Concepts and
  Applications of FEA*, ch. 16), assembled over a mesh;
* `End`, `FEModes`, `fe_modes`: the modes of a beam on translational / rotational end springs
  with end masses (point or spread), improved against rounding by inverse iteration and a
  Rayleigh-Ritz step on the bending energy at Gauss points (used by
  ``tests/verification/test_modes_fe.py``, whose docstring derives its accuracy);
* `PinnedBeam`, `pinned_beam`, `FEPassage`, `sprung_mass_passage`: a pinned-pinned FE beam
  crossed by a sprung mass (no loss of contact), integrated by Newmark's average-acceleration
  rule on the coupled system, optionally on the beam's lowest FE modes (used by
  ``tests/verification/test_yang_wu_2001.py``, whose docstring gives the equations and the
  convergence study);
* `sampled_peak`: max |y| of a sampled signal refined by the parabola through the samples
  around the largest one.

FE error of Hermite cubics with consistent mass: omega_h / omega - 1 ~ (beta h)^4 / 1440
(``beta`` the wavenumber, ``h`` the element length); modal masses ~ (beta h)^4 / 360.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import scipy.linalg as sla

# Hermite cubic element on [0, h], DOFs (w1, h*theta1, w2, h*theta2), unit EI and mu:
# K_e = EI/h^3 * HERMITE_K, M_e = mu h * HERMITE_M (exact integrals of the cubic shape functions).
HERMITE_K = np.array(
    [[12, 6, -12, 6], [6, 4, -6, 2], [-12, -6, 12, -6], [6, 2, -6, 4]], dtype=float
)
HERMITE_M = (
    np.array(
        [[156, 22, 54, -13], [22, 4, 13, -3], [54, 13, 156, -22], [-13, -3, -22, 4]], dtype=float
    )
    / 420.0
)
# Second derivatives (d^2/dxi^2) of the shape functions at the two Gauss points of [0, 1]; the
# curvature is linear on an element, so two points integrate EI w''^2 exactly.
_GAUSS = np.array([0.5 - 0.5 / math.sqrt(3.0), 0.5 + 0.5 / math.sqrt(3.0)])
_B2 = np.stack([-6 + 12 * _GAUSS, -4 + 6 * _GAUSS, 6 - 12 * _GAUSS, -2 + 6 * _GAUSS], axis=1)


def assemble(h: np.ndarray, EI: float, mu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Global stiffness and consistent mass matrices of a chain of Hermite elements.

    ``h`` (n_el,) element lengths [m], ``mu`` (n_el,) or scalar mass per length [kg/m]; DOFs
    (w_i, theta_i) per node, 2 (n_el + 1) in all, no boundary conditions applied.
    """
    h = np.asarray(h, dtype=float)
    mu = np.broadcast_to(np.asarray(mu, dtype=float), h.shape)
    n_el = h.size
    T = np.stack([np.ones_like(h), h, np.ones_like(h), h], axis=1)  # (w, h theta) -> (w, theta)
    TT = T[:, :, None] * T[:, None, :]
    Ke = (EI / h**3)[:, None, None] * HERMITE_K * TT
    Me = (mu * h)[:, None, None] * HERMITE_M * TT
    nd = 2 * (n_el + 1)
    dofs = 2 * np.arange(n_el)[:, None] + np.arange(4)
    rows = np.broadcast_to(dofs[:, :, None], (n_el, 4, 4))
    cols = np.broadcast_to(dofs[:, None, :], (n_el, 4, 4))
    K = np.zeros((nd, nd))
    M = np.zeros((nd, nd))
    np.add.at(K, (rows, cols), Ke)
    np.add.at(M, (rows, cols), Me)
    return K, M


# ---------------------------------------------------------------------------------------------
# Modes of a beam on end springs with end masses
# ---------------------------------------------------------------------------------------------


class End(NamedTuple):
    """Support data, the same meaning as `modal_tbi.bridges.Support` (SI units)."""

    k_v: float = math.inf  # N/m
    k_phi: float = 0.0  # N m/rad
    mass: float = 0.0  # kg
    mass_length: float = 0.0  # m


@dataclass(frozen=True)
class FEModes:
    """FE modes: ``x`` nodes [m] (n_nodes,); ``omega`` [rad/s] (n,); ``w`` nodal translations
    (n, n_nodes) and ``theta`` nodal rotations [1/m] (n, n_nodes) of each FE eigenvector;
    ``generalized_mass`` [kg] (n,) = v^T M v of those vectors (consistent mass + point masses).
    """

    x: np.ndarray
    omega: np.ndarray
    w: np.ndarray
    theta: np.ndarray
    generalized_mass: np.ndarray

    @property
    def f(self) -> np.ndarray:
        return self.omega / (2 * np.pi)


@functools.lru_cache(maxsize=128)
def fe_modes(
    span: float, EI: float, mu: float, left: End, right: End, n_el: int, n_modes: int
) -> FEModes:
    """Lowest `n_modes` modes of the beam by Hermite cubic finite elements (`n_el` on the deck).

    Solved in the dimensionless form x/L, EI = 1, mu = 1 (stiffness unit EI/L^3, mass unit
    mu L, eigenvalue lambda = omega^2 mu L^4 / EI); rotation DOFs are L dw/dx.

    An end mass is lumped at the end node (translation only, no rotary inertia), or spread
    over ``mass_length`` as extra mass per length on the elements inside it (element
    boundaries lie on the ``mass_length`` points, elements there are shortened by
    ``(mu / mu_spread)**0.25`` so that ``beta h`` is the same as on the deck); ``math.inf``
    removes a DOF. ``eigh`` loses the lowest eigenvalues to rounding (absolute error
    ~ eps lambda_max, lambda_max ~ h^-4), so the eigenvectors are improved by one
    inverse-iteration step and the frequencies taken from a Rayleigh-Ritz step whose
    projected stiffness is the bending energy summed from curvatures at Gauss points (a sum
    of squares) plus the spring energies: frequencies independent of rounding to ~1e-12.
    """
    L = span
    a, b = left.mass_length / L, right.mass_length / L
    breaks = [0.0] + ([a] if a > 0 else []) + ([1.0 - b] if b > 0 else []) + [1.0]
    xs, mu_el = [0.0], []
    for x0, x1 in zip(breaks[:-1], breaks[1:], strict=True):
        xm = 0.5 * (x0 + x1)
        mu_rel = 1.0
        if a > 0 and xm < a:
            mu_rel += left.mass / (mu * L) / a
        if b > 0 and xm > 1.0 - b:
            mu_rel += right.mass / (mu * L) / b
        n = max(2, math.ceil((x1 - x0) * n_el * mu_rel**0.25 - 1e-9))
        xs.extend(np.linspace(x0, x1, n + 1)[1:])
        mu_el += [mu_rel] * n
    x = np.array(xs)
    h = np.diff(x)
    n_nodes, n_dof = x.size, 2 * x.size
    K, M = assemble(h, 1.0, np.array(mu_el))
    keep = np.ones(n_dof, dtype=bool)
    springs = []  # (dof, dimensionless stiffness)
    for node, end in ((0, left), (n_nodes - 1, right)):
        for dof, k, unit in ((2 * node, end.k_v, EI / L**3), (2 * node + 1, end.k_phi, EI / L)):
            if math.isinf(k):
                keep[dof] = False
            elif k > 0:
                K[dof, dof] += k / unit
                springs.append((dof, k / unit))
        if end.mass_length == 0.0:
            M[2 * node, 2 * node] += end.mass / (mu * L)
    Kr, Mr = K[np.ix_(keep, keep)], M[np.ix_(keep, keep)]
    p = min(n_modes + 10, int(keep.sum()))
    _, V = sla.eigh(Kr, Mr, subset_by_index=[0, p - 1])
    # one inverse-iteration step (shift 1 keeps K + M positive definite for any springs)
    V = sla.solve(Kr + Mr, Mr @ V, assume_a="pos")
    full = np.zeros((n_dof, p))
    full[keep] = V

    def projected(Z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        Kp = np.zeros((p, p))
        for e, he in enumerate(h):
            curv = _B2 @ (Z[2 * e : 2 * e + 4] * np.array([1, he, 1, he])[:, None]) / he**2
            Kp += 0.5 * he * curv.T @ curv
        for dof, k in springs:
            Kp += k * np.outer(Z[dof], Z[dof])
        return Kp, Z.T @ M @ Z

    Kp, Mp = projected(full)
    _, Y = sla.eigh(Kp, Mp)
    full = full @ Y
    Kp, Mp = projected(full)
    lam = np.diag(Kp) / np.diag(Mp)
    order = np.argsort(lam)[:n_modes]
    return FEModes(
        x=x * L,
        omega=np.sqrt(lam[order] * EI / (mu * L**4)),
        w=full[0::2, order].T.copy(),
        theta=full[1::2, order].T / L,
        generalized_mass=np.diag(Mp)[order] * mu * L,
    )


# ---------------------------------------------------------------------------------------------
# Pinned beam crossed by a sprung mass (Newmark on the coupled FE system)
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PinnedBeam:
    """Pinned-pinned FE beam of `n_el` equal elements; DOFs (w_i, theta_i) per node with the
    end translations removed (`free`: the global DOF numbers kept)."""

    span: float
    n_el: int
    K: np.ndarray
    M: np.ndarray
    free: np.ndarray

    @property
    def h(self) -> float:
        return self.span / self.n_el

    def dof(self, node: int, rotation: bool = False) -> int:
        return int(np.searchsorted(self.free, 2 * node + int(rotation)))

    def shapes(self, x: np.ndarray) -> np.ndarray:
        """Hermite shape-function vectors N(x) over the free DOFs, shape (n_x, n_free)."""
        x = np.asarray(x, dtype=float)
        h = self.h
        e = np.clip((x // h).astype(int), 0, self.n_el - 1)
        s = x / h - e
        loc = np.stack(
            [
                1 - 3 * s**2 + 2 * s**3,
                h * (s - 2 * s**2 + s**3),
                3 * s**2 - 2 * s**3,
                h * (s**3 - s**2),
            ],
            axis=1,
        )
        full = np.zeros((x.size, 2 * (self.n_el + 1)))
        np.add.at(full, (np.arange(x.size)[:, None], 2 * e[:, None] + np.arange(4)), loc)
        return full[:, self.free]


def pinned_beam(span: float, EI: float, mu: float, n_el: int) -> PinnedBeam:
    """Uniform pinned-pinned beam (both end translations removed) of `n_el` elements."""
    K, M = assemble(np.full(n_el, span / n_el), EI, mu)
    free = np.setdiff1d(np.arange(K.shape[0]), [0, 2 * n_el])
    return PinnedBeam(span, n_el, K[np.ix_(free, free)], M[np.ix_(free, free)], free)


@dataclass(frozen=True)
class FEPassage:
    t: np.ndarray  # (n_t,) from 0 to L/v
    w: np.ndarray  # deflection at the output node [m]
    a: np.ndarray  # acceleration at the output node [m/s^2]
    z: np.ndarray  # sprung-mass displacement from static equilibrium [m]
    zdd: np.ndarray  # sprung-mass acceleration [m/s^2]
    force: np.ndarray  # wheel-deck force [N]
    free_w: float  # peak |w| of the free vibration after exit (20 periods of mode 1)
    free_a: float  # peak |w''| of the free vibration after exit (truncated models only)


def sprung_mass_passage(
    bm: PinnedBeam,
    m_v: float,
    k_v: float,
    load: float,
    speed: float,
    dt: float,
    n_modes: int | None = None,
    res_tol: float = 1e-12,
) -> FEPassage:
    """A sprung mass `m_v` on a spring `k_v` (static load `load` [N]) crossing `bm` at `speed`.

    The wheel follows the beam (no loss of contact) at x_c = v t, ``w_c = N(x_c) . d``; with
    z the sprung-mass displacement from static equilibrium (downward) the wheel-deck force is
    ``F = P + k (z - w_c)``. Coupled equations (beam DOFs d, vehicle z)::

        [M 0; 0 m_v] [d''; z''] + (blockdiag(K, 0) + k g g^T) [d; z] = [P N; 0],  g = [N; -1]

    Newmark average acceleration (beta = 1/4, gamma = 1/2), equilibrium at t_{n+1}; the
    effective matrix ``B0 + k g g^T`` by Sherman-Morrison with ``B0^-1`` computed once. The
    residual of the assembled equations at every step, relative to the inertia term a0 M X,
    must be <= `res_tol` (asserted). Output at the midspan node. After the vehicle leaves, the
    exact superposition of the FE modes from the exit state (undamped), 20 periods of mode 1.
    ``n_modes`` projects the beam on its lowest FE modes (mass normalised) first. ``dt`` must
    divide the crossing time L/v.
    """
    L, V, P = bm.span, speed, load
    t_cross = L / V
    n_steps = int(round(t_cross / dt))
    assert abs(n_steps * dt - t_cross) < 1e-12, "dt must divide the crossing time"
    t = np.arange(n_steps + 1) * dt
    om2, Phi = sla.eigh(bm.K, bm.M)
    mid = np.zeros(bm.K.shape[0])
    mid[bm.dof(bm.n_el // 2)] = 1.0
    Nc = bm.shapes(np.minimum(V * t, L))  # contact shape functions, (n_t, n_free)
    if n_modes is None:
        Mb, Kb, out = bm.M, bm.K, mid
    else:
        Phi = Phi[:, :n_modes]
        om2 = om2[:n_modes]
        Mb, Kb, out, Nc = np.eye(n_modes), np.diag(om2), mid @ Phi, Nc @ Phi
    n = Kb.shape[0]
    g_all = np.zeros((n_steps + 1, n + 1))
    g_all[:, :n] = Nc
    g_all[:, n] = -1.0
    Mf = np.zeros((n + 1, n + 1))
    Mf[:n, :n] = Mb
    Mf[n, n] = m_v
    a0, a2 = 4.0 / dt**2, 4.0 / dt
    Kx = np.pad(Kb, ((0, 1), (0, 1)))
    B0inv = np.linalg.inv(a0 * Mf + Kx)
    A = B0inv @ Mf
    U = g_all @ B0inv  # B0^-1 g for every step (B0 symmetric)
    c = k_v / (1.0 + k_v * np.einsum("ij,ij->i", U, g_all))
    f_all = np.zeros_like(g_all)
    f_all[:, :n] = P * g_all[:, :n]
    Bf = f_all @ B0inv
    X = np.zeros((n_steps + 1, n + 1))
    Xd = np.zeros_like(X)
    Xdd = np.zeros_like(X)  # static equilibrium at t = 0: N(0) = 0 on the free DOFs
    for i in range(1, n_steps + 1):
        y = Bf[i] + A @ (a0 * X[i - 1] + a2 * Xd[i - 1] + Xdd[i - 1])
        X[i] = y - U[i] * (c[i] * (g_all[i] @ y))
        Xdd[i] = a0 * (X[i] - X[i - 1]) - a2 * Xd[i - 1] - Xdd[i - 1]
        Xd[i] = Xd[i - 1] + 0.5 * dt * (Xdd[i - 1] + Xdd[i])
    # residual of the assembled equations of motion at every step, relative to the size of the
    # inertia term a0 M X whose cancellation in the Newmark update sets the rounding level
    gX = np.einsum("ij,ij->i", g_all, X)
    res = Xdd @ Mf.T + X @ Kx.T + k_v * g_all * gX[:, None] - f_all
    scale = np.abs(a0 * X @ Mf.T).max() + P
    assert np.abs(res).max() <= res_tol * scale, np.abs(res).max() / scale
    # exact free vibration of the (FE or truncated) beam after exit, 20 periods of mode 1
    if n_modes is None:
        eta, etad = (X[-1, :n] @ bm.M) @ Phi, (Xd[-1, :n] @ bm.M) @ Phi
        phi_mid = mid @ Phi
    else:
        eta, etad, phi_mid = X[-1, :n], Xd[-1, :n], out
    om = np.sqrt(om2)
    tau = np.arange(0.0, 20 * 2 * np.pi / om[0], 2 * np.pi / om[min(n - 1, 9)] / 40)
    modal = eta * np.cos(np.outer(tau, om)) + etad / om * np.sin(np.outer(tau, om))
    free_w = float(np.abs(modal @ phi_mid).max())
    free_a = float(np.abs(modal @ (phi_mid * om2)).max()) if n_modes is not None else math.nan
    return FEPassage(
        t=t,
        w=X[:, :n] @ out,
        a=Xdd[:, :n] @ out,
        z=X[:, n],
        zdd=Xdd[:, n],
        force=P + k_v * (X[:, n] - np.einsum("ij,ij->i", g_all[:, :n], X[:, :n])),
        free_w=free_w,
        free_a=free_a,
    )


def sampled_peak(y: np.ndarray) -> float:
    """max |y| of a sampled signal, refined by the parabola through the samples around it."""
    ay = np.abs(y)
    i = int(np.argmax(ay))
    if 0 < i < ay.size - 1:
        y0, y1, y2 = ay[i - 1], ay[i], ay[i + 1]
        den = y0 - 2 * y1 + y2
        if den < 0:
            return float(y1 - 0.125 * (y0 - y2) ** 2 / den)
    return float(ay[i])
