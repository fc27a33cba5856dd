"""Unit tests (T1) of the coupled train-bridge layer (`solvers.interaction`): the coupled
problem, the exact first-order-hold bridge propagation and the fixed-step integrator in the
limit where it must reduce to the exact moving-force solution; the position of the smallest
contact ratio, the running-peak refinement (`_tracking`), the sampled peaks and the options of
the ``ivp`` path.

Each test states what it guards and where its tolerance comes from.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.solvers.interaction import CoupledProblem, PeakResult, fixed_step, foh_coefficients
from modal_tbi.solvers.moving_forces import solve_modal, time_history
from modal_tbi.solvers.peaks import peaks
from modal_tbi.solvers.vehicle_models import build_vehicle_system

BRIDGE, TRAIN = "erri-d214-10m", "ICE2"

L, EI, MU = 10.0, 3.8e9, 1.0e4
SCALED = (
    "car_body_mass",
    "car_body_pitch_inertia",
    "bogie_mass",
    "bogie_pitch_inertia",
    "wheelset_mass",
    "primary_stiffness",
    "primary_damping",
    "secondary_stiffness",
    "secondary_damping",
)


@pytest.fixture(scope="module")
def ms():
    return mt.SimplySupportedBeam(L, EI, MU, 0.02).modes(n_modes=3)


def _two_cars(factor: float = 1.0) -> mt.Train:
    """ICE 2 power car and first carriage, masses, stiffnesses and dampings x `factor` (unit
    frequencies and damping ratios kept); axle loads unchanged."""
    veh = []
    for v in mt.ice2().vehicles[:2]:
        d = dataclasses.replace(v.data, **{k: getattr(v.data, k) * factor for k in SCALED})
        veh.append(mt.Vehicle(v.name, v.axle_positions, v.axle_loads, d))
    return mt.Train(f"ICE2 x{factor:g}", tuple(veh))


@pytest.mark.parametrize("model", ["MM", "SIM", "RB2"])
def test_highest_frequency_covers_bridge_and_vehicles(model, ms):
    """highest_frequency is the largest of the bridge frequencies and the vehicle units'
    frequencies on rigid track (what the step rule must resolve): >= both, equal to one of
    them (MM has no units: the bridge's). Also the modal matrices: C_b = 2 zeta w M,
    K_b = w^2 M (exact up to rounding 1e-15)."""
    vs = build_vehicle_system(_two_cars(), model)
    pb = CoupledProblem(ms, vs, ms.damping_ratio)
    f_hi = pb.highest_frequency()
    f_veh = vs.frequencies_on_rigid_track().max() if vs.n_units else 0.0
    assert f_hi >= ms.f.max() and f_hi >= f_veh
    assert f_hi == max(float(ms.f.max()), float(f_veh))
    if model == "RB2":
        assert f_veh > ms.f.max() / 100  # the vehicle side is really looked at
    np.testing.assert_allclose(pb.Cb, 2 * 0.02 * ms.omega * ms.modal_mass, rtol=1e-15)
    np.testing.assert_allclose(pb.Kb, ms.omega**2 * ms.modal_mass, rtol=1e-15)
    assert pb.L == L and pb.conv


def _ramp_response(w, z, h, q0, v0, g0, g1):
    """Closed-form state at t = h of q'' + 2 z w q' + w^2 q = g0 + (g1 - g0) t / h from (q0, v0):
    particular solution q_p = (a + b t) / w^2 - 2 z b / w^3 plus the damped free vibration
    from the remaining initial state (any ODE text, e.g. Meirovitch, Elements of Vibration
    Analysis, ch. 3)."""
    a, b = g0, (g1 - g0) / h
    qp0, qp1 = a / w**2 - 2 * z * b / w**3, b / w**2
    d0, e0 = q0 - qp0, v0 - qp1
    sig, wd = z * w, w * math.sqrt(1 - z**2)
    ex, c, s = math.exp(-sig * h), math.cos(wd * h), math.sin(wd * h)
    q = ex * (d0 * c + (e0 + sig * d0) / wd * s) + qp0 + qp1 * h
    v = ex * (e0 * c - (sig * e0 + w**2 * d0) / wd * s) + qp1
    return np.array([q, v])


def test_foh_coefficients_reproduce_the_exact_step():
    """One first-order-hold step [q, q']_{k+1} = Phi [q, q']_k + (Ga - Gb) g_k + Gb g_{k+1}
    equals the closed-form response: free damped oscillation (g = 0) and a linear ramp of the
    forcing, undamped to strongly damped, w h from 0.05 to 3. Guards every entry of Phi, Ga
    and Gb (a transposed or mis-signed entry breaks one case). Tolerance 1e-10 of the state's
    scale: rounding in the cancelling Ga / h - B of Gb grows like eps / (w h)^2 = 1e-13."""
    cases = [  # (w [rad/s], zeta, h [s]): w h from 0.05 to 3
        (60.0, 0.0, 1e-3),
        (60.0, 0.05, 6e-3),
        (500.0, 0.4, 1e-4),
        (500.0, 0.0, 6e-3),
        (3.0, 0.02, 0.2),
    ]
    rng = np.random.default_rng(2)
    for w, z, h in cases:
        Phi, Ga, Gb = foh_coefficients(np.array([w]), np.array([z]), np.array([h]))
        assert Phi.shape == (1, 1, 2, 2) and Ga.shape == Gb.shape == (1, 1, 2)
        Phi, Ga, Gb = Phi[0, 0], Ga[0, 0], Gb[0, 0]
        for g0, g1 in ((0.0, 0.0), tuple(rng.normal(size=2) * w**2)):
            q0, v0 = rng.normal(), rng.normal() * w
            got = Phi @ [q0, v0] + (Ga - Gb) * g0 + Gb * g1
            ref = _ramp_response(w, z, h, q0, v0, g0, g1)
            scale = np.array([1.0, w]) * (abs(q0) + abs(v0) / w + (abs(g0) + abs(g1)) / w**2)
            assert np.all(np.abs(got - ref) <= 1e-10 * scale), (w, z, h, got, ref)


def test_foh_coefficients_vectorised_over_speeds_and_modes():
    """(n_v, n_m) batches give the same coefficients as one (speed, mode) at a time (no
    broadcasting mix-up between the step and the mode axes). Exact."""
    w, z, dt = np.array([3.0, 60.0, 500.0]), np.array([0.0, 0.05, 0.4]), np.array([1e-3, 4e-3])
    batch = foh_coefficients(w, z, dt)
    assert batch[0].shape == (2, 3, 2, 2)
    for iv in range(dt.size):
        for m in range(w.size):
            one = foh_coefficients(w[m : m + 1], z[m : m + 1], dt[iv : iv + 1])
            for a, b in zip(batch, one, strict=True):
                np.testing.assert_array_equal(a[iv, m], b[0, 0])


@pytest.mark.parametrize("model", ["MM", "QC", "RB2"])
def test_vanishing_vehicle_masses_give_the_exact_mf_history(model, ms):
    """All vehicle masses, stiffnesses and dampings x 1e-9 (frequencies kept): the fixed-step
    history of the total modal response q, q'' equals the exact MF closed form at the same
    times, and the contact forces equal the static loads.

    Why tight: the fixed-step path carries the MF part exactly (closed form at the step times)
    and steps only the interaction part, which is proportional to the vehicle masses (1e-9 x
    ICE 2 masses, of the order of the bridge's modal mass): measured 1e-10 of max |q| and
    4e-10 of max |q''|; tolerance 1e-8 (25 x). A mis-aligned MF state (one step off) would
    be ~w dt ~ 0.1 off. Contact ratio |F/P - 1| < 1e-8 likewise."""
    vs = build_vehicle_system(_two_cars(1e-9), model)
    pb = CoupledProblem(ms, vs, ms.damping_ratio)
    v = np.array([50.0, 83.0])
    phi_obs = ms.phi([0.5 * L, 0.25 * L]).T
    r = fixed_step(pb, v, phi_obs, record=True)
    h = r.history
    assert h["q"].shape == h["qdd"].shape == (ms.n_modes, r.n_steps)
    assert h["contact"].shape == (vs.P.size, r.n_steps)
    np.testing.assert_allclose(h["t"], np.arange(1, r.n_steps + 1) * r.dt[0], rtol=1e-12)
    sol = solve_modal(ms, vs.axle_positions, vs.P, v, pb.zeta)
    q, qdd = time_history(sol, 0, h["t"], (0, 2))
    assert np.abs(h["q"] - q).max() < 1e-8 * np.abs(q).max()
    assert np.abs(h["qdd"] - qdd).max() < 1e-8 * np.abs(qdd).max()
    assert np.all(np.abs(r.min_contact_ratio - 1) < 1e-8)
    np.testing.assert_allclose(
        h["contact"], np.broadcast_to(vs.P[:, None], h["contact"].shape), rtol=1e-8
    )


def test_vanishing_vehicle_masses_give_mf_peaks(ms):
    """Peaks of the fixed-step path (QC, masses x 1e-9) vs the exact MF peak search: what
    differs is the fixed-step's sampled-peak search (maximum over the steps refined by a
    parabola), not the physics. Measured 4.4e-7 on displacement (mode 1, ~100 steps per
    period) and 1.4e-4 on acceleration (mode 3 shares it at 10 steps per period); tolerances
    1e-5 and 1e-3. Guards the peak tracking of the step loop (neighbours, refinement, free
    vibration after exit)."""
    vs = build_vehicle_system(_two_cars(1e-9), "QC")
    pb = CoupledProblem(ms, vs, ms.damping_ratio)
    v = np.array([50.0, 83.0])
    phi_obs = ms.phi([0.5 * L, 0.25 * L]).T
    r = fixed_step(pb, v, phi_obs)
    exact = PeakResult.from_search(
        peaks(solve_modal(ms, vs.axle_positions, vs.P, v, pb.zeta), phi_obs)
    )
    np.testing.assert_allclose(r.displacement, exact.displacement, rtol=1e-5)
    np.testing.assert_allclose(r.acceleration, exact.acceleration, rtol=1e-3)


@pytest.mark.parametrize("model", ["SIM", "RB2"])
def test_peak_result_fields(model, ms):
    """PeakResult of the fixed-step path, 2 speeds x 2 points: peaks and times (n_v, n_obs),
    contact outputs (n_v,), car-body acceleration (n_v,) only for models reporting it (None
    for SIM), n_steps > 0, dt (n_v,) with uniform steps in train position (v dt equal,
    rtol 1e-14) and within the step rule (<= 1 / (10 f_hi) and <= 1 / (40 f1) at the lowest
    speed), no history unless recorded. The exact MF result has no interaction outputs."""
    vs = build_vehicle_system(_two_cars(), model)
    pb = CoupledProblem(ms, vs, ms.damping_ratio)
    v = np.array([40.0, 70.0])
    r = fixed_step(pb, v, ms.phi([0.5 * L, 0.25 * L]).T)
    for name in ("acceleration", "displacement", "acceleration_time", "displacement_time"):
        assert getattr(r, name).shape == (2, 2)
    assert np.all(r.displacement > 0) and np.all(r.acceleration > 0)
    assert r.min_contact_ratio.shape == r.min_contact_axle.shape == r.min_contact_x.shape == (2,)
    assert np.issubdtype(r.min_contact_axle.dtype, np.integer)
    assert np.all((r.min_contact_x >= 0) & (r.min_contact_x <= L))
    assert (r.max_body_acc is None) == (model == "SIM")
    if r.max_body_acc is not None:
        assert r.max_body_acc.shape == (2,)
    assert r.n_steps > 0 and r.history is None
    assert r.dt.shape == (2,)
    np.testing.assert_allclose(v * r.dt, v[0] * r.dt[0], rtol=1e-14)
    assert r.dt[0] <= 1 / (10 * pb.highest_frequency()) and r.dt[0] <= 1 / (40 * ms.f[0])
    mf = PeakResult.from_search(
        peaks(solve_modal(ms, vs.axle_positions, vs.P, v, pb.zeta), ms.phi([5.0]).T)
    )
    assert mf.min_contact_ratio is None and mf.max_body_acc is None and mf.dt is None
    assert mf.n_steps == 0 and mf.acceleration.shape == (2, 1)


def test_min_contact_position_is_where_the_recorded_minimum_occurs():
    """``min_contact_x`` (and ``min_contact_axle``, ``min_contact_ratio``) of the fixed-step
    path are the position on the span, the axle and the value of the smallest F_j / P_j in the
    recorded history of the same run.

    Reference: hand computation from the recorded history (contact forces of every axle at
    every step, P_j off the span; train position s = v t; axle j at x = s - a_j). Same samples,
    so the values agree to round-off: 1e-9 m on x (s = v t vs. (k + 1) ds)."""
    ms = mt.load_bridge(BRIDGE).modes(n_modes=3)
    L = mt.load_bridge(BRIDGE).span
    vs = build_vehicle_system(mt.load_train(TRAIN), "SIM")
    pb = CoupledProblem(ms, vs, ms.damping_ratio)
    v = np.array([250 / 3.6])
    r = fixed_step(pb, v, ms.phi([0.5 * L]).T, record=True)
    h = r.history
    ratio = np.asarray(h["contact"]) / np.asarray(vs.P, dtype=float)[:, None]
    j, k = np.unravel_index(np.argmin(ratio), ratio.shape)
    assert ratio[j, k] < 1.0  # the minimum is on the span (off the span F_j = P_j)
    assert r.min_contact_ratio[0] == pytest.approx(ratio[j, k], rel=1e-12)
    assert int(r.min_contact_axle[0]) == j
    x_ref = v[0] * h["t"][k] - vs.axle_positions[j]
    assert 0.0 < x_ref < L
    assert r.min_contact_x[0] == pytest.approx(x_ref, abs=1e-9)


def test_peak_tracker_refinement_exact_for_a_parabola_and_none_at_the_ends():
    """`PeakTracker.refine`: the parabola through the three samples around the maximum is exact
    for a quadratic response, and a maximum at the last sample (no right neighbour) is left as
    sampled (no extrapolation past the data).

    Reference: hand computation. y(t) = 1 - (t - 0.21)^2 sampled at t = 0.1, 0.2, 0.3 has its
    vertex at t = 0.21, value 1 (exact for a parabola: rtol 1e-12, round-off). The rising samples
    1, 2, 3 have their maximum 3 at t = 0.3 exactly (a refinement with a missing neighbour taken
    as 0 would give 3.125 at t = 0.275)."""
    from modal_tbi.solvers.interaction._tracking import PeakTracker

    dt = np.array([0.1])
    pt = PeakTracker(1, 1)
    for t in (0.1, 0.2, 0.3, 0.4):
        pt.update(np.array([[1.0 - (t - 0.21) ** 2]]), np.array([t]))
    pt.refine(dt)
    assert pt.best[0, 0] == pytest.approx(1.0, rel=1e-12)
    assert pt.best_t[0, 0] == pytest.approx(0.21, rel=1e-12)

    pt = PeakTracker(1, 1)
    for t, y in ((0.1, 1.0), (0.2, 2.0), (0.3, 3.0)):
        pt.update(np.array([[y]]), np.array([t]))
    pt.refine(dt)
    assert pt.best[0, 0] == 3.0 and pt.best_t[0, 0] == 0.3


def test_coupled_problem_ivp_forwards_its_options():
    """`CoupledProblem.ivp(..., **options)` is `ivp(pb, ..., **options)`: the options (here
    the sampling density) reach the solver.

    Reference: the module-level `ivp` called with the same options (same computation: equal
    to round-off, rtol 1e-12), and it differs from the default-options result (so dropping
    the options is seen)."""
    from modal_tbi.solvers.interaction.ivp import ivp

    ms = mt.load_bridge(BRIDGE).modes(n_modes=2)
    L = mt.load_bridge(BRIDGE).span
    # two vehicles of the train: the forwarding does not depend on the train's length, and
    # three ivp passages of the whole train cost ~40 s
    vs = build_vehicle_system(mt.Train("two", mt.load_train(TRAIN).vehicles[:2]), "SIM")
    pb = CoupledProblem(ms, vs, ms.damping_ratio)
    phi = ms.phi([0.5 * L]).T
    opts = dict(rtol=1e-6, samples_per_period=7.0)
    a = pb.ivp(250 / 3.6, phi, **opts).acceleration
    b = ivp(pb, 250 / 3.6, phi, **opts).acceleration
    c = ivp(pb, 250 / 3.6, phi).acceleration
    np.testing.assert_allclose(a, b, rtol=1e-12)
    assert not np.allclose(a, c, rtol=1e-9, atol=0)


def test_ivp_sampled_peak_at_the_last_or_first_sample_is_that_sample():
    """The ivp path's sampled peaks: a maximum at the first or last sample has one neighbour
    and is taken as it is (no parabola), an inner one is the vertex of the parabola through
    its neighbours.  Reference: hand values (a rising ramp ends at 3; the samples of -(t-1)^2
    + 4 at t = 0, 0.5, 1.5 have their vertex 4 at t = 1).  Killed mutant: the clip bound of
    the neighbours' index moved past the end (IndexError at the last sample)."""
    from modal_tbi.solvers.interaction.ivp import _sampled_peaks

    t = np.array([0.0, 1.0, 2.0])
    ramp = np.array([[1.0], [2.0], [3.0]])  # (n_t, n_m): one mode, phi = 1
    best, best_t = _sampled_peaks(t, ramp, ramp[::-1], np.ones((1, 1)), 1.0)
    assert best[0][0, 0] == 3.0 and best_t[0][0, 0] == 2.0  # last sample
    assert best[2][0, 0] == 3.0 and best_t[2][0, 0] == 0.0  # first sample
    t = np.array([0.0, 0.5, 1.0])
    y = -((t + 0.25 - 1.0) ** 2) + 4.0  # samples at tau = -0.75, -0.25, 0.25 around the vertex
    best, best_t = _sampled_peaks(t, y[:, None], y[:, None], np.ones((1, 1)), 0.5)
    assert best[0][0, 0] == pytest.approx(4.0, rel=1e-12)
    assert best_t[0][0, 0] == pytest.approx(0.75, abs=1e-12)
