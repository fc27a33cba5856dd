"""Series of decks whose adjacent ends are joined by springs (`SpanSeries(coupling_k_v=...,
coupling_k_phi=...)`, `modes.chain.Joint`; issue 12's optional deck-end coupling).

References and tolerances:

- frequencies and shapes against an independent Hermite finite-element model written here
  (cubic beam elements, consistent mass, each deck end its own nodes joined by the coupling
  springs): three ERRI 10 m decks on rigid bearings with rotational springs of 1e8 and
  1e10 N m/rad, and two spring-supported decks with vertical and rotational couplings;
  200 elements per deck, whose own frequency error is below 1e-8 for these modes: 1e-6
  relative, MAC > 0.9999 on 8 modes;
- limits: a vanishing coupling gives the independent decks (1e-9), an infinite rotational one
  the continuous beam over rigid inner supports (`ContinuousBeam`), reached as 1/k;
- damping: each mode's ratio is the decks' ratios weighted by its kinetic energy on each deck,
  against the energies by quadrature of the shapes (1e-9);
- the coupled series runs through the analyses (MF exact, fixed step against solve_ivp within
  the package's 0.5 %) and TOML; its static load effects are refused with a one-line error.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.linalg import eigh

import modal_tbi as mt
from modal_tbi.bridges.beams import _CHAIN_BYTES_PER_POINT_SEGMENT, mode_resources
from modal_tbi.errors import DataFileError, InvalidModelError
from modal_tbi.modes.chain import BeamChain, Joint

ERRI = mt.load_bridge("erri-d214-10m")


def _hermite(ell, EI, mu):
    k = (
        EI
        / ell**3
        * np.array(
            [
                [12, 6 * ell, -12, 6 * ell],
                [6 * ell, 4 * ell**2, -6 * ell, 2 * ell**2],
                [-12, -6 * ell, 12, -6 * ell],
                [6 * ell, 2 * ell**2, -6 * ell, 4 * ell**2],
            ]
        )
    )
    m = (
        mu
        * ell
        / 420
        * np.array(
            [
                [156, 22 * ell, 54, -13 * ell],
                [22 * ell, 4 * ell**2, 13 * ell, -3 * ell**2],
                [54, 13 * ell, 156, -22 * ell],
                [-13 * ell, -3 * ell**2, -22 * ell, 4 * ell**2],
            ]
        )
    )
    return k, m


def _fe_series(decks, k_v, k_phi, n_el=200):
    """Frequencies [Hz] and shape samples at the decks' quarter points of the series, each
    deck `n_el` Hermite elements on its own nodes, neighbours joined by springs."""
    n_dof = sum(2 * (n_el + 1) for _ in decks)
    K, M = np.zeros((n_dof, n_dof)), np.zeros((n_dof, n_dof))
    fixed, base, ends = [], 0, []
    for d in decks:
        ell = d.span / n_el
        ke, me = _hermite(ell, d.EI, d.mass_per_length)
        for e in range(n_el):
            ii = slice(base + 2 * e, base + 2 * e + 4)
            K[ii, ii] += ke
            M[ii, ii] += me
        last = base + 2 * n_el
        for p, sup in ((base, getattr(d, "left", None)), (last, getattr(d, "right", None))):
            kv, kp = (math.inf, 0.0) if sup is None else (sup.k_v, sup.k_phi)
            if math.isinf(kv):
                fixed.append(p)
            else:
                K[p, p] += kv
            if math.isinf(kp):
                fixed.append(p + 1)
            else:
                K[p + 1, p + 1] += kp
        ends.append((base, last))
        base += 2 * (n_el + 1)
    for (_, a), (b, _) in zip(ends[:-1], ends[1:], strict=True):
        for dd, k in ((0, k_v), (1, k_phi)):
            i, j = a + dd, b + dd
            K[i, i] += k
            K[j, j] += k
            K[i, j] -= k
            K[j, i] -= k
    free = np.setdiff1d(np.arange(n_dof), fixed)
    lam, vec = eigh(K[np.ix_(free, free)], M[np.ix_(free, free)])
    full = np.zeros((n_dof, lam.size))
    full[free] = vec
    # w at every deck's quarter points (nodes n_el/4, n_el/2, 3 n_el/4)
    rows = [
        base0 + 2 * q
        for base0 in range(0, n_dof, 2 * (n_el + 1))
        for q in (n_el // 4, n_el // 2, 3 * n_el // 4)
    ]
    return np.sqrt(lam) / (2 * np.pi), full[rows]


def _quarter_points(decks):
    off = np.concatenate([[0.0], np.cumsum([d.span for d in decks])])[:-1]
    return np.array(
        [o + q * d.span for o, d in zip(off, decks, strict=True) for q in (0.25, 0.5, 0.75)]
    )


SPRUNG = mt.SpringSupportedBeam(
    span=12.0,
    EI=ERRI.EI,
    mass_per_length=ERRI.mass_per_length,
    damping_ratio=0.02,
    left=mt.Support(k_v=2e9, k_phi=5e8),
    right=mt.Support(k_v=3e9, k_phi=2e8),
)


@pytest.mark.parametrize(
    "decks, k_v, k_phi",
    [
        ((ERRI, ERRI, ERRI), 0.0, 1e8),
        ((ERRI, ERRI, ERRI), 0.0, 1e10),
        ((SPRUNG, SPRUNG.with_damping(0.01)), 1e9, 3e8),
    ],
    ids=["erri-1e8", "erri-1e10", "sprung"],
)
def test_modes_against_a_hermite_finite_element_model(decks, k_v, k_phi):
    s = mt.SpanSeries(decks, coupling_k_v=k_v, coupling_k_phi=k_phi)
    ms = s.modes(n_modes=8)
    f_fe, w_fe = _fe_series(decks, k_v, k_phi)
    np.testing.assert_allclose(ms.f, f_fe[:8], rtol=1e-6)
    phi = ms.phi(_quarter_points(decks))  # (8, n_points)
    for n in range(8):
        if n + 1 < 8 and abs(f_fe[n + 1] - f_fe[n]) < 1e-6 * f_fe[n]:
            continue  # a repeated root: any basis of its space
        if n > 0 and abs(f_fe[n] - f_fe[n - 1]) < 1e-6 * f_fe[n]:
            continue
        a, b = phi[n], w_fe[:, n]
        mac = (a @ b) ** 2 / ((a @ a) * (b @ b))
        assert mac > 0.9999, (n, mac)


def test_vanishing_coupling_gives_independent_decks():
    free = mt.SpanSeries((ERRI, SPRUNG)).modes(n_modes=6)
    weak = mt.SpanSeries((ERRI, SPRUNG), coupling_k_phi=1e-6, coupling_k_v=1e-6).modes(n_modes=6)
    assert weak is not free and mt.SpanSeries((ERRI, SPRUNG), coupling_k_phi=1e-6).coupled
    np.testing.assert_allclose(weak.f, free.f, rtol=1e-9)
    np.testing.assert_allclose(weak.damping_ratio, free.damping_ratio, rtol=1e-6)
    # the EN 1991-2 rule keeps every deck's own modes (the coupled structure's f3 alone would
    # cut the ERRI decks' second band at 30 Hz)
    three = (ERRI,) * 3
    en_free = mt.SpanSeries(three).modes()
    en_weak = mt.SpanSeries(three, coupling_k_phi=1e-6).modes()
    assert en_weak.n_modes == en_free.n_modes == 9
    np.testing.assert_allclose(en_weak.f, en_free.f, rtol=1e-9)
    # a physical spring splits each band upward, above the decks' f3 = cut-off: the series
    # still keeps its decks' nine modes (not only those below the cut-off)
    for k in (1.0, 1e8):
        s = mt.SpanSeries(three, coupling_k_phi=k)
        ms = s.modes()
        assert ms.n_modes == 9 and ms.f[-1] > en_free.f[-1]
        assert mt.bridges.beams.en_mode_rule(s)[0] == 9


def test_stiff_rotational_coupling_gives_the_continuous_beam():
    cont = mt.ContinuousBeam([10.0] * 3, ERRI.EI, ERRI.mass_per_length, 0.01).modes(n_modes=6)
    err = {}
    for k in (1e12, 1e13):
        ms = mt.SpanSeries((ERRI,) * 3, coupling_k_phi=k).modes(n_modes=6)
        err[k] = np.abs(ms.f / cont.f - 1).max()
    assert err[1e13] < 1e-4
    assert err[1e12] / err[1e13] == pytest.approx(10.0, rel=0.1)  # first order in 1/k


def test_damping_is_the_kinetic_energy_weighted_mean_of_the_decks():
    other = mt.SimplySupportedBeam(12.0, ERRI.EI, ERRI.mass_per_length, 0.03)
    decks = (ERRI.with_damping(0.01), other)
    ms = mt.SpanSeries(decks, coupling_k_phi=1e9).modes(n_modes=6)
    x1, x2 = np.linspace(0, 10, 4001), np.linspace(10, 22, 4001)
    t1 = np.trapezoid(ms.phi(x1) ** 2, x1, axis=1)
    t2 = np.trapezoid(ms.phi(x2) ** 2, x2, axis=1)
    np.testing.assert_allclose(ms.damping_ratio, (0.01 * t1 + 0.03 * t2) / (t1 + t2), rtol=1e-6)
    assert np.ptp(ms.damping_ratio) > 0.005  # the modes do weigh the decks differently


def test_coupled_series_runs_through_the_analyses():
    s = mt.SpanSeries((ERRI, ERRI, ERRI), coupling_k_phi=1e9, name="coupled")
    free = mt.SpanSeries((ERRI, ERRI, ERRI))
    v = np.array([200.0, 250.0, 300.0]) * (1 / 3.6)
    r = mt.sweep(s, "ICE2", v, ["MF", "SIM"], points=[5.0, 15.0, 25.0])
    r0 = mt.sweep(free, "ICE2", v, ["MF", "SIM"], points=[5.0, 15.0, 25.0])
    assert np.all(np.isfinite(r.envelope("SIM")))
    assert abs(r.peak("MF") / r0.peak("MF") - 1) > 1e-3  # the coupling changes the response
    assert r.info.extra["series_coupling"] == {"k_v_N_per_m": 0.0, "k_phi_Nm_per_rad": 1e9}
    assert r.to_dict()["info"]["series_coupling"]["k_phi_Nm_per_rad"] == 1e9
    assert "series_coupling" not in r0.info.extra
    with pytest.raises(InvalidModelError, match="coupled") as e:
        mt.analysis.load_effects(s, "ICE2", v)
    assert "\n" not in str(e.value)


def test_fixed_step_against_solve_ivp_on_a_coupled_series():
    s = mt.SpanSeries((ERRI, ERRI, ERRI), coupling_k_phi=1e9)
    tr = mt.Train("ICE2-3", mt.ice2().vehicles[:3])
    fixed = mt.simulate(s, tr, 250 / 3.6, "SIM", points=[15.0])
    ivp = mt.simulate(s, tr, 250 / 3.6, "SIM", points=[15.0], method="ivp")
    assert fixed.peak_acceleration.value == pytest.approx(ivp.peak_acceleration.value, rel=5e-3)


def _two_erri_decks(tmp_path, line: str):
    """A series file of two ERRI decks with one more `line`; loaded."""
    p = tmp_path / "coupled.toml"
    p.write_text(
        f'name = "coupled"\ntype = "series"\ndecks = ["erri-d214-10m", "erri-d214-10m"]\n{line}\n'
    )
    return mt.load_bridge(p)


def test_coupling_from_toml(tmp_path):
    p = tmp_path / "coupled.toml"
    b = _two_erri_decks(tmp_path, "coupling_k_phi_Nm_per_rad = 1e9")
    assert b.coupled and b.coupling_k_phi == 1e9 and b.coupling_k_v == 0.0
    p.write_text(
        'name = "coupled"\ntype = "series"\ndecks = ["erri-d214-10m"]\ncoupling_k_phi = 1e9\n'
    )
    with pytest.raises(DataFileError, match="coupling_k_phi_Nm_per_rad"):
        mt.load_bridge(p)
    p.write_text(
        'name = "coupled"\ntype = "series"\ndecks = ["erri-d214-10m"]\n'
        "coupling_k_phi_Nm_per_rad = -1e9\n"
    )
    with pytest.raises(DataFileError, match=r"coupled.toml: field 'coupling_k_phi_Nm_per_rad'"):
        mt.load_bridge(p)


@pytest.mark.parametrize("bad", [-1.0, math.inf, math.nan, "stiff", True])
def test_bad_coupling(bad):
    with pytest.raises(InvalidModelError, match="coupling_k_phi") as e:
        mt.SpanSeries((ERRI, ERRI), coupling_k_phi=bad)
    assert "\n" not in str(e.value)


UNLIKE = mt.SimplySupportedBeam(12.0, 2.0 * ERRI.EI, 1.5 * ERRI.mass_per_length, 0.02)
UNLIKE_SPRUNG = mt.SpringSupportedBeam(
    span=8.0,
    EI=0.5 * ERRI.EI,
    mass_per_length=0.7 * ERRI.mass_per_length,
    damping_ratio=0.01,
    left=mt.Support(k_v=1e9, k_phi=1e8),
    right=mt.Support(k_v=4e9, k_phi=7e8),
)


@pytest.mark.parametrize(
    "decks, k_v, k_phi",
    [((ERRI, UNLIKE, ERRI), 0.0, 1e9), ((SPRUNG, UNLIKE_SPRUNG), 1e9, 3e8)],
    ids=["ss-unlike", "sprung-unlike"],
)
def test_unlike_decks_against_a_hermite_finite_element_model(decks, k_v, k_phi):
    """Decks of different EI and mass: the two ends of a joint have different wavenumbers.
    The shapes are checked too: on rigid bearings a wrong wavenumber in the coupling rescales
    one deck's part of a mode but leaves the frequencies unchanged."""
    s = mt.SpanSeries(decks, coupling_k_v=k_v, coupling_k_phi=k_phi)
    ms = s.modes(n_modes=8)
    f_fe, w_fe = _fe_series(decks, k_v, k_phi)
    np.testing.assert_allclose(ms.f, f_fe[:8], rtol=1e-6)
    phi = ms.phi(_quarter_points(decks))
    for n in range(8):
        a, b = phi[n], w_fe[:, n]
        assert (a @ b) ** 2 / ((a @ a) * (b @ b)) > 0.9999, n


def _two_span_chain(joints, point_mass=(0.0, 0.0, 0.0)):
    return BeamChain(
        nodes=(0.0, 10.0, 20.0),
        mass_per_length=(ERRI.mass_per_length,) * 2,
        EI=ERRI.EI,
        k_v=(math.inf, 0.0, math.inf),
        k_phi=(0.0, 0.0, 0.0),
        point_mass=point_mass,
        joints=joints,
    )


_RIGID = (math.inf, 0.0)


@pytest.mark.parametrize(
    "joints, point_mass",
    [
        ((Joint(1, math.inf, 0.0, _RIGID, _RIGID),), (0.0, 0.0, 0.0)),
        ((Joint(1, 0.0, math.inf, _RIGID, _RIGID),), (0.0, 0.0, 0.0)),
        ((Joint(1, 0.0, -1.0, _RIGID, _RIGID),), (0.0, 0.0, 0.0)),
        ((Joint(1, 0.0, 1e9, _RIGID, _RIGID),) * 2, (0.0, 0.0, 0.0)),
        ((Joint(1, 0.0, 1e9, _RIGID, _RIGID),), (0.0, 5e3, 0.0)),
        ((Joint(2, 0.0, 1e9, _RIGID, _RIGID),), (0.0, 0.0, 0.0)),
    ],
    ids=["k_v-inf", "k_phi-inf", "negative", "twice", "mass", "end-node"],
)
def test_bad_joints_are_refused(joints, point_mass):
    chain = _two_span_chain(joints, point_mass)
    with pytest.raises(InvalidModelError, match="joint"):
        chain.free_dofs()


def test_frequencies_below_counts_the_coupled_modes():
    s = mt.SpanSeries((ERRI,) * 3, coupling_k_phi=1e12)  # nearly the continuous beam
    f = s.modes(n_modes=6).f
    for fmax in (0.5 * (f[0] + f[1]), 0.5 * (f[1] + f[2]), 0.5 * (f[3] + f[4])):
        assert s.frequencies_below(fmax) == int(np.sum(f < fmax))
    assert s.modes(fmax=0.5 * (f[0] + f[1])).n_modes == 1


MASSY = mt.SpringSupportedBeam(
    span=12.0,
    EI=ERRI.EI,
    mass_per_length=ERRI.mass_per_length,
    damping_ratio=0.03,
    left=mt.Support(k_v=2e9, k_phi=5e8, mass=2e4, mass_length=0.5),
    right=mt.Support(k_v=3e9, k_phi=2e8, mass=3e4, mass_length=0.5),
)


def test_vanishing_coupling_of_multi_segment_decks():
    """Decks with spread end masses are several segments each in the chain (unlike spans:
    no repeated frequencies, which a weak coupling would mix)."""
    decks = (MASSY, ERRI, dataclasses.replace(MASSY, span=14.0, damping_ratio=0.02))
    free = mt.SpanSeries(decks).modes(n_modes=8)
    weak = mt.SpanSeries(decks, coupling_k_v=1e-6, coupling_k_phi=1e-6).modes(n_modes=8)
    np.testing.assert_allclose(weak.f, free.f, rtol=1e-9)
    np.testing.assert_allclose(weak.damping_ratio, free.damping_ratio, rtol=1e-6)


def test_lumped_end_masses_are_refused_when_coupled():
    lumped = mt.SpringSupportedBeam(
        span=12.0,
        EI=ERRI.EI,
        mass_per_length=ERRI.mass_per_length,
        damping_ratio=0.02,
        left=mt.Support(k_v=2e9, k_phi=5e8, mass=2e4),
        right=mt.Support(k_v=3e9, k_phi=2e8),
    )
    with pytest.raises(InvalidModelError, match=r"decks\[1\]\.left\.mass.*mass_length") as e:
        mt.SpanSeries((ERRI, lumped), coupling_k_phi=1e9)
    assert "\n" not in str(e.value)
    # at the outer ends of the series a lumped mass stays a point mass of the chain
    ms = mt.SpanSeries((lumped, ERRI), coupling_k_phi=1e-6).modes(n_modes=4)
    free = mt.SpanSeries((lumped, ERRI)).modes(n_modes=4)
    np.testing.assert_allclose(ms.f, free.f, rtol=1e-9)


def test_mode_resources_of_a_coupled_series_are_the_chain_s():
    s = mt.SpanSeries((ERRI,) * 3, coupling_k_phi=1e9)
    n = 40
    n_grid = max(2001.0, 40.0 * n + 1.0)
    mem, ev = mode_resources(s, n)
    assert ev == n * n_grid
    assert mem == pytest.approx(_CHAIN_BYTES_PER_POINT_SEGMENT * s.chain().n_seg * n * n_grid)


def test_vertical_coupling_from_toml(tmp_path):
    b = _two_erri_decks(tmp_path, "coupling_k_v_N_per_m = 2e9")
    assert b.coupled and b.coupling_k_v == 2e9 and b.coupling_k_phi == 0.0


def test_static_load_effects_refused_for_a_vertical_coupling_alone():
    s = mt.SpanSeries((SPRUNG, SPRUNG), coupling_k_v=1e9)
    with pytest.raises(InvalidModelError, match="coupled"):
        mt.analysis.load_effects(s, "ICE2", np.array([250.0 / 3.6]))
