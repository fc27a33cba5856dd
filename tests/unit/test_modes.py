"""Unit tests (T1) of `modal_tbi.modes`: BeamChain, the Wittrick-Williams count, ModeSet.

Each test exercises the modes layer alone (no solver), on small beams, and states what it
guards and where its tolerance comes from.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.errors import InvalidModelError
from modal_tbi.modes import (
    BeamChain,
    ModeSet,
    ModeShapes,
    krylov,
    krylov_end_matrix,
    modal_masses,
    modes_of_chain,
    natural_frequencies,
)
from tests.references import fe as fe_ref

L, EI, MU = 12.0, 5.0e9, 1.2e4
N_MODES = 6


@pytest.fixture(scope="module")
def beam() -> mt.SpringSupportedBeam:
    """Three segments (0.1 m spread masses at both ends), finite springs: every basis term
    of every segment is non-zero, and the short end segments use the Krylov basis."""
    return mt.SpringSupportedBeam(
        L,
        EI,
        MU,
        0.02,
        mt.Support(k_v=2e8, k_phi=3e8, mass=4e4, mass_length=0.1),
        mt.Support(k_v=5e8, k_phi=1e9, mass=2e4, mass_length=0.1),
    )


@pytest.fixture(scope="module")
def ms(beam) -> ModeSet:
    return beam.modes(n_modes=N_MODES)


def _interior_points(nodes: np.ndarray, margin: float, n_per_seg: int = 7) -> np.ndarray:
    """Points strictly inside every segment, at least `margin` from its ends."""
    return np.concatenate(
        [
            np.linspace(a + margin, b - margin, n_per_seg)
            for a, b in zip(nodes[:-1], nodes[1:], strict=True)
        ]
    )


def test_fixture_uses_every_basis_term(ms):
    """Precondition of the shape tests below: all four coefficients of the scaled basis are
    used on every segment (a sign error in any term would otherwise go unnoticed)."""
    assert ms.nodes.size == 4
    assert np.all(np.abs(ms.coeffs).max(axis=0) > 1e-3)


def test_derivatives_match_central_differences(ms):
    """dphi and d2phi equal central differences of phi and dphi inside every segment.

    Guards the derivative terms of `ModeSet._eval` (signs, powers of beta) and the segment
    lookup. Central difference error: truncation (beta h)^2 / 6 of the derivative's scale and
    rounding ~ eps / (beta h); with beta_max h = 1e-4 these are 1.7e-9 and < 1e-11, so the
    tolerance 1e-8 of max |derivative| per mode is tight: a wrong sign of one basis term
    changes the derivative by O(|coefficient|) ~ 0.1-1.
    """
    beta_max = float(ms.beta.max())
    h = 1e-4 / beta_max
    x = _interior_points(ms.nodes, margin=0.01)
    for low, high in ((ms.phi, ms.dphi), (ms.dphi, ms.d2phi)):
        fd = (low(x + h) - low(x - h)) / (2 * h)
        exact = high(x)
        scale = np.abs(high(np.linspace(0, L, 2001))).max(axis=1, keepdims=True)
        assert np.all(np.abs(fd - exact) < 1e-8 * scale)


def test_shapes_and_first_two_derivatives_continuous_at_nodes(ms):
    """phi, phi', phi'' are continuous across the internal nodes (deflection, slope and,
    with one EI, bending moment). Guards the segment lookup of `_eval` and the coefficients of
    adjacent segments. Evaluated 1e-9 m on either side: the jump allowed is the slope times
    2e-9 m plus rounding, 1e-8 of each quantity's scale."""
    for xs in ms.nodes[1:-1]:
        for f in (ms.phi, ms.dphi, ms.d2phi):
            left, right = f([xs - 1e-9])[:, 0], f([xs + 1e-9])[:, 0]
            scale = np.abs(f(np.linspace(0, L, 2001))).max(axis=1)
            assert np.all(np.abs(left - right) < 1e-8 * scale)


def test_shapes_satisfy_the_beam_equation(ms):
    """EI phi'''' = mu omega^2 phi on every segment, i.e. beta^4 = mu_s omega^2 / EI and the
    fourth derivative (central difference of d2phi twice removed: d2 of d2phi) equals
    beta^4 phi. Guards `beta` per segment (mass per length of the right segment) and the
    basis. Second central difference of d2phi: truncation (beta h)^2 / 12, rounding
    eps / (beta h)^2; beta_max h = 1e-3 gives 1e-7 and 2e-10: tolerance 1e-6 of beta^4 max|phi|.
    """
    np.testing.assert_allclose(
        ms.beta**4, ms.mass_per_length[None, :] * ms.omega[:, None] ** 2 / EI, rtol=1e-12
    )
    h = 1e-3 / float(ms.beta.max())
    x = _interior_points(ms.nodes, margin=0.01)
    d4 = (ms.d2phi(x + h) - 2 * ms.d2phi(x) + ms.d2phi(x - h)) / h**2
    seg = np.searchsorted(ms.nodes, x, side="right") - 1
    b4 = ms.beta[:, seg] ** 4
    assert np.all(np.abs(d4 - b4 * ms.phi(x)) < 1e-6 * b4.max())


def test_phi_outside_the_deck_raises_naming_x(ms):
    """Points outside [0, L] are an InvalidModelError naming x (no silent extrapolation of
    the growing exponentials); points within the documented rounding allowance 1e-9 L of the
    ends are accepted."""
    for bad in ([-0.01], [L + 0.01], [1.0, L * 1.001]):
        for f in (ms.phi, ms.dphi, ms.d2phi):
            with pytest.raises(InvalidModelError, match=r"x=.* outside the deck"):
                f(bad)
    assert ms.phi([-1e-12 * L, L * (1 + 1e-12)]).shape == (N_MODES, 2)


def test_normalisation_max_abs_phi_is_plus_one(ms):
    """max |phi| = 1 over the deck and the extreme value is +1 (documented normalisation).
    Grid of 40 001 points plus the nodes: a sampled maximum is at most (beta dx)^2 / 8 < 1e-7
    below the true one; the normalisation refines the extremum, so it may not exceed 1 by more
    than rounding (1e-12)."""
    x = np.unique(np.concatenate([np.linspace(0, L, 40001), ms.nodes]))
    ph = ms.phi(x)
    peak = np.abs(ph).max(axis=1)
    assert np.all(peak <= 1 + 1e-12) and np.all(peak >= 1 - 1e-7), peak
    assert np.all(ph.max(axis=1) >= 1 - 1e-7), "largest |phi| must be positive"


def test_subset_keeps_the_first_modes_exactly(ms):
    """subset(n) gives the first n modes: every per-mode array sliced, shapes bit-identical,
    the per-segment data unchanged, the original untouched."""
    sub = ms.subset(3)
    assert sub.n_modes == 3
    for name in ("omega", "modal_mass", "damping_ratio", "beta", "coeffs"):
        np.testing.assert_array_equal(getattr(sub, name), getattr(ms, name)[:3])
    for name in ("nodes", "mass_per_length", "bending_stiffness"):
        np.testing.assert_array_equal(getattr(sub, name), getattr(ms, name))
    x = np.linspace(0, L, 101)
    for f in ("phi", "dphi", "d2phi"):
        np.testing.assert_array_equal(getattr(sub, f)(x), getattr(ms, f)(x)[:3])
    assert ms.n_modes == N_MODES


def test_with_damping_broadcasts_and_copies(ms):
    """with_damping: a scalar is broadcast to every mode, an array is taken per mode, nothing
    else changes and the original keeps its damping."""
    z = ms.with_damping(0.05)
    assert z.damping_ratio.shape == (N_MODES,) and np.all(z.damping_ratio == 0.05)
    per_mode = np.linspace(0.01, 0.06, N_MODES)
    np.testing.assert_array_equal(ms.with_damping(per_mode).damping_ratio, per_mode)
    np.testing.assert_array_equal(z.omega, ms.omega)
    np.testing.assert_array_equal(z.coeffs, ms.coeffs)
    assert np.all(ms.damping_ratio == 0.02)


def test_EI_returns_the_segment_value(ms):
    """EI(x) is the bending stiffness of the segment holding x (ends included); without
    stored stiffness it is an InvalidModelError. Exact."""
    assert np.all(ms.EI(np.linspace(0, L, 11)) == EI)
    graded = replace(ms, bending_stiffness=np.array([1.0, 2.0, 3.0]))
    x = np.array([0.0, 0.05, 0.1 + 1e-9, 6.0, L - 0.1 - 1e-9, L - 0.05, L])
    np.testing.assert_array_equal(graded.EI(x), [1.0, 1.0, 2.0, 2.0, 2.0, 3.0, 3.0])
    with pytest.raises(InvalidModelError, match="bending stiffness"):
        replace(ms, bending_stiffness=None).EI([1.0])


def test_exp_terms_reproduce_phi(ms):
    """`exp_terms` (what the exact moving-force solver integrates) is the same function as
    phi: Re sum_k C exp(lam (xi - r_k)) on every segment, with every term bounded by |C| on its
    segment (Re(lam (xi - r)) <= 0). Rounding: 1e-12 of max |phi| = 1."""
    lam, C, at_end = ms.exp_terms()
    assert lam.shape == C.shape == (N_MODES, ms.nodes.size - 1, 3)
    lengths = np.diff(ms.nodes)
    for s in range(lengths.size):
        xi = np.linspace(0.0, lengths[s], 41)
        r = np.where(at_end, lengths[s], 0.0)  # (3,)
        arg = lam[:, s, :, None] * (xi[None, None, :] - r[None, :, None])  # (n_m, 3, n_x)
        assert np.all(arg.real <= 1e-12)
        rebuilt = (C[:, s, :, None] * np.exp(arg)).sum(axis=1).real
        np.testing.assert_allclose(rebuilt, ms.phi(ms.nodes[s] + xi), rtol=0, atol=1e-12)


def test_modeset_satisfies_the_protocol(ms):
    """Both ModeSet builders (closed-form chain, simply supported sine modes) provide the
    `ModeShapes` protocol the solvers rely on (runtime_checkable isinstance); an unrelated
    object does not."""
    ss = mt.SimplySupportedBeam(L, EI, MU, 0.01).modes(n_modes=2)
    assert isinstance(ms, ModeShapes) and isinstance(ss, ModeShapes)
    assert isinstance(ms.subset(2), ModeShapes) and isinstance(ms.with_damping(0.0), ModeShapes)
    assert not isinstance(object(), ModeShapes)


# ---------------------------------------------------------------------------------------------
# BeamChain: frequencies and the Wittrick-Williams count
# ---------------------------------------------------------------------------------------------


def _pinned_chain(nodes=(0.0, 2.5, 7.0, 10.0)) -> BeamChain:
    n = len(nodes) - 1
    return BeamChain(tuple(nodes), (1.0e4,) * n, 3.8e9, (math.inf, math.inf), (0.0, 0.0))


def test_pinned_uniform_chain_is_the_simply_supported_beam():
    """A pinned chain of three uniform segments is the simply supported beam:
    omega_n = (n pi / L)^2 sqrt(EI / mu) to 1e-12 (Brent rtol 4 eps on a well-conditioned
    determinant), modal masses mu L / 2 to 1e-12 (closed-form Gram matrices) and
    phi_n = sin(n pi x / L) to 1e-10 (null vector of the global matrix, largest value +1).
    Guards the dynamic stiffness, the global matrix, the root refinement and modal_masses."""
    ch = _pinned_chain()
    n = np.arange(1, 9)
    exact = (n * np.pi / 10.0) ** 2 * math.sqrt(3.8e9 / 1.0e4)
    np.testing.assert_allclose(natural_frequencies(ch, 8), exact, rtol=1e-12)
    ms = modes_of_chain(ch, 8, 0.02)
    np.testing.assert_allclose(ms.omega, exact, rtol=1e-12)
    np.testing.assert_allclose(ms.modal_mass, 1.0e4 * 10.0 / 2, rtol=1e-12)
    np.testing.assert_allclose(modal_masses(ms), ms.modal_mass, rtol=1e-14)
    x = np.linspace(0, 10.0, 501)
    ref = np.sin(np.outer(n, x) * np.pi / 10.0)
    sign = np.sign(np.sum(ms.phi(x) * ref, axis=1))[:, None]
    np.testing.assert_allclose(sign * ms.phi(x), ref, atol=1e-10)


def test_count_is_a_unit_step_at_each_fe_frequency(beam):
    """BeamChain.count (Wittrick-Williams J) against an independent FE model of the same beam
    (tests/references/fe.py, 200 elements, FE error (beta h)^4 / 1440 < 1e-8 here): J is 0 at
    low frequency, jumps from i to i + 1 across the i-th FE frequency (+-1e-4 relative, far
    outside the FE error, far inside the mode spacing) and is non-decreasing on a grid that
    equals the number of FE frequencies below each grid point. Guards the J0 term (clamped
    segment frequencies) and the negative-eigenvalue count of K(omega)."""
    ch = beam.chain()
    left, right = beam.left, beam.right
    fe = fe_ref.fe_modes(
        L,
        EI,
        MU,
        fe_ref.End(left.k_v, left.k_phi, left.mass, left.mass_length),
        fe_ref.End(right.k_v, right.k_phi, right.mass, right.mass_length),
        200,
        N_MODES,
    )
    for i, w in enumerate(fe.omega):
        assert ch.count(w * (1 - 1e-4)) == i
        assert ch.count(w * (1 + 1e-4)) == i + 1
    grid = np.linspace(1e-3, 1.1, 300) * fe.omega[-1]
    grid = grid[np.min(np.abs(grid[:, None] / fe.omega[None, :] - 1), axis=1) > 1e-4]
    counts = np.array([ch.count(w) for w in grid])
    assert np.all(np.diff(counts) >= 0)
    np.testing.assert_array_equal(counts, np.searchsorted(fe.omega, grid))
    # and the package's own frequencies sit on the same steps
    np.testing.assert_allclose(natural_frequencies(ch, N_MODES), fe.omega, rtol=1e-6)


def test_count_includes_clamped_segment_frequencies():
    """A chain whose segments are long enough to have clamped-clamped frequencies below omega:
    the J0 term must supply them (the reduced dynamic stiffness has only 2 x 4 - 2 DOFs, fewer
    than the 8 modes counted). Exact count against the simply supported closed form."""
    ch = _pinned_chain()
    exact = (np.arange(1, 13) * np.pi / 10.0) ** 2 * math.sqrt(3.8e9 / 1.0e4)
    assert ch.j0(exact[7] * 1.01) > 0
    for i, w in enumerate(exact):
        assert ch.count(w * (1 - 1e-6)) == i and ch.count(w * (1 + 1e-6)) == i + 1


def test_mechanism_is_rejected():
    """A chain free to translate (no vertical support) has a zero frequency: InvalidModelError
    naming the supports, not a spurious lowest mode."""
    ch = BeamChain((0.0, 10.0), (1.0e4,), 3.8e9, (0.0, 0.0), (0.0, 0.0))
    with pytest.raises(InvalidModelError, match="mechanism"):
        natural_frequencies(ch, 2)


def test_krylov_functions_closed_form():
    """Krylov functions [S, T, U, V] = ((cosh +- cos)/2, (sinh +- sin)/2) by their power
    series, 1e-14 relative for z in [0, 4] (the range the mode solver uses them in, beta l < 2;
    the cancelling closed forms (cosh - cos)/2 lose ~eps/z^2 near 0, so small z is compared
    with its leading Taylor term instead); their derivative structure dS/dz = V, dT/dz = S, ...
    (the end matrix rows) to central-difference accuracy: rounding eps max|K| / h = 2e-11 with
    h = 1e-5, truncation h^2 / 6 ~ 2e-11; tolerance 1e-9 of the largest entry."""
    z = np.linspace(0.5, 4.0, 36)
    ref = np.array(
        [
            (np.cosh(z) + np.cos(z)) / 2,
            (np.sinh(z) + np.sin(z)) / 2,
            (np.cosh(z) - np.cos(z)) / 2,
            (np.sinh(z) - np.sin(z)) / 2,
        ]
    )
    np.testing.assert_allclose(krylov(z), ref, rtol=1e-14)
    small = np.array([1e-3, 1e-2])
    np.testing.assert_allclose(krylov(small)[3], small**3 / 6 + small**7 / 5040, rtol=1e-14)
    h = 1e-5
    for zz in (0.3, 1.7, 3.2):
        fd = (krylov(zz + h) - krylov(zz - h)) / (2 * h)
        np.testing.assert_allclose(krylov_end_matrix(zz)[1], fd, rtol=0, atol=1e-9 * fd.max())


def test_positions_off_the_deck_or_nan_raise_everywhere():
    """phi, its derivatives and EI reject NaN and points off the deck with a one-line
    InvalidModelError naming x (EI used to clip silently, NaN used to pass)."""
    import modal_tbi as mt
    from modal_tbi.errors import InvalidModelError

    ms = mt.load_bridge("orrvik").modes(n_modes=2)
    for f in (ms.phi, ms.dphi, ms.d2phi, ms.EI):
        for bad in ([np.nan], [-1.0], [ms.span + 1.0]):
            with pytest.raises(InvalidModelError, match="outside the deck"):
                f(bad)
    with pytest.raises(InvalidModelError, match="one per mode"):
        ms.with_damping([0.01, 0.02, 0.03])
