"""Unit tests (T1) of the load-model registry (`solvers.vehicle_models`) and the vehicle systems
(`solvers.interaction.vehicles`), built from catalogue and hand-made trains.

Mechanical checks use rigid-body motions: a vehicle moved as a rigid body (all wheels and the
bodies above them translated, or pitched about the car centre) stretches no spring and no
damper, and its kinetic energy is that of the total mass (inertia). Each test states what it
guards and where its tolerance comes from.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.errors import InvalidModelError
from modal_tbi.solvers.interaction.vehicles import TWO_LAYER_FIELDS, VehicleSystem
from modal_tbi.solvers.vehicle_models import (
    MODELS,
    TBI_MODELS,
    VEHICLE_MODELS,
    build_vehicle_system,
    get_vehicle_model,
)
from modal_tbi.trains import Train, Vehicle, VehicleData

#: plausible values for every VehicleData field [SI]
VALUES = {
    "car_body_mass": 40000.0,
    "car_body_pitch_inertia": 2.0e6,
    "bogie_mass": 3000.0,
    "bogie_pitch_inertia": 2000.0,
    "wheelset_mass": 1500.0,
    "primary_stiffness": 1.5e6,
    "primary_damping": 2.0e4,
    "secondary_stiffness": 4.0e5,
    "secondary_damping": 1.0e4,
    "sprung_mass": 10000.0,
    "unsprung_mass": 1500.0,
    "suspension_stiffness": 1.0e6,
    "suspension_damping": 1.0e4,
}
CAR_AXLES = np.array([0.0, 2.5, 19.0, 21.5])  # two bogies, symmetric about the car centre

#: documented structure: (unit DOFs b, units per 4-axle vehicle, body_dof)
STRUCTURE = {"MM": (0, 0, None), "QC": (1, 4, 0), "SIM": (1, 4, None), "RB1": (2, 1, 0)}
STRUCTURE["RB2"] = (6, 1, 0)


def _car(fields, name="car", axles=CAR_AXLES, load=1.2e5) -> Train:
    data = VehicleData(**{f: VALUES[f] for f in fields})
    return Train("test", (Vehicle(name, axles, np.full(axles.size, load), data),))


@pytest.fixture(scope="module")
def ice2() -> Train:
    return mt.load_train("ICE2")


class _Systems(dict):
    """ICE 2 vehicle systems built on first use (a broken model fails only its own tests)."""

    def __init__(self, train: Train) -> None:
        super().__init__()
        self.train = train

    def __missing__(self, model: str) -> VehicleSystem:
        self[model] = build_vehicle_system(self.train, model)
        return self[model]


@pytest.fixture(scope="module")
def systems(ice2) -> dict[str, VehicleSystem]:
    return _Systems(ice2)


# ---------------------------------------------------------------------------------------------
# Registry
# ---------------------------------------------------------------------------------------------


def test_registry_lists_the_six_models():
    """The registry holds exactly MF, MM, QC, SIM, RB1, RB2, in that order; MF alone is not an
    interaction model, and the interaction models are the rest."""
    assert MODELS == ("MF", "MM", "QC", "SIM", "RB1", "RB2")
    assert tuple(VEHICLE_MODELS) == MODELS
    assert TBI_MODELS == MODELS[1:]
    assert [VEHICLE_MODELS[m].interaction for m in MODELS] == [False] + [True] * 5
    assert all(VEHICLE_MODELS[m].name == m for m in MODELS)


def test_get_load_model_is_case_insensitive_and_lists_names_when_unknown():
    """Lookup ignores case and surrounding blanks and returns the registry entry itself; an
    unknown name is an InvalidModelError quoting it and listing every model."""
    assert get_vehicle_model("rb2") is VEHICLE_MODELS["RB2"]
    assert get_vehicle_model(" Sim ") is VEHICLE_MODELS["SIM"]
    assert get_vehicle_model("mf") is VEHICLE_MODELS["MF"]
    with pytest.raises(InvalidModelError) as err:
        get_vehicle_model("RB3")
    msg = str(err.value)
    assert "'RB3'" in msg and all(m in msg for m in MODELS)


def test_mf_has_no_vehicle_system(ice2):
    """Moving forces have no vehicle side: asking for one is an InvalidModelError."""
    with pytest.raises(InvalidModelError, match="not an interaction model"):
        build_vehicle_system(ice2, "MF")
    with pytest.raises(InvalidModelError, match="not an interaction model"):
        VEHICLE_MODELS["MF"].build(ice2)


def test_body_dof_declared_by_outputs():
    """Models reporting car-body acceleration (QC, RB1, RB2) report unit DOF 0; MM, SIM and MF
    report none."""
    assert {m: VEHICLE_MODELS[m].body_dof for m in MODELS} == {
        "MF": None,
        "MM": None,
        "QC": 0,
        "SIM": None,
        "RB1": 0,
        "RB2": 0,
    }


# ---------------------------------------------------------------------------------------------
# Structure of the systems built from the ICE 2 catalogue train
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("model", TBI_MODELS)
def test_ice2_system_structure(model, systems, ice2):
    """ICE 2 (14 vehicles x 4 axles): unit sizes QC/SIM 1 (one unit per axle), RB1 2 and RB2 6
    (one unit per vehicle), MM no units; body_dof None for MM and SIM, 0 otherwise; every wheel
    belongs to its own vehicle's unit; wheel loads P are the train's axle loads and positions
    its axle positions (static equilibrium about which the model is written: vanishing masses
    give the MF loads). Symmetric M_u, C_u, K_u (rtol 1e-14), M_u and K_u positive definite
    (the units are supported by their springs with the wheels held). Exact otherwise."""
    vs = systems[model]
    b, per_vehicle, body = STRUCTURE[model]
    n_w = ice2.n_axles
    assert vs.model == model
    assert vs.b == b and vs.n_units == per_vehicle * len(ice2.vehicles)
    assert vs.body_dof == body
    np.testing.assert_array_equal(vs.P, ice2.axle_loads)
    np.testing.assert_array_equal(vs.axle_positions, ice2.axle_positions)
    assert vs.m.shape == vs.c.shape == vs.k.shape == vs.unit_of.shape == (n_w,)
    assert vs.kvec.shape == vs.cvec.shape == (n_w, b)
    if model == "MM":
        assert np.all(vs.unit_of == -1) and np.all(vs.k == 0) and np.all(vs.c == 0)
        assert vs.M_u.shape == (0, 0, 0)
        return
    expect_unit = np.arange(n_w) if per_vehicle == 4 else ice2.axle_vehicle_index
    np.testing.assert_array_equal(vs.unit_of, expect_unit)
    for X in (vs.M_u, vs.C_u, vs.K_u):
        assert X.shape == (vs.n_units, b, b)
        np.testing.assert_allclose(X, X.transpose(0, 2, 1), rtol=1e-14, atol=0)
    assert np.all(np.linalg.eigvalsh(vs.M_u) > 0)
    assert np.all(np.linalg.eigvalsh(vs.K_u) > 0)


def _unit_matrices(vs: VehicleSystem, u: int):
    """Full (unit + wheels) mass, damping, stiffness of unit u and its wheels' indices."""
    J = np.nonzero(vs.unit_of == u)[0]
    b = vs.b

    def full(Xu, wheel, coupling):
        X = np.zeros((b + J.size, b + J.size))
        X[:b, :b] = Xu
        X[b:, b:] = np.diag(wheel[J])
        if coupling is not None:
            X[:b, b:] = coupling[J].T
            X[b:, :b] = coupling[J]
        return X

    return (
        full(vs.M_u[u], vs.m, None),
        full(vs.C_u[u], vs.c, vs.cvec),
        full(vs.K_u[u], vs.k, vs.kvec),
        J,
    )


def _rigid_motions(model: str, vs: VehicleSystem, J):
    """Rigid translation by 1 m and (RB1, RB2) pitch by 1 rad about the car centre, nose down:
    unit DOFs and wheel displacements (offset e_j ahead of the centre moves by e_j)."""
    a = vs.axle_positions[J]
    e = 0.5 * (a[0] + a[-1]) - a
    if model in ("QC", "SIM"):
        return [np.array([1.0, 1.0])]
    if model == "RB1":
        return [np.r_[1.0, 0.0, np.ones(J.size)], np.r_[0.0, 1.0, e]]
    eb = 0.5 * (e[0] + e[1]), 0.5 * (e[2] + e[3])  # bogie centres ahead of the car centre
    return [np.r_[1, 0, 1, 0, 1, 0, np.ones(4)], np.r_[0, 1, eb[0], 1, eb[1], 1, e]]


@pytest.mark.parametrize("model", ["QC", "SIM", "RB1", "RB2"])
def test_rigid_body_motions_strain_no_suspension(model, systems):
    """K_full r = 0 and C_full r = 0 for rigid translation and pitch r of every unit with its
    wheels: guards the signs and lever arms of the wheel couplings kvec / cvec (and the
    car-centre offsets). Tolerance 1e-12 of max |K| max |r| (rounding)."""
    vs = systems[model]
    for u in range(vs.n_units):
        _, C, K, J = _unit_matrices(vs, u)
        for r in _rigid_motions(model, vs, J):
            for X in (K, C):
                assert np.abs(X @ r).max() <= 1e-12 * np.abs(X).max() * np.abs(r).max()


def _documented_masses(model: str, d: VehicleData, car_axles: np.ndarray):
    """Total mass [kg] and pitch inertia about the car centre [kg m^2] the model docstrings
    give for one 4-axle vehicle (QC, SIM: sum over the four per-axle units)."""
    mc, Jc, mb, Jb, mw = (
        d.car_body_mass,
        d.car_body_pitch_inertia,
        d.bogie_mass,
        d.bogie_pitch_inertia,
        d.wheelset_mass,
    )
    e = 0.5 * (car_axles[0] + car_axles[-1]) - car_axles
    a = 0.5 * (e[0] + e[1])  # half the bogie-centre distance
    pitch = Jc + 2 * Jb + 2 * mb * a**2 + mw * np.sum(e**2)
    return {
        "QC": (4 * (mc / 4 + mb / 2 + mw), None),
        "SIM": (4 * (mb / 2 + mw), None),
        "RB1": (mc + 2 * mb + 4 * mw, pitch),
        "RB2": (mc + 2 * mb + 4 * mw, pitch),
    }[model]


@pytest.mark.parametrize("model", ["MM", "QC", "SIM", "RB1", "RB2"])
def test_rigid_body_mass_and_pitch_inertia(model, systems, ice2):
    """r^T M_full r of the rigid translation is the vehicle mass the model documents (MM: the
    wheelsets; QC: m_c/4 + m_b/2 on m_w per axle; SIM: m_b/2 on m_w per axle; RB1 and RB2:
    m_c + 2 m_b + 4 m_w), and of the pitch the inertia about the car centre J_c + 2 J_b +
    2 m_b a^2 + m_w sum e_j^2 (RB1 lumps the bogies into the body with Steiner's term, so both
    give it). Guards the masses fed to the generated matrices and RB1's lumping. rtol 1e-12."""
    vs = systems[model]
    for iv, veh in enumerate(ice2.vehicles):
        J = np.nonzero(ice2.axle_vehicle_index == iv)[0]
        if model == "MM":
            np.testing.assert_array_equal(vs.m[J], veh.data.wheelset_mass)
            continue
        total, pitch = _documented_masses(model, veh.data, vs.axle_positions[J])
        units = np.unique(vs.unit_of[J])
        got_total, got_pitch = 0.0, 0.0
        for u in units:
            M, _, _, Ju = _unit_matrices(vs, u)
            r = _rigid_motions(model, vs, Ju)
            got_total += r[0] @ M @ r[0]
            if pitch is not None:
                got_pitch += r[1] @ M @ r[1]
        assert got_total == pytest.approx(total, rel=1e-12)
        if pitch is not None:
            assert got_pitch == pytest.approx(pitch, rel=1e-12)


def test_rb1_from_two_layer_data_keeps_rb2_bounce_stiffness(systems, ice2):
    """RB1 from two-layer data puts the primary and half the secondary suspension in series
    per axle: its car-body bounce stiffness on rigid track equals RB2's statically condensed
    (bogies eliminated, wheels held) bounce stiffness 2 k_s 2 k_p / (k_s + 2 k_p) per bogie
    (exact algebra, rtol 1e-12), and the approximation is recorded in `notes` (RB2 has none).
    Guards the series formula and the halving of the per-bogie secondary value."""
    rb1, rb2 = systems["RB1"], systems["RB2"]
    assert "RB1 from two-layer data" in rb1.notes and "approximation" in rb1.notes
    assert rb2.notes == ""
    for u, veh in enumerate(ice2.vehicles):
        K = rb2.K_u[u]
        body, bogies = [0, 1], [2, 3, 4, 5]
        Kc = K[np.ix_(body, body)] - K[np.ix_(body, bogies)] @ np.linalg.solve(
            K[np.ix_(bogies, bogies)], K[np.ix_(bogies, body)]
        )
        kp, ks = veh.data.primary_stiffness, veh.data.secondary_stiffness
        assert Kc[0, 0] == pytest.approx(2 * ks * 2 * kp / (ks + 2 * kp), rel=1e-12)
        assert rb1.K_u[u, 0, 0] == pytest.approx(Kc[0, 0], rel=1e-12)


def test_sim_wheel_mass_switch(ice2):
    """SIM carries the wheelset mass on the deck unless sim_wheel_mass=False (ERRI D214
    neglected it); the unit (half bogie) is unchanged. Exact."""
    with_w = build_vehicle_system(ice2, "SIM")
    without = build_vehicle_system(ice2, "SIM", sim_wheel_mass=False)
    np.testing.assert_array_equal(
        with_w.m, [v.data.wheelset_mass for v in ice2.vehicles for _ in range(4)]
    )
    assert np.all(without.m == 0)
    np.testing.assert_array_equal(with_w.M_u, without.M_u)


# ---------------------------------------------------------------------------------------------
# What each model needs
# ---------------------------------------------------------------------------------------------

_NEEDS = [(m, i) for m in TBI_MODELS for i in range(len(VEHICLE_MODELS[m].needs))]


@pytest.mark.parametrize(("model", "alt"), _NEEDS, ids=[f"{m}-{i}" for m, i in _NEEDS])
def test_each_declared_field_set_is_enough_and_necessary(model, alt):
    """`VehicleModel.needs` is true: a vehicle holding exactly one of the declared field sets
    builds, with the documented unit size; removing any one field of that set is an
    InvalidModelError naming the vehicle and the train (and, for models with a single field
    set, the missing field). Guards the registry against drifting from the builders."""
    fields = VEHICLE_MODELS[model].needs[alt]
    vs = build_vehicle_system(_car(fields), model)
    b, per_vehicle, _ = STRUCTURE[model]
    assert vs.b == b and vs.n_units == per_vehicle
    for f in fields:
        rest = [g for g in fields if g != f]
        with pytest.raises(InvalidModelError) as err:
            build_vehicle_system(_car(rest, name="coach 7"), model)
        msg = str(err.value)
        assert "coach 7" in msg and "'test'" in msg
        if len(VEHICLE_MODELS[model].needs) == 1:
            assert f in msg


def test_missing_data_names_vehicle_and_fields():
    """A vehicle without data, asked for SIM: the message names the model, the train, the
    vehicle and every missing field."""
    tr = Train("axles only", (Vehicle("loco", CAR_AXLES, np.full(4, 1e5)),))
    with pytest.raises(InvalidModelError) as err:
        build_vehicle_system(tr, "SIM")
    msg = str(err.value)
    for word in ("'SIM'", "'axles only'", "loco", "bogie_mass", "wheelset_mass"):
        assert word in msg
    partial = dataclasses.replace(
        VehicleData(**{f: VALUES[f] for f in TWO_LAYER_FIELDS}), primary_damping=None
    )
    tr = Train("t", (Vehicle("trailer", CAR_AXLES, np.full(4, 1e5), partial),))
    with pytest.raises(InvalidModelError, match=r"trailer: primary_damping\)"):
        build_vehicle_system(tr, "RB2")


def test_rigid_body_models_check_the_axle_count():
    """RB2 needs 4-axle cars, RB1 2- or 4-axle vehicles: other counts are an
    InvalidModelError naming the vehicle and its axle count; RB1 builds a 2-axle vehicle."""
    three = np.array([0.0, 2.5, 12.0])
    for model in ("RB1", "RB2"):
        with pytest.raises(InvalidModelError, match=r"'car' .* has 3 axles"):
            build_vehicle_system(_car(TWO_LAYER_FIELDS, axles=three), model)
    with pytest.raises(InvalidModelError, match="has 2 axles"):
        build_vehicle_system(_car(TWO_LAYER_FIELDS, axles=np.array([0.0, 12.0])), "RB2")
    two = build_vehicle_system(_car(TWO_LAYER_FIELDS, axles=np.array([0.0, 12.0])), "RB1")
    assert two.n_units == 1 and two.b == 2
