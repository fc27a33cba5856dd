"""Bending moments and shears (`modal_tbi.load_effects`, issue 9): the static influence lines
against textbook closed forms, the slow passage, and the mode-acceleration method's convergence
against plain modal summation with many modes.

References: the simply supported and clamped-clamped beam under a point load (closed forms,
to rounding 1e-12), the same influence lines summed by hand over a train (written here), and a
50-mode plain modal summation (the converged moment, to the sampling's 1e-4)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.bridges.statics import influence_lines
from modal_tbi.units import KMH

L, EI, MU = 10.0, 3.80312e9, 1.0e4


def test_influence_lines_simply_supported_and_clamped():
    """Simply supported: M(x; xi) = x (L - xi) / L (x <= xi), V = R_A = (L - xi) / L left of
    the load and R_A - 1 right of it; PL/4 at midspan.  Clamped both ends (k_phi = inf): end
    moments -a b^2 / L^2 and -a^2 b / L^2, 2 a^2 b^2 / L^3 under the load."""
    ss = mt.SimplySupportedBeam(L, EI, MU, 0.01)
    x = np.array([2.0, 5.0, 8.0])
    xi = np.array([1.0, 5.0, 7.0])
    M, V = influence_lines(ss, x, xi)
    X, XI = np.meshgrid(x, xi, indexing="ij")
    want_M = np.where(X <= XI, X * (L - XI) / L, XI * (L - X) / L)
    want_V = np.where(X <= XI, (L - XI) / L, (L - XI) / L - 1.0)
    np.testing.assert_allclose(M, want_M, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(V, want_V, rtol=1e-12, atol=1e-12)
    assert M[1, 1] == pytest.approx(L / 4, rel=1e-12)
    cc = mt.SpringSupportedBeam(
        L, EI, MU, 0.01, left=mt.Support(k_phi=math.inf), right=mt.Support(k_phi=math.inf)
    )
    a, b = 3.0, 7.0
    M, _ = influence_lines(cc, [0.0, 10.0, 3.0], [a])
    np.testing.assert_allclose(
        M.ravel(), [-a * b**2 / L**2, -(a**2) * b / L**2, 2 * a**2 * b**2 / L**3], rtol=1e-10
    )


def test_soft_rotational_springs_approach_the_simply_supported_lines():
    """A portal-frame span with k_phi -> 0 tends to the simply supported lines; a very stiff
    one to the clamped (continuity of the spring formulation)."""
    soft = mt.SpringSupportedBeam(
        L, EI, MU, left=mt.Support(k_phi=1e-3), right=mt.Support(k_phi=1e-3)
    )
    ss = mt.SimplySupportedBeam(L, EI, MU)
    M1, V1 = influence_lines(soft, [5.0], [4.0])
    M0, V0 = influence_lines(ss, [5.0], [4.0])
    np.testing.assert_allclose([M1, V1], [M0, V0], rtol=1e-9)
    stiff = mt.SpringSupportedBeam(
        L, EI, MU, left=mt.Support(k_phi=1e15), right=mt.Support(k_phi=1e15)
    )
    M2, _ = influence_lines(stiff, [0.0], [3.0])
    assert M2[0, 0] == pytest.approx(-3.0 * 49.0 / 100.0, rel=1e-5)


def test_mechanism_is_refused():
    """No vertical support at either end: a one-line error, no silent numbers."""
    free = mt.SpringSupportedBeam(L, EI, MU, left=mt.Support(k_v=0.0), right=mt.Support(k_v=0.0))
    with pytest.raises(mt.InvalidModelError, match="mechanism"):
        influence_lines(free, [5.0], [3.0])


def test_static_maximum_of_a_train_is_the_influence_line_sum():
    """Static maximum under ICE 2's first 3 vehicles at 2.5 and 5 m: the largest over train
    positions of sum_j P_j M(x; s - a_j), evaluated here independently on a 1 mm position grid
    plus the axle-at-section positions; and PL/4 for one 100 kN axle."""
    r1 = mt.load_effects("erri-d214-10m", mt.regular_train(1, 1.0, 100e3), [10.0])
    assert r1.moment_static[0, 0] == pytest.approx(100e3 * L / 4, rel=1e-12)
    tr = mt.Train("ICE2-3", mt.ice2().vehicles[:3])
    r = mt.load_effects("erri-d214-10m", tr, [20.0], sections=[2.5, 5.0])
    a, P = tr.axle_positions, tr.axle_loads
    for i, x in enumerate((2.5, 5.0)):
        s = np.union1d(np.arange(0, a[-1] + L, 1e-3), a + x)
        xi = s[:, None] - a[None, :]
        on = (xi >= 0) & (xi <= L)
        m = np.where(xi >= x, x * (L - xi) / L, xi * (L - x) / L) * P * on
        assert r.moment_static[0, i] == pytest.approx(m.sum(1).max(), rel=1e-12)


def test_walking_speed_gives_no_dynamic_factor():
    """phi'_dyn -> 0 as v -> 0 (6.4.6.5: y_stat is the slow passage).  What remains is the
    modes' damping lag and inertia (q'' + 2 zeta w q') / w^2: measured for one axle on the 10 m
    beam at midspan +9.1e-6 / -6.4e-5 (moment, 0.5 / 1 m/s) and -1.6e-5 / -2.9e-6 (shear,
    taken just as the axle reaches the section); tolerances 1e-4 and 2e-4 for the moment,
    5e-5 for the shear.  A dynamic factor from a wrong static value (e.g. the moment's kink
    missed by the sampling) would be ~1e-3 here."""
    r = mt.load_effects("erri-d214-10m", mt.regular_train(1, 1.0, 100e3), [0.5, 1.0])
    phi_m, phi_v = r.dynamic_factor("moment")[0, :, 0], r.dynamic_factor("shear")[0, :, 0]
    assert abs(phi_m[0]) < 1e-4 and abs(phi_m[1]) < 2e-4
    assert np.all(np.abs(phi_v) < 5e-5)


def test_mode_acceleration_converges_with_three_modes():
    """ICE 2 at its MF resonance on the ERRI 10 m beam (307.17 km/h): the mode-acceleration
    moment at midspan with 3 modes is within 1 % of a 50-mode plain summation (measured
    1.0e-4), and plain summation with 3 modes is worse (measured +0.96 %); with 10 modes the
    mode-acceleration result moves by 3e-5 (converged)."""
    v = [307.17 * KMH]
    ma3 = mt.load_effects("erri-d214-10m", "ICE2", v, n_modes=3).moment[0, 0, 0]
    ma10 = mt.load_effects("erri-d214-10m", "ICE2", v, n_modes=10).moment[0, 0, 0]
    plain3 = mt.load_effects("erri-d214-10m", "ICE2", v, n_modes=3, summation="modal").moment[
        0, 0, 0
    ]
    plain50 = mt.load_effects(
        "erri-d214-10m", "ICE2", v, n_modes=50, summation="modal", history_samples_per_period=8
    ).moment[0, 0, 0]
    assert abs(ma3 / plain50 - 1) < 0.01
    assert abs(plain3 / plain50 - 1) > 3 * abs(ma3 / plain50 - 1)
    assert abs(ma10 / ma3 - 1) < 1e-3


def test_result_summary_and_bad_input():
    """to_dict: per section the envelope over trains and speeds (kN m, kN), its static value
    and phi'_dyn = max / static - 1; bad parameters are one-line errors naming them."""
    tr = mt.Train("ICE2-3", mt.ice2().vehicles[:3])
    r = mt.load_effects("erri-d214-10m", tr, np.array([200.0, 300.0]) * KMH, sections=[5.0])
    d = r.to_dict()
    (row,) = d["moment"]
    iv = int(np.argmax(r.moment[0, :, 0]))
    assert row["max_kNm"] == pytest.approx(r.moment[0, iv, 0] / 1e3)
    assert row["phi_dyn"] == pytest.approx(r.moment[0, iv, 0] / r.moment_static[0, 0] - 1)
    assert (
        row["speed_kmh"] == pytest.approx([200.0, 300.0][iv])
        and d["summation"] == "mode-acceleration"
    )
    for kw, match in (
        (dict(summation="fem"), "summation="),
        (dict(history_samples_per_period=4), "history_samples_per_period="),
    ):
        with pytest.raises(mt.InvalidModelError, match=match):
            mt.load_effects("erri-d214-10m", tr, [50.0], **kw)
    with pytest.raises(mt.InvalidModelError, match="quantity="):
        r.dynamic_factor("torsion")


def test_one_fast_axle_against_the_closed_form():
    """One 100 kN axle at 250 m/s on the 10 m beam with 10 % damping (a mathematical case:
    its maximum comes after it leaves the span, alpha = v / (2 f1 L) = 1.3, so the free
    vibration's search is exercised):
    the largest midspan moment of both methods against the closed form of Frýba's single
    moving force (tests/references/moving_force.py, 3 modes, 0.2 us samples, the static
    moment P x (L - vt) / L written here).  The package samples 20 times per period of f3:
    measured 3.9e-5 low for both (the peak is in the free vibration, where the two sums are
    the same); tolerance 1e-3.  At 10 % damping the term 2 zeta w q' of the mode-acceleration
    sum moves this peak by 2.2 %."""
    from tests.references.moving_force import single_force_closed_form

    zeta, P, v, x = 0.10, 100e3, 250.0, 5.0
    beam = mt.SimplySupportedBeam(L, EI, MU, zeta)
    t = np.arange(0.0, L / v + 3 / 9.687, 2e-7)
    n = np.arange(1, 4)
    w = (n * np.pi / L) ** 2 * np.sqrt(EI / MU)
    d2phi = -((n * np.pi / L) ** 2) * np.sin(n * np.pi * x / L)
    q = np.array([single_force_closed_form(t, k, P, v, zeta) for k in n])  # (3, 3, n_t)
    plain = -EI * np.einsum("n,nt->t", d2phi, q[:, 0])
    xi = v * t
    static = np.where(xi <= L, np.where(xi >= x, P * x * (L - xi) / L, P * xi * (L - x) / L), 0.0)
    ma = static + EI * np.einsum("n,nt->t", d2phi / w**2, q[:, 2] + 2 * zeta * w[:, None] * q[:, 1])
    assert np.argmax(np.abs(plain)) > np.searchsorted(t, L / v)  # the peak is after the exit
    one = mt.regular_train(1, 1.0, P)
    for method, ref in (("modal", plain), ("mode-acceleration", ma)):
        r = mt.load_effects(beam, one, [v], sections=[x], n_modes=3, summation=method)
        assert r.moment[0, 0, 0] == pytest.approx(np.abs(ref).max(), rel=1e-3), method


def test_lm71_static_effects_against_hand_integration():
    """LM71 (EN 1991-2 6.3.2: 4 x 250 kN at 1.6 m, 80 kN/m beyond 0.8 m of the outer axles) on
    the simply supported 10 m beam, the group centred (the extreme for midspan, by symmetry):
    axles at 2.6, 4.2, 5.8, 7.4 m and the distributed load on 0-1.8 m and 8.2-10 m, summed here
    with the textbook influence lines and scipy's quad (deflection); the midspan moment's
    extreme by brute force over group positions (1 mm) with the exact integral of its line;
    and the end rotation (its extreme puts the group nearer the support: the package's maximum
    over positions is at least the centred value).  Tolerance 1e-6 (trapezoidal rule on 4001
    points; measured 4e-9 for the deflection).  alpha scales linearly."""
    from scipy.integrate import quad

    from modal_tbi.analysis.load_effects import lm71_static

    beam = mt.SimplySupportedBeam(L, EI, MU)
    x = 5.0

    def w(a):  # deflection at x under a unit load at a
        if a <= x:
            return a * (L - x) * (2 * L * x - x * x - a * a) / (6 * EI * L)
        b, xx = L - a, L - x
        return b * x * (2 * L * xx - xx * xx - b * b) / (6 * EI * L)

    def m(a):  # moment at x
        return a * (L - x) / L if a <= x else x * (L - a) / L

    def rot(a):  # rotation at the left end (positive: dw/dx)
        b = L - a
        return b * (L * L - b * b) / (6 * EI * L)

    pts = [2.6, 4.2, 5.8, 7.4]

    def lm71(f):
        return 250e3 * sum(f(a) for a in pts) + 80e3 * (quad(f, 0, 1.8)[0] + quad(f, 8.2, L)[0])

    got_w = lm71_static(beam, [x], "deflection")
    assert got_w["value"][0] == pytest.approx(lm71(w), rel=1e-6)
    assert got_w["group_centre_m"][0] == pytest.approx(5.0)

    # the moment's extreme has an axle at the section (its influence line's kink), not the
    # centred group: brute force over group positions with the exact integral of the line
    def m_int(a):  # antiderivative of m
        a = np.clip(a, 0.0, L)
        return np.where(
            a <= x,
            (L - x) / L * a**2 / 2,
            (L - x) / L * x**2 / 2 + x / L * (L * (a - x) - (a**2 - x**2) / 2),
        )

    c = np.union1d(np.arange(-2.4, L + 2.4, 1e-3), x - np.array(pts) + 5.0)
    axles = sum(
        250e3 * np.vectorize(lambda a: m(a) if 0 <= a <= L else 0.0)(c + o)
        for o in (-2.4, -0.8, 0.8, 2.4)
    )
    udl = 80e3 * (m_int(L) - (m_int(c + 3.2) - m_int(c - 3.2)))
    best_m = float((axles + udl).max())
    assert best_m > lm71(m)  # the centred group is not the extreme for the moment
    assert lm71_static(beam, [x], "moment")["value"][0] == pytest.approx(best_m, rel=1e-6)
    assert lm71_static(beam, [0.0], "rotation")["value"][0] >= lm71(rot) * (1 - 1e-6)
    assert lm71_static(beam, [x], "deflection", alpha=1.33)["value"][0] == pytest.approx(
        1.33 * lm71(w), rel=1e-6
    )
    with pytest.raises(mt.InvalidModelError, match="quantity="):
        lm71_static(beam, [x], "torsion")


def test_deflection_against_the_exact_moving_force_sweep():
    """The mode-acceleration midspan deflection against the exact moving-force solution of
    `sweep` (an independent path: closed-form modal response, its maximum searched in time),
    ICE 2 on the ERRI 10 m beam at 200 km/h and at the resonance 307.17 km/h: within 2e-3
    (the samples: 20 per period of the highest mode; measured 9e-4 and 3e-4).  The static
    deflection is the influence-line maximum: for one axle of 100 kN at midspan
    P L^3 / (48 EI) = 100e3 x 1000 / (48 x 3.80312e9) = 0.5478 mm; at walking speed
    phi'_dyn -> 0 (measured 1e-5 at 0.5 m/s)."""
    v = np.array([200.0, 307.17]) * KMH
    le = mt.load_effects("erri-d214-10m", "ICE2", v)
    exact = mt.sweep("erri-d214-10m", "ICE2", v).results["MF"].displacement[0, 0]
    np.testing.assert_allclose(le.deflection[0, :, 0], exact, rtol=2e-3)
    one = mt.load_effects("erri-d214-10m", mt.regular_train(1, 1.0, 100e3), [0.5])
    assert one.deflection_static[0, 0] == pytest.approx(100e3 * 1e3 / (48 * 3.80312e9), 1e-9)
    assert abs(one.dynamic_factor("deflection")[0, 0, 0]) < 1e-4
    assert "deflection" in one.to_dict() and one.to_dict()["deflection"][0]["static_mm"] > 0


def test_end_rotation_static_and_slow():
    """End rotation of a simply supported span under one moving axle: the largest static
    value, P a (L - a)(2L - a) / (6 L EI) at a = L (1 - 1/sqrt(3)), is
    P L^2 / (9 sqrt(3) EI) = 0.06415 P L^2 / EI (for 100 kN on the 10 m beam: 0.16868 mrad;
    the sampling of the positions: 1e-6); at walking speed phi'_dyn -> 0 (measured 1.1e-5)."""
    one = mt.load_effects("erri-d214-10m", mt.regular_train(1, 1.0, 100e3), [0.5], sections=[0.0])
    exact = 100e3 * 100.0 / (9 * math.sqrt(3) * 3.80312e9)
    assert one.rotation_static[0, 0] == pytest.approx(exact, rel=1e-6)
    assert abs(one.dynamic_factor("rotation")[0, 0, 0]) < 1e-4
