"""The one set of number validators (`modal_tbi._validate`): values accepted and returned as
floats, and messages ``parameter=value is invalid: fix`` that name the parameter, the value as
given and the fix (the one-line error contract).  Exact expectations: pure checks."""

from __future__ import annotations

import pytest

from modal_tbi._validate import MAGNITUDE, at_least, check_int, fraction, positive
from modal_tbi.errors import InvalidModelError


def test_validators_accept_and_return_floats():
    assert positive("span", "12.5", "m") == 12.5 and isinstance(positive("span", 3, "m"), float)
    assert at_least("steps_per_period", 2, 2.0, "use at least 2") == 2.0
    assert fraction("delta_zeta", 0.0, "0.005 for 0.5 %", "0.005 = 0.5 %") == 0.0
    assert fraction("delta_zeta", 0.4999, "0.005 for 0.5 %", "0.005 = 0.5 %") == 0.4999
    assert check_int(3, "n", 1, 10, "fix") == 3 and check_int(10, "n", 1, None, "fix") == 10


@pytest.mark.parametrize(
    ("call", "start", "fix"),
    [
        (
            lambda: positive("span", 0.0, "m"),
            "span=0.0 is invalid: ",
            "positive, finite number in m",
        ),
        (lambda: positive("span", -1, "m"), "span=-1 is invalid: ", "positive, finite number in m"),
        (lambda: positive("span", float("inf"), "m"), "span=inf is invalid: ", "finite"),
        (lambda: positive("EI", "x", "N m^2"), "EI='x' is invalid: ", "positive number in N m^2"),
        (lambda: positive("EI", True, "N m^2"), "EI=True is invalid: ", "positive number"),
        (lambda: at_least("steps", 1.9, 2.0, "use >= 2"), "steps=1.9 is invalid: ", "use >= 2"),
        (lambda: at_least("steps", float("nan"), 2.0, "use >= 2"), "steps=nan", "use >= 2"),
        (lambda: at_least("steps", None, 2.0, "use >= 2"), "steps=None is invalid: ", "use >= 2"),
        (
            lambda: fraction("delta_zeta", 0.5, "0.005 for 0.5 %", "0.005 = 0.5 %"),
            "delta_zeta=0.5 is invalid: ",
            "it is a fraction, not a percentage: 0.005 = 0.5 %",
        ),
        (
            lambda: fraction("delta_zeta", -0.01, "0.005 for 0.5 %", "0.005 = 0.5 %"),
            "delta_zeta=-0.01 is invalid: ",
            "give a fraction >= 0, e.g. 0.005 for 0.5 %",
        ),
        (
            lambda: fraction("delta_zeta", "half", "0.005 for 0.5 %", "0.005 = 0.5 %"),
            "delta_zeta='half' is invalid: ",
            "give a fraction, e.g. 0.005 for 0.5 %",
        ),
        (lambda: check_int(0, "n", 1, 10, "choose 1 to 10"), "n=0 is invalid: ", "choose 1 to 10"),
        (lambda: check_int(11, "n", 1, 10, "choose 1 to 10"), "n=11 is invalid: ", "choose"),
        (lambda: check_int(2.0, "n", 1, 10, "whole"), "n=2.0 is invalid: ", "whole"),
        (lambda: check_int(True, "n", 0, 10, "whole"), "n=True is invalid: ", "whole"),
    ],
)
def test_validator_messages(call, start, fix):
    """Messages: ``parameter=value is invalid: fix`` with the value as given."""
    with pytest.raises(InvalidModelError) as exc:
        call()
    assert str(exc.value).startswith(start) and fix in str(exc.value)


@pytest.mark.parametrize("value", [MAGNITUDE[1] * 10, MAGNITUDE[0] / 10, 1e308, 5e-324])
def test_positive_numbers_within_the_magnitudes(value):
    with pytest.raises(InvalidModelError, match="between 1e-30 and 1e\\+30"):
        positive("EI", value, "N m^2")
    assert positive("EI", 3.8e9, "N m^2") == 3.8e9
