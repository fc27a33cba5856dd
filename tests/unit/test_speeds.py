"""Speed and range text (`modal_tbi.analysis.speeds`): ``START:STOP:STEP`` and ``V1,V2,...``
values, and messages that name the flag, the value and the fix (the one-line error contract).
Exact expectations: pure parsing."""

from __future__ import annotations

import numpy as np
import pytest

from modal_tbi.analysis.speeds import parse_range, parse_speeds
from modal_tbi.errors import InvalidModelError
from modal_tbi.units import KMH


@pytest.mark.parametrize(
    ("text", "kmh"),
    [
        ("150:350:1", np.arange(150.0, 351.0, 1.0)),
        (" 100:110:5 ", np.array([100.0, 105.0, 110.0])),
        ("100:111:5", np.array([100.0, 105.0, 110.0])),  # STOP not on the grid: not passed
        ("0.5:0.5:1", np.array([0.5])),  # START == STOP: one speed
        ("150,200,250", np.array([150.0, 200.0, 250.0])),
        ("150, 200,", np.array([150.0, 200.0])),  # blanks and a trailing comma
        ("300", np.array([300.0])),
    ],
)
def test_parse_speeds_values(text, kmh):
    """START:STOP:STEP includes STOP when it lies on the grid; lists keep their order; the
    result is in m/s (km/h * KMH)."""
    v = parse_speeds(text)
    np.testing.assert_array_equal(v, kmh * KMH)


@pytest.mark.parametrize(
    ("text", "fix"),
    [
        ("abc", "write START:STOP:STEP in km/h"),
        ("150:350", "write START:STOP:STEP in km/h"),
        ("150:350:1:2", "write START:STOP:STEP in km/h"),
        ("150:350:0", "STEP must be positive"),
        ("150:350:-1", "STEP must be positive"),
        ("150:inf:1", "with finite numbers"),
        ("350:150:1", "the range is empty"),
        (",", "the speed range is empty"),
        ("0,100", "speeds must be positive km/h"),
        ("-5:10:5", "speeds must be positive km/h"),
    ],
)
def test_parse_speeds_errors_name_flag_value_and_fix(text, fix):
    """Each bad speed text gives ``--speeds='<text>' is invalid: <fix>``."""
    with pytest.raises(InvalidModelError) as exc:
        parse_speeds(text)
    msg = str(exc.value)
    assert msg.startswith(f"--speeds={text!r} is invalid: ") and fix in msg


def test_parse_range_values_and_errors():
    """Spans: one value or START:STOP:STEP (STOP included); errors name the flag given."""
    np.testing.assert_array_equal(parse_range("5:30:5", "--spans"), [5, 10, 15, 20, 25, 30])
    np.testing.assert_array_equal(parse_range("5:31:5", "--spans"), [5, 10, 15, 20, 25, 30])
    np.testing.assert_array_equal(parse_range("12", "--spans"), [12.0])
    np.testing.assert_array_equal(parse_range("5:5:1", "--spans"), [5.0])  # START == STOP
    for bad, fix in (
        ("a:b:c", "write START:STOP:STEP, e.g. 5:30:1"),
        ("5:30", "write START:STOP:STEP, e.g. 5:30:1"),
        ("5:30:0", "STEP must be positive"),
        ("30:5:1", "STOP must be >= START"),
        ("5:inf:1", "with finite numbers"),
    ):
        with pytest.raises(InvalidModelError) as exc:
            parse_range(bad, "--spans")
        assert str(exc.value).startswith(f"--spans={bad!r} is invalid: ") and fix in str(exc.value)
