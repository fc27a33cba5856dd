"""Track irregularities in the interaction models (issue 14): the wheel follows deck + r(x).

References: the smooth-track solution (a zero profile must reproduce it exactly), linearity of
the constrained model in the profile amplitude, the closed-form steady state of a sprung mass
base-excited by a sinusoid, an independent solve_ivp integration of a sprung mass over a dip
(written here), and the package's own ``ivp`` reference path for whole trains.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import modal_tbi as mt
from modal_tbi.excitation.profiles import (
    CosineDip,
    Sinusoid,
    ZeroProfile,
    german_spectrum,
    random_profile,
)
from modal_tbi.excitation.track import Irregularity
from modal_tbi.solvers.interaction import CoupledProblem, fixed_step
from modal_tbi.solvers.interaction import _compiled as compiled_kernel
from modal_tbi.solvers.vehicle_models import build_vehicle_system
from modal_tbi.units import G
from tests.references.quarter_car import C_S, K_S, M_S, M_U, quarter_car, rigid_deck

BRIDGE = "erri-d214-10m"
KMH = 1 / 3.6

# the quarter car and the rigid deck of the closed-form checks (`tests.references.quarter_car`)
_quarter_car, _rigid_deck = quarter_car, rigid_deck


def _problem(bridge, train, model, irregularity, n_modes=None):
    ms = bridge.modes(n_modes=n_modes) if n_modes else bridge.modes()
    vs = build_vehicle_system(train, model)
    return ms, CoupledProblem(ms, vs, ms.damping_ratio, irregularity=irregularity)


def _ice2(n=2):
    return mt.trains.ice2(n_carriages=n)


def test_zero_amplitude_profile_is_the_smooth_track_solution():
    """A profile of zero amplitude goes through every profile branch of the fixed-step loop
    (lead-in, off-span forcing, wheel motion) and must give the smooth-track numbers: peaks
    to round-off (1e-12 of the peak) on both the numpy loop and the compiled kernel."""
    br = mt.load_bridge(BRIDGE)
    v = np.array([220.0, 300.0]) * KMH
    for model in ("SIM", "RB2"):
        ms, smooth = _problem(br, _ice2(), model, None)
        _, zero = _problem(br, _ice2(), model, Irregularity(Sinusoid(0.0, 3.0)))
        assert zero.irregularity is not None
        phi = ms.phi([0.5 * br.span]).T
        ref = fixed_step(smooth, v, phi, compiled=False)
        for comp in (False, True) if compiled_kernel.AVAILABLE else (False,):
            got = fixed_step(zero, v, phi, compiled=comp)
            np.testing.assert_allclose(got.acceleration, ref.acceleration, rtol=1e-12)
            np.testing.assert_allclose(got.displacement, ref.displacement, rtol=1e-12)
    # the smooth profile is no profile at all
    _, none = _problem(br, _ice2(), "SIM", Irregularity(ZeroProfile()))
    assert none.irregularity is None


def test_response_is_linear_in_the_profile_amplitude():
    """The constrained model is linear: q(alpha r) - q(0) = alpha (q(r) - q(0)) at every step
    (bridge histories, contact forces and car-body accelerations), for alpha = 2 and -1.
    Reference: linearity itself; rtol 1e-9 of the profile's own contribution (round-off of
    ~1e4 steps)."""
    br = mt.load_bridge(BRIDGE)
    prof = random_profile(german_spectrum("low"), (2.0, 60.0), 300, seed=3)
    v = np.array([250.0 * KMH])
    runs = {}
    for alpha in (0.0, 1.0, 2.0, -1.0):
        scaled = type(prof)(prof.omega, alpha * prof.amplitude, prof.phase)
        ms, pb = _problem(br, _ice2(), "RB2", Irregularity(scaled))
        runs[alpha] = fixed_step(pb, v, ms.phi([5.0]).T, record=True, compiled=False).history
    for key in ("q", "contact", "ydd"):
        base = np.asarray(runs[0.0][key])
        one = np.asarray(runs[1.0][key]) - base
        assert np.abs(one).max() > 1e-3 * np.abs(base).max()  # the profile acts
        for alpha in (2.0, -1.0):
            np.testing.assert_allclose(
                np.asarray(runs[alpha][key]) - base, alpha * one, atol=1e-9 * np.abs(one).max()
            )


def test_quarter_car_on_a_sinusoid_has_the_closed_form_steady_state(tmp_path):
    """A quarter car on a rigid deck over r = R sin(2 pi x / lambda): the wheel follows r, the
    body is a base-excited oscillator, ``Z / R = (k + i c w) / (k - m_s w^2 + i c w)``, and the
    wheel load varies by ``Delta Q = w^2 R |m_u + m_s Z / R|``.

    The lead-in (400 m, 20 s at 72 km/h, > 50 e-folding times of the body) lets the start
    transient die out.  Tolerance 1e-3: the deck's flexibility (1e-6), the Newmark period error
    of the body, (w dt)^2 / 12 ~ 1e-5, and sampling the maxima at 400 steps per period."""
    train = _quarter_car(tmp_path)
    lam, v = 16.0, 20.0
    w = 2 * math.pi * v / lam
    R = 1.0e-3
    H = (K_S + 1j * C_S * w) / (K_S - M_S * w * w + 1j * C_S * w)
    body = w * w * R * abs(H)
    dq = w * w * R * abs(M_U + M_S * H) / ((M_S + M_U) * G)
    irr = Irregularity(Sinusoid(R, lam), lead_in=400.0)
    ms, pb = _problem(_rigid_deck(), train, "QC", irr, n_modes=1)
    r = fixed_step(pb, np.array([v]), ms.phi([20.0]).T, compiled=False)
    assert r.max_body_acc[0] == pytest.approx(body, rel=1e-3)
    assert r.max_load_ratio[0, 0] == pytest.approx(dq, rel=1e-3)


def _sprung_mass_over_dip(profile: CosineDip, v: float, t_end: float):
    """Independent reference: m_s z'' + c (z' - w') + k (z - w) = 0 with w = r(v t), from rest,
    solve_ivp (DOP853, rtol 1e-11) with breaks at the dip's ends; returns max |z''| and
    max |Delta Q| / Q with Delta Q = -(m_u w'' + m_s z'')."""
    ends = sorted({0.0, profile.start / v, (profile.start + profile.length) / v, t_end})

    def rhs(t, y):
        x = v * t
        w, wd = profile.r(x), v * profile.dr(x)
        return [y[1], -(C_S * (y[1] - wd) + K_S * (y[0] - w)) / M_S]

    acc, dq = [], []
    y0 = [0.0, 0.0]
    for a, b in zip(ends[:-1], ends[1:], strict=True):
        sol = solve_ivp(rhs, (a, b), y0, method="DOP853", rtol=1e-11, atol=1e-15, dense_output=True)
        t = np.linspace(a, b, 4000)
        y = sol.sol(t)
        zdd = -(C_S * (y[1] - v * profile.dr(v * t)) + K_S * (y[0] - profile.r(v * t))) / M_S
        acc.append(np.abs(zdd).max())
        dq.append(np.abs(M_U * v * v * profile.d2r(v * t) + M_S * zdd).max())
        y0 = sol.y[:, -1]
    return max(acc), max(dq) / ((M_S + M_U) * G)


def test_sprung_mass_over_a_dip_matches_an_independent_integration(tmp_path):
    """Quarter car on a rigid deck over a 2 m cosine dip of 2 mm (r'' jumps at both ends):
    peak body acceleration and Delta Q / Q against `_sprung_mass_over_dip` (solve_ivp).
    The dip lies on the deck (5-7 m of 40 m) and the body's response has decayed before the
    wheel leaves.  Tolerance 0.5 %: average-acceleration Newmark at ~30 steps per dip length;
    measured below (the numbers are printed by -s)."""
    train = _quarter_car(tmp_path)
    dip = CosineDip(2e-3, 2.0, start=5.0)
    v = 20.0
    ms, pb = _problem(_rigid_deck(), train, "QC", Irregularity(dip, lead_in=10.0), n_modes=1)
    r = fixed_step(pb, np.array([v]), ms.phi([20.0]).T, steps_per_period=20, compiled=False)
    body, dq = _sprung_mass_over_dip(dip, v, 40.0 / v)
    print(r.max_body_acc[0] / body - 1, r.max_load_ratio[0, 0] / dq - 1)
    assert r.max_body_acc[0] == pytest.approx(body, rel=5e-3)
    assert r.max_load_ratio[0, 0] == pytest.approx(dq, rel=5e-3)


def test_vehicles_arrive_excited_from_the_lead_in():
    """A long dip (30 m, 10 mm: ~2.3 Hz at 250 km/h, near the car bodies' bounce) ending 30 m
    ahead of the deck sets the cars bouncing before they arrive: their body acceleration on
    the deck changes by more than 5 %.  The same dip ahead of the lead-in's start (ending 170
    m ahead with a 100 m lead-in) does nothing: the smooth-track numbers to round-off."""
    br = mt.load_bridge(BRIDGE)
    v = np.array([250.0 * KMH])
    ms, smooth = _problem(br, _ice2(), "RB2", None)
    phi = ms.phi([5.0]).T
    ref = fixed_step(smooth, v, phi, compiled=False)
    _, near = _problem(br, _ice2(), "RB2", Irregularity(CosineDip(10e-3, 30.0, start=-60.0)))
    _, far = _problem(br, _ice2(), "RB2", Irregularity(CosineDip(10e-3, 30.0, start=-200.0)))
    got_near = fixed_step(near, v, phi, compiled=False)
    got_far = fixed_step(far, v, phi, compiled=False)
    print(got_near.max_body_acc[0] / ref.max_body_acc[0] - 1)
    assert abs(got_near.max_body_acc[0] / ref.max_body_acc[0] - 1) > 0.05
    np.testing.assert_allclose(got_far.acceleration, ref.acceleration, rtol=1e-12)


@pytest.mark.slow  # the default suite compares fixed step and ivp on a dip past the deck
@pytest.mark.parametrize("model", ["SIM", "RB2"])
def test_fixed_step_agrees_with_solve_ivp_on_a_random_profile(model):
    """ICE 2 (power car + 1 carriage; + 2 in the slow tier's SIM run) on the ERRI 10 m beam
    over German low-disturbance track (1-80 m, seed 1) at 250 km/h: the fixed-step path
    against the ``ivp`` reference (DOP853, rtol 1e-9), within the 0.5 % that issue 12/14 ask
    of the fast path (measured with 2 carriages: -0.13 % SIM, -0.15 % RB2); Delta Q / Q and
    the car-body acceleration within 0.5 % too."""
    br = mt.load_bridge(BRIDGE)
    prof = random_profile(german_spectrum("low"), (1.0, 80.0), 1000, seed=1)
    ms, pb = _problem(br, _ice2(2 if model == "SIM" else 1), model, Irregularity(prof))
    phi = ms.phi([5.0]).T
    v = 250.0 * KMH
    fs = fixed_step(pb, np.array([v]), phi)
    ref = pb.ivp(v, phi)
    assert fs.acceleration[0, 0] == pytest.approx(ref.acceleration[0, 0], rel=5e-3)
    assert fs.displacement[0, 0] == pytest.approx(ref.displacement[0, 0], rel=5e-3)
    # Delta Q / Q of every axle (measured within 0.30 %)
    np.testing.assert_allclose(fs.max_load_ratio, ref.max_load_ratio, rtol=5e-3)
    if model == "RB2":
        assert fs.max_body_acc[0] == pytest.approx(ref.max_body_acc[0], rel=5e-3)


def test_wheels_past_the_deck_still_follow_the_profile():
    """A 5 mm dip 1 m past the deck's end: the front bogie of each car rides it while the
    rear bogie is still on the deck, so the car body is excited within its window; fixed step
    (20 steps per period) and ivp agree on the car-body peak and on every axle's Delta Q / Q
    within 0.5 % (measured 0.06 %; with the wheels past the deck unforced the fixed step
    gives -43 %)."""
    br = mt.load_bridge(BRIDGE)
    ms, pb = _problem(br, _ice2(1), "RB2", Irregularity(CosineDip(5e-3, 3.0, start=br.span + 1.0)))
    phi = ms.phi([5.0]).T
    v = 250.0 * KMH
    fs = fixed_step(pb, np.array([v]), phi, steps_per_period=20)
    ref = pb.ivp(v, phi)
    assert fs.max_body_acc[0] == pytest.approx(ref.max_body_acc[0], rel=5e-3)
    np.testing.assert_allclose(fs.max_load_ratio, ref.max_load_ratio, rtol=5e-3)


@pytest.mark.skipif(not compiled_kernel.AVAILABLE, reason="numba not installed")
def test_compiled_kernel_equals_numpy_loop_with_a_profile():
    """The compiled kernel does what the numpy loop does, profile included (same numbers to
    round-off: 1e-9 relative, as `test_fixed_step_compiled`: another order of the sums over
    ~1e4 steps; measured 3e-11)."""
    br = mt.load_bridge(BRIDGE)
    prof = random_profile(german_spectrum("high"), (1.0, 80.0), 500, seed=7)
    v = np.array([160.0, 240.0, 320.0]) * KMH
    for model in ("QC", "SIM", "RB2"):
        ms, pb = _problem(br, _ice2(), model, Irregularity(prof))
        phi = ms.phi([2.5, 5.0]).T
        a = fixed_step(pb, v, phi, compiled=False)
        b = fixed_step(pb, v, phi, compiled=True)
        for name in ("acceleration", "displacement", "max_load_ratio", "min_contact_ratio"):
            np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=1e-9)
        if a.max_body_acc is not None:
            np.testing.assert_allclose(b.max_body_acc, a.max_body_acc, rtol=1e-9)
