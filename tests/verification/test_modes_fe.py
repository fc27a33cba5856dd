"""Independent finite-element check of the analytic beam modes.

``modal_tbi.bridges`` / ``modal_tbi.modes`` compute the modes of simply supported and
spring-supported Euler-Bernoulli beams (portal-frame equivalents, domain brief section 2) from
the exact segment solution. This module checks them against a finite-element model sharing no
code with the package (``tests/references/fe.py``, the test suite's one FE reference):

* Hermite cubic beam elements with the consistent mass matrix (the element matrices are the
  exact integrals for a uniform segment, e.g. Przemieniecki, *Theory of Matrix Structural
  Analysis*, 1968, or Cook et al., *Concepts and Applications of FEA*, ch. 16);
* translational and rotational springs added at the end nodes; ``math.inf`` removes the DOF;
* an end mass lumped at the end node (translation only, no rotary inertia), or spread over
  ``mass_length`` as extra mass per length on the elements inside it (element boundaries lie on
  the ``mass_length`` points, elements there are shortened by ``(mu / mu_spread)**0.25`` so that
  ``beta h`` is the same as on the deck);
* the generalised eigenproblem ``K v = omega^2 M v`` by ``scipy.linalg.eigh``.

A second, non-FE reference for the frequencies is a transfer-matrix solution in 50-digit
``mpmath`` arithmetic (Krylov-Duncan functions per uniform segment, secant iteration on the
2 x 2 boundary determinant; ``tests/references/beam_exact.py``, with the classical clamped
solutions), which the FE model matches to <= 6.4e-8 in every case below.

Numerics of the FE model. Solved naively, ``eigh`` loses the lowest eigenvalues to rounding:
its absolute error is about ``eps * lambda_max`` and ``lambda_max`` grows as ``h**-4`` (with 400
elements mode 1 of the simply supported beam is off by 2e-5, with soft springs the quasi rigid
body modes by 1 %). The eigenvectors of the lowest 22 modes from ``eigh`` are therefore improved
by one inverse-iteration step with ``K + lambda_ref M`` and the frequencies taken from a
Rayleigh-Ritz step in which the projected stiffness is the bending energy summed over elements
from curvatures at Gauss points (a sum of squares, free of the cancellation in ``v^T K v``) plus
the spring energies; the final values are the Rayleigh quotients of the Ritz vectors. That makes
the frequencies independent of rounding to ~1e-12 for all cases below (checked against the
50-digit reference).

FE accuracy, the origin of the tolerances. For Hermite cubics with the consistent mass matrix
the frequency error is ``omega_h / omega - 1 ~ (beta h)**4 / 1440`` (``beta`` the wavenumber,
``h`` the element length). With ``N_EL = 400`` elements this is 5.5e-8 for the 12th simply
supported mode (``beta L = 12 pi``). Measured (tests in section 0):

* frequencies: <= 6e-8 against the closed forms and <= 6.4e-8 against the 50-digit reference,
  observed order 4; every comparison also checks the FE model's own Richardson estimate
  ``|omega_400 - omega_200| / 15 < RTOL_FREQ / 10``. ``RTOL_FREQ = 1e-6`` (15 x the FE error);
* modal masses of the scaled FE eigenvectors: error ~``(beta h)**4 / 360`` <= 2.6e-7,
  ``RTOL_MASS = 2e-6``;
* nodal translations and rotations: superconvergent without point masses (<= 1e-10), order
  ``h**4`` with end point masses, worst 5e-7 (mode 12, point masses at near-clamped ends),
  ``RTOL_SHAPE = 5e-6``. ``1 - MAC`` is then below ``RTOL_SHAPE**2``; required
  ``MAC > 0.9999`` (brief) and ``1 - MAC < 1e-10``.

Quantities that do not involve the FE model (orthogonality of the analytic modes by
Gauss-Legendre quadrature, the moment boundary condition, the stiff-spring limit, the 50-digit
reference) have tolerances derived from floating-point rounding, from the solver's stated root
tolerance or from perturbation theory, stated in each test.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import pytest

from modal_tbi.bridges import SimplySupportedBeam, SpringSupportedBeam, Support
from tests.references import beam_exact
from tests.references import fe as fe_ref
from tests.references.beam_exact import clamped_roots as _clamped_roots
from tests.references.beam_exact import clamped_shape as _clamped_shape
from tests.references.fe import End, FEModes

N_EL = 400  # elements over the span (element length L / N_EL on the deck)
N_MODES = 12
RTOL_FREQ = 1e-6
RTOL_SHAPE = 5e-6
RTOL_MASS = 2e-6
MAC_MIN = 0.9999
ONE_MINUS_MAC_MAX = 1e-10

# ---------------------------------------------------------------------------------------------
# The finite-element model (tests/references/fe.py) and the mesh used here
# ---------------------------------------------------------------------------------------------


def fe_modes(
    span: float,
    EI: float,
    mu: float,
    left: End,
    right: End,
    n_el: int = N_EL,
    n_modes: int = N_MODES,
) -> FEModes:
    """Lowest `n_modes` modes of the beam by Hermite cubic finite elements
    (`tests.references.fe.fe_modes`, cached there)."""
    return fe_ref.fe_modes(span, EI, mu, left, right, n_el, n_modes)


# ---------------------------------------------------------------------------------------------
# Cases
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Case:
    span: float
    EI: float
    mu: float
    left: End
    right: End

    def analytic(self, n_modes: int = N_MODES):
        beam = SpringSupportedBeam(
            span=self.span,
            EI=self.EI,
            mass_per_length=self.mu,
            damping_ratio=0.02,
            left=Support(*self.left),
            right=Support(*self.right),
        )
        return beam.modes(n_modes=n_modes)

    def fe(self, n_el: int = N_EL) -> FEModes:
        return fe_modes(self.span, self.EI, self.mu, self.left, self.right, n_el=n_el)


# Base beam: the ERRI D214 10 m beam of the domain brief (EI = 3 803 120 kNm^2, 10 t/m).
L0, EI0, MU0 = 10.0, 3.80312e9, 1.0e4
KV0, KP0 = EI0 / L0**3, EI0 / L0  # stiffness scales [N/m], [N m/rad]
M_LEFT, M_RIGHT = 0.5 * MU0 * L0, 0.2 * MU0 * L0  # end masses [kg]
SPREAD = 0.1  # m, as in the published portal-frame models

_STIFFNESS = {  # (left k_v, left k_phi), (right k_v, right k_phi) in units of EI/L^3, EI/L
    "soft": ((1e-3, 2e-3), (3e-3, 0.5e-3)),  # two quasi-rigid-body modes lowest
    "moderate": ((1.0, 2.0), (0.5, 3.0)),
    "stiff": ((1e6, 2e6), (3e6, 0.5e6)),  # near clamped-clamped (k_phi large too)
}
_MASSES = {  # (left mass, left mass_length), (right mass, right mass_length)
    "no-mass": ((0.0, 0.0), (0.0, 0.0)),
    "point": ((M_LEFT, 0.0), (M_RIGHT, 0.0)),
    "spread": ((M_LEFT, SPREAD), (M_RIGHT, SPREAD)),
    "mixed": ((M_LEFT, 0.0), (M_RIGHT, SPREAD)),
}


def _sweep_case(stiff: str, mass: str) -> Case:
    (kvl, kpl), (kvr, kpr) = _STIFFNESS[stiff]
    (ml, ll), (mr, lr) = _MASSES[mass]
    return Case(
        L0,
        EI0,
        MU0,
        End(kvl * KV0, kpl * KP0, ml, ll),
        End(kvr * KV0, kpr * KP0, mr, lr),
    )


CASES: dict[str, Case] = {f"{s}-{m}": _sweep_case(s, m) for s in _STIFFNESS for m in _MASSES}
CASES.update(
    {
        # rigid / free DOFs combined with springs and masses
        "pinned|spring-spread": Case(
            L0, EI0, MU0, End(math.inf, 0.0, M_LEFT, SPREAD), End(KV0, 2 * KP0, M_RIGHT, SPREAD)
        ),
        "clamped|free-tipmass": Case(
            L0, EI0, MU0, End(math.inf, math.inf), End(0.0, 0.0, M_RIGHT, 0.0)
        ),
        "rigid-kv|rotational-springs": Case(
            L0, EI0, MU0, End(math.inf, 0.3 * KP0, M_LEFT, 0.0), End(math.inf, 5 * KP0)
        ),
        "vertical-springs|no-rotation": Case(
            L0, EI0, MU0, End(0.01 * KV0, math.inf, M_LEFT, SPREAD), End(0.1 * KV0, math.inf)
        ),
    }
)

# Reference portal frames (domain brief section 2): E = 20.4 GPa; I [m^4], m [kg/m],
# m_foundation [kg], k_v [N/m], k_phi [N m/rad] at both ends; published f1..f3 [Hz].
E_PORTAL = 20.4e9
PORTALS = {
    "Ava": (6.5, 0.14, 17126.0, 368267.0, 1604e6, 959e6, (9.59, 10.55, 22.25)),
    "Orrvik": (15.25, 0.48, 22625.0, 459410.0, 1984e6, 2208e6, (5.88, 9.74, 11.0)),
    "Norra Kungsvägen": (15.7, 1.59, 21712.0, 547456.0, 2294e6, 6581e6, (8.09, 9.9, 13.68)),
}


def _portal(name: str, mass_length: float) -> Case:
    L, inertia, mu, m_f, k_v, k_phi, _ = PORTALS[name]
    end = End(k_v, k_phi, m_f, mass_length)
    return Case(L, E_PORTAL * inertia, mu, end, end)


for _name in PORTALS:
    _slug = _name.replace(" ", "").replace("ä", "a")  # ASCII test ids
    CASES[f"portal-{_slug}-spread"] = _portal(_name, SPREAD)
    CASES[f"portal-{_slug}-point"] = _portal(_name, 0.0)

CASE_IDS = list(CASES)


# ---------------------------------------------------------------------------------------------
# Helpers
# ---------------------------------------------------------------------------------------------


def _scale_to(target: np.ndarray, v: np.ndarray) -> float:
    """Least-squares factor c minimising |c v - target|."""
    return float(v @ target / (v @ v))


def _mac(a: np.ndarray, b: np.ndarray) -> float:
    return float((a @ b) ** 2 / ((a @ a) * (b @ b)))


def _quadrature(case: Case, n_panels: int = 16, n_gauss: int = 48):
    """Gauss-Legendre nodes x [m], weights [m] and mu(x) [kg/m] over the deck.

    The deck is split at the mass_length points; each piece into `n_panels` panels with
    `n_gauss` points each (exact for polynomials of degree 95 per panel; the integrands
    phi_i phi_j of 12 modes have at most ~24 half-waves per span, < 2 per panel). Converged:
    8 x 24 and 32 x 96 points give the same Gram matrices to 1e-13.
    """
    L, mu = case.span, case.mu
    pieces = []  # (x0, x1, mu)
    a, b = case.left.mass_length, case.right.mass_length
    x_in, x_out = (a if a > 0 else 0.0), (L - b if b > 0 else L)
    if a > 0:
        pieces.append((0.0, a, mu + case.left.mass / a))
    pieces.append((x_in, x_out, mu))
    if b > 0:
        pieces.append((x_out, L, mu + case.right.mass / b))
    t, wt = np.polynomial.legendre.leggauss(n_gauss)
    xs, ws, mus = [], [], []
    for x0, x1, m in pieces:
        edges = np.linspace(x0, x1, n_panels + 1)
        for p0, p1 in zip(edges[:-1], edges[1:], strict=True):
            xs.append(0.5 * (p0 + p1) + 0.5 * (p1 - p0) * t)
            ws.append(0.5 * (p1 - p0) * wt)
            mus.append(np.full(n_gauss, m))
    return np.concatenate(xs), np.concatenate(ws), np.concatenate(mus)


def _point_masses(case: Case) -> list[tuple[float, float]]:
    out = []
    if case.left.mass > 0 and case.left.mass_length == 0:
        out.append((0.0, case.left.mass))
    if case.right.mass > 0 and case.right.mass_length == 0:
        out.append((case.span, case.right.mass))
    return out


def _fe_error_estimate(case: Case) -> np.ndarray:
    """Richardson estimate of the relative FE frequency error with N_EL elements (order 4)."""
    fine, coarse = case.fe(N_EL), case.fe(N_EL // 2)
    return np.abs(coarse.omega / fine.omega - 1.0) / 15.0


@functools.lru_cache(maxsize=64)
def _mp_frequencies(case_id: str) -> np.ndarray:
    """Natural frequencies [rad/s] of CASES[case_id] by the secant method on the 50-digit
    transfer-matrix determinant (`tests.references.beam_exact.mp_frequencies`), started at the
    FE frequency and 1e-6 above it (FE error < 1e-7 while modes are > 1e-2 apart, so each start
    converges to its own root; the tests check that the root stays within 1e-6 of the FE
    value). Converged to |d omega| < 1e-30 omega."""
    case = CASES[case_id]
    return beam_exact.mp_frequencies(
        case.span, case.EI, case.mu, case.left, case.right, case.fe().omega, dps=50
    )


# ---------------------------------------------------------------------------------------------
# 0. The FE model against closed forms (establishes the FE error used in the tolerances)
# ---------------------------------------------------------------------------------------------


def test_fe_reproduces_simply_supported_closed_form():
    """FE model vs omega_n = (n pi / L)^2 sqrt(EI/m), phi_n = sin(n pi x / L), M_n = m L / 2.

    Reference: closed form (domain brief section 2). Expected FE error (beta h)^4 / 1440
    (Hermite cubics, consistent mass): 5.5e-8 for n = 12 with 400 elements; asserted < 1e-7,
    with observed convergence order 4 (error ratio 200 -> 400 elements in [14, 18] for the
    modes where the error is well above rounding), nodal shapes < 2e-7 and modal masses
    < 3e-7 (their error is ~(beta h)^4 / 360 = 2.2e-7 for n = 12).
    """
    n = np.arange(1, N_MODES + 1)
    exact = (n * np.pi / L0) ** 2 * math.sqrt(EI0 / MU0)
    ss = End(math.inf, 0.0)
    fine = fe_modes(L0, EI0, MU0, ss, ss, N_EL)
    coarse = fe_modes(L0, EI0, MU0, ss, ss, N_EL // 2)
    err_f, err_c = fine.omega / exact - 1, coarse.omega / exact - 1
    predicted = (n * np.pi / N_EL) ** 4 / 1440
    assert np.all(np.abs(err_f) < 1e-7), err_f
    assert np.allclose(err_f[3:], predicted[3:], rtol=0.05), (err_f, predicted)
    ratio = err_c[5:] / err_f[5:]
    assert np.all((ratio > 14) & (ratio < 18)), ratio
    shapes = np.sin(np.outer(n, fine.x) * np.pi / L0)
    for i in range(N_MODES):
        c = _scale_to(shapes[i], fine.w[i])
        assert np.max(np.abs(c * fine.w[i] - shapes[i])) < 2e-7
        assert abs(c**2 * fine.generalized_mass[i] / (MU0 * L0 / 2) - 1) < 3e-7
        d_exact = (n[i] * np.pi / L0) * np.cos(n[i] * np.pi * fine.x / L0)
        assert np.max(np.abs(c * fine.theta[i] - d_exact)) < 2e-7 * n[i] * np.pi / L0


@pytest.mark.parametrize(
    ("label", "left", "right", "sign"),
    [
        ("clamped-clamped", End(math.inf, math.inf), End(math.inf, math.inf), 1.0),
        ("clamped-free", End(math.inf, math.inf), End(0.0, 0.0), -1.0),
    ],
)
def test_fe_reproduces_classical_end_conditions(label, left, right, sign):
    """FE model and analytic ModeSet vs the classical solutions: frequency equation
    cos(bL) cosh(bL) = +1 (clamped-clamped) or -1 (cantilever), omega = (bL/L)^2 sqrt(EI/m),
    phi = cosh - cos - sigma (sinh - sin) with int phi^2 dx = L (Blevins, *Formulas for Natural
    Frequency and Mode Shape*, table 8-1). Checks rigid and free DOFs and sets the tolerances:

    * FE frequencies: error (beta h)^4 / 1440 <= 6e-8 for 12 modes, asserted < 1e-7;
    * FE modal masses (scaled as below): error ~(beta h)^4 / 360, measured <= 2.6e-7,
      asserted < 3e-7 -- hence RTOL_MASS = 2e-6 elsewhere;
    * FE nodal translations and rotations after least-squares scaling: without point masses
      the nodal values are superconvergent (measured <= 1e-11 of the maximum), asserted
      < 1e-9 (with point masses see ``test_fe_nodal_shapes_converge_with_point_masses``);
    * the analytic ModeSet against the same closed form: frequencies rtol 1e-10 (root finder
      1e-13), shapes 1e-9 of max |phi| (rounding of the segment solution).
    """
    roots = _clamped_roots(sign, N_MODES)
    exact = (roots / L0) ** 2 * math.sqrt(EI0 / MU0)
    fe = fe_modes(L0, EI0, MU0, left, right, N_EL)
    assert np.all(np.abs(fe.omega / exact - 1) < 1e-7), (label, fe.omega / exact - 1)
    for i, z in enumerate(roots):
        phi, dphi = _clamped_shape(z, fe.x / L0, sign)
        c = _scale_to(phi, fe.w[i])
        dev_w = np.max(np.abs(c * fe.w[i] - phi)) / np.max(np.abs(phi))
        dev_t = np.max(np.abs(c * fe.theta[i] * L0 - dphi)) / np.max(np.abs(dphi))
        dev_m = c**2 * fe.generalized_mass[i] / (MU0 * L0) - 1
        assert dev_w < 1e-9 and dev_t < 1e-9 and abs(dev_m) < 3e-7, (i + 1, dev_w, dev_t, dev_m)
    ms = Case(L0, EI0, MU0, left, right).analytic()
    np.testing.assert_allclose(ms.omega, exact, rtol=1e-10, err_msg=label)
    x = np.linspace(0.0, L0, 2001)
    got = ms.phi(x)
    for i, z in enumerate(roots):
        phi, _ = _clamped_shape(z, x / L0, sign)
        c = _scale_to(got[i], phi)
        dev = np.max(np.abs(c * phi - got[i]))
        assert dev < 1e-9, f"{label} mode {i + 1}: analytic shape deviates by {dev:.2e}"


def test_fe_nodal_shapes_converge_with_point_masses():
    """FE nodal shapes with end point masses (case ``stiff-point``: point masses at nearly
    clamped ends, the worst case for the FE shapes): the difference between 400 and 800
    elements at the common nodes, an h^4 Richardson estimate of the 400-element error times
    15/16, must be < RTOL_SHAPE / 5 (measured 5e-7 for mode 12); its ratio to the 200 vs 400
    difference confirms order 4 (ratio 16 +- 3 where above rounding).
    """
    case = CASES["stiff-point"]
    meshes = [case.fe(n) for n in (N_EL // 2, N_EL, 2 * N_EL)]
    diffs = []
    for coarse, fine in zip(meshes[:-1], meshes[1:], strict=True):
        common = np.isin(np.round(fine.x, 12), np.round(coarse.x, 12))
        assert common.sum() == coarse.x.size
        d = []
        for i in range(N_MODES):
            ref = fine.w[i, common]
            c = _scale_to(ref, coarse.w[i])
            d.append(np.max(np.abs(c * coarse.w[i] - ref)) / np.max(np.abs(ref)))
        diffs.append(np.array(d))
    est_400 = diffs[1]
    assert np.all(est_400 < RTOL_SHAPE / 5), est_400
    big = diffs[1] > 1e-9
    ratio = diffs[0][big] / diffs[1][big]
    assert np.all((ratio > 13) & (ratio < 19)), ratio


@pytest.mark.parametrize("case_id", CASE_IDS)
def test_frequencies_match_transfer_matrix_reference(case_id):
    """Frequencies vs the 50-digit transfer-matrix reference of this module (exact
    Krylov-Duncan transfer matrices per uniform segment, boundary determinant, secant to
    1e-30; independent of both the FE model and the package's dynamic-stiffness solver).

    * FE model: < RTOL_FREQ / 10 (its discretisation error, (beta h)^4 / 1440 <= 6e-8);
    * analytic ModeSet: rtol 1e-10. ``modes.natural_frequencies`` claims rtol 1e-13 (Brent on
      the determinant); 1e-10 leaves three orders of magnitude for its conditioning.
    """
    case = CASES[case_id]
    ref = _mp_frequencies(case_id)
    fe = case.fe()
    assert np.all(np.abs(ref / fe.omega - 1) < 1e-6), "secant left its FE start"
    assert np.all(np.diff(ref) > 0), "reference roots not distinct"
    err_fe = np.abs(fe.omega / ref - 1)
    assert np.all(err_fe < RTOL_FREQ / 10), f"FE model: {err_fe}"
    ms = case.analytic()
    rel = ms.omega / ref - 1
    bad = np.flatnonzero(np.abs(rel) > 1e-10)
    assert bad.size == 0, "\n".join(
        f"{case_id} mode {i + 1}: analytic f = {ms.f[i]:.13g} Hz, reference "
        f"f = {ref[i] / (2 * np.pi):.13g} Hz, rel diff {rel[i]:.2e}"
        for i in bad
    )


# ---------------------------------------------------------------------------------------------
# 1.-3. Analytic ModeSet vs FE: frequencies, shapes, modal masses
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("case_id", CASE_IDS)
def test_frequencies_match_fe(case_id):
    """12 analytic frequencies vs the FE model (this module), spring stiffnesses from 1e-3 to
    1e6 x (EI/L^3, EI/L), left != right, no / point / spread (0.1 m) / mixed end masses, rigid
    and free DOFs, and the three reference portal frames.

    Tolerance RTOL_FREQ = 1e-6: the FE error is <= 6.4e-8 (module docstring; checked per case
    by the FE model's own Richardson estimate, which must be < RTOL_FREQ / 10, and by
    ``test_frequencies_match_transfer_matrix_reference``).
    """
    case = CASES[case_id]
    ms, fe = case.analytic(), case.fe()
    assert ms.omega.shape == (N_MODES,)
    assert np.all(np.diff(ms.omega) > 0), "frequencies not ascending"
    est = _fe_error_estimate(case)
    assert np.all(est < RTOL_FREQ / 10), f"FE model under-resolved: {est}"
    np.testing.assert_allclose(ms.f, ms.omega / (2 * np.pi), rtol=1e-15)
    rel = ms.omega / fe.omega - 1
    bad = np.flatnonzero(np.abs(rel) > RTOL_FREQ)
    assert bad.size == 0, "\n".join(
        f"{case_id} mode {i + 1}: analytic f = {ms.f[i]:.10g} Hz, FE f = {fe.f[i]:.10g} Hz, "
        f"rel diff {rel[i]:.2e}"
        for i in bad
    )


@pytest.mark.parametrize("case_id", CASE_IDS)
def test_mode_shapes_match_fe(case_id):
    """Analytic phi(x) and dphi(x) at the FE nodes vs the FE eigenvectors (translations and
    rotations), and the normalisation max |phi| = 1 over the deck.

    MAC > 0.9999 as required, and 1 - MAC < 1e-10; after least-squares scaling the nodal
    deviation is < RTOL_SHAPE = 5e-6 of max |phi| (translations) and of max(max |dphi|,
    1/L) (rotations; 1/L keeps the scale finite for quasi-rigid translation modes): the FE
    nodal error is <= 5e-7 (module docstring). Normalisation:
    max |phi| on a grid of 20 001 points plus the segment ends is <= 1 + 1e-9 and >= 1 - 1e-6
    (grid resolution: (beta dx)^2 / 8 < 1e-6 for 12 modes).
    """
    case = CASES[case_id]
    ms, fe = case.analytic(), case.fe()
    phi, dphi = ms.phi(fe.x), ms.dphi(fe.x)
    assert phi.shape == dphi.shape == (N_MODES, fe.x.size)
    msgs = []
    for i in range(N_MODES):
        mac = _mac(phi[i], fe.w[i])
        c = _scale_to(phi[i], fe.w[i])
        dev_w = np.max(np.abs(c * fe.w[i] - phi[i])) / np.max(np.abs(phi[i]))
        slope_scale = max(np.max(np.abs(dphi[i])), 1.0 / case.span)
        dev_t = np.max(np.abs(c * fe.theta[i] - dphi[i])) / slope_scale
        if not (mac > MAC_MIN and 1 - mac < ONE_MINUS_MAC_MAX):
            msgs.append(f"mode {i + 1}: MAC = {mac:.15f}")
        if dev_w > RTOL_SHAPE or dev_t > RTOL_SHAPE:
            msgs.append(f"mode {i + 1}: shape dev {dev_w:.2e}, slope dev {dev_t:.2e}")
    x = np.unique(np.concatenate([np.linspace(0, case.span, 20001), fe.x[[0, -1]]]))
    peak = np.max(np.abs(ms.phi(x)), axis=1)
    for i in np.flatnonzero((peak > 1 + 1e-9) | (peak < 1 - 1e-6)):
        msgs.append(f"mode {i + 1}: max|phi| = {peak[i]:.12f}, expected 1")
    assert not msgs, f"{case_id}: " + "; ".join(msgs)


@pytest.mark.parametrize("case_id", CASE_IDS)
def test_modal_mass_matches_fe(case_id):
    """Analytic modal mass vs the FE generalised mass v^T M v of the FE eigenvector scaled to
    the analytic normalisation (least squares on the nodal translations).

    Tolerance RTOL_MASS = 2e-6: FE modal masses converge as h^4 with error ~(beta h)^4 / 360,
    measured <= 2.6e-7 against the closed forms (section 0).
    """
    case = CASES[case_id]
    ms, fe = case.analytic(), case.fe()
    phi = ms.phi(fe.x)
    fe_mass = np.array(
        [_scale_to(phi[i], fe.w[i]) ** 2 * fe.generalized_mass[i] for i in range(N_MODES)]
    )
    rel = ms.modal_mass / fe_mass - 1
    bad = np.flatnonzero(np.abs(rel) > RTOL_MASS)
    assert bad.size == 0, "\n".join(
        f"{case_id} mode {i + 1}: analytic M = {ms.modal_mass[i]:.10g} kg, "
        f"FE M = {fe_mass[i]:.10g} kg, rel diff {rel[i]:.2e}"
        for i in bad
    )


# ---------------------------------------------------------------------------------------------
# 4. Orthogonality and boundary conditions of the analytic modes (no FE involved)
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("case_id", CASE_IDS)
def test_modes_orthogonal_in_mass_and_stiffness(case_id):
    """Mass and stiffness Gram matrices of the analytic modes by Gauss-Legendre quadrature.

    M_ij = int mu(x) phi_i phi_j dx + sum_p m_p phi_i(x_p) phi_j(x_p) (spread masses in mu(x),
    split at the mass_length points), K_ij = int EI phi_i'' phi_j'' dx + sum_ends (k_v phi_i
    phi_j + k_phi phi_i' phi_j') over finite springs. Reference: orthogonality of the modes of a
    self-adjoint beam problem in the mass inner product (domain brief section 2; style guide B9).
    Tolerances: |M_ij| < 1e-10 sqrt(M_ii M_jj) for i != j (brief) and M_ii = modal_mass within
    1e-10; the quadrature is converged to 1e-13 (see `_quadrature`), so what remains is the
    accuracy of phi itself. Stiffness: |K_ij - delta_ij omega_i^2 M_ii| < 1e-9 sqrt(K_ii K_jj):
    phi'' of quasi-rigid-body modes is a small difference of terms of size beta^2; where the
    analytic frequencies match the 50-digit reference to 1e-12 this Gram residual is
    <= 2e-11 (soft springs with point masses), the tolerance is 50 x that.
    """
    case = CASES[case_id]
    ms = case.analytic()
    xq, wq, muq = _quadrature(case)
    ph = ms.phi(xq)
    Mg = (ph * (wq * muq)) @ ph.T
    for x_p, m_p in _point_masses(case):
        v = ms.phi([x_p])[:, 0]
        Mg += m_p * np.outer(v, v)
    d2 = ms.d2phi(xq)
    Kg = case.EI * (d2 * wq) @ d2.T
    for x_e, end in ((0.0, case.left), (case.span, case.right)):
        if math.isfinite(end.k_v) and end.k_v > 0:
            v = ms.phi([x_e])[:, 0]
            Kg += end.k_v * np.outer(v, v)
        if math.isfinite(end.k_phi) and end.k_phi > 0:
            v = ms.dphi([x_e])[:, 0]
            Kg += end.k_phi * np.outer(v, v)
    dM, dK = np.diag(Mg), np.diag(Kg)
    off_m = (Mg - np.diag(dM)) / np.sqrt(np.outer(dM, dM))
    np.testing.assert_allclose(dM, ms.modal_mass, rtol=1e-10, err_msg=f"{case_id}: modal mass")
    i, j = np.unravel_index(np.argmax(np.abs(off_m)), off_m.shape)
    assert np.abs(off_m).max() < 1e-10, f"{case_id}: M_{i + 1},{j + 1} / diag = {off_m[i, j]:.2e}"
    target = np.diag(ms.omega**2 * ms.modal_mass)
    off_k = (Kg - target) / np.sqrt(np.outer(dK, dK))
    i, j = np.unravel_index(np.argmax(np.abs(off_k)), off_k.shape)
    assert np.abs(off_k).max() < 1e-9, (
        f"{case_id}: (K - omega^2 M)_{i + 1},{j + 1} / diag = {off_k[i, j]:.2e}"
    )


@pytest.mark.parametrize("case_id", CASE_IDS)
def test_moment_boundary_condition(case_id):
    """Natural boundary condition at each end: EI phi''(0) = k_phi phi'(0) and
    EI phi''(L) = -k_phi phi'(L) (from the variation of (1/2) int EI w''^2 + (1/2) k_phi w'^2;
    no rotary inertia at the ends), phi' = 0 at a clamped end, phi = 0 where k_v = inf.

    Tolerance: 1e-9 of the size of the terms, EI max|phi''| + k_phi |phi'(end)|. Where the
    analytic frequencies match the 50-digit reference to 1e-11 the residual is <= 6e-11
    (rounding of the segment solution); 1e-9 is 15 x that. Rigid DOFs: |phi| or |phi'| below
    1e-10 of the maximum.
    """
    case = CASES[case_id]
    ms = case.analytic()
    x = np.linspace(0, case.span, 4001)
    scale_m = case.EI * np.max(np.abs(ms.d2phi(x)), axis=1)
    msgs = []
    for sign, x_e, end in ((1.0, 0.0, case.left), (-1.0, case.span, case.right)):
        p, dp, d2p = (f([x_e])[:, 0] for f in (ms.phi, ms.dphi, ms.d2phi))
        if math.isinf(end.k_v) and np.any(np.abs(p) > 1e-10):
            msgs.append(f"x={x_e}: phi = {p} with rigid k_v")
        if math.isinf(end.k_phi):
            slope_scale = np.max(np.abs(ms.dphi(x)), axis=1)
            if np.any(np.abs(dp) > 1e-10 * slope_scale):
                msgs.append(f"x={x_e}: phi' = {dp} at a clamped end")
        else:
            resid = case.EI * d2p - sign * end.k_phi * dp
            tol = 1e-9 * (scale_m + end.k_phi * np.abs(dp))
            for i in np.flatnonzero(np.abs(resid) > tol):
                msgs.append(
                    f"x={x_e} mode {i + 1}: EI phi'' = {case.EI * d2p[i]:.6e}, "
                    f"+-k_phi phi' = {sign * end.k_phi * dp[i]:.6e}"
                )
    assert not msgs, f"{case_id}: " + "; ".join(msgs)


# ---------------------------------------------------------------------------------------------
# 5. Reference portal frames
# ---------------------------------------------------------------------------------------------


def _portal_table() -> str:
    rows = [
        f"{'bridge':<18}{'model':<14}{'f1':>9}{'f2':>9}{'f3':>9}   (Hz; published = authors' model)"
    ]
    for name, data in PORTALS.items():
        published = data[-1]
        for label, case in (
            ("FE spread", _portal(name, SPREAD)),
            ("FE point", _portal(name, 0.0)),
        ):
            f = case.fe().f[:3]
            dev = "  ".join(
                f"{100 * (fi / pi - 1):+.2f}%" for fi, pi in zip(f, published, strict=True)
            )
            rows.append(f"{name:<18}{label:<14}" + "".join(f"{fi:9.3f}" for fi in f) + f"   {dev}")
        ms = _portal(name, SPREAD).analytic(3)
        rows.append(f"{name:<18}{'analytic spr.':<14}" + "".join(f"{fi:9.3f}" for fi in ms.f))
        rows.append(f"{name:<18}{'published':<14}" + "".join(f"{fi:9.3f}" for fi in published))
    return "\n".join(rows)


def test_portal_frame_frequencies_vs_published():
    """Portal frames Ava, Orrvik, Norra Kungsvägen (domain brief section 2): first three FE
    frequencies with m_foundation spread over 0.1 m and lumped at the support vs the published
    ones. The table is printed (pytest -s) and included in any failure message.

    Claims checked (domain brief): spread over 0.1 m all nine published frequencies are
    reproduced within 1 %; as a point mass Ava's third frequency comes out about 4 % low
    (asserted: 3-5 % low). The analytic modes of the same models are checked against the FE
    model by the ``portal-*`` cases of the tests above (RTOL_FREQ).
    """
    table = _portal_table()
    print("\n" + table)
    for name, data in PORTALS.items():
        published = np.array(data[-1])
        f_spread = _portal(name, SPREAD).fe().f[:3]
        dev = f_spread / published - 1
        assert np.all(np.abs(dev) < 0.01), f"{name}: spread-mass FE {dev}\n{table}"
    f3_point = _portal("Ava", 0.0).fe().f[2]
    dev3 = f3_point / PORTALS["Ava"][-1][2] - 1
    assert -0.05 < dev3 < -0.03, f"Ava point-mass f3 deviation {dev3:+.3%}\n{table}"


# ---------------------------------------------------------------------------------------------
# 6. Stiff-support limit and exact limits
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("alpha", [1e6, 1e8, 1e10])
@pytest.mark.parametrize("ratio", [1.0, 3.0])
def test_stiff_vertical_springs_tend_to_simply_supported(alpha, ratio):
    """k_phi = 0, k_v = alpha EI/L^3 (left) and ratio * alpha EI/L^3 (right): the analytic
    frequencies tend to omega_n = (n pi/L)^2 sqrt(EI/m) (simply supported, domain brief
    section 2; style guide B9 "characteristic equation tending to (n pi/L)^2 sqrt(EI/mu)").

    Tolerance from first-order perturbation in the support compliance: relaxing a constraint
    with reaction R_n (here the end shear EI beta^3 of phi = sin) by a spring k lowers
    omega_n^2 by R_n^2 / (k M_n), M_n = m L / 2, i.e.
    omega / omega_SS - 1 = delta_1 = -sum_ends (beta_n L)^2 / alpha_end + O(delta_1^2).
    The next term is O(delta_1^2): measured with the FE model of this module (same mesh for
    the spring and the SS beam, so the discretisation error cancels) it is c_n delta_1^2 with
    |c_n| <= 11 for n <= 12, i.e. <= 0.03 |delta_1| for the |delta_1| <= 2.9e-3 used here.
    Asserted: |omega/omega_SS - 1 - delta_1| <= 0.1 |delta_1| + 1e-11 (1e-11: root finder) --
    the deviation from SS has the sign and, within 10 %, the size first-order theory predicts.
    """
    n = np.arange(1, N_MODES + 1)
    bl = n * np.pi
    exact = (bl / L0) ** 2 * math.sqrt(EI0 / MU0)
    case = Case(L0, EI0, MU0, End(alpha * KV0, 0.0), End(ratio * alpha * KV0, 0.0))
    ms = case.analytic()
    delta1 = -(bl**2) * (1 / alpha + 1 / (ratio * alpha))
    resid = ms.omega / exact - 1 - delta1
    tol = 0.1 * np.abs(delta1) + 1e-11
    bad = np.flatnonzero(np.abs(resid) > tol)
    assert bad.size == 0, "; ".join(
        f"mode {i + 1}: omega/omega_SS - 1 = {ms.omega[i] / exact[i] - 1:.6e}, "
        f"first order {delta1[i]:.6e}"
        for i in bad
    )


def test_rigid_pinned_supports_equal_simply_supported():
    """SpringSupportedBeam with k_v = inf, k_phi = 0, no masses is the simply supported beam:
    frequencies equal (n pi/L)^2 sqrt(EI/m) and SimplySupportedBeam's within 1e-11 (root
    finder rtol 1e-13 plus rounding), modal masses m L / 2 and shapes sin(n pi x / L) within
    1e-9 (rounding of the segment solution; sign arbitrary).
    """
    n = np.arange(1, N_MODES + 1)
    exact = (n * np.pi / L0) ** 2 * math.sqrt(EI0 / MU0)
    ms = Case(L0, EI0, MU0, End(math.inf, 0.0), End(math.inf, 0.0)).analytic()
    ss = SimplySupportedBeam(L0, EI0, MU0, 0.02).modes(n_modes=N_MODES)
    np.testing.assert_allclose(ms.omega, exact, rtol=1e-11)
    np.testing.assert_allclose(ss.omega, exact, rtol=1e-12)
    np.testing.assert_allclose(ms.modal_mass, MU0 * L0 / 2, rtol=1e-9)
    np.testing.assert_allclose(ss.modal_mass, MU0 * L0 / 2, rtol=1e-12)
    x = np.linspace(0, L0, 1001)
    ref = np.sin(np.outer(n, x) * np.pi / L0)
    for got in (ms.phi(x), ss.phi(x)):
        sign = np.sign(np.sum(got * ref, axis=1))[:, None]
        np.testing.assert_allclose(sign * got, ref, atol=1e-9)
