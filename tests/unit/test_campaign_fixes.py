"""API-level checks of the bugs the randomized CLI campaign found (tests/test_cli_campaign.py):
each gave an internal error or a hang and now gives a one-line input error naming the parameter,
or the right (zero) answer."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi import _json
from modal_tbi._validate import MAGNITUDE, positive
from modal_tbi.errors import InvalidModelError
from modal_tbi.studies.damping_curve import MAX_FAMILY, bridge_family, damping_curve
from modal_tbi.units import KMH


def test_standard_json_has_no_nan():
    """Every written or printed document: NaN and infinities are null, numpy values plain."""
    doc = {"a": float("nan"), "b": np.float32(np.inf), "c": np.array([1.0, np.nan]), "d": (1,)}
    text = _json.dumps(doc)
    assert json.loads(text) == {"a": None, "b": None, "c": [1.0, None], "d": [1]}
    assert "NaN" not in text and "Infinity" not in text


@pytest.mark.parametrize("value", [MAGNITUDE[1] * 10, MAGNITUDE[0] / 10, 1e308, 5e-324])
def test_positive_numbers_within_the_magnitudes(value):
    with pytest.raises(InvalidModelError, match="between 1e-30 and 1e\\+30"):
        positive("EI", value, "N m^2")
    assert positive("EI", 3.8e9, "N m^2") == 3.8e9


def test_bridge_values_that_would_overflow_are_refused():
    """span 1e200 overflowed in the mode solver (OverflowError, exit 1), mass 1e-100 gave
    negative repeat counts in the peak search."""
    with pytest.raises(InvalidModelError, match="span=1e\\+200"):
        mt.SimplySupportedBeam(span=1e200, EI=1e10, mass_per_length=1e4, damping_ratio=0.01)
    with pytest.raises(InvalidModelError, match="mass_per_length"):
        mt.SimplySupportedBeam(span=10, EI=1e10, mass_per_length=1e-100, damping_ratio=0.01)


def test_speed_and_step_upper_bounds():
    with pytest.raises(InvalidModelError, match="speed=.*not train speeds"):
        mt.sweep("ava", "regular:3,20,170", [1e50])
    with pytest.raises(InvalidModelError, match="steps_per_period=.*at most"):
        mt.simulate("erri-d214-10m", "ICE2", 200 * KMH, model="SIM", steps_per_period=1e308)
    with pytest.raises(InvalidModelError, match="fmax=1e\\+308"):
        mt.load_bridge("ava").modes(fmax=1e308)


def test_response_at_a_support_is_zero():
    """x = 0 on a simply supported beam is a node of every mode: the exact response is 0 (was
    a zero-size reduction, exit 1)."""
    r = mt.sweep("erri-d214-10m", "regular:3,20,170", np.array([200.0, 210.0]) * KMH, points=[0.0])
    assert np.all(r.results["MF"].acceleration == 0.0)
    assert np.all(r.results["MF"].displacement == 0.0)
    both = mt.sweep("erri-d214-10m", "regular:3,20,170", [200 * KMH], points=[0.0, 5.0])
    mid = mt.sweep("erri-d214-10m", "regular:3,20,170", [200 * KMH], points=[5.0])
    assert both.results["MF"].acceleration[0, 0, 0] == 0.0
    assert both.results["MF"].acceleration[0, 1, 0] == mid.results["MF"].acceleration[0, 0, 0]


def test_bridge_family_checks_its_inputs_before_building():
    with pytest.raises(InvalidModelError, match="masses=nan"):
        bridge_family([8.0], 1, [math.nan])
    with pytest.raises(InvalidModelError, match=f"more than the {MAX_FAMILY:g}"):
        bridge_family([8.0], 1_000_000, [1e4])


def test_damping_curve_refuses_a_train_the_model_cannot_represent():
    """HSLM-A1 has no vehicle data: every row was an error and the run exited 0."""
    fam = bridge_family([8.0], 1, [2e4])
    with pytest.raises(InvalidModelError, match="needs vehicle data"):
        damping_curve(fam, trains=["HSLM-A1"], model="SIM", executor="serial", progress=False)
    with pytest.raises(InvalidModelError, match="single trains"):
        damping_curve(fam, trains=["HSLM-A"], model="SIM", executor="serial", progress=False)


@pytest.mark.parametrize("text, part", [("regular:3,1e308,170", "d"), ("regular:3,20,-5", "P")])
def test_regular_train_names_the_part_of_its_text(text, part):
    """`regular:3,1e308,170` overflowed into 'Vehicle.axle_positions=array([inf])' (an API name,
    not what the user wrote): the message names the train text and its part."""
    with pytest.raises(InvalidModelError, match=f"train='{text}'.*{part} must be a positive"):
        mt.load_train(text)
