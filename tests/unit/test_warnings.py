"""Warnings of silent accuracy loss, implausible inputs and sweep edges: each is raised and
recorded in the result's ``info.extra["warnings"]``; none on the catalogue bridges with the
default settings."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.analysis import AccuracyWarning, PlausibilityWarning, SpeedRangeEdgeWarning
from modal_tbi.analysis.setup import MIN_ACCURATE_STEPS
from modal_tbi.bridges import catalogue_bridges

KMH = mt.units.KMH
V_RES = np.arange(296, 318, 2.0) * KMH  # around the ICE 2 resonance on the ERRI 10 m beam


def short_ice2(n: int = 2) -> mt.Train:
    return mt.Train(name=f"ICE2-{n}", vehicles=mt.ice2().vehicles[:n])


def _recorded(result, category: type[Warning]) -> list[str]:
    rows = result.info.extra["warnings"]
    assert all(set(r) == {"category", "message"} for r in rows)
    return [r["message"] for r in rows if r["category"] == category.__name__]


def _run(fn, *args, **kwargs):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = fn(*args, **kwargs)
    return result, caught


def _of(caught, category) -> list[str]:
    return [str(w.message) for w in caught if issubclass(w.category, category)]


# ------------------------------------------------------------------------------------------
# 4. accuracy
# ------------------------------------------------------------------------------------------


def test_fewer_modes_than_the_en_rule_warns_and_is_recorded():
    r, caught = _run(mt.sweep, "erri-d214-10m", "ICE2", V_RES, n_modes=1)
    (msg,) = _of(caught, AccuracyWarning)
    assert "n_modes=1" in msg and "3 of the EN 1991-2 rule" in msg and "87.18 Hz" in msg
    assert _recorded(r, AccuracyWarning) == [msg]
    # the same for one passage, and through a cut-off below f3
    t, caught = _run(mt.simulate, "erri-d214-10m", "ICE2", 300 * KMH, fmax=50.0)
    (msg,) = _of(caught, AccuracyWarning)
    assert "fmax=50.0 gives 2 mode(s)" in msg
    assert _recorded(t, AccuracyWarning) == [msg]


def test_the_en_mode_set_or_more_does_not_warn():
    for kwargs in ({}, {"n_modes": 3}, {"n_modes": 5}, {"fmax": 200.0}):
        r, caught = _run(mt.sweep, "erri-d214-10m", "ICE2", V_RES, **kwargs)
        assert not _of(caught, AccuracyWarning), kwargs
        assert _recorded(r, AccuracyWarning) == []


def test_coarse_fixed_step_warns_and_the_threshold_is_justified():
    """Below 5 steps per period: with 6 modes (the step set by the highest one, not by the
    40-steps-per-f1 floor) the peak moves by 1.2 % at 2 steps and 0.5 % at 3 (measured), while
    5 steps stay within 0.2 % of 20 (test_tbi: 1.1e-3 at 5 against solve_ivp)."""
    b, tr, v, nm = "erri-d214-10m", short_ice2(), 270 * KMH, 6
    ref = mt.simulate(b, tr, v, model="SIM", steps_per_period=20, n_modes=nm)
    coarse, caught = _run(mt.simulate, b, tr, v, model="SIM", steps_per_period=2, n_modes=nm)
    (msg,) = _of(caught, AccuracyWarning)
    assert "steps_per_period=2 is below 5" in msg and "default 10" in msg
    assert _recorded(coarse, AccuracyWarning) == [msg]
    assert abs(coarse.peak_acceleration.value / ref.peak_acceleration.value - 1) > 0.01
    ok, caught = _run(
        mt.simulate, b, tr, v, model="SIM", steps_per_period=MIN_ACCURATE_STEPS, n_modes=nm
    )
    assert not _of(caught, AccuracyWarning) and _recorded(ok, AccuracyWarning) == []
    assert abs(ok.peak_acceleration.value / ref.peak_acceleration.value - 1) < 2e-3
    # sweeps warn too; MF and the ivp reference do not use the step
    r, caught = _run(mt.sweep, b, tr, [v, 280 * KMH], models=("SIM",), steps_per_period=3)
    assert _of(caught, AccuracyWarning) and _recorded(r, AccuracyWarning)
    _, caught = _run(mt.sweep, b, tr, [v, 280 * KMH], steps_per_period=3)
    assert not _of(caught, AccuracyWarning)


# ------------------------------------------------------------------------------------------
# 5. plausibility
# ------------------------------------------------------------------------------------------

ERRI = mt.load_bridge("erri-d214-10m")


def _beam(EI_factor: float) -> mt.SimplySupportedBeam:
    return mt.SimplySupportedBeam(
        ERRI.span, ERRI.EI * EI_factor, ERRI.mass_per_length, ERRI.damping_ratio, name="unit"
    )


def test_ei_in_kn_m2_warns_frequency_and_deflection():
    """EI given in kN m^2 (1/1000): f1 = 0.31 Hz, far below the 8 Hz of the band, and a
    single 200 kN force deflects the 10 m span ~0.46 m (> span/100)."""
    r, caught = _run(mt.sweep, _beam(1e-3), "ICE2", V_RES)
    msgs = _of(caught, PlausibilityWarning)
    assert len(msgs) == 2
    assert "f1 = 0.306 Hz" in msgs[0] and "band 8-16.9 Hz" in msgs[0]
    assert "200 kN" in msgs[1] and "span/100 = 100 mm" in msgs[1] and "kN m^2" in msgs[1]
    assert _recorded(r, PlausibilityWarning) == msgs


def test_ei_times_1000_warns_frequency_only():
    r, caught = _run(mt.simulate, _beam(1e3), "ICE2", 300 * KMH)
    (msg,) = _of(caught, PlausibilityWarning)
    assert "f1 = 306 Hz is far outside" in msg
    assert _recorded(r, PlausibilityWarning) == [msg]


def test_frequency_band_edges_and_spans_outside_it():
    """Just inside half the lower limit: no warning; spans outside 4-100 m are not checked."""
    from modal_tbi.bridges.beams import plausibility
    from modal_tbi.codes.en1991_2 import first_frequency_limits_hz

    lo, up = first_frequency_limits_hz(ERRI.span)
    f1 = ERRI.modes(n_modes=1).f[0]
    for factor, n_warn in ((0.51 * lo / f1, 0), (0.49 * lo / f1, 1), (1.99 * up / f1, 0)):
        b = _beam(factor**2)  # f1 scales with sqrt(EI)
        notes = [m for m in plausibility(b, b.modes()) if "f1 =" in m]
        assert len(notes) == n_warn, (factor, notes)
    short = mt.SimplySupportedBeam(3.0, 1e12, 1e4, 0.02)
    assert not [m for m in plausibility(short, short.modes()) if "f1 =" in m]


def test_axle_load_in_n_instead_of_kn_warns():
    heavy = mt.regular_train(4, 3.0, 1665e3)  # 1665 kN = 170 t per axle
    r, caught = _run(mt.sweep, "erri-d214-10m", heavy, V_RES)
    (msg,) = _of(caught, PlausibilityWarning)
    assert "axle load 1665 kN (170 t) is above 40 t" in msg
    assert _recorded(r, PlausibilityWarning) == [msg]
    _, caught = _run(mt.sweep, "erri-d214-10m", mt.regular_train(4, 3.0, 390e3), V_RES)
    assert not _of(caught, PlausibilityWarning)


def test_speed_in_kmh_given_as_m_s_warns():
    t, caught = _run(mt.simulate, "erri-d214-10m", "ICE2", 300.0)
    (msg,) = _of(caught, PlausibilityWarning)
    assert "speed=300 m/s (1080 km/h)" in msg and "speed_kmh * modal_tbi.units.KMH" in msg
    assert _recorded(t, PlausibilityWarning) == [msg]
    _, caught = _run(mt.simulate, "erri-d214-10m", "ICE2", 149.0)
    assert not _of(caught, PlausibilityWarning)


@pytest.mark.parametrize("bridge", catalogue_bridges())
def test_catalogue_bridges_with_default_sweeps_do_not_warn(bridge):
    """All six catalogue bridges, HSLM-A and ICE 2, default modes, 150-350 km/h in 10 km/h:
    no accuracy or plausibility warning (edge warnings may come from the coarse range)."""
    v = np.arange(150, 351, 10.0) * KMH
    for train in ("HSLM-A", "ICE2"):
        r, caught = _run(mt.sweep, bridge, train, v)
        assert not _of(caught, PlausibilityWarning), (bridge, train)
        assert not _of(caught, AccuracyWarning), (bridge, train)
        assert _recorded(r, PlausibilityWarning) == _recorded(r, AccuracyWarning) == []


# ------------------------------------------------------------------------------------------
# 3. the maximum at a sweep's edge
# ------------------------------------------------------------------------------------------


def test_maximum_at_the_last_or_first_speed_warns_and_is_recorded():
    below = np.arange(200, 261, 10.0) * KMH  # rising towards the 307 km/h resonance
    r, caught = _run(mt.sweep, "erri-d214-10m", "ICE2", below)
    (msg,) = _of(caught, SpeedRangeEdgeWarning)
    assert msg.startswith("MF: ") and "last speed (260.0 km/h" in msg and "widen" in msg
    assert _recorded(r, SpeedRangeEdgeWarning) == [msg]
    above = np.arange(330, 391, 10.0) * KMH
    r, caught = _run(mt.sweep, "erri-d214-10m", "ICE2", above)
    msgs = _of(caught, SpeedRangeEdgeWarning)
    i = int(np.argmax(np.max(r.results["MF"].acceleration, axis=(0, 1))))
    assert (len(msgs) == 1) == (i in (0, above.size - 1)), (msgs, i)
    if i == 0:
        assert "first speed (330.0 km/h" in msgs[0]


def test_maximum_inside_the_range_or_two_speeds_do_not_warn():
    r, caught = _run(mt.sweep, "erri-d214-10m", "ICE2", V_RES)
    assert not _of(caught, SpeedRangeEdgeWarning)
    assert _recorded(r, SpeedRangeEdgeWarning) == []
    _, caught = _run(mt.sweep, "erri-d214-10m", "ICE2", [200 * KMH, 250 * KMH])
    assert not _of(caught, SpeedRangeEdgeWarning)


def test_a_fit_says_each_kind_once_for_its_trial_sweeps():
    """ICE 2 on the ERRI 10 m beam, SIM, 200-320 km/h every 10 km/h (grid peaks): the Delta
    zeta search runs a dozen MF trial sweeps, and the heavily damped ones have their maximum
    at the band's last speed, each with its own value (3 of them, measured); the fit says so
    once, with the number of sweeps, instead of once per trial sweep (issue 24: warnings a
    person can read)."""
    v = np.arange(200.0, 321.0, 10.0) * KMH
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fit = mt.fit_additional_damping("erri-d214-10m", "ICE2", "SIM", v, refine=False)
    edge = [str(c.message) for c in caught if c.category is SpeedRangeEdgeWarning]
    assert len(edge) == 1 and edge[0].startswith("3 trial sweeps of the fit: MF:"), edge
    assert fit.n_mf_evaluations > 3
