"""Mode sets of beams built from uniform Euler–Bernoulli segments.

A beam is a chain of segments between nodes at ``x_0 = 0 < x_1 < ... < x_S = L``; segment
``s`` has bending stiffness EI and mass per length ``mu_s``.  On each segment a mode shape is
written in the scaled basis (see ``derivations/beam_segment.py``)

    phi(x) = a cos(beta_s xi) + b sin(beta_s xi) + c exp(-beta_s xi) + d exp(-beta_s (l_s - xi)),

with ``xi = x - x_s``, ``l_s`` the segment length and ``beta_s^4 = mu_s omega^2 / EI``.  Every
term is bounded on the segment, so high modes neither overflow nor lose precision.

Natural frequencies are the roots of ``det K(omega) = 0`` where ``K`` is the assembled exact
dynamic stiffness (segments + springs to ground + lumped masses).  They are found with the
Wittrick–Williams algorithm: the number of natural frequencies below ``omega`` is

    J(omega) = sum_s J0_s(omega) + s{K(omega)},

``s{K}`` the number of negative eigenvalues of ``K(omega)`` and ``J0_s`` the number of
clamped–clamped frequencies of segment ``s`` below ``omega``.  ``J`` never misses or
duplicates a root (multiple roots included); bisection on ``J`` isolates each root.  Each root
is then refined by Brent's method on the determinant of the *global* boundary/continuity
matrix of the segment coefficients (``BeamChain.global_matrix``), whose rows are scaled to
O(1) and which has no poles; its null vector is the mode shape.  Short segments with
``beta*l < 2`` (the 0.1 m end segments that carry spread foundation masses, quasi-rigid modes
on soft springs) use the Krylov basis [S, T, U, V](beta xi) there, because the scaled basis
and the dynamic stiffness lose precision like eps/(beta l)^4 for them.

References
----------
W. H. Wittrick, F. W. Williams (1971), A general algorithm for computing natural frequencies
of elastic structures, Q. J. Mech. Appl. Math. 24(3), 263–284.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._generated import beam_segment as _seg
from .._lazy import lazy_module
from .._numeric import sampled_maximum
from ..errors import InvalidModelError, SolverError
from .modeset import ModeSet

linalg = lazy_module("scipy.linalg")  # imported at first use (issue 24: fast import)
optimize = lazy_module("scipy.optimize")

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Joint:
    """A cut in the chain at inner node `node`: the two beam ends there are joined by a
    vertical spring `k_v` [N/m] between their displacements and a rotational spring `k_phi`
    [N m/rad] between their rotations (finite), and each end has its own support to ground,
    `left` and `right` = (k_v, k_phi) [N/m, N m/rad] (``math.inf``: rigid).  Lumped masses
    at a joint are not supported: spread them over a short end segment."""

    node: int
    k_v: float
    k_phi: float
    left: tuple[float, float] = (0.0, 0.0)
    right: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class BeamChain:
    """Segment-wise description of a beam for the mode solver (SI units).

    Attributes
    ----------
    nodes : tuple of float
        Node positions ``x_0 = 0 < ... < x_S = L`` [m].
    mass_per_length : tuple of float
        Mass per length of each segment [kg/m].
    EI : float or tuple of float
        Bending stiffness, one value for every segment or one per segment [N m^2].
    k_v, k_phi : tuple of float
        Vertical [N/m] and rotational [N m/rad] springs to ground: two values (the first and
        last node; inner nodes free) or one per node; ``math.inf`` means rigid (the DOF is
        removed), 0 free.
    point_mass : tuple of float
        Lumped masses [kg]: two (the end nodes) or one per node.
    joints : tuple of Joint
        Inner nodes where the beam is cut and its two ends joined by springs.
    """

    nodes: tuple[float, ...]
    mass_per_length: tuple[float, ...]
    EI: float | tuple[float, ...]
    k_v: tuple[float, ...]
    k_phi: tuple[float, ...]
    point_mass: tuple[float, ...] = (0.0, 0.0)
    #: cuts of the chain joined by springs (`Joint`); their nodes' k_v, k_phi and point_mass
    #: entries are not used
    joints: tuple[Joint, ...] = ()

    @property
    def n_seg(self) -> int:
        return len(self.mass_per_length)

    @property
    def lengths(self) -> FloatArray:
        return np.diff(np.asarray(self.nodes, dtype=float))

    @functools.cached_property
    def EIs(self) -> FloatArray:
        """EI of every segment [N m^2], shape (n_seg,)."""
        return np.broadcast_to(np.asarray(self.EI, dtype=float), (self.n_seg,)).copy()

    @functools.cached_property
    def _supports(self) -> tuple[tuple[float, float, float], ...]:
        n_nodes = self.n_seg + 1
        cols = []
        for values in (self.k_v, self.k_phi, self.point_mass):
            if len(values) == n_nodes:
                cols.append([float(v) for v in values])
            elif len(values) == 2:
                cols.append([float(values[0])] + [0.0] * (n_nodes - 2) + [float(values[1])])
            else:
                raise InvalidModelError(
                    f"BeamChain: {len(values)} support values for {n_nodes} nodes: give 2 (the "
                    "ends) or one per node"
                )
        return tuple(zip(*cols, strict=True))

    def node_support(self, i: int) -> tuple[float, float, float]:
        """(k_v, k_phi, mass) at node `i` (inner nodes of two-value tuples are free)."""
        return self._supports[i]

    @functools.cached_property
    def _joint_at(self) -> dict[int, Joint]:
        out = {}
        for j in self.joints:
            if not 0 < j.node < self.n_seg or j.node in out:
                raise InvalidModelError(
                    f"BeamChain: joint at node {j.node}: give each inner node (1..{self.n_seg - 1})"
                    " at most once"
                )
            for name, v in (("k_v", j.k_v), ("k_phi", j.k_phi)):
                if not (math.isfinite(v) and v >= 0):
                    raise InvalidModelError(
                        f"BeamChain: joint coupling {name}={v!r}: give a finite value >= 0"
                    )
            if self.node_support(j.node)[2] != 0:
                raise InvalidModelError(
                    f"BeamChain: a lumped mass at joint node {j.node}: spread it over a short "
                    "end segment"
                )
            out[j.node] = j
        return out

    @functools.cached_property
    def _dofs(self) -> tuple[tuple[tuple[int, tuple[float, float, float]], ...], ...]:
        """Per node, its DOF pairs [w, theta] as (first index, (k_v, k_phi, mass) to ground):
        one pair at an ordinary node, the left end's and the right end's at a joint."""
        out: list[tuple[tuple[int, tuple[float, float, float]], ...]] = []
        p = 0
        for i in range(self.n_seg + 1):
            j = self._joint_at.get(i)
            if j is None:
                out.append(((p, self.node_support(i)),))
                p += 2
            else:
                out.append(((p, (*j.left, 0.0)), (p + 2, (*j.right, 0.0))))
                p += 4
        return tuple(out)

    def free_dofs(self) -> NDArray[np.int_]:
        """Indices of the unconstrained DOFs [w0, th0, w1, th1, ...] (two pairs at a joint)."""
        fixed, n_dof = [], 0
        for pairs in self._dofs:
            for p, (kv, kp, _) in pairs:
                if math.isinf(kv):
                    fixed.append(p)
                if math.isinf(kp):
                    fixed.append(p + 1)
                n_dof = p + 2
        return np.array([i for i in range(n_dof) if i not in fixed], dtype=int)

    def betas(self, omega: float) -> FloatArray:
        mu = np.asarray(self.mass_per_length)
        return (mu * omega**2 / self.EIs) ** 0.25

    def assembled(self, omega: float) -> FloatArray:
        """Reduced dynamic stiffness matrix K(omega) on the free DOFs."""
        dofs = self._dofs
        n_dof = dofs[-1][-1][0] + 2
        K = np.zeros((n_dof, n_dof))
        lengths, EIs = self.lengths, self.EIs
        for s, (b, ell) in enumerate(zip(self.betas(omega), lengths, strict=True)):
            a, c = dofs[s][-1][0], dofs[s + 1][0][0]  # right end of node s, left of s + 1
            ii = np.array([a, a + 1, c, c + 1])
            K[np.ix_(ii, ii)] += _seg.dynamic_stiffness(b, ell, EIs[s])
        for pairs in dofs:
            for p, (kv, kp, m) in pairs:
                kv = 0.0 if math.isinf(kv) else kv
                kp = 0.0 if math.isinf(kp) else kp
                if kv or kp or m:
                    K[p : p + 2, p : p + 2] += _seg.point_dynamic_stiffness(kv, kp, m, omega)
        for j in self.joints:  # the coupling springs between the two ends
            (pl, _), (pr, _) = dofs[j.node]
            for d, k in ((0, j.k_v), (1, j.k_phi)):
                K[pl + d, pl + d] += k
                K[pr + d, pr + d] += k
                K[pl + d, pr + d] -= k
                K[pr + d, pl + d] -= k
        free = self.free_dofs()
        return K[np.ix_(free, free)]

    def j0(self, omega: float) -> int:
        """Clamped–clamped frequencies of all segments below omega (Wittrick–Williams J0)."""
        total = 0
        for b, ell in zip(self.betas(omega), self.lengths, strict=True):
            z = b * ell
            i = int(math.floor(z / math.pi))
            sg = np.sign(_seg.clamped_determinant(b, ell))
            total += i - int(round((1 - (-1) ** i * sg) / 2))
        return total

    def krylov_mask(self, omega: float) -> NDArray[np.bool_]:
        """Segments that use the Krylov basis at this frequency (beta*l < KRYLOV_Z)."""
        return self.betas(omega) * self.lengths < KRYLOV_Z

    def global_matrix(self, omega: float, mask: NDArray[np.bool_] | None = None) -> FloatArray:
        """Boundary and continuity conditions on the segment coefficients, (4S, 4S).

        Segment s uses the scaled basis or (``mask[s]``) the Krylov basis [S, T, U, V](beta xi);
        every row is scaled to O(1), so ``det`` changes sign exactly at natural frequencies
        (with the basis choice held fixed) and the null vector gives the mode shape.
        Ends: EI w3 + (k_v - omega^2 m) w = 0 and -EI w2 + k_phi w1 = 0 at x = 0 (signs of the
        EI terms reversed at x = L), w_k the k-th derivative.  Inner nodes: a rigid DOF gives
        w = 0 (or w1 = 0) on both sides; a free or elastic one continuity of w (w1) and the
        equilibrium ``EI_L w3_L - EI_R w3_R - k_d w = 0`` (``EI_L w2_L - EI_R w2_R + k_phi w1
        = 0``), k_d = k_v - omega^2 m: with no spring, continuity of w2 and w3 (x EI).
        """
        if mask is None:
            mask = self.krylov_mask(omega)
        n = self.n_seg
        betas = self.betas(omega)
        lengths = self.lengths
        EIs = self.EIs
        N0, N1 = [], []  # normalised derivative matrices (4x4) at xi = 0 and xi = l
        for sg in range(n):
            b, ell = betas[sg], lengths[sg]
            if mask[sg]:
                N0.append(np.eye(4))
                N1.append(krylov_end_matrix(b * ell))
            else:
                D8 = _seg.basis_end_derivatives(b, ell)
                N0.append(D8[:4])
                N1.append(D8[4:])
        G = np.zeros((4 * n, 4 * n))
        row = 0
        for side in (0, 1):
            sg = 0 if side == 0 else n - 1
            Nm = N0[0] if side == 0 else N1[n - 1]
            b, EI = betas[sg], EIs[sg]
            sgn = 1.0 if side == 0 else -1.0
            cols = slice(4 * sg, 4 * sg + 4)
            kv, kp, m = self.node_support(0 if side == 0 else n)
            if math.isinf(kv):
                G[row, cols] = Nm[0]
            else:
                kd = kv - omega**2 * m
                G[row, cols] = (sgn * EI * b**3 * Nm[3] + kd * Nm[0]) / (EI * b**3 + abs(kd))
            row += 1
            if math.isinf(kp):
                G[row, cols] = Nm[1]
            else:
                G[row, cols] = (-sgn * EI * b**2 * Nm[2] + kp * b * Nm[1]) / (EI * b**2 + kp * b)
            row += 1
        for sg in range(n - 1):
            joint = self._joint_at.get(sg + 1)
            if joint is not None:
                row = _joint_rows(G, row, sg, betas, EIs, N0, N1, joint)
            else:
                support = self.node_support(sg + 1)
                row = _inner_node_rows(G, row, sg, betas, EIs, N0, N1, support, omega)
        return G

    def count(self, omega: float) -> int:
        """Number of natural frequencies strictly below omega (Wittrick–Williams J)."""
        K = self.assembled(omega)
        K = 0.5 * (K + K.T)
        neg = int(np.sum(linalg.eigvalsh(K) < 0.0))
        return self.j0(omega) + neg


KRYLOV_Z = 2.0  # segments with beta*l below this use the Krylov basis (no cancellation)


def _inner_node_rows(G, row, sg, betas, EIs, N0, N1, support, omega) -> int:
    """The four rows of the inner node between segments `sg` and `sg` + 1 (see
    `BeamChain.global_matrix`); returns the next row."""
    kv, kp, m = support
    b1, b2 = betas[sg], betas[sg + 1]
    E1, E2 = EIs[sg], EIs[sg + 1]
    bref, Eref = max(b1, b2), max(E1, E2)
    left, right = slice(4 * sg, 4 * sg + 4), slice(4 * sg + 4, 4 * sg + 8)
    if kv == 0.0 and kp == 0.0 and m == 0.0 and E1 == E2:  # a free inner node: continuity
        for k in range(4):
            G[row + k, left] = (b1 / bref) ** k * N1[sg][k]
            G[row + k, right] = -((b2 / bref) ** k) * N0[sg + 1][k]
        return row + 4
    L1 = [(b1 / bref) ** k * N1[sg][k] for k in range(4)]  # w_k / bref^k, left of the node
    R0 = [(b2 / bref) ** k * N0[sg + 1][k] for k in range(4)]
    for k, rigid, spring in ((0, math.isinf(kv), kv - omega**2 * m), (1, math.isinf(kp), kp)):
        if rigid:  # w_k = 0 on both sides
            G[row, left] = L1[k]
            G[row + 1, right] = R0[k]
            row += 2
            continue
        G[row, left], G[row, right] = L1[k], -R0[k]  # continuity of w_k
        # equilibrium: moment (k = 1, rows of w2) or shear (k = 0, rows of w3)
        j = 3 if k == 0 else 2
        sgn = -1.0 if k == 0 else 1.0
        c = spring / (Eref * bref ** (j - k))
        scale = 1.0 + abs(c)
        G[row + 1, left] = ((E1 / Eref) * L1[j] + sgn * c * L1[k]) / scale
        G[row + 1, right] = -(E2 / Eref) * R0[j] / scale
        row += 2
    return row


def _joint_rows(G, row, sg, betas, EIs, N0, N1, joint: Joint) -> int:
    """The four rows of a joint between segments `sg` and `sg` + 1: each end's shear and
    moment in equilibrium with its support and the coupling springs (the end conditions of
    `BeamChain.global_matrix` with the spring force k (w_other - w) as the load), or w = 0
    (w1 = 0) where that end's support is rigid; returns the next row."""
    b1, b2 = betas[sg], betas[sg + 1]
    E1, E2 = EIs[sg], EIs[sg + 1]
    bm = max(b1, b2)
    left, right = slice(4 * sg, 4 * sg + 4), slice(4 * sg + 4, 4 * sg + 8)
    NL, NR = N1[sg], N0[sg + 1]  # w_k / b^k at the two ends
    ends = ((left, right, NL, NR, b1, b2, E1, joint.left, -1.0),
            (right, left, NR, NL, b2, b1, E2, joint.right, 1.0))  # fmt: skip
    for own, other, N, No, b, bo, E, (kv, kp), sgn in ends:
        if math.isinf(kv):
            G[row, own] = N[0]
        else:  # sgn EI w3 + (k_v + k_c) w - k_c w_other = 0
            scale = E * b**3 + kv + joint.k_v
            G[row, own] = (sgn * E * b**3 * N[3] + (kv + joint.k_v) * N[0]) / scale
            G[row, other] = -joint.k_v * No[0] / scale
        row += 1
        if math.isinf(kp):
            G[row, own] = N[1]
        else:  # -sgn EI w2 + (k_phi + k_c) w1 - k_c w1_other = 0
            scale = E * b**2 + (kp + joint.k_phi) * bm
            G[row, own] = (-sgn * E * b**2 * N[2] + (kp + joint.k_phi) * b * N[1]) / scale
            G[row, other] = -joint.k_phi * bo * No[1] / scale
        row += 1
    return row


def krylov(z: ArrayLike) -> FloatArray:
    """Krylov functions [S, T, U, V](z) by their power series (accurate for z <= ~4).

    S = (cosh z + cos z)/2 = sum z^(4k)/(4k)!, T = (sinh z + sin z)/2, U = (cosh z - cos z)/2,
    V = (sinh z - sin z)/2; shape (4,) + shape(z).
    """
    z = np.asarray(z, dtype=float)
    out = np.zeros((4,) + z.shape)
    term = np.ones_like(z)  # z^m / m!
    for m in range(0, 80):
        if m > 0:
            term = term * z / m
        out[m % 4] += term
        if m > 8 and np.all(np.abs(term) < 1e-18 * np.maximum(np.abs(out[0]), 1.0)):
            break
    return out


def krylov_end_matrix(z: float) -> FloatArray:
    """Normalised derivatives (rows k = 0..3) of [S, T, U, V] at z (columns)."""
    S, T, U, V = krylov(z)
    return np.array([[S, T, U, V], [V, S, T, U], [U, V, S, T], [T, U, V, S]])


def _det_scaled(chain: BeamChain, omega: float) -> float:
    K = chain.assembled(omega)
    sign, logdet = np.linalg.slogdet(K)
    return float(sign * math.exp(logdet / K.shape[0] - 30.0)) if sign != 0 else 0.0


def _omega_scale(chain: BeamChain) -> float:
    """A frequency scale: first SS frequency of the whole beam with the mean mass."""
    L = chain.nodes[-1]
    mu_mean = float(np.sum(np.asarray(chain.mass_per_length) * chain.lengths) / L)
    EI_mean = float(np.sum(chain.EIs * chain.lengths) / L)
    return (math.pi / L) ** 2 * math.sqrt(EI_mean / mu_mean)


def natural_frequencies(
    chain: BeamChain, n_modes: int, rtol: float = 4 * np.finfo(float).eps
) -> FloatArray:
    """The lowest `n_modes` circular frequencies [rad/s] of `chain` (ascending, with repeats).

    Raises
    ------
    InvalidModelError
        If the beam is a mechanism (rigid-body modes at zero frequency).
    SolverError
        If a root cannot be bracketed.
    """
    w_ref = _omega_scale(chain)
    w_min = 1e-4 * w_ref  # dynamic stiffness loses precision for beta*l << 1e-2
    if chain.count(w_min) > 0:
        raise InvalidModelError(
            "supports: the beam is a mechanism (zero-frequency rigid-body mode); "
            "give a vertical spring at both ends or a rotational spring (k_v/k_phi > 0)"
        )
    # upper bracket
    hi = w_ref * max(1.0, n_modes) ** 2
    for _ in range(200):
        if chain.count(hi) >= n_modes:
            break
        hi *= 2.0
    else:  # pragma: no cover
        raise SolverError(f"n_modes={n_modes}: could not bracket the frequencies")
    lo_b = np.full(n_modes, w_min)
    hi_b = np.full(n_modes, hi)
    roots = np.empty(n_modes)
    for i in range(n_modes):  # mode i+1: J(lo) <= i, J(hi) >= i+1
        lo, up = lo_b[i], hi_b[i]
        for _ in range(200):
            j_lo, j_up = chain.count(lo), chain.count(up)
            if (
                j_lo == i
                and j_up == i + 1
                and chain.j0(lo) == chain.j0(up)
                and (up - lo) < 0.5 * up
            ):
                break
            if (up - lo) <= 4 * np.finfo(float).eps * up:
                break  # multiple root (J jumps by more than one): bisection has converged
            mid = 0.5 * (lo + up)
            j_mid = chain.count(mid)
            # use every evaluation to tighten the brackets of all modes
            below = np.arange(n_modes) >= j_mid  # modes with index >= j_mid lie above mid
            lo_b[below] = np.maximum(lo_b[below], mid)
            hi_b[~below] = np.minimum(hi_b[~below], mid)
            lo, up = lo_b[i], hi_b[i]
        else:  # pragma: no cover
            raise SolverError(f"mode {i + 1}: Wittrick–Williams bisection did not converge")
        if (up - lo) <= 4 * np.finfo(float).eps * up:
            roots[i] = 0.5 * (lo + up)
            continue
        roots[i] = _refine(chain, lo, up, i, rtol)
        lo_b[i + 1 :] = np.maximum(lo_b[i + 1 :], lo)
    return roots


def _det_global(chain: BeamChain, omega: float, mask: NDArray[np.bool_]) -> float:
    sign, logdet = np.linalg.slogdet(chain.global_matrix(omega, mask))
    return float(sign * math.exp(logdet / (4 * chain.n_seg))) if sign != 0 else 0.0


def _refine(chain: BeamChain, lo: float, up: float, i: int, rtol: float) -> float:
    """Root in [lo, up] (isolated by the Wittrick–Williams count) to `rtol`.

    Brent's method on the determinant of the well-conditioned global matrix; the bracket is
    widened slightly because the count, made with the dynamic stiffness, can be less precise
    than the global determinant for very short, heavy segments at low frequency.  Falls back
    to the determinant of the dynamic stiffness, then to bisection on the count.
    """
    mask = chain.krylov_mask(0.5 * (lo + up))
    for widen in (0.0, 1e-6, 1e-4):
        a, b = lo * (1 - widen), up * (1 + widen)
        fa, fb = _det_global(chain, a, mask), _det_global(chain, b, mask)
        if fa == 0.0:
            return a
        if fb == 0.0:
            return b
        if np.sign(fa) != np.sign(fb):
            return optimize.brentq(
                lambda w: _det_global(chain, w, mask), a, b, xtol=1e-300, rtol=rtol, maxiter=200
            )
    f_lo, f_up = _det_scaled(chain, lo), _det_scaled(chain, up)
    if f_lo != 0.0 and f_up != 0.0 and np.sign(f_lo) != np.sign(f_up):
        return optimize.brentq(
            lambda w: _det_scaled(chain, w), lo, up, xtol=1e-300, rtol=rtol, maxiter=200
        )
    return _bisect_count(chain, lo, up, i, rtol)


def _bisect_count(chain: BeamChain, lo: float, up: float, i: int, rtol: float) -> float:
    while up - lo > rtol * up:
        mid = 0.5 * (lo + up)
        if chain.count(mid) > i:
            up = mid
        else:
            lo = mid
    return 0.5 * (lo + up)


def modes_of_chain(
    chain: BeamChain, n_modes: int, damping_ratio: float, label: str = ""
) -> ModeSet:
    """Compute, normalise and mass-normalise-check the lowest `n_modes` modes of `chain`."""
    omegas = natural_frequencies(chain, n_modes)
    betas = np.empty((n_modes, chain.n_seg))
    coeffs = np.empty((n_modes, chain.n_seg, 4))
    i = 0
    while i < n_modes:
        w = omegas[i]
        # group (numerically) repeated roots
        j = i + 1
        while j < n_modes and abs(omegas[j] - w) <= 1e-10 * w:
            j += 1
        mask = chain.krylov_mask(w)
        _, _, vh = np.linalg.svd(chain.global_matrix(w, mask))
        null = vh[-(j - i) :]  # (multiplicity, 4 n_seg)
        b = chain.betas(w)
        for m in range(j - i):
            c = null[m].reshape(chain.n_seg, 4)
            for sg in range(chain.n_seg):
                if mask[sg]:
                    c[sg] = _seg.krylov_to_scaled(b[sg], chain.lengths[sg]) @ c[sg]
            betas[i + m] = b
            coeffs[i + m] = c
        i = j
    ms = ModeSet(
        omega=omegas,
        modal_mass=np.ones(n_modes),
        damping_ratio=np.full(n_modes, damping_ratio),
        nodes=np.asarray(chain.nodes, dtype=float),
        beta=betas,
        coeffs=coeffs,
        mass_per_length=np.asarray(chain.mass_per_length, dtype=float),
        point_masses=tuple(
            (float(chain.nodes[i]), chain.node_support(i)[2])
            for i in range(chain.n_seg + 1)
            if chain.node_support(i)[2] > 0
        ),
        label=label,
        bending_stiffness=chain.EIs,
    )
    return _normalise(ms)


def _normalise(ms: ModeSet) -> ModeSet:
    """Scale to max |phi| = 1 (largest value positive) and compute the modal masses."""
    L = ms.span
    n_grid = max(2001, int(40 * np.max(ms.beta) * L / np.pi) + 1)
    x = np.unique(np.concatenate([np.linspace(0.0, L, n_grid), ms.nodes]))
    ph = ms.phi(x)
    rows = np.arange(ms.n_modes)
    scale = ph[rows, np.argmax(np.abs(ph), axis=1)]
    # the extremum between grid points: at the vertex of the parabola through the three
    # samples (of the shape turned positive there), evaluated exactly
    idx, _, shift = sampled_maximum(np.sign(scale)[:, None] * ph, axis=1)
    ok = (idx > 0) & (idx < x.size - 1)
    if np.any(ok):
        h = np.diff(x)[np.clip(idx, 1, x.size - 2) - 1]
        xs = np.clip(x[idx] + shift * h, 0.0, L)
        peak = ms.phi(xs)[rows, rows]
        scale = np.where(ok & (np.abs(peak) > np.abs(scale)), peak, scale)
    ms2 = replace(ms, coeffs=ms.coeffs / scale[:, None, None])
    return replace(ms2, modal_mass=modal_masses(ms2))


def segment_masses(ms: ModeSet) -> FloatArray:
    """Each segment's share of the modal masses, mu_s c^T G_s c: (n_modes, n_seg) [kg]."""
    lengths = np.diff(ms.nodes)
    out = np.zeros((ms.n_modes, lengths.size))
    for n in range(ms.n_modes):
        for s, ell in enumerate(lengths):
            G = _seg.gram_matrix(ms.beta[n, s], ell)
            c = ms.coeffs[n, s]
            out[n, s] = ms.mass_per_length[s] * float(c @ G @ c)
    return out


def modal_masses(ms: ModeSet) -> FloatArray:
    """Closed-form modal masses: sum_s mu_s c^T G_s c + point masses (Gram matrix of the basis)."""
    out = segment_masses(ms).sum(axis=1)
    for x, m in ms.point_masses:
        out += m * ms.phi([x])[:, 0] ** 2
    return out
