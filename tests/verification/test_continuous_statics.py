"""Static influence lines of continuous beams and the design check on them (issues 9 and 12).

References: the closed forms of one span (x (L - xi) / L etc., `bridges.statics` for one span:
a separate implementation, 8 equations per load), the spring-supported one-span solver for a
one-span continuous beam on springs, and the two-span textbook results (e.g. Roark's Formulas,
continuous beams): the inner-support moment under P at a in span 1, -P a (L^2 - a^2) / (4 L^2),
and the deflection under P at midspan of span 1, 23 P L^3 / (1536 EI).  Both implementations
are exact for point loads (cubics): tolerances are rounding (1e-10 relative)."""

from __future__ import annotations

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.analysis.load_effects import lm71_static
from modal_tbi.bridges.statics import deflection_lines, influence_lines
from modal_tbi.codes import en1990_a2 as a2
from modal_tbi.codes import en1991_2 as ec
from modal_tbi.units import KMH

L, EI, MU = 10.0, 3.8e9, 1e4


def _all(bridge, x, xi):
    return (*influence_lines(bridge, x, xi), *deflection_lines(bridge, x, xi))


def test_one_span_equals_the_single_span_solvers():
    xi = np.union1d(np.linspace(0, L, 801), [2.5, 5.0, 7.3])
    x = [0.0, 2.5, 5.0, 7.3, L]
    for a, b in zip(
        _all(mt.ContinuousBeam([L], EI, MU), x, xi),
        _all(mt.SimplySupportedBeam(L, EI, MU), x, xi),
        strict=True,
    ):
        np.testing.assert_allclose(a, b, atol=1e-10 * np.abs(b).max())
    left, right = mt.Support(k_v=2e9, k_phi=5e8), mt.Support(k_v=1e9, k_phi=0.0)
    springs = mt.SpringSupportedBeam(L, EI, MU, left=left, right=right)
    cont = mt.ContinuousBeam([L], EI, MU, supports=[left, right])
    for a, b in zip(_all(cont, x, xi), _all(springs, x, xi), strict=True):
        np.testing.assert_allclose(a, b, atol=1e-9 * np.abs(b).max())


def test_two_span_closed_forms():
    beam = mt.ContinuousBeam([L, L], EI, MU)
    a = np.array([1.0, 3.0, 5.0, 8.5])
    M, _ = influence_lines(beam, [L], a)
    np.testing.assert_allclose(M[0], -a * (L**2 - a**2) / (4 * L**2), rtol=1e-10)
    w, _ = deflection_lines(beam, [0.5 * L], [0.5 * L])
    assert w[0, 0] == pytest.approx(23 * L**3 / (1536 * EI), rel=1e-10)
    # the shear just left of the inner support under P = 1 at a = 5 m: R_A - 1, with the
    # end reaction R_A = (L - a) / L + M_B / L = 0.5 - 0.09375
    _, V = influence_lines(beam, [L], [5.0])
    assert V[0, 0] == pytest.approx(0.5 - 0.9375 / L - 1.0, rel=1e-10)


def test_mode_acceleration_at_the_inner_support():
    """Two 10 m spans, ICE 2 at 300 km/h: the mode-acceleration hogging moment over the inner
    support with the EN modes is within 1 % of a 60-mode plain summation (and the plain
    summation with the EN modes is further off)."""
    beam = mt.ContinuousBeam([L, L], EI, MU, damping_ratio=0.01)
    v = [300.0 * KMH]
    ma = mt.load_effects(beam, "ICE2", v, sections=[L]).moment[0, 0, 0]
    plain = mt.load_effects(beam, "ICE2", v, sections=[L], summation="modal").moment[0, 0, 0]
    ref = mt.load_effects(
        beam, "ICE2", v, sections=[L], n_modes=60, summation="modal", history_samples_per_period=8
    ).moment[0, 0, 0]
    assert abs(ma / ref - 1) < 0.01
    assert abs(plain / ref - 1) > abs(ma / ref - 1)


def test_check_on_a_continuous_beam():
    """Two continuous 10 m spans at 250 km/h: structure "continuous" (dynamic analysis
    required, HSLM-A), L_Phi = 1.2 x 10 = 12 m (Table 6.2), sections at both midspans and the
    inner support, the comfort factor k = 0.7 of two continuous spans, no Delta zeta."""
    beam = mt.ContinuousBeam([L, L], EI, MU, damping_ratio=0.01, name="two-span")
    r = mt.check(beam, 250.0 * KMH, speed_step=10.0 * KMH, refine=False)
    assert r.inputs["structure"] == "continuous" and r.dynamic_analysis_required
    assert r.L_Phi_m == pytest.approx(12.0) and r.Phi2 == pytest.approx(ec.dynamic_factor_Phi2(12))
    assert r.load_models == ("HSLM-A", "LM71") and r.delta_zeta_percent == 0.0
    assert r.inputs["sections_m"] == [5.0, 10.0, 15.0]
    comfort = r.governing("comfort_deflection")
    ratio = a2.comfort_span_to_deflection(L, 250.0, n_spans=2, continuous=True)
    assert comfort.limit == pytest.approx(L / ratio * 1e3)
    moments = [c for c in r.checks if c.check == "dynamic_factor_moment"]
    assert sorted(c.x_m for c in moments) == [5.0, 10.0, 15.0]
    hog = next(c for c in moments if c.x_m == 10.0)
    lm = abs(lm71_static(beam, [10.0], "moment")["value"][0])
    assert hog.limit == pytest.approx(r.Phi2 * lm / 1e3, rel=1e-12)
    # no deflection check over the rigid support (its LM71 deflection is 0)
    assert all(c.x_m != 10.0 for c in r.checks if c.check == "dynamic_factor_deflection")
