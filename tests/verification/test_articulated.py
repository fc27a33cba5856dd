"""Articulated trains under RB2 (issue 10): car bodies hinged above shared Jacobs bogies.

References: an independent eigen-solution of a two-body articulated set written here (bodies
in their own bounce/pitch coordinates, the hinge imposed by a null-space projection); today's
RB2 for a conventional train expressed through the articulated topology; solve_ivp.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import scipy.linalg

import modal_tbi as mt
from modal_tbi.solvers.vehicle_models import build_vehicle_system

pytestmark = pytest.mark.filterwarnings("ignore::modal_tbi.errors.AccuracyWarning")

BOGIE = dict(
    bogie_mass=2900.0,
    bogie_pitch_inertia=2508.0,
    wheelset_mass=1900.0,
    primary_stiffness=2.0e6,
    primary_damping=12e3,
    secondary_stiffness=0.58e6,
    secondary_damping=20e3,
)


def _set(bodies: list[tuple[float, float]], pitch: float = 18.7, base: float = 3.0) -> mt.Train:
    """An articulated set: len(bodies) + 1 bogies every `pitch` m, body i = (m, J) on bogies
    i and i + 1 (Eurostar-trailer-like numbers, Domenech 2014 via TTB-2D)."""
    vehicles = []
    for k in range(len(bodies) + 1):
        body = bodies[k] if k < len(bodies) else (None, None)
        data = mt.VehicleData(
            car_body_mass=body[0],
            car_body_pitch_inertia=body[1],
            articulated=k < len(bodies),
            **BOGIE,
        )
        x = k * pitch
        vehicles.append(mt.Vehicle("bogie", [x, x + base], [150e3, 150e3], data))
    return mt.Train("articulated set", tuple(vehicles))


def _independent_frequencies(bodies, pitch, base) -> np.ndarray:
    """Two-body set on rigid track, written independently: DOFs z_i, th_i per body and
    z_b, th_b per bogie; body ends at +-pitch/2; the hinge z_1 - e th_1 = z_2 + e th_2 is
    imposed by projecting onto the null space of the constraint; wheels fixed (k_p to ground)."""
    nb, e, d = len(bodies) + 1, pitch / 2, base / 2
    nq = 2 * len(bodies) + 2 * nb
    M, K = np.zeros((nq, nq)), np.zeros((nq, nq))
    for i, (m, J) in enumerate(bodies):
        M[2 * i, 2 * i], M[2 * i + 1, 2 * i + 1] = m, J
    ob = 2 * len(bodies)
    for j in range(nb):
        zb, tb = ob + 2 * j, ob + 2 * j + 1
        M[zb, zb], M[tb, tb] = BOGIE["bogie_mass"], BOGIE["bogie_pitch_inertia"]
        kp = BOGIE["primary_stiffness"]
        K[zb, zb] += 2 * kp  # two wheels fixed at z_b +- d th_b
        K[tb, tb] += 2 * kp * d**2
        # the joint above bogie j: front of body j (or rear of body j - 1 for the last)
        i, sign = (j, 1.0) if j < len(bodies) else (j - 1, -1.0)
        g = np.zeros(nq)
        g[2 * i], g[2 * i + 1], g[zb] = 1.0, sign * e, -1.0  # joint - z_b
        K += BOGIE["secondary_stiffness"] * np.outer(g, g)
    A = np.zeros((len(bodies) - 1, nq))  # hinges between consecutive bodies
    for i in range(len(bodies) - 1):
        A[i, 2 * i], A[i, 2 * i + 1] = 1.0, -e
        A[i, 2 * i + 2], A[i, 2 * i + 3] = -1.0, -e
    T = scipy.linalg.null_space(A) if len(bodies) > 1 else np.eye(nq)
    w2 = scipy.linalg.eigh(T.T @ K @ T, T.T @ M @ T, eigvals_only=True)
    return np.sqrt(w2) / (2 * math.pi)


@pytest.mark.parametrize("bodies", [[(22525.0, 0.81e6)], [(22525.0, 0.81e6), (35860.0, 1.658e6)]])
def test_rigid_track_frequencies_against_independent_solution(bodies):
    """Every rigid-track frequency of the one- and two-body sets, 1e-10 (the same physics in
    different coordinates; eigen-solver round-off)."""
    tr = _set(bodies)
    f = build_vehicle_system(tr, "RB2").frequencies_on_rigid_track()[0]
    ref = _independent_frequencies(bodies, 18.7, 3.0)
    np.testing.assert_allclose(f, ref, rtol=1e-10)


def _split(train: mt.Train) -> mt.Train:
    """Every 4-axle car of `train` as an articulated 'rake' of its two bogies (the body on
    bogies that are not shared): the same mechanics in joint coordinates."""
    vehicles = []
    for v in train.vehicles:
        front = dataclasses.replace(v.data, articulated=True)
        vehicles.append(mt.Vehicle(v.name, v.axle_positions[:2], v.axle_loads[:2], front))
        vehicles.append(mt.Vehicle(v.name, v.axle_positions[2:], v.axle_loads[2:], v.data))
    return dataclasses.replace(train, vehicles=tuple(vehicles))


def test_conventional_train_through_the_articulated_topology_is_rb2():
    """ICE 2 (power car + 2 carriages) with every car written as a two-bogie rake gives
    today's RB2: the change of coordinates (z_c, th_c) -> joint displacements is linear and
    the time integration is invariant under it, so deck peaks and contact forces agree to
    round-off (1e-9); rigid-track frequencies 1e-10."""
    ice = mt.Train("ICE2-3", mt.ice2().vehicles[:3])
    art = _split(ice)
    f0 = build_vehicle_system(ice, "RB2").frequencies_on_rigid_track()
    f1 = build_vehicle_system(art, "RB2").frequencies_on_rigid_track()
    np.testing.assert_allclose(f1, f0, rtol=1e-10)
    b = mt.load_bridge("erri-d214-10m")
    for kmh in (250.0, 300.0):
        r0 = mt.simulate(b, ice, kmh / 3.6, model="RB2")
        r1 = mt.simulate(b, art, kmh / 3.6, model="RB2")
        assert r1.peak_acceleration.value == pytest.approx(r0.peak_acceleration.value, rel=1e-9)
        assert r1.peak_displacement.value == pytest.approx(r0.peak_displacement.value, rel=1e-9)
        assert r1.min_contact_ratio == pytest.approx(r0.min_contact_ratio, rel=1e-9)


def test_eurostar_rb2_is_articulated():
    """The catalogue Eurostar runs with RB2: power cars conventional (6 DOFs), each half-set of
    9 trailers one rake on 10 bogies (10 joints + 20 bogie DOFs = 30)."""
    vs = build_vehicle_system(mt.load_train("Eurostar"), "RB2")
    np.testing.assert_array_equal(vs.unit_sizes, [6, 30, 30, 6])
    assert "articulated RB2" in vs.notes


@pytest.mark.parametrize("kmh", [300.0, pytest.param(260.0, marks=pytest.mark.slow)])
def test_fixed_step_agrees_with_solve_ivp_articulated(kmh):
    """Fast fixed-step path vs solve_ivp (DOP853, rtol 1e-9) within 0.5 % on the peak deck
    acceleration, 0.1 % on displacement: Eurostar power car + a 3-body articulated set (a
    conventional unit padded next to the rake) on the ERRI 10 m beam, at 300 km/h and, in the
    slow tier, 260 km/h.  Measured: -1.3e-3 and -1.8e-3 (acceleration), displacement <= 2e-5."""
    es = mt.load_train("Eurostar")
    head = list(es.vehicles[:4])  # power car, MS end bogie, two Jacobs bogies
    close = dataclasses.replace(head[-1].data, articulated=False)
    head[-1] = mt.Vehicle(head[-1].name, head[-1].axle_positions, head[-1].axle_loads, close)
    tr = dataclasses.replace(es, vehicles=tuple(head), name="Eurostar head")
    vs = build_vehicle_system(tr, "RB2")
    np.testing.assert_array_equal(vs.unit_sizes, [6, 9])
    b = mt.load_bridge("erri-d214-10m")
    fast = mt.simulate(b, tr, kmh / 3.6, model="RB2")
    ref = mt.simulate(b, tr, kmh / 3.6, model="RB2", method="ivp")
    assert fast.peak_acceleration.value == pytest.approx(ref.peak_acceleration.value, rel=5e-3)
    assert fast.peak_displacement.value == pytest.approx(ref.peak_displacement.value, rel=1e-3)


@pytest.mark.parametrize("model", ["RB1", "QC"])
def test_per_car_models_refuse_articulated_rakes(model):
    """RB1 and QC from two-layer data would place a whole body (RB1) or half a body (QC) on
    every bogie of a rake: refused with one line naming the model, the vehicle and the fix;
    SIM (half a bogie per axle) runs."""
    with pytest.raises(mt.InvalidModelError, match=f"model='{model}'.*articulated rake.*RB2"):
        build_vehicle_system(mt.load_train("Eurostar"), model)
    assert build_vehicle_system(mt.load_train("Eurostar"), "SIM").n_units == 48


def test_rake_errors():
    tr = _set([(22525.0, 0.81e6)])
    open_end = dataclasses.replace(tr, vehicles=tr.vehicles[:1])
    with pytest.raises(mt.InvalidModelError, match="no bogie follows"):
        build_vehicle_system(open_end, "RB2")
    ice = mt.ice2()
    car = ice.vehicles[1]
    bad = mt.Vehicle(
        "car", car.axle_positions, car.axle_loads, dataclasses.replace(car.data, articulated=True)
    )
    tr2 = dataclasses.replace(ice, vehicles=(ice.vehicles[0], bad, *ice.vehicles[2:]))
    with pytest.raises(mt.InvalidModelError, match="rake vehicles are 2-axle bogies"):
        build_vehicle_system(tr2, "RB2")


# --------------------------------------------------------------------------------------------
# Real passenger fleet with published 2D vehicle data
# --------------------------------------------------------------------------------------------


def test_ave_s103_geometry_and_loads():
    """AVE S-103 (Goicolea 2014 via TTB-2D): pivots 17.375 m, ends 3.70 m (4.76 m at the
    noses), axle base 2.5 m: 200.32 m over couplers, so the first-to-last axle distance is
    200.32 - 2 (4.76 - 1.25) = 193.30 m; axle loads (m_c + 2 m_b + 4 m_w) g / 4 = 152.055 kN
    (47.8 t bodies) and 135.8685 kN (41.2 t bodies, cars 4 and 5)."""
    tr = mt.load_train("AVE-S103")
    assert tr.n_axles == 32 and tr.length == pytest.approx(193.30, abs=1e-9)
    np.testing.assert_allclose(tr.axle_positions[:5], [0, 2.5, 17.375, 19.875, 24.775])
    loads = tr.axle_loads.reshape(8, 4)[:, 0] / 1e3
    heavy, light = (47800 + 7000 + 7200) * 9.81 / 4e3, (41200 + 7000 + 7200) * 9.81 / 4e3
    np.testing.assert_allclose(loads, [heavy] * 3 + [light] * 2 + [heavy] * 3, rtol=1e-12)


def test_manchester_benchmark_train():
    """Manchester benchmark car (Iwnicki 1998 via TTB-2D): axles at 0, 2.56, 19.0, 21.56 m;
    8 coupled cars repeat every 19 + 2 x 3 = 25 m."""
    one = mt.load_train("Manchester-benchmark")
    np.testing.assert_allclose(one.axle_positions, [0, 2.56, 19.0, 21.56], atol=1e-9)
    eight = mt.load_train("Manchester-benchmark-8")
    assert eight.name == "Manchester-benchmark-8" and eight.n_axles == 32
    np.testing.assert_allclose(np.diff(eight.axle_positions[::4]), 25.0, atol=1e-9)
    r = mt.sweep("erri-d214-10m", eight, np.array([200.0, 250.0]) / 3.6, models=("RB2",))
    assert np.all(r.envelope("RB2") > 0)


# --------------------------------------------------------------------------------------------
# Single-axle articulated sets (Talgo-like)
# --------------------------------------------------------------------------------------------

GEAR = dict(
    bogie_mass=1200.0,
    wheelset_mass=1000.0,
    primary_stiffness=3.0e6,
    primary_damping=20e3,
    secondary_stiffness=0.5e6,
    secondary_damping=15e3,
)


def _single_axle_set(bodies: list[tuple[float, float]], pitch: float = 13.14) -> mt.Train:
    """Bodies on single-axle running gears every `pitch` m (synthetic numbers: no public
    Talgo data set is at hand; 13.14 m is a Talgo-like coach pitch)."""
    vehicles = []
    for k in range(len(bodies) + 1):
        body = bodies[k] if k < len(bodies) else (None, None)
        data = mt.VehicleData(
            car_body_mass=body[0],
            car_body_pitch_inertia=body[1],
            articulated=k < len(bodies),
            **GEAR,
        )
        vehicles.append(mt.Vehicle("gear", [k * pitch], [100e3], data))
    return mt.Train("single-axle set", tuple(vehicles))


def _independent_single_axle(bodies, pitch) -> np.ndarray:
    """Bodies (z_i, th_i) hinged end to end (null-space projection), each joint on a gear z_b
    (k_s to the joint, k_p to the fixed wheel)."""
    nb, e = len(bodies) + 1, pitch / 2
    nq = 2 * len(bodies) + nb
    M, K = np.zeros((nq, nq)), np.zeros((nq, nq))
    for i, (m, J) in enumerate(bodies):
        M[2 * i, 2 * i], M[2 * i + 1, 2 * i + 1] = m, J
    for j in range(nb):
        zb = 2 * len(bodies) + j
        M[zb, zb] = GEAR["bogie_mass"]
        K[zb, zb] += GEAR["primary_stiffness"]
        i, sign = (j, 1.0) if j < len(bodies) else (j - 1, -1.0)
        g = np.zeros(nq)
        g[2 * i], g[2 * i + 1], g[zb] = 1.0, sign * e, -1.0
        K += GEAR["secondary_stiffness"] * np.outer(g, g)
    A = np.zeros((len(bodies) - 1, nq))
    for i in range(len(bodies) - 1):
        A[i, 2 * i], A[i, 2 * i + 1], A[i, 2 * i + 2], A[i, 2 * i + 3] = 1.0, -e, -1.0, -e
    T = scipy.linalg.null_space(A)
    return np.sqrt(scipy.linalg.eigh(T.T @ K @ T, T.T @ M @ T, eigvals_only=True)) / (2 * math.pi)


def test_single_axle_set_frequencies_against_independent_solution():
    """Three bodies on four single-axle gears: every rigid-track frequency, 1e-10."""
    bodies = [(17_000.0, 0.25e6), (12_000.0, 0.17e6), (17_000.0, 0.25e6)]
    f = build_vehicle_system(_single_axle_set(bodies), "RB2").frequencies_on_rigid_track()[0]
    np.testing.assert_allclose(f, _independent_single_axle(bodies, 13.14), rtol=1e-10)


@pytest.mark.parametrize("kmh", [300.0, pytest.param(220.0, marks=pytest.mark.slow)])
def test_single_axle_set_fixed_step_agrees_with_solve_ivp(kmh):
    """Fixed-step vs solve_ivp on the ERRI 10 m beam: peak acceleration 0.5 %, displacement
    0.1 % (as for the other models); 300 km/h, and 220 km/h in the slow tier."""
    tr = _single_axle_set([(17_000.0, 0.25e6)] * 4)
    b = mt.load_bridge("erri-d214-10m")
    fast = mt.simulate(b, tr, kmh / 3.6, model="RB2")
    ref = mt.simulate(b, tr, kmh / 3.6, model="RB2", method="ivp")
    assert fast.peak_acceleration.value == pytest.approx(ref.peak_acceleration.value, rel=5e-3)
    assert fast.peak_displacement.value == pytest.approx(ref.peak_displacement.value, rel=1e-3)
