"""The profile as the solvers apply it (`excitation.track`): the lead-in fade, the tabulated
evaluation of random profiles, the shipped example profiles and the input errors."""

from __future__ import annotations

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.excitation.io import catalogue_profiles, load_profile
from modal_tbi.excitation.profiles import Sinusoid, german_spectrum, random_profile
from modal_tbi.excitation.track import Irregularity, as_irregularity, describe


def test_fade_is_zero_ahead_smooth_and_complete_after_half_the_lead_in():
    """r = 0 (and r', r'') before -lead_in, the profile itself after -lead_in / 2, and r', r''
    the derivatives of the faded r (central differences, h = 1e-4 m: error ~h^2 r'''' ~ 1e-8
    of the derivatives' scale)."""
    irr = Irregularity(Sinusoid(1e-3, 7.0), lead_in=40.0)
    x = np.linspace(-60.0, 10.0, 7001)
    r, dr, d2r = irr.at(x)
    ahead = x < -40.0
    assert np.all(r[ahead] == 0) and np.all(dr[ahead] == 0) and np.all(d2r[ahead] == 0)
    full = x >= -20.0
    np.testing.assert_allclose(r[full], Sinusoid(1e-3, 7.0).r(x[full]), rtol=0, atol=1e-18)
    h = 1e-4
    inner = (x > -39.9) & (x < -20.1)
    rp, _, _ = irr.at(x[inner] + h)
    rm, _, _ = irr.at(x[inner] - h)
    scale = np.abs(dr).max()
    np.testing.assert_allclose((rp - rm) / (2 * h), dr[inner], atol=1e-6 * scale)
    dp, dm = irr.at(x[inner] + h)[1], irr.at(x[inner] - h)[1]
    np.testing.assert_allclose((dp - dm) / (2 * h), d2r[inner], atol=1e-6 * np.abs(d2r).max())


def test_tabulated_random_profile_matches_the_exact_sum():
    """The quintic Hermite table (16 nodes per shortest wavelength) reproduces the random sum
    and its two derivatives, relative to each one's largest value over 300 m: measured 6e-10
    (r), 8e-8 (r'), 3.7e-6 (r'': each derivative loses an order of h; the table is sixth
    order, 64 nodes give 1.6e-8), asserted 1e-8, 1e-6, 1e-5."""
    prof = random_profile(german_spectrum("high"), (1.0, 80.0), 800, seed=2)
    irr = Irregularity(prof, lead_in=50.0)
    ev = irr.evaluator(-60.0, 250.0)
    x = np.random.default_rng(0).uniform(-49.0, 249.0, 4000)
    for got, exact, tol in zip(ev(x), irr.at(x), (1e-8, 1e-6, 1e-5), strict=True):
        assert np.abs(got - exact).max() <= tol * np.abs(exact).max()
    assert np.all(np.concatenate(ev(np.array([-70.0]))) == 0)  # ahead of the fade


def test_shipped_profiles_load_and_describe_themselves():
    names = catalogue_profiles()
    assert {"dip-2mm-2m", "german-low-1-80m", "german-high-1-80m"} <= set(names)
    low, high = load_profile("german-low-1-80m"), load_profile("german-high-1-80m")
    # same seed and band: the high-disturbance realisation is sqrt(A_high / A_low) x the low
    x = np.linspace(0, 100, 50)
    np.testing.assert_allclose(high.r(x), np.sqrt(10.80 / 4.032) * low.r(x), rtol=1e-12)
    doc = describe(as_irregularity("german-low-1-80m"))
    assert doc["lead_in_m"] == 100.0 and doc["std_m"] == pytest.approx(np.sqrt(low.variance))
    assert describe(None) is None


@pytest.mark.parametrize(
    "value, lead_in, match",
    [
        (None, 50.0, "lead_in"),
        ("no-such-profile", None, "did you mean|neither a file"),
        (3.0, None, "irregularity"),
        (Sinusoid(1e-3, 5.0), -1.0, "lead_in"),
    ],
)
def test_bad_irregularity_inputs(value, lead_in, match):
    with pytest.raises(mt.InvalidModelError, match=match):
        as_irregularity(value, lead_in)


def test_moving_forces_refuse_a_profile():
    with pytest.raises(mt.InvalidModelError, match="no vehicle"):
        mt.sweep("erri-d214-10m", "ICE2", [250 / 3.6], models=("MF",), irregularity="dip-2mm-2m")
    with pytest.raises(mt.InvalidModelError, match="no vehicle"):
        mt.simulate("erri-d214-10m", "ICE2", 250 / 3.6, "MF", irregularity="dip-2mm-2m")


def test_fade_must_be_at_least_the_shortest_wave():
    """Half the lead-in carries the fade: shorter than the profile's shortest wave it would
    itself be a sharp shape (a one-line error naming the smallest lead-in)."""
    with pytest.raises(mt.InvalidModelError, match="lead_in >= 10"):
        Irregularity(Sinusoid(1e-3, 5.0), lead_in=6.0)
    Irregularity(Sinusoid(1e-3, 5.0), lead_in=10.0)


def test_sampled_profile_with_a_step_at_its_end_warns():
    from modal_tbi.errors import PlausibilityWarning
    from modal_tbi.excitation.profiles import SampledProfile

    x = np.linspace(0.0, 10.0, 11)
    with pytest.warns(PlausibilityWarning, match="step"):
        SampledProfile(x, 1e-3 * np.ones_like(x))
    SampledProfile(x, 1e-3 * np.sin(np.pi * x / 10.0) ** 2)  # tapered ends: no warning


def test_a_random_profile_shorter_than_the_run_warns():
    """Evenly spaced wavenumbers repeat after 2 pi / dOmega (about n_waves x the shortest
    wavelength): 50 waves over 1-80 m repeat every ~51 m, less than a train's run."""
    from modal_tbi.errors import PlausibilityWarning
    from modal_tbi.solvers.interaction import CoupledProblem
    from modal_tbi.solvers.vehicle_models import build_vehicle_system

    prof = random_profile(german_spectrum("low"), (1.0, 80.0), 50, seed=0)
    assert prof.period == pytest.approx(2 * np.pi / (prof.omega[1] - prof.omega[0]))
    ms = mt.load_bridge("erri-d214-10m").modes()
    vs = build_vehicle_system(mt.trains.ice2(n_carriages=1), "SIM")
    with pytest.warns(PlausibilityWarning, match="repeats every"):
        CoupledProblem(ms, vs, ms.damping_ratio, irregularity=Irregularity(prof))


def test_contact_spring_needs_a_wheel_mass_and_a_vehicle():
    from modal_tbi.solvers.interaction.contact import with_contact_spring
    from modal_tbi.solvers.vehicle_models import build_vehicle_system

    vs = build_vehicle_system(mt.trains.yang_wu_vehicle(), "QC")  # no unsprung mass
    with pytest.raises(mt.InvalidModelError, match="no wheel mass"):
        with_contact_spring(vs, 2e9)
    with pytest.raises(mt.InvalidModelError, match="no vehicle"):
        mt.sweep("erri-d214-10m", "ICE2", [250 / 3.6], models=("MF",), contact_stiffness=2e9)


def test_lead_in_replaces_that_of_a_given_irregularity_and_the_fade_ends_exactly():
    irr = Irregularity(Sinusoid(1e-3, 5.0))
    assert as_irregularity(irr, 50.0).lead_in == 50.0
    assert as_irregularity(irr).lead_in == irr.lead_in
    r, dr, d2r = irr.at(np.array([-irr.lead_in]))
    assert r[0] == 0 and dr[0] == 0 and d2r[0] == 0
    x = np.array([-0.5 * irr.lead_in])
    exact = Sinusoid(1e-3, 5.0)
    got = irr.at(x)
    for g, e in zip(got, (exact.r(x), exact.dr(x), exact.d2r(x)), strict=True):
        assert g[0] == pytest.approx(e[0], abs=1e-15)
