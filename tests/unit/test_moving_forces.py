"""Unit tests (T1) of the moving-force solver layer: `solvers.events`, `solvers.moving_forces`
and `solvers.peaks`.

The closed-form modal solution is checked against its defining properties (the modal
equation, rest before entry, continuity of the state at every event), not against another
solver; each test states what it guards and where its tolerance comes from.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.errors import InvalidModelError
from modal_tbi.solvers import moving_forces as mf_module
from modal_tbi.solvers.events import build_events
from modal_tbi.solvers.moving_forces import solve_modal, time_history
from modal_tbi.solvers.peaks import free_vibration_peaks, parabolic_peak, peaks
from modal_tbi.units import KMH

L_SS, EI_SS, MU_SS = 10.0, 3.8e9, 1.0e4
L_SP = 12.0
ZETA_SS = np.array([0.01, 0.02, 0.03, 0.05])
ZETA_SP = np.linspace(0.01, 0.05, 6)
AXLES = np.array([0.0, 3.0, 17.0])  # [m] behind the first axle
LOADS = np.array([1.0e5, 1.5e5, 1.2e5])  # [N]


@pytest.fixture(scope="module")
def ss():
    """Simply supported beam, 4 sine modes (one segment, oscillatory terms only)."""
    return mt.SimplySupportedBeam(L_SS, EI_SS, MU_SS, 0.02).modes(n_modes=4)


@pytest.fixture(scope="module")
def sp():
    """Spring-supported beam, 3 segments (0.1 m spread end masses), 6 modes: decaying and
    growing exponential terms on every segment."""
    beam = mt.SpringSupportedBeam(
        L_SP,
        5.0e9,
        1.2e4,
        0.02,
        mt.Support(k_v=2e8, k_phi=3e8, mass=4e4, mass_length=0.1),
        mt.Support(k_v=5e8, k_phi=1e9, mass=2e4, mass_length=0.1),
    )
    return beam.modes(n_modes=6)


def _forces(ms, axles, loads, v, t):
    """Modal forces F_n(t) = sum_j P_j phi_n(v t - a_j) over the axles on the span."""
    x = v * t[None, :] - axles[:, None]
    on = (x >= 0) & (x <= ms.span)
    F = np.zeros((ms.n_modes, t.size))
    for j in range(axles.size):
        F[:, on[j]] += loads[j] * ms.phi(x[j, on[j]])
    return F


# ---------------------------------------------------------------------------------------------
# Events
# ---------------------------------------------------------------------------------------------


def test_events_sorted_with_leaving_before_entering():
    """Axles 0 and 4 m on nodes 0, 4, 10 m: events sorted by train position, and where two
    coincide (axle 0 reaching the inner node when axle 1 reaches the entrance) the axle leaving
    a segment comes first, so the occupancy never counts one axle on two segments. Exact."""
    ev = build_events(np.array([0.0, 4.0]), np.array([0.0, 4.0, 10.0]))
    np.testing.assert_array_equal(ev.pos, [0.0, 4.0, 4.0, 8.0, 10.0, 14.0])
    np.testing.assert_array_equal(ev.axle, [0, 0, 1, 1, 0, 1])
    np.testing.assert_array_equal(ev.seg_in, [0, 1, 0, 1, -1, -1])
    np.testing.assert_array_equal(ev.seg_out, [-1, 0, -1, 0, 1, 1])
    np.testing.assert_array_equal(
        ev.occupied,
        [[1, 0], [0, 1], [1, 1], [0, 1], [0, 1], [0, 0]],
    )


def test_events_tie_at_the_span_exit():
    """An axle leaving the span exactly when the next one enters (axle spacing = span): the exit
    is processed first, so the span is empty for an instant. Exact."""
    ev = build_events(np.array([0.0, 10.0]), np.array([0.0, 10.0]))
    np.testing.assert_array_equal(ev.pos, [0.0, 10.0, 10.0, 20.0])
    np.testing.assert_array_equal(ev.axle, [0, 0, 1, 1])
    np.testing.assert_array_equal(ev.occupied[:, 0], [True, False, True, False])


def test_occupancy_between_events_is_geometric():
    """Three axles on a three-segment beam (no coinciding events): one event per axle and node,
    sorted, and `occupied[e]` is exactly which segments hold an axle between events e and e + 1
    (checked geometrically at the midpoint train position); empty after the last event.
    Guards the occupancy pattern that `ModalSolution.evaluate` uses to skip the particular
    terms of empty segments. Exact."""
    nodes = np.array([0.0, 0.1, 11.9, 12.0])
    ev = build_events(AXLES, nodes)
    assert ev.pos.size == AXLES.size * nodes.size
    assert np.all(np.diff(ev.pos) > 0)
    assert not ev.occupied[-1].any()
    for e in range(ev.pos.size - 1):
        x = 0.5 * (ev.pos[e] + ev.pos[e + 1]) - AXLES  # axle positions on the deck
        seg = np.searchsorted(nodes, x, side="right") - 1
        on = seg[(x > 0) & (x < nodes[-1])]
        np.testing.assert_array_equal(ev.occupied[e], np.isin(np.arange(3), on))


# ---------------------------------------------------------------------------------------------
# The closed-form modal solution
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("case", ["ss-single-axle", "springs-three-axles"])
def test_modal_equation_residual_and_initial_rest(case, ss, sp):
    """q'' + 2 zeta w q' + w^2 q - F(t)/M = 0 at random times during and after the crossing,
    with q, q', q'' all from the closed form; q = q' = 0 at entry and q = 0 before it.

    Simply supported beam, one axle: F_n = P sin(n pi v t / L). Spring-supported beam, three
    axles: F_n = sum_j P_j phi_n(v t - a_j), phi from `ModeSet.phi` (every exponential term).
    Guards the particular amplitudes H(mu) C / M, the exponents, the derivative factors
    s^p, mu^p and the homogeneous decay. Tolerance 1e-11 of the largest term per mode
    (rounding, measured <= 3e-15)."""
    if case == "ss-single-axle":
        ms, zeta, axles, loads = ss, ZETA_SS, np.array([0.0]), np.array([1.0e5])
    else:
        ms, zeta, axles, loads = sp, ZETA_SP, AXLES, LOADS
    v = np.array([25.0, 80.0])
    sol = solve_modal(ms, axles, loads, v, zeta)
    rng = np.random.default_rng(7)
    w = ms.omega[:, None]
    for iv, vv in enumerate(v):
        t = rng.uniform(0.0, (axles[-1] + 2 * ms.span) / vv, 500)
        q, qd, qdd = time_history(sol, iv, t, (0, 1, 2))
        F = _forces(ms, axles, loads, vv, t)
        if case == "ss-single-axle":
            n = np.arange(1, ms.n_modes + 1)[:, None]
            F_closed = np.where(vv * t <= ms.span, loads[0] * np.sin(n * np.pi * vv * t / L_SS), 0)
            np.testing.assert_allclose(F, F_closed, rtol=0, atol=1e-9 * loads[0])
        res = qdd + 2 * zeta[:, None] * w * qd + w**2 * q - F / ms.modal_mass[:, None]
        scale = np.max([np.abs(qdd).max(1), (w**2 * np.abs(q)).max(1)], axis=0)
        assert np.all(np.abs(res).max(axis=1) < 1e-11 * scale), np.abs(res).max(1) / scale
        before = time_history(sol, iv, np.array([-1.0, -1e-6]), (0, 1, 2))
        assert all(np.all(b == 0.0) for b in before)
        q0, qd0 = time_history(sol, iv, np.array([0.0]), (0, 1))
        assert np.all(np.abs(q0) <= 1e-15 * np.abs(q).max()) and np.all(
            np.abs(qd0) <= 1e-15 * np.abs(qd).max()
        )


def test_state_continuous_at_every_event(sp):
    """q and q' are continuous at every event (axle entering / leaving a segment): the end of
    interval e - 1 equals the start of interval e. Together with the modal equation and rest at
    entry this pins the solution down uniquely. Guards the homogeneous amplitude update
    (absorbing the particular state of the terms switched on or off), the sign of that jump and
    the decay carried between events. Tolerance 1e-11 of max |q^(p)| (rounding in the growing
    exponentials, measured <= 2.3e-13)."""
    v = np.array([25.0, 80.0])
    sol = solve_modal(sp, AXLES, LOADS, v, ZETA_SP)
    t_ev = sol.event_times()
    e = np.arange(1, t_ev.shape[1])
    for iv in range(v.size):
        ivs = np.full(e.size, iv)
        left = sol.evaluate(ivs, e - 1, t_ev[iv, e] - t_ev[iv, e - 1], (0, 1))
        right = sol.evaluate(ivs, e, np.zeros(e.size), (0, 1))
        for lo, hi in zip(left, right, strict=True):
            scale = np.abs(hi).max(axis=0)
            assert np.all(np.abs(lo - hi).max(axis=0) < 1e-11 * scale)


def test_derivatives_are_derivatives(sp):
    """Inside each interval q' and q'' from the closed form equal central differences of q and
    q'. Guards the derivative orders of `ModalSolution.evaluate` (s^p, mu^p). Step
    h = 1e-4 / (fastest exponent): truncation (w h)^2 / 6 = 1.7e-9, rounding ~ eps / (w h)
    = 2e-12 of the derivative's scale; tolerance 1e-7."""
    v = np.array([30.0])
    sol = solve_modal(sp, AXLES, LOADS, v, ZETA_SP)
    w_hi = max(float(np.abs(sol.s).max()), float(np.abs(sol.mu).max()))
    h = 1e-4 / w_hi
    t_ev = sol.event_times()[0]
    rng = np.random.default_rng(3)
    t = rng.uniform(0, t_ev[-1] + 0.5, 400)
    t = t[np.min(np.abs(t[:, None] - t_ev[None, :]), axis=1) > 10 * h]
    qp, qdp, _ = time_history(sol, 0, t + h, (0, 1, 2))
    qm, qdm, _ = time_history(sol, 0, t - h, (0, 1, 2))
    _, qd, qdd = time_history(sol, 0, t, (0, 1, 2))
    for fd, exact in (((qp - qm) / (2 * h), qd), ((qdp - qdm) / (2 * h), qdd)):
        scale = np.abs(exact).max(axis=1, keepdims=True)
        assert np.all(np.abs(fd - exact) < 1e-7 * scale)


def test_superposition_of_axles_and_loads(sp):
    """Linearity: the three-axle response equals the sum of single-axle responses, each
    delayed by a_j / v (an axle behind the first enters later), and scales with the loads.
    Guards the per-axle bookkeeping of the event loop (which axle, which load, which
    segment). Tolerance 1e-11 of max |q| (rounding, as for the residual)."""
    v = np.array([40.0])
    t = np.linspace(0.0, (AXLES[-1] + 1.5 * L_SP) / v[0], 700)
    total = time_history(solve_modal(sp, AXLES, LOADS, v, ZETA_SP), 0, t, (0, 2))
    parts = [np.zeros_like(total[0]), np.zeros_like(total[1])]
    for a, P in zip(AXLES, LOADS, strict=True):
        single = solve_modal(sp, np.array([0.0]), np.array([P]), v, ZETA_SP)
        for k, q in enumerate(time_history(single, 0, t - a / v[0], (0, 2))):
            parts[k] += q
    for got, ref in zip(total, parts, strict=True):
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-11 * np.abs(ref).max())
    doubled = time_history(solve_modal(sp, AXLES, 2 * LOADS, v, ZETA_SP), 0, t, (0,))[0]
    np.testing.assert_allclose(doubled, 2 * total[0], rtol=0, atol=1e-12 * np.abs(total[0]).max())


def test_speeds_are_independent(ss):
    """A sweep solves every speed as if alone (the speed-vectorised event pass must not mix
    them). Exact up to rounding 1e-13 of max |q|."""
    v = np.array([20.0, 55.0, 90.0])
    both = solve_modal(ss, AXLES, LOADS, v, ZETA_SS)
    for iv, vv in enumerate(v):
        alone = solve_modal(ss, AXLES, LOADS, np.array([vv]), ZETA_SS)
        t = np.linspace(0, (AXLES[-1] + 2 * L_SS) / vv, 300)
        a, b = time_history(both, iv, t, (0,))[0], time_history(alone, 0, t, (0,))[0]
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-13 * np.abs(b).max())


def test_invalid_damping_and_too_many_samples(ss, monkeypatch):
    """damping_ratio >= 1 is an InvalidModelError; time_history refuses more than MAX_SAMPLES
    mode-samples (memory guard) with an error naming dt, and accepts exactly that many."""
    with pytest.raises(InvalidModelError, match="damping_ratio"):
        solve_modal(ss, AXLES, LOADS, np.array([30.0]), np.array([0.02, 0.02, 1.0, 0.02]))
    sol = solve_modal(ss, AXLES, LOADS, np.array([30.0]), ZETA_SS)
    monkeypatch.setattr(mf_module, "MAX_SAMPLES", 4 * 250)
    assert time_history(sol, 0, np.linspace(0, 1, 250), (0,))[0].shape == (4, 250)
    with pytest.raises(InvalidModelError, match=r"dt: 251 output samples x 4 modes"):
        time_history(sol, 0, np.linspace(0, 1, 251), (0,))


# ---------------------------------------------------------------------------------------------
# Peaks
# ---------------------------------------------------------------------------------------------


def test_parabolic_peak_recovers_the_vertex():
    """Samples of a parabola c - k (s - s0)^2 at s = -1, 0, 1 with |s0| < 1/2 (the middle
    sample is the largest): the refined value is c and the shift s0 (exact algebra; 1e-12
    rounding)."""
    rng = np.random.default_rng(11)
    s0 = rng.uniform(-0.5, 0.5, 200)
    k = rng.uniform(0.1, 10.0, 200)
    c = rng.uniform(1.0, 5.0, 200)
    y = [c - k * (s - s0) ** 2 for s in (-1.0, 0.0, 1.0)]
    val, sh = parabolic_peak(*y, np.ones(200, dtype=bool))
    np.testing.assert_allclose(val, c, rtol=1e-12)
    np.testing.assert_allclose(sh, s0, rtol=0, atol=1e-12)


def test_parabolic_peak_never_below_the_sample_and_shift_clipped():
    """Random triples (concave, convex, middle not the largest) and a random validity mask:
    the value is never below y1, equals y1 where invalid or not concave (shift 0 there), and
    the shift lies in [-1, 1]; a concave triple whose vertex lies 4.5 samples away is clipped
    to a shift of -1. Exact."""
    rng = np.random.default_rng(5)
    y0, y1, y2 = rng.uniform(0, 1, (3, 2000))
    valid = rng.uniform(size=2000) < 0.8
    val, sh = parabolic_peak(y0, y1, y2, valid)
    assert np.all(val >= y1) and np.all(np.abs(sh) <= 1)
    flat = ~valid | (y0 - 2 * y1 + y2 >= 0)
    assert np.all(val[flat] == y1[flat]) and np.all(sh[flat] == 0)
    val, sh = parabolic_peak(np.array([10.0]), np.array([6.0]), np.array([1.0]), np.array([True]))
    assert sh[0] == -1.0 and val[0] >= 6.0


def test_free_vibration_peaks_of_single_modes(ss):
    """Exact free vibration from (q0, q0'): a mode released from rest at q0 = A peaks at
    tau = 0 with |w| = A phi and |a| = w^2 A phi (undamped and damped; exact to rounding
    1e-12); released with velocity only (undamped) its amplitude is q0'/w, and the sampled
    peak (16 samples per period, no refinement) lies within 1 - cos(pi/16) = 1.9 % below it.
    Two speeds and two points: the output shapes (n_v, n_obs). Point phi = (1, 0) and
    (0, 0.5) isolate modes 1 and 2."""
    ms = ss.subset(2)
    phi_obs = np.array([[1.0, 0.0], [0.0, 0.5]])
    A = 2e-3
    floor = {0: np.zeros((2, 2)), 2: np.zeros((2, 2))}
    for zeta in (np.zeros(2), np.array([0.02, 0.05])):
        q0 = np.array([[A, A], [A, 2 * A]])
        out = free_vibration_peaks(ms, zeta, q0, np.zeros((2, 2)), phi_obs, floor)
        (d, td), (a, ta) = out[0], out[2]
        assert d.shape == td.shape == a.shape == ta.shape == (2, 2)
        expect_d = np.abs(q0) * np.array([1.0, 0.5])
        np.testing.assert_allclose(d, expect_d, rtol=1e-12)
        np.testing.assert_allclose(a, expect_d * ms.omega**2, rtol=1e-12)
        assert np.all(td == 0) and np.all(ta == 0)
    qd0 = np.array([[0.3, 0.0], [0.0, 0.7]])
    d, _ = free_vibration_peaks(ms, np.zeros(2), np.zeros((2, 2)), qd0, phi_obs, floor)[0]
    amp = np.array([[0.3 / ms.omega[0], 0.0], [0.0, 0.5 * 0.7 / ms.omega[1]]])
    assert np.all(d <= amp * (1 + 1e-12)) and np.all(d >= amp * math.cos(math.pi / 16) - 1e-15)


def test_peak_search_is_a_true_maximum(ss):
    """`peaks` on the exact MF solution: the value is attained at the reported time (|y(t)|
    equals it to rounding 1e-12), no sample of a dense grid (100 samples per period of the
    fastest component, covering the reported times) exceeds it by more than rounding, and the
    dense maximum is within (2 pi / 100)^2 / 8 = 5e-4 below it. Guards the bound-and-refine
    search and the Newton polish (orders 0 and 2, two speeds, two points)."""
    v = np.array([35.0, 62.0])
    sol = solve_modal(ss, AXLES, LOADS, v, ZETA_SS)
    x_obs = np.array([0.5 * L_SS, 0.3 * L_SS])
    phi_obs = ss.phi(x_obs).T
    found = peaks(sol, phi_obs)
    w_hi = max(float(np.abs(sol.s).max()), float(np.abs(sol.mu).max()))
    dt = 2 * np.pi / w_hi / 100
    for p in (0, 2):
        val, tim = found[p].value, found[p].time
        assert val.shape == tim.shape == (2, 2)
        for iv in range(v.size):
            t_end = max(float(tim[iv].max()), (AXLES[-1] + L_SS) / v[iv]) + 0.2
            t = np.arange(0.0, t_end, dt)
            y = np.abs(time_history(sol, iv, t, (p,))[0].T @ phi_obs.T)  # (n_t, n_obs)
            dense = y.max(axis=0)
            at = np.abs(np.einsum("om,mo->o", phi_obs, time_history(sol, iv, tim[iv], (p,))[0]))
            np.testing.assert_allclose(at, val[iv], rtol=1e-12)
            assert np.all(dense <= val[iv] * (1 + 1e-12))
            assert np.all(dense >= val[iv] * (1 - 5e-4))


def test_response_at_a_support_is_zero():
    """x = 0 on a simply supported beam is a node of every mode: the exact response is 0 (was
    a zero-size reduction, exit 1)."""
    r = mt.sweep("erri-d214-10m", "regular:3,20,170", np.array([200.0, 210.0]) * KMH, points=[0.0])
    assert np.all(r.results["MF"].acceleration == 0.0)
    assert np.all(r.results["MF"].displacement == 0.0)
    both = mt.sweep("erri-d214-10m", "regular:3,20,170", [200 * KMH], points=[0.0, 5.0])
    mid = mt.sweep("erri-d214-10m", "regular:3,20,170", [200 * KMH], points=[5.0])
    assert both.results["MF"].acceleration[0, 0, 0] == 0.0
    assert both.results["MF"].acceleration[0, 1, 0] == mid.results["MF"].acceleration[0, 0, 0]
