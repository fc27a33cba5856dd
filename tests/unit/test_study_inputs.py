"""The studies check their inputs before any work: a one-line `InvalidModelError` naming the
parameter (the additional-damping fit, the bridge families and trains of the damping curve).
Each test names its reference (the documented contract) and needs no tolerance."""

from __future__ import annotations

import math

import pytest

import modal_tbi as mt
from modal_tbi.errors import InvalidModelError
from modal_tbi.studies.damping_curve import MAX_FAMILY, bridge_family, damping_curve

BRIDGE, TRAIN = "erri-d214-10m", "ICE2"


def test_fit_refuses_fewer_than_three_speeds():
    """`fit_additional_damping` needs a band of >= 3 speeds; fewer is an `InvalidModelError`
    naming ``speeds`` (not a crash inside the error path).

    Reference: the documented contract (no tolerance)."""
    with pytest.raises(mt.InvalidModelError, match="speeds=2"):
        mt.fit_additional_damping(BRIDGE, TRAIN, "SIM", speeds=[50.0, 60.0])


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
