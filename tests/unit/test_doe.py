"""Two-level factorial designs and effect estimates (`modal_tbi.stats.doe`; domain.md section 5;
Box, Hunter & Hunter): full and fractional designs, aliases, effects, Lenth's method."""

from __future__ import annotations

import numpy as np
import pytest

from modal_tbi.errors import InvalidModelError
from modal_tbi.stats import doe as sc  # `sc`: the name these tests gave the old screening module


def test_worked_example_exact():
    """domain.md: Y00 = 26.74, Y10 = 29.29, Y01 = 25.49, Y11 = 27.92 (first index S) gives
    mu = 27.36, S = 2.49, M = -1.31, S*M = -0.06 (rounded to 2 decimals as published)."""
    X = sc.full_factorial(2)
    y = [26.74, 29.29, 25.49, 27.92]  # standard order: S alternates fastest
    e = sc.estimate_effects(X, y, ["S", "M"])
    assert round(e["mean"], 2) == 27.36 and round(e["S"], 2) == 2.49
    assert round(e["M"], 2) == -1.31 and round(e["S*M"], 2) == -0.06
    # the +-1 regression form reproduces every run exactly
    for row, yy in zip(X, y, strict=True):
        assert sc.predict(e, {"S": row[0], "M": row[1]}) == pytest.approx(yy, abs=1e-12)


def test_full_factorial_standard_order():
    X = sc.full_factorial(3)
    assert X.shape == (8, 3)
    np.testing.assert_array_equal(X[:, 0], [-1, 1, -1, 1, -1, 1, -1, 1])
    np.testing.assert_array_equal(X[:, 2], [-1, -1, -1, -1, 1, 1, 1, 1])
    assert np.allclose(X.T @ X, 8 * np.eye(3))  # orthogonal columns


def test_2_7_4_resolution_iii():
    """Textbook 2^(7-4)_III with D = AB, E = AC, F = BC, G = ABC: 16 defining words (15 + I),
    shortest of length 3; A aliased with BD, CE, FG (Box, Hunter & Hunter Table 6.2)."""
    d = sc.fractional_factorial(3, "D=AB, E=AC, F=BC, G=ABC")
    assert d.matrix.shape == (8, 7) and d.resolution == 3 and len(d.defining_relation) == 15
    assert {"ABD", "ACE", "BCF", "ABCG"} <= set(d.defining_relation)
    al = d.aliases(2)
    assert {"BD", "CE", "FG"} <= set(al["A"])
    X = d.matrix
    assert np.allclose(X.T @ X, 8 * np.eye(7))


def test_2_5_1_resolution_v():
    """2^(5-1)_V with E = ABCD: I = ABCDE; main effects aliased with 4-factor, 2-factor with
    3-factor interactions."""
    d = sc.fractional_factorial(4, {"E": "ABCD"})
    assert d.resolution == 5 and d.defining_relation == ("ABCDE",)
    al = d.aliases(2)
    assert al["A"] == ["BCDE"] and al["AB"] == ["CDE"]


def test_lenth_pse_and_significance():
    """Lenth (1989): with one large effect among small ones it is the only significant one."""
    rng = np.random.default_rng(1)
    X = sc.full_factorial(4)
    names = list("ABCD")
    y = 10 + 3.0 * X[:, 0] + 0.05 * rng.standard_normal(16)
    e = sc.estimate_effects(X, y, names)
    L = sc.lenth(e)
    assert L.significant == ("A",)
    assert 0 < L.pse < 0.2 and L.me > L.pse and L.sme > L.me


def test_log_transform_and_replicates():
    X = sc.full_factorial(2)
    y = np.exp(1 + 0.2 * X[:, 0] - 0.1 * X[:, 1])
    e = sc.estimate_effects(X, y, ["A", "B"], log=True)
    assert e["A"] == pytest.approx(0.4) and e["B"] == pytest.approx(-0.2) and abs(e["A*B"]) < 1e-12
    reps = np.column_stack([y, y * 1.0])
    assert sc.estimate_effects(X, reps, ["A", "B"])["A"] == pytest.approx(
        sc.estimate_effects(X, y, ["A", "B"])["A"]
    )
    with pytest.raises(InvalidModelError, match="positive"):
        sc.estimate_effects(X, -y, ["A", "B"], log=True)


def test_half_normal_scores_sorted():
    e = {"mean": 1.0, "A": 3.0, "B": -0.1, "A*B": 0.5}
    names, vals, q = sc.half_normal_scores(e)
    assert names == ["B", "A*B", "A"] and np.all(np.diff(vals) >= 0) and np.all(np.diff(q) > 0)


# --- issue 13: designs that used to be accepted when wrong ---


def test_generator_words_are_checked():
    """D=AAB used to give a column equal to B with a reported resolution III; a one-letter
    word, a repeated generated letter, I and two equal words are rejected the same way."""
    for bad, phrase in [
        ("D=AAB", "a letter repeats"),
        ("D=B", "confounded main effects"),
        ("D=AB, D=AC", "generated twice"),
        ("I=AB", "identity"),
        ("D=AB, E=AB", "resolution II"),
        ("C=AB", "is a base factor"),
        ("D=AE", "is not a base factor"),
    ]:
        with pytest.raises(InvalidModelError, match=phrase):
            sc.fractional_factorial(3, bad)
    d = sc.fractional_factorial(3, "d = ab")  # lower case is read as upper case
    assert d.generators == {"D": "AB"} and d.resolution == 3


def test_log_must_be_a_boolean():
    X = sc.full_factorial(2)
    with pytest.raises(InvalidModelError, match="log='false'"):
        sc.estimate_effects(X, [1.0, 2.0, 3.0, 4.0], ["A", "B"], log="false")


def test_lenth_with_zero_pse_reports_nothing_significant():
    """More than half the effects exactly zero: PSE = ME = 0 used to make every non-zero
    effect 'significant'."""
    L = sc.lenth({"mean": 1.0, "A": 2.0, "B": 0.0, "A*B": 0.0})
    assert L.pse == 0 and L.me == 0 and L.significant == ()
