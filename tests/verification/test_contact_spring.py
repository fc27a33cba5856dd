"""The linear wheel–rail contact spring (issue 14, bilateral): references are the closed-form
steady state of a base-excited 2-DOF quarter car, the constrained model as the spring's
stiff limit, and the package's ``ivp`` path."""

from __future__ import annotations

import math

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.errors import AccuracyWarning
from modal_tbi.excitation.profiles import Sinusoid
from modal_tbi.excitation.track import Irregularity
from modal_tbi.solvers.interaction import CoupledProblem, fixed_step
from modal_tbi.solvers.interaction.contact import hertz_stiffness, with_contact_spring
from modal_tbi.solvers.vehicle_models import build_vehicle_system
from modal_tbi.units import G
from tests.references.quarter_car import C_S, K_S, M_S, M_U
from tests.references.quarter_car import quarter_car as _quarter_car
from tests.references.quarter_car import rigid_deck as _rigid_deck

KMH = 1 / 3.6


def test_hertz_stiffness_is_the_linearised_formula():
    """k = 2 x 1.5 P_w^(1/3) / G, G = 4.57e-8 R^-0.149 (Zhai's formula as stated in
    `contact`): 170 kN axle, R = 0.46 m -> 2.571e9 N/m (hand calculation: P_w = 85 kN,
    P_w^(1/3) = 43.97, G = 5.132e-8)."""
    assert hertz_stiffness(170e3) == pytest.approx(2.571e9, rel=1e-3)
    with pytest.raises(mt.InvalidModelError, match="axle_load"):
        hertz_stiffness(-1.0)


def test_two_dof_quarter_car_on_a_sinusoid_has_the_closed_form_steady_state(tmp_path):
    """Quarter car with a contact spring k_H = 2e8 N/m (contact frequency 58 Hz) on a rigid
    deck over r = R sin(2 pi x / lambda), lambda = 2 m at 72 km/h (10 Hz: between the body and
    the contact frequency, where the wheel's own dynamics matter): body acceleration
    ``w^2 |X_s|`` and ``Delta Q = k_H |X_u - R|`` from the 2-DOF frequency response
    ``(K - w^2 M + i w C) X = [0, k_H R]``.  Tolerance 1e-3: Newmark period error at 100+ steps
    per contact period (~1e-4) and the deck's 1e-6 flexibility."""
    k_h = 2e8
    lam, v = 2.0, 20.0
    w = 2 * math.pi * v / lam
    R = 0.5e-3
    M = np.diag([M_S, M_U])
    K = np.array([[K_S, -K_S], [-K_S, K_S + k_h]])
    C = np.array([[C_S, -C_S], [-C_S, C_S]])
    X = np.linalg.solve(K - w * w * M + 1j * w * C, np.array([0.0, k_h * R]))
    body = w * w * abs(X[0])
    dq = k_h * abs(X[1] - R) / ((M_S + M_U) * G)
    ms = _rigid_deck().modes(n_modes=1)
    vs = with_contact_spring(build_vehicle_system(_quarter_car(tmp_path), "QC"), k_h)
    pb = CoupledProblem(
        ms, vs, ms.damping_ratio, irregularity=Irregularity(Sinusoid(R, lam), lead_in=400.0)
    )
    r = fixed_step(pb, np.array([v]), ms.phi([20.0]).T, steps_per_period=20, compiled=False)
    assert r.max_body_acc[0] == pytest.approx(body, rel=1e-3)
    assert r.max_load_ratio[0, 0] == pytest.approx(dq, rel=1e-3)


@pytest.mark.parametrize("model", ["QC", "SIM"])
def test_stiff_contact_spring_recovers_the_constrained_model_for_one_axle(tmp_path, model):
    """One axle on the ERRI 10 m beam at 100-300 km/h: with k_H = 1e11 N/m the peaks are the
    constrained model's within 0.5 % (the issue's bound; measured QC 0.07 % acceleration,
    3e-6 displacement); a softer 1e8 N/m spring changes them by more (sensitivity)."""
    br = mt.load_bridge("erri-d214-10m")
    ms = br.modes()
    phi = ms.phi([5.0]).T
    v = np.array([100.0, 200.0, 300.0]) * KMH
    if model == "QC":
        tr = _quarter_car(tmp_path)
    else:
        ice = mt.trains.ice2(n_carriages=1)
        veh = ice.vehicles[0]
        one = mt.trains.Vehicle(veh.name, veh.axle_positions[:1] * 0, veh.axle_loads[:1], veh.data)
        tr = mt.trains.Train("one SIM axle", (one,))
    vs0 = build_vehicle_system(tr, model)
    ref = fixed_step(CoupledProblem(ms, vs0, ms.damping_ratio), v, phi)
    stiff = fixed_step(CoupledProblem(ms, with_contact_spring(vs0, 1e11), ms.damping_ratio), v, phi)
    soft = fixed_step(CoupledProblem(ms, with_contact_spring(vs0, 1e8), ms.damping_ratio), v, phi)
    np.testing.assert_allclose(stiff.acceleration, ref.acceleration, rtol=5e-3)
    np.testing.assert_allclose(stiff.displacement, ref.displacement, rtol=5e-3)
    assert np.max(np.abs(soft.acceleration / ref.acceleration - 1)) > 5e-3


def test_contact_spring_fixed_step_agrees_with_ivp_and_runs_through_sweep(tmp_path):
    """ICE 2 (power car + 1 carriage, SIM) with the Hertz stiffness of its axle load (contact
    frequency 199 Hz) on the ERRI 10 m beam at 250 km/h.  The rail's slope kink at the
    abutments rings the wheels (Delta Q / Q 0.82 against 0.14 with a 1e8 N/m spring: the
    issue's pitfall), and the fixed step needs many steps per contact period for the deck
    acceleration: measured -15.5 % at 10, -2.9 % at 20, -0.54 % at 40, -0.14 % at 80 against
    solve_ivp (second order); asserted within 0.5 % at 80.  At the default 10 the sweep's
    step-halving check says so (an `AccuracyWarning`).  `sweep` takes ``contact_stiffness``
    and records it in the JSON info."""
    br = mt.load_bridge("erri-d214-10m")
    ms = br.modes()
    phi = ms.phi([5.0]).T
    tr = mt.trains.ice2(n_carriages=1)
    k_h = hertz_stiffness(float(tr.axle_loads.max()))
    vs = with_contact_spring(build_vehicle_system(tr, "SIM"), k_h)
    pb = CoupledProblem(ms, vs, ms.damping_ratio)
    v = 250.0 * KMH
    fs = fixed_step(pb, np.array([v]), phi, steps_per_period=80)
    ref = pb.ivp(v, phi)
    assert fs.acceleration[0, 0] == pytest.approx(ref.acceleration[0, 0], rel=5e-3)
    assert fs.displacement[0, 0] == pytest.approx(ref.displacement[0, 0], rel=5e-3)
    assert fs.max_load_ratio.max() == pytest.approx(ref.max_load_ratio.max(), rel=5e-3)
    with pytest.warns(AccuracyWarning, match="halving the time step"):
        r = mt.sweep(br, tr, np.array([v]), models=("SIM",), contact_stiffness=k_h, step_check=True)
    assert r.to_dict()["info"]["contact_stiffness_N_per_m"] == k_h
