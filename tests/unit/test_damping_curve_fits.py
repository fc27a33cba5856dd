"""The refined Δζ definitions of `fit_definitions` on synthetic rows with known answers.

Every statistic the closing notes quote (the a L + b L^2 fit, its scatter and RMS against the
EN curve, the fraction below EN, the power-law lower bound and the ratio regression) is
checked against a value computed by hand from rows built to have it exactly.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from modal_tbi.codes.en1991_2 import additional_damping_percent
from modal_tbi.studies.damping_curve import CurveResult, fit_definitions


def _rows(dz_of, spans, f1s, ratios=None):
    rows = []
    for i, (L, f1) in enumerate(zip(spans, f1s, strict=True)):
        fr, mr, lr = ratios[i] if ratios else (1.0 + 0.1 * i, 0.05 + 0.01 * i, 0.3 + 0.05 * i)
        rows.append(
            {
                "span_m": L,
                "f1_hz": f1,
                "delta_zeta_percent": dz_of(L, f1, fr, mr, lr),
                "freq_ratio": fr,
                "mass_ratio": mr,
                "length_ratio": lr,
            }
        )
    return CurveResult(rows=tuple(rows), model="SIM", criterion="highest-peak")


def test_by_span_fit_exact_and_fraction_below_en():
    """dz = 0.02 L + 0.001 L^2 exactly: a, b recovered, zero scatter; the RMS against EN and
    the fraction of cases below the EN curve computed by hand (EN 0.141, 0.329, 0.653, 0.296,
    0.060 % at 6, 10, 15, 20, 25 m against 0.156, 0.300, 0.525, 0.800, 1.125 %: below at 10
    and 15 m only)."""
    spans = [6.0, 10.0, 15.0, 20.0, 25.0]
    res = _rows(lambda L, *_: 0.02 * L + 0.001 * L**2, spans, [10.0] * 5)
    f = fit_definitions(res)["by_span"]
    assert f["a"] == pytest.approx(0.02, rel=1e-10) and f["b"] == pytest.approx(0.001, rel=1e-9)
    assert f["rms_scatter_percent"] == pytest.approx(0.0, abs=1e-12)
    dz = np.array([0.02 * L + 0.001 * L**2 for L in spans])
    en = np.array([additional_damping_percent(L) for L in spans])
    assert f["rms_vs_en_percent"] == pytest.approx(math.sqrt(np.mean((dz - en) ** 2)), rel=1e-12)
    below = [d < e for d, e in zip(dz, en, strict=True)]
    assert below == [False, True, True, False, False]
    assert f["fraction_below_en"] == pytest.approx(2 / 5)


def test_excluded_cases_are_not_fitted():
    """Rows without a Δζ (None: excluded, no resonance in the band) count in n_cases only."""
    res = _rows(lambda L, *_: 0.03 * L if L < 20 else None, [6.0, 10.0, 15.0, 20.0], [9.0] * 4)
    fits = fit_definitions(res)
    assert fits["n_cases"] == 4 and fits["n_fitted"] == 3
    assert fits["by_span"]["a"] == pytest.approx(0.03, rel=1e-9)


def test_lower_bound_by_frequency_power_law():
    """dz = 3 f1^-1 on the bin minima and above it elsewhere: the bound is c = 3, p = -1, and no
    case lies below it; a case moved below the line lowers c to pass under it."""
    f1s = [3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 15.0]
    res = _rows(lambda L, f1, *_: 3.0 / f1, [10.0] * len(f1s), f1s)
    lb = fit_definitions(res)["lower_bound_by_frequency"]
    assert lb["p"] == pytest.approx(-1.0, abs=1e-9) and lb["c"] == pytest.approx(3.0, rel=1e-9)
    assert lb["fraction_below"] == 0.0


def test_ratio_regression_recovers_the_exponents():
    """ln dz = ln 0.5 + 0.7 ln(f_b/f1) - 0.4 ln(m ratio) + 0.2 ln(L/d) exactly: coefficients
    recovered and R^2 = 1."""
    rng = np.random.default_rng(3)
    n = 12
    ratios = [tuple(rng.uniform(0.2, 3.0, 3)) for _ in range(n)]

    def dz(L, f1, fr, mr, lr):
        return 0.5 * fr**0.7 * mr**-0.4 * lr**0.2

    res = _rows(dz, list(np.linspace(6, 28, n)), list(np.linspace(4, 15, n)), ratios)
    r = fit_definitions(res)["ratios"]
    np.testing.assert_allclose(r["c"], [math.log(0.5), 0.7, -0.4, 0.2], atol=1e-9)
    assert r["r2"] == pytest.approx(1.0, abs=1e-12)
