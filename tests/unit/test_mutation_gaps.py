"""Tests written after a mutation-testing run (mutmut 3.10, sampled mutants of the numerical
core): each one kills a mutant that the suite let survive and that is a realistic bug. Each test
names its reference and where its tolerance comes from."""

from __future__ import annotations

import json

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.cli import main
from modal_tbi.solvers.interaction import CoupledProblem, fixed_step
from modal_tbi.solvers.load_models import build_vehicle_system

BRIDGE, TRAIN = "erri-d214-10m", "ICE2"


def _cli_json(capsys, *argv):
    rc = main(list(argv))
    out, _ = capsys.readouterr()
    assert rc == 0
    return json.loads(out)


def test_cli_delta_zeta_is_percent_of_critical(capsys):
    """``--delta-zeta 0.5`` (percent) is the API's ``delta_zeta=0.005`` (fraction).

    Reference: the API result for the same passage (same code path after the unit conversion),
    so the two agree to round-off; rtol 1e-9 covers the one-ulp difference between 200 * KMH
    and 200 / 3.6. A wrong divisor (e.g. /101: dzeta 0.00495 instead of 0.005) changes the
    resonant peak by far more than 1e-9 (checked: the peaks with 0 and 0.5 % differ by > 1 %,
    asserted below, so the test is sensitive)."""
    doc = _cli_json(capsys, "run", BRIDGE, TRAIN, "--speed", "200", "--delta-zeta", "0.5", "--json")
    ref = mt.simulate(BRIDGE, TRAIN, 200 / 3.6, delta_zeta=0.005).peak_acceleration.value
    none = mt.simulate(BRIDGE, TRAIN, 200 / 3.6, delta_zeta=0.0).peak_acceleration.value
    assert abs(none / ref - 1) > 1e-2
    assert doc["max_acc_ms2"] == pytest.approx(ref, rel=1e-9)


def test_deck_max_with_points_keeps_the_points_and_their_response():
    """``deck_max=True`` with ``points`` adds the points to the deck grid (union), and the
    response there is the one computed for the points alone.

    Reference: the same passage with ``points=[x]`` and no deck grid (the modal response at a
    point does not depend on the other output points), so agreement is to round-off
    (atol 1e-12 of the peak)."""
    L = mt.load_bridge(BRIDGE).span
    x = 0.37 * L  # not on the 51-point deck grid
    r = mt.simulate(BRIDGE, TRAIN, 250 / 3.6, points=[x], deck_max=True)
    assert r.x_obs.size == 52 and np.any(r.x_obs == x)
    r1 = mt.simulate(BRIDGE, TRAIN, 250 / 3.6, points=[x])
    i = int(np.nonzero(r.x_obs == x)[0][0])
    a, a1 = np.asarray(r.acceleration), np.asarray(r1.acceleration)
    col = a[i] if a.shape[0] == r.x_obs.size else a[:, i]
    ref = a1[0] if a1.shape[0] == 1 else a1[:, 0]
    np.testing.assert_allclose(col, ref, rtol=0, atol=1e-12 * np.abs(ref).max())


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


def test_support_rejects_an_infinite_mass_length():
    """A support's `mass_length` is a length over which the mass is spread: it must be finite
    (``inf`` is allowed for the stiffnesses only, as the docstring and the error say).

    Reference: the documented contract of `Support` (no tolerance: an exception or not)."""
    import math

    with pytest.raises(mt.InvalidModelError, match="mass_length"):
        mt.Support(mass=1.0, mass_length=math.inf)
    with pytest.raises(mt.InvalidModelError, match="mass="):
        mt.Support(mass=math.inf, mass_length=1.0)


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


def test_fit_refuses_fewer_than_three_speeds():
    """`fit_additional_damping` needs a band of >= 3 speeds; fewer is an `InvalidModelError`
    naming ``speeds`` (not a crash inside the error path).

    Reference: the documented contract (no tolerance)."""
    with pytest.raises(mt.InvalidModelError, match="speeds=2"):
        mt.fit_additional_damping(BRIDGE, TRAIN, "SIM", speeds=[50.0, 60.0])


@pytest.mark.filterwarnings("ignore:.*widen the speed range")
def test_cli_sweep_text_per_train_critical_speeds_in_kmh(capsys):
    """The text output of ``sweep`` for a train set gives each train's critical speed in km/h.

    Reference: the API's ``critical_speed(model, train=name)`` [m/s] times 3.6 for the same
    sweep; the text has one decimal, so the tolerance is 0.051 km/h (half a unit of the last
    printed digit plus round-off). The header's band is the typed 200-300 km/h (exact: %g of
    200.0 and 300.0 after the km/h -> m/s -> km/h round trip, which %g's 6 digits absorb)."""
    import re

    rc = main(["sweep", BRIDGE, "HSLM-A", "--speeds", "200:300:50", "--models", "MF"])
    out, _ = capsys.readouterr()
    assert rc == 0
    from modal_tbi.units import KMH

    r = mt.sweep(BRIDGE, "HSLM-A", np.arange(200.0, 300.0 + 1e-9, 50.0) * KMH, models=["MF"])
    assert len(r.train_names) > 1
    seen = 0
    for name in r.train_names:
        m = re.search(rf"^\s+{re.escape(name)}\s+\S+ m/s\^2 at\s+([0-9.]+) km/h", out, re.M)
        assert m, f"no per-train line for {name}"
        assert float(m.group(1)) == pytest.approx(
            r.critical_speed("MF", train=name) * 3.6, abs=0.051
        )
        seen += 1
    assert seen == len(r.train_names)
    # the header gives the speed band in km/h as typed (200-300)
    assert re.search(r": 3 speeds 200-300 km/h, ", out), out.splitlines()[0]


def test_check_speeds_reports_the_first_bad_speed():
    """`check_speeds` with one non-positive speed among good ones raises `InvalidModelError`
    naming that speed (not an IndexError from picking a second bad value).

    Reference: the documented contract (no tolerance)."""
    from modal_tbi.analysis.setup import check_speeds

    with pytest.raises(mt.InvalidModelError, match=r"speed=-5\.0"):
        check_speeds([50.0, -5.0, 60.0])


def test_support_rejects_a_non_number():
    """A non-numeric support value is an `InvalidModelError` naming it (not a TypeError raised
    while building the message). Reference: the documented contract (no tolerance)."""
    with pytest.raises(mt.InvalidModelError, match="k_v='stiff'"):
        mt.Support(k_v="stiff")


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
