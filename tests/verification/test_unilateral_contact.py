"""Unilateral wheel–rail contact (issue 14): lift-off and landing as events of the solve_ivp
path.  References: free flight under gravity (a closed form: z'' = g for a lone wheelset, the
centre of mass of a quarter car on its suspension), the half period pi sqrt(m / k_H) of an
elastic landing on a spring, and the bilateral model where no wheel lifts off."""

from __future__ import annotations

import math

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.errors import SolverError
from modal_tbi.excitation.profiles import CosineDip
from modal_tbi.excitation.track import Irregularity
from modal_tbi.solvers.interaction import CoupledProblem, fixed_step
from modal_tbi.solvers.interaction.contact import with_contact_spring
from modal_tbi.solvers.vehicle_models import build_vehicle_system
from modal_tbi.units import G
from tests.references.quarter_car import M_S, M_U, quarter_car, rigid_deck

K_H = 2e8  # contact spring [N/m]: contact frequency 58 Hz for the 1.5 t wheelset
BUMP = CosineDip(-5e-3, 1.0, start=3.0)  # a 5 mm bump over 1 m: v^2 r'' >> g at 30 m/s


def _wheelset(tmp_path, mass=1500.0):
    p = tmp_path / "mm.toml"
    p.write_text(
        'name = "mm"\nsource = "test"\naxle_positions_m = [0.0]\n'
        f"axle_loads_kN = [{mass * G / 1000.0!r}]\n"
        f'[[vehicle]]\nname = "w"\nn_axles = 1\nwheelset_mass_kg = {mass}\n'
    )
    return mt.trains.train_from_toml(p)


def _run(train, model, unilateral, v=30.0):
    """Over the bump on a 15 m rigid deck (`rigid_deck`'s section)."""
    deck = rigid_deck()
    ms = mt.SimplySupportedBeam(15.0, deck.EI, deck.mass_per_length, 0.02).modes(n_modes=1)
    vs = with_contact_spring(build_vehicle_system(train, model), K_H)
    irr = Irregularity(BUMP, lead_in=5.0)
    pb = CoupledProblem(ms, vs, ms.damping_ratio, irregularity=irr, unilateral=unilateral)
    return pb.ivp(v, ms.phi([7.5]).T, rtol=1e-8), vs


def _flights(r):
    """(t, z-samples) of every complete flight, and the landings' contact times."""
    h, out = r.history, []
    for s in r.separations:
        if s["t_end"] is None:
            continue
        inside = (h["t"] > s["t_start"]) & (h["t"] < s["t_end"])
        out.append((h["t"][inside], inside))
    return out


def test_a_lone_wheelset_flies_on_a_parabola_and_lands_on_its_spring(tmp_path):
    """A 1.5 t wheelset without suspension over the bump at 108 km/h lifts off; in the air
    z'' = g exactly, so z - g t^2 / 2 is linear in t (residual below 1e-9 of the flight's
    height: the solver's tolerance).  It lands on flat rail with speed v_l (the parabola's
    slope) and stays on its spring, a harmonic motion about the static deflection
    delta_s = m g / k_H of amplitude A = sqrt(delta_s^2 + (v_l / w)^2), until the spring is
    unloaded again: ``(pi + 2 asin(delta_s / A)) / w`` with w = sqrt(k_H / m) (closed form;
    1e-6 for the event location).  The contact force is never tensile; with the bilateral
    spring it would be."""
    m = 1500.0
    r, vs = _run(_wheelset(tmp_path, m), "MM", True)
    assert len(r.separations) >= 3
    assert np.asarray(r.history["contact"]).min() >= 0.0
    z_all = np.asarray(r.history["y"])[vs.contact_dof[0]]
    w = math.sqrt(K_H / m)
    d_s = m * G / K_H
    seps = r.separations
    for i, (t, inside) in enumerate(_flights(r)):
        z = z_all[inside]
        a1, a0 = np.polyfit(t, z - 0.5 * G * t**2, 1)
        resid = z - 0.5 * G * t**2 - (a1 * t + a0)
        assert np.abs(resid).max() <= 1e-9 * np.ptp(z)
        if i + 1 < len(seps):
            v_land = a1 + G * seps[i]["t_end"]
            A = math.hypot(d_s, v_land / w)
            contact = (math.pi + 2 * math.asin(d_s / A)) / w
            assert seps[i + 1]["t_start"] - seps[i]["t_end"] == pytest.approx(contact, rel=1e-6)
    bil, _ = _run(_wheelset(tmp_path, m), "MM", False)
    assert bil.separations is None and bil.min_contact_ratio[0] < 0


def test_a_quarter_car_in_the_air_keeps_its_centre_of_mass_on_a_parabola(tmp_path):
    """Quarter car (8 t body on its suspension, 1.5 t wheel): while the wheel is in the air the
    only external force is gravity, so the centre of mass (m_s z_s + m_u z_u) / (m_s + m_u)
    follows z'' = g exactly while body and wheel oscillate on the suspension (residual 1e-9
    of the flight's wheel travel)."""
    r, vs = _run(quarter_car(tmp_path), "QC", True)
    assert r.separations
    y = np.asarray(r.history["y"])
    zu = y[vs.contact_dof[0]]
    zs = y[vs.contact_dof[0] - 1]  # the body: the unit's DOF before the wheel's
    zc = (M_S * zs + M_U * zu) / (M_S + M_U)
    for t, inside in _flights(r):
        c = zc[inside] - 0.5 * G * t**2
        resid = c - np.polyval(np.polyfit(t, c, 1), t)
        assert np.abs(resid).max() <= 1e-9 * np.ptp(zu[inside])


def _ice2_problems():
    br = mt.load_bridge("erri-d214-10m")
    ms = br.modes()
    vs = with_contact_spring(build_vehicle_system(mt.trains.ice2(n_carriages=1), "SIM"), 2.6e9)
    uni = CoupledProblem(ms, vs, ms.damping_ratio, unilateral=True)
    bil = CoupledProblem(ms, vs, ms.damping_ratio)
    return ms, uni, bil


@pytest.mark.slow
def test_unilateral_equals_bilateral_without_lift_off():
    """ICE 2 (power car + 1 carriage, SIM) on the ERRI 10 m beam with a Hertz-like spring at
    200 km/h on smooth track: no wheel lifts off, so the unilateral run is the bilateral one
    (peaks to 1e-9)."""
    ms, uni, bil = _ice2_problems()
    phi = ms.phi([5.0]).T
    a, b = uni.ivp(200 / 3.6, phi), bil.ivp(200 / 3.6, phi)
    assert a.separations == ()
    assert a.acceleration[0, 0] == pytest.approx(b.acceleration[0, 0], rel=1e-9)


def test_fixed_step_refuses_unilateral_contact():
    """One-line errors: the fixed-step path has no events; unilateral contact needs a spring."""
    ms, uni, _ = _ice2_problems()
    phi = ms.phi([5.0]).T
    with pytest.raises(SolverError, match="method='ivp'"):
        fixed_step(uni, np.array([200 / 3.6]), phi)
    with pytest.raises(mt.InvalidModelError, match="contact spring"):
        CoupledProblem(
            ms,
            build_vehicle_system(mt.trains.ice2(n_carriages=1), "SIM"),
            ms.damping_ratio,
            unilateral=True,
        )
