"""EN 1991-2 rules against hand-computed values (EN 1991-2:2003, 6.4.6)."""

from __future__ import annotations

import numpy as np
import pytest

from modal_tbi.codes import en1991_2 as ec
from modal_tbi.errors import InvalidModelError


def test_additional_damping_curve():
    """Eq. (6.13): 0.16 % at 6.5 m and 0.65 % at 15.25 m (domain.md), 0.329 % at 10 m by hand:
    (0.187 - 0.064) / (1 - 0.441 - 0.44 + 0.255) = 0.123 / 0.374; zero from 30 m."""
    assert ec.additional_damping_percent(6.5) == pytest.approx(0.16, abs=0.005)
    assert ec.additional_damping_percent(15.25) == pytest.approx(0.65, abs=0.005)
    assert ec.additional_damping_percent(10.0) == pytest.approx(0.123 / 0.374, rel=1e-12)
    assert ec.additional_damping_percent(30.0) == 0.0 and ec.additional_damping_percent(45.0) == 0.0
    with pytest.raises(InvalidModelError, match="span"):
        ec.additional_damping_percent(-1)


def test_lower_bound_damping_table():
    """Table 6.6: steel/composite 0.5 + 0.125 (20 - L); prestressed 1.0 + 0.07 (20 - L);
    filler beam / reinforced 1.5 + 0.07 (20 - L) below 20 m, constant above."""
    assert ec.lower_bound_damping_percent(10, "steel-composite") == pytest.approx(1.75)
    assert ec.lower_bound_damping_percent(10, "prestressed-concrete") == pytest.approx(1.7)
    assert ec.lower_bound_damping_percent(10, "reinforced-concrete") == pytest.approx(2.2)
    assert ec.lower_bound_damping_percent(25, "filler beam") == pytest.approx(1.5)
    with pytest.raises(InvalidModelError, match="bridge_type"):
        ec.lower_bound_damping_percent(10, "timber")


def test_first_frequency_limits():
    """Fig. 6.10: upper 94.76 L^-0.748, lower 80/L (4-20 m) and 23.58 L^-0.592 (20-100 m)."""
    lo, up = ec.first_frequency_limits_hz(10.0)
    assert lo == pytest.approx(8.0) and up == pytest.approx(94.76 * 10**-0.748)
    lo, up = ec.first_frequency_limits_hz(48.0)
    assert lo == pytest.approx(23.58 * 48**-0.592)
    with pytest.raises(InvalidModelError, match="4 m <= L <= 100 m"):
        ec.first_frequency_limits_hz(120.0)


def test_mode_rule_and_speeds():
    assert ec.mode_cutoff_hz([9.7, 38.7, 87.2]) == 87.2
    assert ec.mode_cutoff_hz([2.05, 8.2, 18.5]) == 30.0
    assert ec.mode_cutoff_hz([25.0, 60.0, 70.0]) == 70.0
    v = ec.check_speeds(300 / 3.6)
    assert v[0] == 40.0 and v[-1] <= 1.2 * 300 / 3.6 + 1e-9 and np.allclose(np.diff(v), 1 / 3.6)
    assert ec.max_check_speed(100.0) == pytest.approx(120.0)


def test_additional_damping_is_never_negative():
    """The numerator of eq. (6.13), L (0.0187 - 0.00064 L), changes sign at L = 29.22 m; the
    curve (Figure 6.15) is zero from there to 30 m, not -0.002 % at 29.5 m.  Continuous at
    the sign change, positive just before it (0.0018 % at 29 m by hand)."""
    L0 = 0.0187 / 0.00064
    assert ec.additional_damping_percent(29.0) == pytest.approx(
        (0.0187 * 29 - 0.00064 * 29**2) / (1 - 0.0441 * 29 - 0.0044 * 29**2 + 0.000255 * 29**3),
        rel=1e-12,
    )
    assert ec.additional_damping_percent(29.0) > 0
    for L in (L0 + 1e-9, 29.5, 29.9, 29.999):
        assert ec.additional_damping_percent(L) == 0.0
    assert ec.additional_damping_percent(L0 - 1e-6) == pytest.approx(0.0, abs=1e-6)
