"""The input checks every analysis shares (`modal_tbi.analysis.setup`): speeds, steps and
mode cut-offs beyond physical bounds are one-line `InvalidModelError` messages naming the value,
before any work.  References: the documented contract (no tolerance)."""

from __future__ import annotations

import pytest

import modal_tbi as mt
from modal_tbi.errors import InvalidModelError
from modal_tbi.units import KMH


def test_check_speeds_reports_the_first_bad_speed():
    """`check_speeds` with one non-positive speed among good ones raises `InvalidModelError`
    naming that speed (not an IndexError from picking a second bad value).

    Reference: the documented contract (no tolerance)."""
    from modal_tbi.analysis.setup import check_speeds

    with pytest.raises(mt.InvalidModelError, match=r"speed=-5\.0"):
        check_speeds([50.0, -5.0, 60.0])


def test_speed_and_step_upper_bounds():
    with pytest.raises(InvalidModelError, match="speed=.*not train speeds"):
        mt.sweep("ava", "regular:3,20,170", [1e50])
    with pytest.raises(InvalidModelError, match="steps_per_period=.*at most"):
        mt.simulate("erri-d214-10m", "ICE2", 200 * KMH, model="SIM", steps_per_period=1e308)
    with pytest.raises(InvalidModelError, match="fmax=1e\\+308"):
        mt.load_bridge("ava").modes(fmax=1e308)
