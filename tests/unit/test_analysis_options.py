"""`AnalysisOptions`: one options object for every analysis (issue 24).

The contract: the settings the analyses share are the fields of one frozen object, each
default written once (there) and each value checked when the object is made; the public
analysis functions take it (and its fields as keywords, a thin convenience that builds it),
have at most 10 parameters, and do not list a field of it as a parameter of their own.
"""

from __future__ import annotations

import dataclasses
import inspect
import json

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.analysis.options import FIELDS, AnalysisOptions, resolve_options
from modal_tbi.cli import main
from modal_tbi.studies.check import CheckOptions
from modal_tbi.studies.monte_carlo import MonteCarloOptions, monte_carlo
from modal_tbi.units import KMH

PUBLIC = {
    "simulate": mt.simulate,
    "sweep": mt.sweep,
    "load_effects": mt.load_effects,
    "fit_additional_damping": mt.fit_additional_damping,
    "monte_carlo": monte_carlo,
    "check": mt.check,
}


@pytest.mark.parametrize("name", list(PUBLIC))
def test_public_functions_take_the_options_object(name):
    """At most 10 parameters; an `options` parameter; no field of `AnalysisOptions` written
    again as a parameter with a default of its own (the one-default rule)."""
    params = inspect.signature(PUBLIC[name]).parameters
    assert len(params) <= 10, list(params)
    assert "options" in params
    again = [p for p in params if p in FIELDS and p != "refine"]
    # fit_additional_damping's own `refine` (default True: fits match refined peaks) is the
    # one field a function keeps as its own, documented there
    assert not again, again
    if name != "fit_additional_damping":
        assert "refine" not in params


def test_every_field_is_documented_once():
    """Each field is in the class docstring's Parameters (numpydoc), so `help()` shows it."""
    doc = AnalysisOptions.__doc__
    missing = [f for f in FIELDS if f"\n    {f} :" not in doc and f"    {f}," not in doc]
    assert not missing, missing


@pytest.mark.parametrize(
    "field, value",
    [
        ("n_modes", 0),
        ("n_modes", 2.5),
        ("fmax", -1.0),
        ("delta_zeta", 0.5),  # a percentage given as a fraction
        ("delta_zeta", -0.01),
        ("deck_max", "yes"),
        ("method", "newmark"),
        ("convective", "no"),
        ("sim_wheel_mass", 1),
        ("steps_per_period", 1.0),
        ("ivp_samples_per_period", 2.0),
        ("samples_per_period", 3.0),
        ("contact_stiffness", 0.0),
        ("unilateral_contact", "yes"),
        ("rail_bending", "no"),
        ("approach_length", -0.5),
        ("lead_in", 0.0),
        ("refine", "no"),
        ("refine_threshold", 1.5),
        ("step_check", "auto"),
        ("workers", 0),
        ("limits", 4.0),
        ("points", "2.5,5"),
    ],
)
def test_each_field_is_checked_with_a_one_line_message(field, value):
    with pytest.raises(mt.InvalidModelError, match=field) as exc:
        AnalysisOptions(**{field: value})
    assert "\n" not in str(exc.value)


def test_both_mode_selections_refused():
    with pytest.raises(mt.InvalidModelError, match="n_modes and fmax"):
        AnalysisOptions(n_modes=3, fmax=30.0)


def test_unknown_keyword_names_the_closest_field():
    with pytest.raises(mt.InvalidModelError, match="did you mean 'n_modes'"):
        mt.sweep("erri-d214-10m", "ICE2", [80.0], n_mdoes=3)
    with pytest.raises(mt.InvalidModelError, match="did you mean 'delta_zeta'"):
        mt.simulate("erri-d214-10m", "ICE2", 80.0, zeta_add=0.01)  # the old name
    with pytest.raises(mt.InvalidModelError, match="options"):
        resolve_options({"n_modes": 3}, {}, "sweep")


def test_keywords_build_the_same_options_and_override_them():
    """``sweep(..., n_modes=3, delta_zeta=0.004)`` is ``sweep(..., options=AnalysisOptions(...))``
    bit for bit, and a keyword replaces the field of a given `options`."""
    v = np.array([250.0, 300.0]) * KMH
    a = mt.sweep("erri-d214-10m", "ICE2", v, n_modes=3, delta_zeta=0.004)
    b = mt.sweep("erri-d214-10m", "ICE2", v, options=AnalysisOptions(n_modes=3, delta_zeta=0.004))
    c = mt.sweep(
        "erri-d214-10m", "ICE2", v, options=AnalysisOptions(n_modes=1), n_modes=3, delta_zeta=0.004
    )
    for r in (b, c):
        assert np.array_equal(a.results["MF"].acceleration, r.results["MF"].acceleration)
    assert c.info.n_modes == 3 and c.info.delta_zeta == 0.004


def test_replace_checks_its_changes():
    o = AnalysisOptions(n_modes=3)
    assert o.replace(n_modes=4).n_modes == 4 and o.n_modes == 3
    with pytest.raises(mt.InvalidModelError, match="steps_per_period"):
        o.replace(steps_per_period=0.5)
    with pytest.raises(mt.InvalidModelError, match="unknown option"):
        o.replace(n_mode=4)


def test_options_are_frozen_and_normalised():
    o = AnalysisOptions(points=np.array([2.5, 5.0]), approach_length="0.5", delta_zeta=0)
    assert o.points == (2.5, 5.0) and o.approach_length == 0.5 and o.delta_zeta == 0.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        o.n_modes = 3  # type: ignore[misc]
    assert o.to_dict()["points"] == [2.5, 5.0]


def test_models_given_as_one_string_refused():
    """``models="SIM"`` would be read as the models S, I, M: refused with the fix."""
    with pytest.raises(mt.InvalidModelError, match=r"models='SIM'.*\['SIM'\]"):
        mt.sweep("erri-d214-10m", "ICE2", [80.0], models="SIM")


def test_command_line_builds_the_same_options(capsys):
    """``sweep --n-modes 4 --delta-zeta 0.5 --points 2.5,5`` gives the numbers of the API call
    with ``AnalysisOptions(n_modes=4, delta_zeta=0.005, points=[2.5, 5])``."""
    rc = main(
        [
            "sweep",
            "erri-d214-10m",
            "ICE2",
            "--speeds",
            "250,300",
            "--n-modes",
            "4",
            "--delta-zeta",
            "0.5",
            "--points",
            "2.5,5",
            "--json",
        ]
    )
    doc = json.loads(capsys.readouterr().out)
    r = mt.sweep(
        "erri-d214-10m",
        "ICE2",
        np.array([250.0, 300.0]) * KMH,
        options=AnalysisOptions(n_modes=4, delta_zeta=0.005, points=[2.5, 5.0]),
    )
    assert rc == 0 and doc["info"]["n_modes"] == 4 and doc["info"]["delta_zeta_percent"] == 0.5
    assert doc["results"]["MF"]["max_acc_ms2"] == r.envelope("MF").tolist()


def test_check_takes_metres_per_second_and_only_its_options():
    """A km/h value given to the API is named as such; analysis settings the code fixes
    (modes, points) are refused rather than ignored; a single string is not split."""
    with pytest.raises(mt.InvalidModelError, match=r"line_speed.*KMH"):
        mt.check("erri-d214-10m", 300.0)
    with pytest.raises(mt.InvalidModelError, match="n_modes"):
        mt.check("erri-d214-10m", 300.0 * KMH, n_modes=3)
    with pytest.raises(mt.InvalidModelError, match=r"trains='ICE2'"):
        CheckOptions(trains="ICE2")
    with pytest.raises(mt.InvalidModelError, match="unknown option"):
        mt.check("erri-d214-10m", 300.0 * KMH, line_speed_kmh=300.0)


def test_monte_carlo_routes_keywords_to_its_two_option_objects():
    """Study keywords go to `MonteCarloOptions`, analysis keywords to `AnalysisOptions`; a
    given irregularity is refused (the study draws its own)."""
    with pytest.raises(mt.InvalidModelError, match="fractile"):
        monte_carlo("erri-d214-10m", "ICE2", [80.0], fractile=1.5)
    with pytest.raises(mt.InvalidModelError, match="steps_per_period"):
        monte_carlo("erri-d214-10m", "ICE2", [80.0], steps_per_period=1.0)
    with pytest.raises(mt.InvalidModelError, match="irregularity"):
        monte_carlo("erri-d214-10m", "ICE2", [80.0], irregularity="dip-2mm-2m")
    assert MonteCarloOptions(fractile=0.9).fractile == 0.9


def test_load_effects_refuses_what_it_does_not_use():
    """`load_effects` runs moving forces at its sections: an interaction setting (or the old
    name of its summation, ``method``) is refused with the fix, not silently ignored."""
    with pytest.raises(mt.InvalidModelError, match=r"method='modal'.*summation="):
        mt.load_effects("erri-d214-10m", "ICE2", [80.0], method="modal")
    with pytest.raises(mt.InvalidModelError, match=r"steps_per_period=20.*load_effects"):
        mt.load_effects("erri-d214-10m", "ICE2", [80.0], steps_per_period=20.0)
    with pytest.raises(mt.InvalidModelError, match="points"):
        mt.load_effects("erri-d214-10m", "ICE2", [80.0], options=AnalysisOptions(points=[2.5]))
