"""The EN 1991-2 and EN 1990 A2 rules of the dynamic design check against hand calculations
(issue 9): determinant length (Table 6.2), Phi2/Phi3 (6.4.5.2), phi'' (Annex C), the sleeper
distribution (6.3.6.1), the comfort deflection (A2.4.4.3, Figure A2.3 as digitised).

The hand values are computed in the docstrings; tolerances are rounding (1e-12) except where a
hand value is given to its printed digits (1e-4 relative)."""

from __future__ import annotations

import math

import pytest

from modal_tbi.codes import en1990_a2 as a2
from modal_tbi.codes import en1991_2 as ec
from modal_tbi.errors import InvalidModelError


def test_determinant_length_table_6_2():
    """One span: L.  Continuous 20-30-20 m (n = 3, k = 1.3): 1.3 x 23.33 = 30.33 m >= 30 m.
    Two equal 10 m spans: 1.2 x 10 = 12 m.  Continuous 10-40 m (n = 2): 1.2 x 25 = 30 < 40:
    the longest span, 40 m.  Six spans: k = 1.5.  Several spans not said continuous: error."""
    assert ec.determinant_length([10.0]) == 10.0 and ec.determinant_length(12.5) == 12.5
    assert ec.determinant_length([20, 30, 20], continuous=True) == pytest.approx(1.3 * 70 / 3)
    assert ec.determinant_length([10, 10], continuous=True) == pytest.approx(12.0)
    assert ec.determinant_length([10, 40], continuous=True) == 40.0
    assert ec.determinant_length([20] * 6, continuous=True) == pytest.approx(30.0)
    assert ec.determinant_length([20] * 4, continuous=True) == pytest.approx(28.0)
    with pytest.raises(InvalidModelError, match="continuous=True"):
        ec.determinant_length([10, 10])
    with pytest.raises(InvalidModelError, match="span"):
        ec.determinant_length([10, -1], continuous=True)


def test_dynamic_factors_Phi2_Phi3():
    """L_Phi = 10 m: Phi2 = 1.44 / (3.16228 - 0.2) + 0.82 = 1.30611, Phi3 = 2.16 / 2.96228 +
    0.73 = 1.45917.  Short spans reach the caps (1.67, 2.00 at 3 m: 1.44 / 1.532 + 0.82 = 1.76
    -> 1.67; 2.16 / 1.532 + 0.73 = 2.14 -> 2.00); long ones the floor 1.00 (Phi2 at 100 m:
    1.44 / 9.8 + 0.82 = 0.967 -> 1.00; Phi3 at 100 m: 0.950 -> 1.00)."""
    root = math.sqrt(10.0) - 0.2
    assert ec.dynamic_factor_Phi2(10.0) == pytest.approx(1.44 / root + 0.82, rel=1e-12)
    assert ec.dynamic_factor_Phi2(10.0) == pytest.approx(1.30611, rel=1e-5)
    assert ec.dynamic_factor_Phi3(10.0) == pytest.approx(1.45917, rel=1e-5)
    assert ec.dynamic_factor_Phi2(3.0) == 1.67 and ec.dynamic_factor_Phi3(3.0) == 2.0
    assert ec.dynamic_factor_Phi2(100.0) == 1.0 and ec.dynamic_factor_Phi3(100.0) == 1.0


def test_irregularity_factor_annex_c():
    """L_Phi = 10 m, n0 = 9.69 Hz, 300 km/h (alpha = 1): (1/100) [56 e^-1 + 50 (0.21125)
    e^-0.25] = (20.6014 + 8.2261) / 100 = 0.28828.  At 11 m/s alpha = 0.5 halves it.  A
    negative bracket (low n0, long span) gives 0."""
    assert ec.irregularity_factor(10.0, 9.69, 300 / 3.6) == pytest.approx(0.28828, rel=1e-4)
    half = ec.irregularity_factor(10.0, 9.69, 11.0)
    assert half == pytest.approx(0.5 * ec.irregularity_factor(10.0, 9.69, 22.0), rel=1e-12)
    # L = 30 m, n0 = 1 Hz: 56 e^-9 + 50 (30/80 - 1) e^-2.25 = 0.0070 - 3.294 < 0
    assert ec.irregularity_factor(30.0, 1.0, 50.0) == 0.0
    with pytest.raises(InvalidModelError, match="n0_hz"):
        ec.irregularity_factor(10.0, 0.0, 50.0)


def test_sleeper_distribution_and_hslm_b_family():
    """6.3.6.1: 25 / 50 / 25 % at -a, 0, +a (sums to the axle load); HSLM-B: 170 kN, N 10-20,
    d 2.5-3.5 m (the range that a check envelopes)."""
    assert sum(ec.SLEEPER_SHARES) == 1.0 and ec.SLEEPER_SHARES[1] == 0.5
    assert ec.SLEEPER_SPACING_M == 0.6
    assert ec.HSLM_B_FORCE_N == 170e3
    assert ec.HSLM_B_N_RANGE == (10, 20) and ec.HSLM_B_D_RANGE_M == (2.5, 3.5)


def test_comfort_deflection_figure_a2_3():
    """Figure A2.3 as digitised: at 120 km/h the plateau 800 up to 10.2 m, 889 at 22.2 m, 600
    beyond 36.8 m; at 300 km/h and 30 m: 1400 + (30 - 24.6) / (56.2 - 24.6) x (2276 - 1400) =
    1549.70.  A speed between curves takes the next faster curve (290 -> 300 km/h).  Required
    L/delta for one span, very good comfort: 0.7 x 1549.70 = 1084.79; acceptable (b_v = 2):
    542.4 -> the floor 600; three simply supported spans (k = 1.0): 1549.70."""
    assert a2.figure_a2_3(5.0, 120) == 800.0 and a2.figure_a2_3(10.2, 100) == 800.0
    assert a2.figure_a2_3(22.2, 120) == pytest.approx(889.0)
    assert a2.figure_a2_3(40.0, 120) == 600.0
    hand = 1400 + (30 - 24.6) / (56.2 - 24.6) * (2276 - 1400)
    assert a2.figure_a2_3(30.0, 300) == pytest.approx(hand, rel=1e-12)
    assert a2.figure_a2_3(30.0, 290) == a2.figure_a2_3(30.0, 300)
    assert a2.comfort_span_to_deflection(30.0, 300) == pytest.approx(0.7 * hand, rel=1e-12)
    assert a2.comfort_span_to_deflection(30.0, 300, level="acceptable") == 600.0
    three = a2.comfort_span_to_deflection(30.0, 300, n_spans=3)
    assert three == pytest.approx(hand) and three > a2.comfort_span_to_deflection(
        30.0, 300, n_spans=3, continuous=True
    )
    for bad, match in (
        (dict(span=130.0, speed_kmh=300), "120 m"),
        (dict(span=30.0, speed_kmh=400), "350 km/h"),
    ):
        with pytest.raises(InvalidModelError, match=match):
            a2.figure_a2_3(**bad)
    with pytest.raises(InvalidModelError, match="level"):
        a2.comfort_span_to_deflection(30.0, 300, level="excellent")
