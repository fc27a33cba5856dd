"""Static influence lines of bending moment and shear of a single-span bridge.

For a unit load at xi on a span with elastic end supports (vertical spring k_v, rotational
spring k_phi at each end; ``inf`` = rigid / clamped, EI uniform), the deflection w (positive
in the load's direction) solves ``EI w'''' = delta(x - xi)`` with a cubic on each side of xi:

- left end:  ``-EI w'''(0) = k_v w(0)`` (shear = the spring's reaction), ``EI w''(0) =
  k_phi w'(0)`` (a hogging spring moment against the end's rotation); right end: ``EI w'''(L) =
  k_v w(L)``, ``-EI w''(L) = k_phi w'(L)``; a rigid spring becomes w = 0, a clamp w' = 0;
- at xi: w, w', w'' continuous and ``EI [w'''] = 1`` (the unit load's jump of the shear).

Eight linear equations per load position (solved batched, in the span's dimensionless
coordinate).  Internal forces: moment ``M = -EI w''`` (sagging positive), shear
``V = dM/dx = -EI w'''``.  A simply supported span gives the textbook lines
``M(x; xi) = x (L - xi) / L`` for x <= xi (tested).  These are the static parts of the
mode-acceleration method (`analysis.load_effects`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidModelError, bad_value
from .beams import SimplySupportedBeam, SpringSupportedBeam
from .continuous import ContinuousBeam
from .series import SpanSeries
from .table import ModalTable

FloatArray = NDArray[np.float64]


def _end_conditions(bridge) -> tuple[float, float, float, float]:
    """Dimensionless (k_v L^3 / EI, k_phi L / EI) at the left and right ends (inf kept)."""
    if isinstance(bridge, SimplySupportedBeam):
        return math.inf, 0.0, math.inf, 0.0
    if isinstance(bridge, SpringSupportedBeam):
        L, EI = bridge.span, bridge.EI
        return (
            bridge.left.k_v * L**3 / EI,
            bridge.left.k_phi * L / EI,
            bridge.right.k_v * L**3 / EI,
            bridge.right.k_phi * L / EI,
        )
    raise bad_value(
        "bridge", bridge, "static influence lines need a SimplySupportedBeam or SpringSupportedBeam"
    )


def _rows(s: float, kv: float, kphi: float, right: bool) -> list[list[float]]:
    """Two boundary equations on the cubic c0 + c1 s + c2 s^2 + c3 s^3 at end s (0 or 1)."""
    w = [1.0, s, s * s, s**3]
    dw = [0.0, 1.0, 2 * s, 3 * s * s]
    d2w = [0.0, 0.0, 2.0, 6 * s]
    d3w = [0.0, 0.0, 0.0, 6.0]
    sign = 1.0 if right else -1.0
    if math.isinf(kv):
        vertical = w
    else:  # -w''' = kv w (left), w''' = kv w (right)
        vertical = [sign * a - kv * b for a, b in zip(d3w, w, strict=True)]
    if math.isinf(kphi):
        rotation = dw
    else:  # w'' = kphi w' (left), -w'' = kphi w' (right)
        rotation = [-sign * a - kphi * b for a, b in zip(d2w, dw, strict=True)]
    return [vertical, rotation]


def _coefficients(bridge, xi: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Cubic coefficients (n_xi, 4) left and right of each load position (dimensionless)."""
    kv0, kp0, kv1, kp1 = _end_conditions(bridge)
    n = xi.size
    A = np.zeros((n, 8, 8))
    rhs = np.zeros((n, 8))
    left, right = _rows(0.0, kv0, kp0, False), _rows(1.0, kv1, kp1, True)
    A[:, 0, :4], A[:, 1, :4] = left
    A[:, 2, 4:], A[:, 3, 4:] = right
    p = np.stack([np.ones(n), xi, xi**2, xi**3], axis=1)
    dp = np.stack([np.zeros(n), np.ones(n), 2 * xi, 3 * xi**2], axis=1)
    d2p = np.stack([np.zeros(n), np.zeros(n), 2 * np.ones(n), 6 * xi], axis=1)
    d3p = np.stack([np.zeros(n), np.zeros(n), np.zeros(n), 6 * np.ones(n)], axis=1)
    for row, basis in zip((4, 5, 6), (p, dp, d2p), strict=True):  # continuity
        A[:, row, :4], A[:, row, 4:] = basis, -basis
    A[:, 7, :4], A[:, 7, 4:] = -d3p, d3p  # w'''(xi+) - w'''(xi-) = 1
    rhs[:, 7] = 1.0
    if n == 0 or np.linalg.cond(A[0]) > 1e12:
        if n == 0:
            return np.zeros((0, 4)), np.zeros((0, 4))
        raise InvalidModelError(
            "bridge: the supports do not hold the span (a mechanism): give vertical springs "
            "at both ends, or a clamp where one end is free"
        )
    c: FloatArray = np.linalg.solve(A, rhs[..., None])[..., 0].astype(float, copy=False)
    return c[:, :4], c[:, 4:]


def _cubics(bridge, x: ArrayLike, xi: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """The cubic coefficients (n_x, n_xi, 4) that hold at each section for each load position,
    and the sections' dimensionless coordinates (n_x, 1)."""
    L = bridge.span
    xs = np.atleast_1d(np.asarray(x, dtype=float)) / L
    xl = np.atleast_1d(np.asarray(xi, dtype=float)) / L
    for name, val in (("x", xs), ("xi", xl)):
        if not np.all(np.isfinite(val)) or np.any(val < -1e-12) or np.any(val > 1 + 1e-12):
            raise bad_value(name, val * L, f"give positions on the span, 0 ... {L:g} m")
    cl, cr = _coefficients(bridge, np.clip(xl, 0.0, 1.0))
    left = xs[:, None] <= xl[None, :]  # section left of (or under) the load
    return np.where(left[..., None], cl[None], cr[None]), xs[:, None]


def _refuse_table(bridge) -> None:
    if isinstance(bridge, ModalTable):
        raise bad_value(
            "bridge",
            bridge.name or "ModalTable",
            "static lines (moments, shear, static deflection) need the structure, which a "
            "modal table does not give: use its accelerations and displacements, or model the "
            "deck as a beam type for load effects",
        )


def influence_lines(bridge, x: ArrayLike, xi: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Bending moment [N m] and shear [N] at the sections `x` [m] under a unit load (1 N) at
    each position `xi` [m] on the span: arrays (n_x, n_xi).  At a section under the load the
    shear is the value just left of it (x <= xi); at x = 0 the value just right."""
    _refuse_table(bridge)
    if isinstance(bridge, ContinuousBeam):
        out = _continuous_lines(bridge, x, xi)
        return out["moment"], out["shear"]
    if isinstance(bridge, SpanSeries):
        return _series_lines(bridge, x, xi, influence_lines)
    c, s = _cubics(bridge, x, xi)
    d2w = 2 * c[..., 2] + 6 * c[..., 3] * s
    d3w = 6 * c[..., 3]
    # dimensional: w = L^3 / EI w_hat(s), so M = -EI w'' = -L w_hat'', V = -w_hat'''
    return -bridge.span * d2w, -d3w


def deflection_lines(bridge, x: ArrayLike, xi: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Deflection [m] (in the load's direction) and rotation dw/dx [rad] at the sections `x`
    [m] under a unit load (1 N) at each position `xi` [m]: arrays (n_x, n_xi)."""
    _refuse_table(bridge)
    if isinstance(bridge, ContinuousBeam):
        out = _continuous_lines(bridge, x, xi)
        return out["deflection"], out["rotation"]
    if isinstance(bridge, SpanSeries):
        return _series_lines(bridge, x, xi, deflection_lines)
    c, s = _cubics(bridge, x, xi)
    L, EI = bridge.span, bridge.EI
    w = c[..., 0] + c[..., 1] * s + c[..., 2] * s**2 + c[..., 3] * s**3
    dw = c[..., 1] + 2 * c[..., 2] * s + 3 * c[..., 3] * s**2
    return w * L**3 / EI, dw * L**2 / EI


# --------------------------------------------------------------------------------------------
# Continuous beams: the exact static stiffness of Hermite cubic elements
# --------------------------------------------------------------------------------------------
#
# Between nodes (the supports and the sections) a unit load at xi gives the exact deflection as
# the Hermite interpolation of the nodal displacements plus, in the element holding the load,
# the fixed-fixed particular solution (zero at the element's ends).  The nodal displacements
# are exact with the consistent load vector N(r) of the point load (Hermite cubics solve
# EI w'''' = 0 exactly), so w, w' at a section node are exact and M = -EI w'', V = -EI w'''
# at it follow from the element next to it: the left one (the value just left of the
# section, as for one span), the right one at x = 0.

_CHUNK = 100_000  # load positions per block (memory ~ 200 bytes per position and section)


def _hermite(r: FloatArray, h: FloatArray) -> FloatArray:
    """The consistent load vector of a unit point load at r = (xi - x_a) / h: (n, 4) on
    (w_a, theta_a, w_b, theta_b)."""
    return np.stack(
        [
            1 - 3 * r**2 + 2 * r**3,
            h * (r - 2 * r**2 + r**3),
            3 * r**2 - 2 * r**3,
            h * (r**3 - r**2),
        ],
        axis=1,
    )


def _element_stiffness(h: float, EI: float) -> FloatArray:
    a = h
    k = np.array(
        [
            [12, 6 * a, -12, 6 * a],
            [6 * a, 4 * a * a, -6 * a, 2 * a * a],
            [-12, -6 * a, 12, -6 * a],
            [6 * a, 2 * a * a, -6 * a, 4 * a * a],
        ]
    )
    return EI / h**3 * k


def _continuous_system(bridge: ContinuousBeam, x: FloatArray):
    """Nodes, element lengths and EI, and the flexibility (the inverse of the reduced
    stiffness, scattered to all DOFs [w_0, theta_0, w_1, ...])."""
    nodes = np.unique(np.concatenate([bridge.support_positions, x]))
    h = np.diff(nodes)
    span_of = np.clip(
        np.searchsorted(bridge.support_positions, nodes[:-1] + 0.5 * h, side="right") - 1,
        0,
        bridge.n_spans - 1,
    )
    EI = bridge.span_EI()[span_of]
    n_dof = 2 * nodes.size
    K = np.zeros((n_dof, n_dof))
    for e in range(h.size):
        K[2 * e : 2 * e + 4, 2 * e : 2 * e + 4] += _element_stiffness(h[e], EI[e])
    keep = np.ones(n_dof, dtype=bool)
    for xs, sup in zip(bridge.support_positions, bridge.supports, strict=True):
        i = int(np.argmin(np.abs(nodes - xs)))
        for dof, k in ((2 * i, sup.k_v), (2 * i + 1, sup.k_phi)):
            if math.isinf(k):
                keep[dof] = False
            else:
                K[dof, dof] += k
    Kr = K[np.ix_(keep, keep)]
    if np.linalg.cond(Kr) > 1e14:
        raise InvalidModelError("bridge: the supports do not hold the beam (a mechanism)")
    flex = np.zeros((n_dof, n_dof))
    flex[np.ix_(keep, keep)] = np.linalg.inv(Kr)
    return nodes, h, EI, flex


def _continuous_lines(bridge: ContinuousBeam, x: ArrayLike, xi: ArrayLike) -> dict:
    """Deflection, rotation, moment and shear at the sections under a unit load at each xi:
    arrays (n_x, n_xi) in a dict."""
    L = bridge.span
    xs = np.atleast_1d(np.asarray(x, dtype=float))
    xl = np.atleast_1d(np.asarray(xi, dtype=float))
    for name, val in (("x", xs), ("xi", xl)):
        if not np.all(np.isfinite(val)) or np.any(val < -1e-9 * L) or np.any(val > L + 1e-9 * L):
            raise bad_value(name, val, f"give positions on the deck, 0 ... {L:g} m")
    xs, xl = np.clip(xs, 0.0, L), np.clip(xl, 0.0, L)
    nodes, h, EI, flex = _continuous_system(bridge, xs)
    out = {q: np.zeros((xs.size, xl.size)) for q in ("deflection", "rotation", "moment", "shear")}
    for lo in range(0, xl.size, _CHUNK):
        sl = slice(lo, min(xl.size, lo + _CHUNK))
        e = np.clip(np.searchsorted(nodes, xl[sl], side="right") - 1, 0, h.size - 1)
        r = (xl[sl] - nodes[e]) / h[e]
        N = _hermite(r, h[e])  # (n, 4)
        dofs = 2 * e[:, None] + np.arange(4)[None, :]  # (n, 4)
        for i, xv in enumerate(xs):
            k = int(np.argmin(np.abs(nodes - xv)))
            el = k - 1 if k > 0 else 0  # the element left of the section (right one at 0)
            rows = np.concatenate([[2 * k, 2 * k + 1], 2 * el + np.arange(4)])
            U = np.einsum("dnk,nk->dn", flex[rows][:, dofs], N)  # (6, n)
            out["deflection"][i, sl], out["rotation"][i, sl] = U[0], U[1]
            # a load exactly on a node is a nodal load (no element holds it)
            inside = (e == el) & (r < 1.0)
            M, V = _section_forces(U[2:], h[el], EI[el], k > 0, inside, r * h[el])
            out["moment"][i, sl], out["shear"][i, sl] = M, V
    return out


def _section_forces(u, he, EI, right_end, inside, a):
    """M = -EI w'', V = -EI w''' at the left (``right_end`` False) or right end of an element
    from its nodal displacements `u` (4, n), plus the fixed-fixed particular part of a unit
    load at distance `a` from the element's left node where it is ``inside`` the element:
    end moments -a b^2 / h^2 and -a^2 b / h^2, shears b^2 (3a + b) / h^3 and
    -a^2 (a + 3b) / h^3 (b = h - a)."""
    s = 1.0 if right_end else 0.0
    d2 = np.array([-6 + 12 * s, (-4 + 6 * s) * he, 6 - 12 * s, (-2 + 6 * s) * he]) / he**2
    d3 = np.array([12, 6 * he, -12, 6 * he]) / he**3
    M, V = -EI * (d2 @ u), -EI * (d3 @ u)
    a = np.where(inside, a, 0.0)
    b = he - a
    if right_end:
        M = M + np.where(inside, -(a**2) * b / he**2, 0.0)
        V = V + np.where(inside, -(a**2) * (a + 3 * b) / he**3, 0.0)
    else:
        M = M + np.where(inside, -a * b**2 / he**2, 0.0)
        V = V + np.where(inside, b**2 * (3 * a + b) / he**3, 0.0)
    return M, V


def _series_lines(bridge: SpanSeries, x: ArrayLike, xi: ArrayLike, lines):
    """Independent decks: a load acts only on the deck it stands on (a section at a shared
    deck end belongs to the deck on its left, a load there to the deck on its right)."""
    if bridge.coupled:
        raise bad_value(
            "bridge",
            bridge.name or "SpanSeries",
            "static load effects of decks coupled by springs are not modelled: use the "
            "uncoupled series (coupling 0) for moments, shears and static deflections",
        )
    xs = np.atleast_1d(np.asarray(x, dtype=float))
    xl = np.atleast_1d(np.asarray(xi, dtype=float))
    ends = bridge.support_positions
    L = bridge.span
    for name, val in (("x", xs), ("xi", xl)):
        if not np.all(np.isfinite(val)) or np.any(val < -1e-9 * L) or np.any(val > L + 1e-9 * L):
            raise bad_value(name, val, f"give positions on the deck, 0 ... {L:g} m")
    n = len(bridge.decks)
    deck_x = np.clip(np.searchsorted(ends, xs, side="left") - 1, 0, n - 1)
    deck_xi = np.clip(np.searchsorted(ends, xl, side="right") - 1, 0, n - 1)
    out = (np.zeros((xs.size, xl.size)), np.zeros((xs.size, xl.size)))
    for d, deck in enumerate(bridge.decks):
        i, j = np.flatnonzero(deck_x == d), np.flatnonzero(deck_xi == d)
        if i.size and j.size:
            a = np.clip(xs[i] - ends[d], 0.0, deck.span)
            b = np.clip(xl[j] - ends[d], 0.0, deck.span)
            for k, part in enumerate(lines(deck, a, b)):
                out[k][np.ix_(i, j)] = part
    return out
