"""Freight trains (issue 10): wagon geometry against EN 15528, the single-layer vehicle models
on freight wagons against closed forms and limits, fixed-step vs solve_ivp, the freight
resonance speeds of MF."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.solvers.vehicle_models import build_vehicle_system
from modal_tbi.trains.freight import wagon_names, wagon_spec

pytestmark = pytest.mark.filterwarnings("ignore::modal_tbi.errors.AccuracyWarning")

G = 9.81

#: EN 15528:2021 Table A.1, typed from the standard independently of the data file: wagon ->
#: (axle load [t], X [m]); overhangs 1.5 m, axle spacings 1.8, X, 1.8 m, length 6.6 + X m.
EN15528_TABLE_A1 = {
    "A1": (16.0, 6.20),
    "B1": (18.0, 7.80),
    "B2": (18.0, 4.65),
    "C2": (20.0, 5.90),
    "C3": (20.0, 4.50),
    "C4": (20.0, 3.40),
    "D2": (22.5, 7.45),
    "D3": (22.5, 5.90),
    "D4": (22.5, 4.65),
    "D5": (22.5, 3.62),
    "E4": (25.0, 5.90),
    "E5": (25.0, 4.75),
}


def test_every_en15528_reference_wagon_is_in_the_data():
    assert set(EN15528_TABLE_A1) <= set(wagon_names())


@pytest.mark.parametrize("wagon", sorted(EN15528_TABLE_A1))
def test_en15528_wagon_axles_and_loads(wagon):
    """Three coupled wagons: axle positions 0, 1.8, 1.8 + X, 3.6 + X repeated every 6.6 + X
    (buffer to buffer, overhangs 1.5 m each side), every axle P = t x 9.81 kN; exact to 1e-9 m
    (positions are sums of the table's numbers)."""
    t_axle, X = EN15528_TABLE_A1[wagon]
    tr = mt.load_train(f"freight:{wagon},3")
    one = np.array([0.0, 1.8, 1.8 + X, 3.6 + X])
    expected = np.concatenate([one + k * (6.6 + X) for k in range(3)])
    np.testing.assert_allclose(tr.axle_positions, expected, atol=1e-9)
    np.testing.assert_allclose(tr.axle_loads, t_axle * 1e3 * G, rtol=1e-12)
    assert tr.category == "freight" and len(tr.vehicles) == 3
    assert wagon_spec(wagon).length == pytest.approx(6.6 + X, abs=1e-12)


def test_documented_wagon_tare_and_laden():
    """Sgmmns 40' (UWC data sheet): 13.6 m over buffers, bogie centres 8.0 m, wheelbase 1.8 m
    -> axles 1.9, 3.7, 9.9, 11.7 m from the buffer; tare 15.5 t, laden 90 t (22.5 t/axle)."""
    laden, tare = wagon_spec("Sgmmns"), wagon_spec("Sgmmns", "tare")
    np.testing.assert_allclose(laden.axle_offsets, [1.9, 3.7, 9.9, 11.7], atol=1e-12)
    assert laden.axle_load == pytest.approx(22.5e3 * G)
    assert tare.axle_load == pytest.approx(15.5e3 * G / 4)
    tr = mt.load_train("freight:Sgmmns-tare,2")
    np.testing.assert_allclose(np.diff(tr.axle_positions)[3], 1.9 + 1.9, atol=1e-9)


def test_locomotive_and_train_names():
    tr = mt.load_train("freight:E4,10,2xTRAXX-F140AC")
    assert [v.name for v in tr.vehicles[:3]] == ["locomotive", "locomotive", "wagon E4"]
    # TRAXX: 18.9 m over buffers, pivots 10.35 m, wheelbase 2.6 m -> first gap 2.6, then 7.75
    np.testing.assert_allclose(tr.axle_positions[:5], [0.0, 2.6, 10.35, 12.95, 18.9])
    # first axle 2.975 m behind the front buffer; the rear buffer of the second locomotive at
    # 2 x 18.9 m, then the 1.5 m overhang of E4: its first axle 37.8 + 1.5 - 2.975 m behind
    assert tr.axle_positions[8] == pytest.approx(37.8 + 1.5 - 2.975, abs=1e-9)
    assert tr.approximate and "ASSUMED" in tr.notes
    # EN 1991-2 Annex D locomotive of types 5/6: gaps 2.0|2.1|2.1|4.4|2.1|2.1|2.0 m, 225 kN
    en = mt.load_train("freight:D4,1,EN-loco-5")
    np.testing.assert_allclose(en.axle_positions[:7], [0, 2.1, 4.2, 8.6, 10.7, 12.8, 16.3])
    np.testing.assert_allclose(en.axle_loads[:6], 225e3)
    assert mt.load_train("steel-25t-generic").name == "steel-25t-generic"
    same = mt.load_train("freight:smmnps,25,2xtraxx-f140ac")  # case-insensitive names
    assert same.name == "steel-25t-generic"  # a shorthand that is a catalogue entry: its name
    np.testing.assert_array_equal(
        same.axle_positions, mt.load_train("steel-25t-generic").axle_positions
    )


@pytest.mark.parametrize(
    "spec, match",
    [
        ("freight:D4", "freight:WAGON,N"),
        ("freight:D4,2.5", "whole number"),
        ("freight:Q9,3", "wagon='Q9'.*D4"),
        ("freight:D4-tare,3", "laden state only"),
        ("freight:D4,3,Vektron", "locomotive='Vektron'.*TRAXX"),
        ("freight:D4,3,3xTRAXX-F140AC", "1 or 2 locomotives"),
        ("freight:D4,3.0", "whole number"),
        ("freight:D4,1e300", "whole number"),
        ("freight:Sgmmns-tare-laden,2", "one state suffix"),
        ("freight:D4,100000000", "n_wagons=100000000 would need"),
    ],
)
def test_bad_freight_specifications(spec, match):
    with pytest.raises(mt.InvalidModelError, match=match):
        mt.load_train(spec)


# --------------------------------------------------------------------------------------------
# Vehicle models on freight wagons
# --------------------------------------------------------------------------------------------


def test_rb1_rigid_track_frequencies_closed_form():
    """RB1 on rigid track = a rigid bar on four springs k at offsets e_i from its centre:
    bounce sqrt(4 k / m)/2pi, pitch sqrt(k sum e_i^2 / J)/2pi (uncoupled: symmetric axles),
    laden and tare; to 1e-12."""
    for state in ("laden", "tare"):
        tr = mt.load_train(f"freight:Sgmmns{'-tare' if state == 'tare' else ''},1")
        d = tr.vehicles[0].data
        e = tr.axle_positions - tr.axle_positions.mean()
        f = build_vehicle_system(tr, "RB1").frequencies_on_rigid_track()[0]
        k = d.suspension_stiffness
        bounce = math.sqrt(4 * k / d.car_body_mass) / (2 * math.pi)
        pitch = math.sqrt(k * np.sum(e**2) / d.car_body_pitch_inertia) / (2 * math.pi)
        np.testing.assert_allclose(f, sorted([bounce, pitch]), rtol=1e-12)


def test_wagon_masses_add_up_to_the_axle_loads():
    """Sprung mass / 4 + unsprung mass = axle load / g for every wagon and state (the static
    equilibrium the interaction models are written about), 1e-12."""
    for wagon in wagon_names():
        for state in ("laden", "tare"):
            try:
                tr = mt.freight_train(wagon, 1, state=state)
            except mt.InvalidModelError:
                assert state == "tare"
                continue
            d = tr.vehicles[0].data
            assert d.sprung_mass + d.unsprung_mass == pytest.approx(tr.axle_loads[0] / G, rel=1e-12)


def _scaled(train: mt.Train, mass: float, stiff: float) -> mt.Train:
    veh = []
    for v in train.vehicles:
        d = v.data
        if d is not None and not d.as_moving_forces:
            d = dataclasses.replace(
                d,
                car_body_mass=d.car_body_mass * mass,
                car_body_pitch_inertia=d.car_body_pitch_inertia * mass,
                sprung_mass=d.sprung_mass * mass,
                unsprung_mass=d.unsprung_mass * mass,
                wheelset_mass=d.wheelset_mass * mass,
                suspension_stiffness=d.suspension_stiffness * stiff,
                suspension_damping=d.suspension_damping * math.sqrt(mass * stiff),
            )
        veh.append(mt.Vehicle(v.name, v.axle_positions, v.axle_loads, d))
    return dataclasses.replace(train, vehicles=tuple(veh))


def _bridge(span: float = 20.0, f1: float = 4.0, mu: float = 12_000.0) -> mt.SimplySupportedBeam:
    EI = mu * (2 * math.pi * f1 * span**2 / math.pi**2) ** 2
    return mt.SimplySupportedBeam(span, EI, mu, 0.01, name=f"{span:g} m, {f1:g} Hz")


@pytest.mark.parametrize("model", ["QC", "RB1"])
def test_vanishing_wagon_masses_give_moving_forces(model):
    """Wagon masses -> 0 (stiffness with them, frequencies kept) gives MF, with a locomotive
    acting as moving forces at the head.  The interaction part is ~1e-6; the rest is the peak
    search on the step samples: measured at 110 km/h 3.0e-4, 3.6e-5, 3.3e-7 at 10, 20, 40
    steps per period of the highest mode (ivp: 5e-8).  40 steps, tolerance 1e-5."""
    tr = _scaled(mt.load_train("freight:D4,4,TRAXX-F140AC"), 1e-6, 1e-6)
    v = np.array([70.0, 110.0]) / 3.6
    mf = mt.sweep(_bridge(), tr, v)
    tb = mt.sweep(_bridge(), tr, v, models=(model,), steps_per_period=40)
    np.testing.assert_allclose(tb.envelope(model), mf.envelope(), rtol=1e-5)


def test_locomotive_without_data_is_exactly_moving_forces():
    """A train of locomotives only (as_moving_forces) under RB1 is the MF response: the
    fixed-step path carries MF exactly, what remains is the peak search on the step samples
    (40 steps per period: < 1e-6 measured above; tolerance 1e-5)."""
    tr = mt.load_train("freight:D4,1,2xTRAXX-F140AC")
    locos = dataclasses.replace(tr, vehicles=tr.vehicles[:2])
    v = np.array([80.0, 120.0]) / 3.6
    mf = mt.sweep(_bridge(), locos, v)
    rb = mt.sweep(_bridge(), locos, v, models=("RB1",), steps_per_period=40)
    np.testing.assert_allclose(rb.envelope("RB1"), mf.envelope(), rtol=1e-5)
    r = mt.simulate(_bridge(), tr, 100 / 3.6, model="RB1")
    assert (
        "locomotive: no vehicle data, axles act as moving forces" in r.info.extra["vehicle_notes"]
    )


def test_stiff_two_axle_rb1_gives_moving_masses():
    """A two-axle RB1 body with J = m e^2 (its mass at the two axles) on a very stiff
    suspension (bounce 100 Hz = 25 f1) is two moving masses m/2 + m_w: deck displacement
    within 2e-3 (the finite-stiffness effect ~ (f1/f_v)^2 = 1.6e-3; measured 4e-5).  The axles
    are 12 m apart on a 10 m deck, so each enters an already vibrating deck: the slope kink of
    the rail path at the abutment excites the stiff spring (the pitfall issue 14 describes for
    contact springs), so the deck *acceleration* does not converge to the moving-mass value
    (measured +51 % at 100 Hz, +181 % at 300 Hz) and is not asserted; the contact force
    stays compressive at these speeds (it goes tensile at the exit kink at 140 km/h)."""
    m, mw, e = 20_000.0, 1_500.0, 6.0
    k = (m / 2) * (2 * math.pi * 100.0) ** 2
    P = (m / 2 + mw) * G
    rb1 = mt.VehicleData(
        car_body_mass=m,
        car_body_pitch_inertia=m * e**2,
        wheelset_mass=mw,
        suspension_stiffness=k,
        suspension_damping=0.0,
    )
    tr1 = mt.Train("rb1", (mt.Vehicle("wagon", [0.0, 2 * e], [P, P], rb1),))
    mm = mt.VehicleData(wheelset_mass=m / 2 + mw)
    tr2 = mt.Train("mm", (mt.Vehicle("wagon", [0.0, 2 * e], [P, P], mm),))
    b = _bridge(10.0, 4.0, 10_000.0)
    for kmh in (60.0, 80.0):
        r1 = mt.simulate(b, tr1, kmh / 3.6, model="RB1", n_modes=1)
        r2 = mt.simulate(b, tr2, kmh / 3.6, model="MM", n_modes=1)
        assert r1.peak_displacement.value == pytest.approx(r2.peak_displacement.value, rel=2e-3)
        assert r1.min_contact_ratio > 0.0


@pytest.mark.parametrize("kmh", [98.0, pytest.param(130.0, marks=pytest.mark.slow)])
@pytest.mark.parametrize("model", ["QC", "RB1"])
def test_fixed_step_agrees_with_solve_ivp_on_freight(model, kmh):
    """Fast fixed-step path vs the solve_ivp reference (DOP853, rtol 1e-9): peak deck
    acceleration within 0.5 % (the issue's requirement), displacement 0.1 %; a locomotive
    (moving forces) and three laden Sgmmns on a 20 m, 4 Hz deck, at the k = 2 resonance
    (13.6 x 4 / 2 m/s = 98 km/h) and, in the slow tier, off it (130 km/h).  Measured: QC
    4.2e-4 / 7.6e-5, RB1 4.1e-4 / -4.7e-5 (acceleration), displacement <= 8e-5."""
    tr = mt.load_train("freight:Sgmmns,3,TRAXX-F140AC")
    b = _bridge()
    fast = mt.simulate(b, tr, kmh / 3.6, model=model)
    ref = mt.simulate(b, tr, kmh / 3.6, model=model, method="ivp")
    assert fast.peak_acceleration.value == pytest.approx(ref.peak_acceleration.value, rel=5e-3)
    assert fast.peak_displacement.value == pytest.approx(ref.peak_displacement.value, rel=1e-3)


# --------------------------------------------------------------------------------------------
# Freight resonance (MF)
# --------------------------------------------------------------------------------------------


def test_regular_freight_train_resonance_speeds():
    """30 EN 15528 E4 wagons (d = 12.5 m) on a 20 m, 3 Hz deck (one mode): the MF resonance
    peaks lie at v = d f1 / k (k = 1, 2, 3: 135, 67.5, 45 km/h) within 1 % (the issue's
    tolerance; the damped shift is ~zeta^2 and the finite train ~1/N)."""
    b = _bridge(20.0, 3.0, 12_000.0)
    d, f1 = 12.5, 3.0
    v = np.arange(40.0, 160.01, 0.25) / 3.6
    r = mt.sweep(b, "freight:E4,30", v, n_modes=1, refine=True)
    env = r.envelope("MF")
    for k in (1, 2, 3):
        v_k = d * f1 / k
        near = np.abs(v - v_k) < 0.08 * v_k
        i = np.flatnonzero(near)[np.argmax(env[near])]
        assert v[i] == pytest.approx(v_k, rel=1e-2), (k, v[i] * 3.6)
        assert env[i] > 1.5 * np.median(env[near])  # a resonance peak, not a plateau


@pytest.mark.parametrize(
    "kind, length, front, rear, total_kN",
    [
        (5, 270.30, 2.0, 2.0, 21_600.0),
        (6, 333.10, 2.0, 1.8, 14_310.0),
        (7, 196.50, 1.4, 1.6, 10_350.0),
        (8, 212.50, 1.4, 2.1, 10_350.0),
        (11, 198.50, 1.4, 1.5, 11_350.0),
        (12, 212.50, 1.4, 2.1, 11_350.0),
    ],
)
def test_en1991_fatigue_trains_totals(kind, length, front, rear, total_kN):
    """EN 1991-2 Annex D.3 freight trains: the train length L and total load of the code's
    table (types 5-8; 11, 12 by the same rule), first-to-last axle = L - the end overhangs;
    exact to 1e-9 (sums of the code's decimals)."""
    tr = mt.load_train(f"EN-fatigue-{kind}")
    assert tr.length == pytest.approx(length - front - rear, abs=1e-9)
    assert tr.total_load == pytest.approx(total_kN * 1e3, rel=1e-12)
    assert tr.category == "freight" and all(v.data is None for v in tr.vehicles)
