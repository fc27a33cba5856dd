"""The EN 1991-2 dynamic design check end to end (issue 9), against independent computations.

- The deck-acceleration check's governing value against `simulate` of that train at that speed
  on a dense grid of 201 deck points (an independent path: one passage, no sweep, no refinement,
  no deck search): within 1e-3 (the deck grid of 5 cm and the time sampling of the passage).
- The L/600 and comfort limits, Phi2 and the LM71 deflection against the hand values.
- The design comparison (1 + phi'_dyn + phi''/2) x train against Phi x LM71 x alpha recomputed
  from `load_effects` and `lm71_static` directly.
- The static path (flow chart exempts the bridge) runs no dynamic analysis.
- Variants, interaction models with a car body (b_v), the sleeper option and bad input.
Speed grids are coarse (the refinement does the rest) to keep the tier fast."""

from __future__ import annotations

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.analysis.load_effects import lm71_static
from modal_tbi.codes import en1990_a2 as a2
from modal_tbi.codes import en1991_2 as ec
from modal_tbi.errors import InvalidModelError
from modal_tbi.results.design import CHECK_NAMES
from modal_tbi.units import KMH

CONTRACT = (
    "bridge line_speed_kmh dynamic_analysis_required decision L_Phi_m Phi2 Phi3 load_models "
    "speeds_kmh damping_percent delta_zeta_percent checks passed version command"
).split()
ITEM = "check value limit unit utilisation passed train speed_kmh x_m variant".split()


@pytest.fixture(scope="module")
def erri():
    """ERRI 10 m beam, line speed 160 km/h (the flow chart requires a dynamic analysis without
    an Annex F limit), HSLM-A, 144-192 km/h every 4 km/h, refined."""
    return mt.check(
        "erri-d214-10m",
        160.0 * KMH,
        force_dynamic=True,
        load_models=["HSLM-A"],
        speed_step=4.0 * KMH,
    )


def test_json_contract(erri):
    d = erri.to_dict()
    assert all(k in d for k in CONTRACT)
    assert d["speeds_kmh"] == pytest.approx([144.0, 192.0])
    assert d["load_models"] == ["HSLM-A", "LM71"]
    for c in d["checks"]:
        assert all(k in c for k in ITEM) and c["check"] in CHECK_NAMES
        if c["limit"] is not None:
            assert c["passed"] == (c["value"] <= c["limit"])
    assert d["passed"] == all(c["passed"] is not False for c in d["checks"])
    # no Annex F limit given: required anyway (conservative), so the force changes nothing
    assert d["dynamic_analysis_required"] and "Annex F" in d["decision"][-2]
    assert d["decision"][-1] == "load models given by the user: HSLM-A"


def test_deck_acceleration_against_a_single_passage(erri):
    """The governing deck acceleration, recomputed by `simulate` for its train and speed on 201
    deck points with the same damping (1 %) and Delta zeta (eq. 6.13 at 10 m)."""
    c = erri.governing("deck_acceleration")
    assert c.limit == a2.ACC_LIMIT_BALLASTED and c.train.startswith("HSLM-A")
    dz = ec.additional_damping_percent(10.0) / 100
    assert erri.delta_zeta_percent == pytest.approx(100 * dz)
    r = mt.simulate(
        "erri-d214-10m", c.train, c.speed_kmh * KMH, delta_zeta=dz, points=np.linspace(0, 10, 201)
    )
    peak = max(p.value for p in r.peak_acceleration_obs)
    assert c.value == pytest.approx(peak, rel=1e-3)


def test_static_limits_against_hand_values(erri):
    """LM71 midspan deflection of the 10 m beam (EI = 3.80312e9 N m^2), by hand: axles at 2.6
    and 4.2 m from either support, P a (3 L^2 - 4 a^2) / (48 EI) each, plus 80 kN/m over 1.8 m
    at either end, q (150 a^2 - a^4)/(48 EI) from 0 to 1.8 m, twice: 4.5833 + 0.4167 = 5.000
    mm.  Times Phi2(10 m) = 1.44 / (sqrt(10) - 0.2) + 0.82 = 1.3062.  Limits: L/600 and
    L / max(0.7 x 1000 (Figure A2.3 at 160 km/h... the 200 km/h curve's plateau) / 1.0, 600)."""
    EI, L = 3.80312e9, 10.0
    w = sum(2 * 250e3 * a * (3 * L**2 - 4 * a**2) / (48 * EI) for a in (2.6, 4.2))
    w += 2 * 80e3 * (150 * 1.8**2 - 1.8**4) / (48 * EI)
    Phi2 = 1.44 / (np.sqrt(10.0) - 0.2) + 0.82
    assert erri.Phi2 == pytest.approx(Phi2, rel=1e-12)
    comfort = next(c for c in erri.checks if c.check == "comfort_deflection")
    assert comfort.value == pytest.approx(Phi2 * w * 1e3, rel=1e-5)
    ratio = a2.comfort_span_to_deflection(10.0, 160.0)
    assert ratio == pytest.approx(max(0.7 * 900.0, 600.0))  # the 160 km/h curve's plateau
    assert comfort.limit == pytest.approx(L / ratio * 1e3)
    defl = erri.governing("deflection")
    assert defl.limit == pytest.approx(L / 600 * 1e3)
    assert defl.value >= comfort.value  # the larger of LM71 x Phi and the dynamic one


def test_design_comparison_recomputed(erri):
    """dynamic_factor_moment = max over HSLM-A of [max_v M_dyn + phi''/2 M_stat], against
    Phi2 x LM71 (alpha = 1), from `load_effects` and `lm71_static` called here on a dense
    0.25 km/h grid.  The check evaluates a 4 km/h grid plus the refined displacement peaks
    and then locates the governing train's moment maximum between them (to 0.01 km/h):
    measured +9.9e-5 against this grid (+2.9e-5 against 0.05 km/h), tolerance 5e-4; the
    4 km/h grid alone would be 7 % low, grid + displacement peaks -0.40 %."""
    c = next(c for c in erri.checks if c.check == "dynamic_factor_moment")
    speeds = np.arange(144.0, 192.01, 0.25) * KMH
    le = mt.load_effects(
        "erri-d214-10m", "HSLM-A", speeds, delta_zeta=ec.additional_damping_percent(10) / 100
    )
    n0 = float(mt.load_bridge("erri-d214-10m").modes(1).f[0])
    phi_double_prime = ec.irregularity_factor(10.0, n0, 40.0)
    design = le.moment[:, :, 0].max(axis=1) + 0.5 * phi_double_prime * le.moment_static[:, 0]
    assert c.value == pytest.approx(design.max() / 1e3, rel=5e-4)
    assert c.train == le.train_names[int(np.argmax(design))]
    lm = lm71_static("erri-d214-10m", [5.0], "moment")["value"][0]
    assert c.limit == pytest.approx(erri.Phi2 * lm / 1e3, rel=1e-12)


def test_shear_at_the_support_is_compared(erri):
    """The shear rows of the design comparison: at the left support, against Phi2 x LM71 by
    hand: the first axle at the support, R = 250 (1 + 0.84 + 0.68 + 0.52) = 760 kN, plus
    80 kN/m from 5.6 m to 10 m, 80 (4.4 - (100 - 5.6^2) / 20) = 77.44 kN: 837.44 kN."""
    rows = [e for e in erri.effects if e["quantity"] == "shear"]
    assert rows and all(e["x_m"] == 0.0 for e in rows)
    assert rows[0]["Phi_LM71"] == pytest.approx(erri.Phi2 * 837.44, rel=1e-6)
    assert rows[0]["design"] > 0 and rows[0]["utilisation"] == pytest.approx(
        rows[0]["design"] / rows[0]["Phi_LM71"]
    )
    assert {e["quantity"] for e in erri.effects} == {"moment", "deflection", "shear", "rotation"}


def test_end_rotations_take_the_dynamic_value(erri):
    """Each end rotation is the larger of Phi2 x LM71 (alpha = 1) and the dynamic design
    rotation (1 + phi'_dyn + phi''/2) x train of the effects table at that end."""
    lm = lm71_static("erri-d214-10m", [0.0, 10.0], "rotation")["value"]
    for c, x, stat in zip(
        [c for c in erri.checks if c.check == "end_rotation"], (0.0, 10.0), lm, strict=True
    ):
        rows = [e for e in erri.effects if e["quantity"] == "rotation" and e["x_m"] == x]
        assert rows and c.x_m == x and c.limit is None and c.passed is None
        assert c.value == pytest.approx(max(erri.Phi2 * abs(stat), *(e["design"] for e in rows)))


def test_exempt_bridge_runs_no_dynamic_analysis():
    """V = 160 km/h, (v/n0)_lim = 5 m > 44.4 / 9.7 = 4.58 m: not required; the checks are
    the static ones (deflection, comfort deflection, end rotations) under LM71 x Phi."""
    r = mt.check("erri-d214-10m", 160.0 * KMH, annex_f_limit=5.0)
    assert not r.dynamic_analysis_required and not r.dynamic_analysis_run
    assert r.load_models == ("LM71",) and r.speeds_kmh is None
    assert {c.check for c in r.checks} == {"deflection", "comfort_deflection", "end_rotation"}
    assert r.passed  # 6.5 mm < 16.7 mm and < 15.9 mm


def test_variants_tbi_and_options():
    """Mass variants x0.9 / x1.1 each give a case; RB2 with ICE 2 gives a car-body check
    against b_v = 1.3 m/s^2 (good); the sleeper option is said in the notes; Table 6.6
    damping for prestressed concrete at 10 m: 1.0 + 0.07 x 10 = 1.7 %."""
    r = mt.check(
        "erri-d214-10m",
        160.0 * KMH,
        force_dynamic=True,
        load_models=["HSLM-A"],
        trains=["ICE2"],
        vehicle_models=["RB2"],
        mass_factors=[0.9, 1.1],
        speed_step=8.0 * KMH,
        sleepers=0.6,
        bridge_type="prestressed-concrete",
        comfort_level="good",
        refine=False,
    )
    assert r.damping_percent == pytest.approx(1.7)
    variants = {c["variant"] for c in r.cases}
    assert variants == {"mass x0.9, EI x1", "mass x1.1, EI x1"}
    assert {c["model"] for c in r.cases} == {"MF", "RB2"}
    body = r.governing("body_acceleration")
    assert body.limit == 1.3 and body.value > 0 and body.train == "ICE2"
    assert any("three sleepers" in n for n in r.notes)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(line_speed=0.0), "line_speed"),
        (dict(track="slab"), "track"),
        (dict(vehicle_models=["XX"]), "vehicle_models"),
        (dict(mass_factors=[0.0]), "mass_factors"),
        (dict(sections=[12.0]), "sections"),
        (dict(load_models=["LM2"]), "load_models"),
        (dict(line_speed=100.0 * KMH), "line_speed"),  # 1.2 V = 120 < 144 km/h
        (dict(line_speed=300.0), "line_speed"),  # 300 m/s: km/h given to the API
        (dict(comfort_level="fine"), "comfort_level"),
    ],
)
def test_bad_input_is_one_line(kwargs, name):
    args = dict(bridge="erri-d214-10m", line_speed=250.0 * KMH)
    args.update(kwargs)
    with pytest.raises(InvalidModelError, match=name) as exc:
        mt.check(**args)
    assert "\n" not in str(exc.value)


def test_fitted_delta_zeta_on_request():
    """fit_delta_zeta="SIM" with ICE 2 over the check's speeds (144-360 km/h, 4 km/h, refined):
    the Delta zeta of `fit_additional_damping` on the same band (0.60 %, the README's ERRI
    value) replaces eq. (6.13)'s 0.33 %; without a train with vehicle data it is an error."""
    r = mt.check(
        "erri-d214-10m",
        300.0 * KMH,
        load_models=["HSLM-A"],
        trains=["ICE2"],
        fit_delta_zeta="SIM",
        speed_step=4.0 * KMH,
    )
    fit = mt.fit_additional_damping(
        "erri-d214-10m", "ICE2", "SIM", np.arange(144.0, 360.1, 4.0) * KMH
    )
    assert r.delta_zeta_percent == pytest.approx(100 * fit.delta_zeta, rel=1e-9)
    assert round(r.delta_zeta_percent, 2) == 0.60
    assert any("fitted with SIM on ICE2" in n for n in r.notes)
    with pytest.raises(InvalidModelError, match="fit_delta_zeta"):
        mt.check("erri-d214-10m", 300.0 * KMH, load_models=["HSLM-A"], fit_delta_zeta="SIM")
