"""Tabulated mode shapes (from any FE program) as a `ModeSet`: `fit_table`.

An FE program gives each mode at stations ``x_i`` along the track line (and, if it exports
rotations, the slopes).  The solvers need the shapes and their first two derivatives
everywhere, and the exact moving-force solver needs every shape as a sum of exponentials on a
few segments.  So the table is represented, segment by segment (segments between the supports
and any breakpoints the user declares, e.g. where the section changes), in the basis of the
Euler–Bernoulli segment solution the closed-form bridges use::

    phi_n(x) = a cos(beta xi) + b sin(beta xi) + c exp(-beta xi) + d exp(-beta (l - xi)),

``beta_n = sqrt(omega_n / c_s)`` with the segment's wave parameter ``c_s = sqrt(EI_s / mu_s)``
[m^2/s] (given, or fitted when the table does not state EI and mass), the four coefficients
fitted to the stations by least squares under continuity of phi and phi' at every inner node
(and of the bending moment EI phi'' at breakpoints inside a span).  Where the FE model is an
Euler–Bernoulli beam the true mode is in this basis on every uniform segment, so the
representation reproduces it to the FE error; otherwise the basis contains the cubics in the
limit ``beta l -> 0``, and shorter segments (more breakpoints) make it a C1/C2 piecewise
interpolant.  The moving-force solution stays exact for the representation (it is the same
exponential form as the closed-form bridges): no time step.  The worst station residual of
every mode is reported and must stay below a tolerance.

A piecewise cubic would need a polynomial term type in the exact solver and in its peak
bounds; the Euler–Bernoulli basis needs none and is exact for beam segments.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .._lazy import lazy_module
from .._numeric import sampled_maximum
from ..errors import InvalidModelError
from .modeset import ModeSet

sla = lazy_module("scipy.linalg")  # imported at first use (issue 24: fast import)
optimize = lazy_module("scipy.optimize")

FloatArray = NDArray[np.float64]

#: points per segment and wavelength of the grid on which the fitted shapes are normalised to
#: max |phi| = 1 (the largest value refined by a parabola, as for the closed-form chains)
_GRID_PER_WAVE = 40
#: the wave parameter c = sqrt(EI / mu) is searched over beta_1 L_max in [0.3 pi, 5 pi] (the
#: first mode of any beam-like deck: pi for a simply supported span, 4.73 clamped-clamped,
#: lower for elastic supports), first on a log grid of this many points, then refined
_C_GRID = 25


def basis(beta: float | FloatArray, xi: FloatArray, ell: float, order: int) -> FloatArray:
    """The segment basis [cos, sin, exp(-beta xi), exp(-beta (l - xi))] and its derivatives:
    (n_xi, 4) for derivative `order` 0, 1 or 2 (the same basis as `ModeSet`)."""
    bx = beta * xi
    cs, sn, e1, e2 = np.cos(bx), np.sin(bx), np.exp(-bx), np.exp(-beta * (ell - xi))
    terms = {
        0: (cs, sn, e1, e2),
        1: (-sn, cs, -e1, e2),
        2: (-cs, -sn, e1, e2),
    }[order]
    return beta**order * np.stack(terms, axis=-1)


@dataclass(frozen=True)
class FitReport:
    """How well the representation reproduces the table.

    ``residual[n]``: max over the stations of |fitted phi_n - tabulated phi_n| / max |phi_n|;
    ``worst_station[n]``: x of that station [m]; ``wave_speed``: the segments' c [m^2/s];
    ``wave_speed_fitted``: True if c was fitted (the table gave no EI and mass).
    """

    residual: FloatArray
    worst_station: FloatArray
    wave_speed: FloatArray
    wave_speed_fitted: bool


def _constraints(betas: FloatArray, lengths: FloatArray, moment: NDArray[np.bool_], EI):
    """Rows C (n_c, 4 n_seg) of C c = 0: phi and phi' continuous at every inner node, and
    EI phi'' where `moment[k]` (a breakpoint inside a span); rows scaled to unit norm."""
    n_seg = lengths.size
    rows = []
    for k in range(n_seg - 1):
        orders = (0, 1, 2) if moment[k] else (0, 1)
        for p in orders:
            r = np.zeros(4 * n_seg)
            wl = EI[k] if p == 2 else 1.0
            wr = EI[k + 1] if p == 2 else 1.0
            r[4 * k : 4 * k + 4] = wl * basis(betas[k], np.array([lengths[k]]), lengths[k], p)[0]
            r[4 * k + 4 : 4 * k + 8] = (
                -wr * basis(betas[k + 1], np.array([0.0]), lengths[k + 1], p)[0]
            )
            rows.append(r / np.linalg.norm(r))
    return np.array(rows).reshape(-1, 4 * n_seg)


def _fit_mode(
    betas: FloatArray,
    nodes: FloatArray,
    seg: NDArray[np.int_],
    xi: FloatArray,
    phi: FloatArray,
    dphi: FloatArray | None,
    moment: NDArray[np.bool_],
    EI: FloatArray,
) -> FloatArray:
    """Coefficients (n_seg, 4) of one mode: least squares on the stations under continuity."""
    lengths = np.diff(nodes)
    n_seg = lengths.size
    blocks = [np.zeros((xi.size, 4 * n_seg))]
    rhs = [phi]
    for s in range(n_seg):
        on = seg == s
        blocks[0][on, 4 * s : 4 * s + 4] = basis(betas[s], xi[on], lengths[s], 0)
    if dphi is not None:  # slopes scaled by 1/beta: the same size as the values
        D = np.zeros((xi.size, 4 * n_seg))
        for s in range(n_seg):
            on = seg == s
            D[on, 4 * s : 4 * s + 4] = basis(betas[s], xi[on], lengths[s], 1) / betas[s]
        blocks.append(D)
        rhs.append(dphi / betas[seg])
    A, y = np.vstack(blocks), np.concatenate(rhs)
    if n_seg > 1:
        Z = sla.null_space(_constraints(betas, lengths, moment, EI))
        coef, *_ = sla.lstsq(A @ Z, y)
        c = Z @ coef
    else:
        c, *_ = sla.lstsq(A, y)
    return c.reshape(n_seg, 4)


def _evaluate(betas: FloatArray, coeffs: FloatArray, nodes, seg, xi) -> FloatArray:
    lengths = np.diff(nodes)
    out = np.empty(xi.size)
    for s in range(lengths.size):
        on = seg == s
        out[on] = basis(betas[s], xi[on], lengths[s], 0) @ coeffs[s]
    return out


def _fit_all(c_seg, omega, nodes, seg, xi, phi, dphi, moment, EI):
    """(betas (n_m, n_seg), coeffs (n_m, n_seg, 4), residual (n_m,), worst index (n_m,))."""
    n_m = omega.size
    betas = np.sqrt(omega[:, None] / c_seg[None, :])
    coeffs = np.empty((n_m, c_seg.size, 4))
    res = np.empty(n_m)
    worst = np.empty(n_m, dtype=int)
    for n in range(n_m):
        coeffs[n] = _fit_mode(
            betas[n], nodes, seg, xi, phi[n], None if dphi is None else dphi[n], moment, EI
        )
        err = np.abs(_evaluate(betas[n], coeffs[n], nodes, seg, xi) - phi[n])
        worst[n] = int(np.argmax(err))
        res[n] = err[worst[n]] / np.max(np.abs(phi[n]))
    return betas, coeffs, res, worst


def _search_wave_speed(omega, nodes, seg, xi, phi, dphi, moment, EI) -> float:
    """One c for every segment, minimising the summed squared residuals (log grid + Brent)."""
    L = float(np.max(np.diff(nodes)))  # the longest segment sets the first mode's wavenumber

    def cost(log_c: float) -> float:
        c_seg = np.full(nodes.size - 1, math.exp(log_c))
        return float(np.sum(_fit_all(c_seg, omega, nodes, seg, xi, phi, dphi, moment, EI)[2] ** 2))

    # beta_1 L = pi k  <=>  c = omega_1 L^2 / (pi k)^2, k in [0.3, 5]
    lo = math.log(omega[0] * L**2 / (5.0 * math.pi) ** 2)
    hi = math.log(omega[0] * L**2 / (0.3 * math.pi) ** 2)
    grid = np.linspace(lo, hi, _C_GRID)
    costs = [cost(g) for g in grid]
    i = int(np.argmin(costs))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    best = optimize.minimize_scalar(cost, bounds=(a, b), method="bounded", options={"xatol": 1e-6})
    return math.exp(best.x if best.fun <= costs[i] else grid[i])


def _normalise(betas, coeffs, nodes) -> FloatArray:
    """Signed scale of each fitted mode: its value of largest modulus on a fine grid."""
    L = float(nodes[-1] - nodes[0])
    n_grid = int(max(2001, _GRID_PER_WAVE * np.max(betas) * L / math.pi + 1))
    x = np.unique(np.concatenate([np.linspace(nodes[0], nodes[-1], n_grid), nodes]))
    seg = np.clip(np.searchsorted(nodes, x, side="right") - 1, 0, nodes.size - 2)
    xi = x - nodes[seg]
    scale = np.empty(betas.shape[0])
    for n in range(betas.shape[0]):
        ph = _evaluate(betas[n], coeffs[n], nodes, seg, xi)
        sign = np.sign(ph[int(np.argmax(np.abs(ph)))])
        # the parabola through the three samples around the extremum (turned positive)
        scale[n] = sign * sampled_maximum(sign * ph)[1]
    return scale


def fit_table(
    x: FloatArray,
    phi: FloatArray,
    omega: FloatArray,
    modal_mass: FloatArray,
    damping_ratio: FloatArray,
    nodes: FloatArray,
    *,
    moment_nodes: NDArray[np.bool_] | None = None,
    dphi: FloatArray | None = None,
    EI: FloatArray | None = None,
    mass_per_length: FloatArray | None = None,
    label: str = "",
) -> tuple[ModeSet, FitReport]:
    """Represent tabulated shapes as a `ModeSet` (see the module docstring).

    Parameters
    ----------
    x : (n_x,) stations [m], ascending, from ``nodes[0]`` to ``nodes[-1]``.
    phi : (n_m, n_x) shapes at the stations (any scale).
    omega : (n_m,) [rad/s] ascending.
    modal_mass : (n_m,) [kg] modal masses of the shapes *as tabulated*.
    damping_ratio : (n_m,) [-].
    nodes : (n_seg + 1,) segment ends [m]: supports and breakpoints (``nodes[0] = 0``).
    moment_nodes : (n_seg - 1,) bool: inner nodes where EI phi'' is continuous too.
    dphi : (n_m, n_x), optional, slopes d phi / dx at the stations [1/m].
    EI, mass_per_length : (n_seg,), optional: with both, c = sqrt(EI / mu) per segment;
        otherwise one c is fitted.  EI is kept for internal forces.

    Returns the modes (normalised to max |phi| = 1, modal masses scaled accordingly) and the
    `FitReport`.
    """
    nodes = np.asarray(nodes, dtype=float)
    n_seg = nodes.size - 1
    seg = np.clip(np.searchsorted(nodes, x, side="right") - 1, 0, n_seg - 1)
    xi = x - nodes[seg]
    moment = np.zeros(n_seg - 1, dtype=bool) if moment_nodes is None else np.asarray(moment_nodes)
    ei_rel = np.ones(n_seg) if EI is None else np.asarray(EI, dtype=float) / float(np.max(EI))
    fitted = EI is None or mass_per_length is None
    if fitted:
        c_seg = np.full(n_seg, _search_wave_speed(omega, nodes, seg, xi, phi, dphi, moment, ei_rel))
    else:
        c_seg = np.sqrt(np.asarray(EI, dtype=float) / np.asarray(mass_per_length, dtype=float))
    betas, coeffs, res, worst = _fit_all(c_seg, omega, nodes, seg, xi, phi, dphi, moment, ei_rel)
    scale = _normalise(betas, coeffs, nodes)
    if np.any(scale == 0):
        raise InvalidModelError(f"modes {label!r}: a fitted shape is zero everywhere")
    ms = ModeSet(
        omega=np.asarray(omega, dtype=float),
        modal_mass=np.asarray(modal_mass, dtype=float) / scale**2,
        damping_ratio=np.asarray(damping_ratio, dtype=float),
        nodes=nodes,
        beta=betas,
        coeffs=coeffs / scale[:, None, None],
        mass_per_length=(
            np.full(n_seg, np.nan)
            if mass_per_length is None
            else np.asarray(mass_per_length, dtype=float)
        ),
        label=label,
        bending_stiffness=None if EI is None else np.asarray(EI, dtype=float),
    )
    return ms, FitReport(
        residual=res, worst_station=x[worst], wave_speed=c_seg, wave_speed_fitted=fitted
    )
