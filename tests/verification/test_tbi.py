"""Train-bridge interaction: vehicle models and the coupled solver (issue 3 verification)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.solvers.interaction.vehicles import rb2_car_frequencies
from modal_tbi.solvers.vehicle_models import build_vehicle_system


def short_ice2(n: int = 3) -> mt.Train:
    """Power car + (n - 1) carriages of ICE 2 (keeps the solve_ivp reference fast)."""
    return mt.Train(name=f"ICE2-{n}", vehicles=mt.ice2().vehicles[:n])


def test_qc_bounce_frequency_on_rigid_track():
    """Sprung mass on a spring over rigid track: f = sqrt(k/m)/(2 pi) (Yang & Wu vehicle)."""
    vs = build_vehicle_system(mt.load_train("yang-wu-2001-vehicle"), "QC")
    assert vs.frequencies_on_rigid_track()[0, 0] == pytest.approx(
        math.sqrt(1595e3 / 5750) / (2 * math.pi), rel=1e-12
    )


def test_rb2_ice2_carriage_frequencies():
    """RB2 ICE 2 carriage on rigid track: car-body bounce ~0.64 Hz and bogie bounce ~6.11 Hz,
    the values the literature reports for the per-axle primary / per-bogie secondary reading
    (domain.md); sqrt((2 k_p + k_s)/m_b)/2pi = 6.11 Hz for an isolated bogie, so 0.1 % is the
    coupling through the car body."""
    car = mt.ice2().vehicles[1]
    f = rb2_car_frequencies(car.data, car.axle_positions)
    assert f[0] == pytest.approx(0.64, abs=0.005)
    iso = math.sqrt((2 * 1600e3 + 300e3) / 2373) / (2 * math.pi)
    assert np.min(np.abs(f - 6.11)) < 0.01 and iso == pytest.approx(6.11, abs=0.005)


def test_missing_vehicle_data_is_a_clear_error():
    with pytest.raises(mt.InvalidModelError, match="HSLM-A1.*bogie_mass|bogie_mass"):
        mt.sweep("erri-d214-10m", "HSLM-A1", [80.0], models=("SIM",))
    with pytest.raises(mt.InvalidModelError, match="wheelset_mass"):
        mt.simulate("erri-d214-10m", "regular:4,3,100", 60.0, model="MM")


def _scaled_data(train: mt.Train, mass: float = 1.0, stiff: float = 1.0) -> mt.Train:
    veh = []
    for v in train.vehicles:
        d = v.data
        d2 = dataclasses.replace(
            d,
            car_body_mass=d.car_body_mass * mass,
            car_body_pitch_inertia=d.car_body_pitch_inertia * mass,
            bogie_mass=d.bogie_mass * mass,
            bogie_pitch_inertia=d.bogie_pitch_inertia * mass,
            wheelset_mass=d.wheelset_mass * mass,
            primary_stiffness=d.primary_stiffness * stiff,
            secondary_stiffness=d.secondary_stiffness * stiff,
            primary_damping=d.primary_damping * math.sqrt(mass * stiff),
            secondary_damping=d.secondary_damping * math.sqrt(mass * stiff),
        )
        veh.append(mt.Vehicle(v.name, v.axle_positions, v.axle_loads, d2))
    return mt.Train(train.name + " (scaled)", tuple(veh))


@pytest.mark.parametrize("model", ["MM", "SIM", "RB2"])
def test_vanishing_vehicle_masses_give_moving_forces(model):
    """Vehicle masses -> 0 (stiffness scaled with them, frequencies kept) gives MF.

    The fixed-step path carries the MF response exactly, so the physical difference is the
    interaction part, proportional to the masses (1e-6 here); what remains is the peak search
    on the step samples (parabolic refinement, error ~(2 pi/12)^4/100 ~ 1e-5 of the highest
    mode's share): tolerance 1e-4.  The contact force equals the static load to 1e-5."""
    tr = _scaled_data(short_ice2(), mass=1e-6, stiff=1e-6)
    v = np.array([200.0, 300.0]) / 3.6
    mf = mt.sweep("erri-d214-10m", tr, v)
    tb = mt.sweep("erri-d214-10m", tr, v, models=(model,))
    np.testing.assert_allclose(tb.envelope(model), mf.envelope(), rtol=1e-4)
    assert tb.results[model].min_contact_ratio.min() == pytest.approx(1.0, abs=1e-5)


def test_stiff_suspension_gives_moving_mass():
    """QC with a very stiff suspension tends to a moving mass m_s + m_u.

    Single axle (so the wheel does not enter an already deflected deck, whose kink in the path a
    stiff spring would turn into a contact shock), bounce frequency 300 Hz = 30 f1: measured
    difference 4e-4 on acceleration with the ivp reference, 1e-6 on displacement; the
    finite-stiffness effect scales as (f1/f_v)^2 ~ 1e-3.  Tolerance 2e-3 (fixed-step error
    at 40 steps per period of f1 included)."""
    ms_, mu_ = 8000.0, 1500.0
    k = ms_ * (2 * math.pi * 300.0) ** 2
    P = (ms_ + mu_) * 9.81
    qc = mt.Train(
        "qc",
        (
            mt.Vehicle(
                "axle",
                [0.0],
                [P],
                mt.VehicleData(
                    sprung_mass=ms_,
                    unsprung_mass=mu_,
                    suspension_stiffness=k,
                    suspension_damping=0.0,
                ),
            ),
        ),
    )
    mm = mt.Train("mm", (mt.Vehicle("axle", [0.0], [P], mt.VehicleData(wheelset_mass=ms_ + mu_)),))
    b = mt.load_bridge("erri-d214-10m")
    for kmh in (250.0, 300.0):
        r_qc = mt.simulate(b, qc, kmh / 3.6, model="QC", n_modes=1)
        r_mm = mt.simulate(b, mm, kmh / 3.6, model="MM", n_modes=1)
        assert r_qc.peak_acceleration.value == pytest.approx(r_mm.peak_acceleration.value, rel=2e-3)
        assert r_qc.peak_displacement.value == pytest.approx(r_mm.peak_displacement.value, rel=2e-3)
        assert r_qc.min_contact_ratio == pytest.approx(r_mm.min_contact_ratio, abs=2e-3)


def test_heavy_stiff_bridge_leaves_vehicle_unexcited():
    """A bridge 1e4 x stiffer and 100 x heavier barely moves: car-body acceleration drops by
    more than 1e3 against the ERRI 10 m beam (the deck deflection drops by ~1e4)."""
    b = mt.load_bridge("erri-d214-10m")
    heavy = mt.SimplySupportedBeam(b.span, b.EI * 1e4, b.mass_per_length * 100, b.damping_ratio)
    tr = short_ice2()
    r1 = mt.simulate(b, tr, 300 / 3.6, model="RB2")
    r2 = mt.simulate(heavy, tr, 300 / 3.6, model="RB2")
    assert r2.max_body_acc < 1e-3 * r1.max_body_acc


@pytest.mark.parametrize("model", ["MM", "SIM", "RB2"])
def test_fixed_step_agrees_with_solve_ivp(model):
    """Fast fixed-step path vs the solve_ivp reference (DOP853, rtol 1e-9) within 0.5 % on the
    peak deck acceleration (the issue's requirement) and 0.1 % on displacement, 3-car ICE 2 on
    the ERRI 10 m beam, default 10 steps per period of the highest frequency (full ICE 2,
    measured by benchmarks/bench_tbi.py: 1.9e-3 at 250 km/h, 5e-4 at resonance)."""
    b = mt.load_bridge("erri-d214-10m")
    tr = short_ice2()
    for kmh in (250.0, 300.0):
        fast = mt.simulate(b, tr, kmh / 3.6, model=model)
        ref = mt.simulate(b, tr, kmh / 3.6, model=model, method="ivp")
        assert fast.peak_acceleration.value == pytest.approx(ref.peak_acceleration.value, rel=5e-3)
        assert fast.peak_displacement.value == pytest.approx(ref.peak_displacement.value, rel=1e-3)
        assert fast.min_contact_ratio == pytest.approx(ref.min_contact_ratio, abs=2e-3)


def test_fixed_step_convergence_order():
    """Observed order of the fixed-step path in the step (SIM, 2-car ICE 2, 270 km/h) against
    the solve_ivp reference: errors at 5, 10, 20, 40 steps per period were 1.1e-3, 2.4e-4,
    -1.4e-4, 1.6e-5 (measured): second order on average (ratio 67 over three halvings; the
    sign change near 20 is a zero crossing of the error, caused by wheel entries/exits that
    fall inside a step).  Asserted: average order > 1.5 and error < 5e-4 at >= 10 steps."""
    b = mt.load_bridge("erri-d214-10m")
    tr = short_ice2(2)
    v = 270 / 3.6
    ref = mt.simulate(
        b, tr, v, model="SIM", method="ivp", ivp_samples_per_period=1000
    ).peak_acceleration.value
    errs = [
        abs(
            mt.simulate(b, tr, v, model="SIM", steps_per_period=k).peak_acceleration.value / ref - 1
        )
        for k in (5, 10, 20, 40)
    ]
    order = math.log2(errs[0] / errs[3]) / 3
    assert order > 1.5, errs
    assert max(errs[1:]) < 5e-4, errs


def test_mf_exceeds_tbi_at_resonance_erri_10m_ice2():
    """ERRI D214 10 m beam under ICE 2 around the k = 3 carriage resonance (26.4 f1 / 3 =
    307 km/h): interaction lowers the peak (ERRI D214; reduction ~28 % here for this light
    10 t/m beam), SIM and RB2 agree within 5 %, no loss of contact."""
    v = np.arange(296, 318, 2.0) / 3.6
    r = mt.sweep("erri-d214-10m", "ICE2", v, models=("MF", "SIM", "RB2"))
    mf, sim, rb2 = r.peak("MF"), r.peak("SIM"), r.peak("RB2")
    assert sim < 0.9 * mf and rb2 < 0.9 * mf
    assert sim == pytest.approx(rb2, rel=0.05)
    d = r.to_dict()["results"]
    assert d["SIM"]["reduction_vs_mf"] == pytest.approx(1 - sim / mf)
    assert (
        d["SIM"]["min_contact_ratio"] > 0
        and "max_body_acc_ms2" in d["RB2"]
        and "max_body_acc_ms2" not in d["SIM"]
    )


def test_sim_and_rb2_nearly_equal_on_stiff_short_span():
    """On a stiff short span (f1 ~ 20 Hz, far above the bogie and body frequencies) the car body
    decouples: SIM and RB2 envelopes agree within 3 % over 150-350 km/h."""
    b = mt.SimplySupportedBeam(8.0, 1.0e10, 1.2e4, 0.02)
    v = np.arange(150, 351, 25.0) / 3.6
    tr = short_ice2(4)
    r = mt.sweep(b, tr, v, models=("SIM", "RB2"))
    np.testing.assert_allclose(r.envelope("SIM"), r.envelope("RB2"), rtol=0.03)


def test_convective_switch_changes_little_at_low_speed():
    """Dropping the convective terms v phi', v^2 phi'' matters less at low speed (they scale with
    v and v^2): the difference at 100 km/h is below 1 %."""
    tr = short_ice2(2)
    a = mt.simulate("erri-d214-10m", tr, 100 / 3.6, model="SIM").peak_acceleration.value
    b_ = mt.simulate(
        "erri-d214-10m", tr, 100 / 3.6, model="SIM", convective=False
    ).peak_acceleration.value
    assert abs(a / b_ - 1) < 0.01


def test_contact_loss_is_flagged():
    """A very light, flexible bridge under heavy, fast axles makes the wheel-deck force tensile:
    the result is marked (success False, which axle, where, speed) and a warning is issued."""
    b = mt.SimplySupportedBeam(10.0, 3.8e8, 1500.0, 0.01)
    tr = short_ice2(2)
    with pytest.warns(mt.errors.ContactLossWarning):
        r = mt.sweep(b, tr, np.array([330.0]) / 3.6, models=("SIM",))
    assert r.info.success is False and "loss of contact" in r.info.message
    ev = r.results["SIM"].contact_loss[0]
    assert (
        set(ev) == {"train", "speed_kmh", "axle", "x_m", "min_contact_ratio"}
        and ev["min_contact_ratio"] < 0
    )


def test_foh_closed_form_matches_matrix_exponential():
    """The closed-form first-order-hold coefficients equal expm of the augmented system
    (Van Loan) to round-off (rtol 1e-10: cancellation in Phi - I for small w h)."""
    from modal_tbi.solvers.interaction import foh_coefficients
    from tests.references.foh import foh_coefficients_expm

    w = np.array([5.0, 60.9, 548.0])
    z = np.array([0.0, 0.01, 0.05])
    dt = np.array([1e-4, 1e-3, 5e-3])
    for a, b in zip(foh_coefficients(w, z, dt), foh_coefficients_expm(w, z, dt), strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-10 * np.abs(b).max())
