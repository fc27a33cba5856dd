"""The design check's decisions (issue 9): whether a dynamic analysis is required (EN 1991-2
6.4.4, Figure 6.9, applied conservatively), the HSLM selection (Table 6.4 as read in the domain
notes), the maintenance factors, and the axle-load distribution over three sleepers (6.3.6.1)
for trains and for LM71.

Hand values are in the docstrings; the Figure 6.10 limits at L = 10 m are 80/10 = 8 Hz and
94.76 x 10^-0.748 = 16.93 Hz.  Tolerances are rounding (1e-12) unless said."""

from __future__ import annotations

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.analysis.load_effects import lm71_static
from modal_tbi.codes import en1991_2 as ec
from modal_tbi.errors import InvalidModelError


def test_above_200_kmh_always_dynamic():
    req, path = ec.dynamic_analysis_decision(200.1, 10.0, 12.0, annex_f_limit_m=100.0)
    assert req and len(path) == 1 and "200.1 km/h > 200" in path[0]


def test_simple_span_needs_every_criterion():
    """L = 10 m, n0 = 12 Hz (within [8, 16.93]), V = 160 km/h: v/n0 = 44.44 / 12 = 3.704 m.
    Exempt only with (v/n0)_lim >= 3.704 m; without the Annex F limit: required, said why."""
    req, path = ec.dynamic_analysis_decision(160.0, 10.0, 12.0, annex_f_limit_m=3.71)
    assert not req and "3.704 m <= (v/n0)_lim = 3.71" in path[-1]
    req, path = ec.dynamic_analysis_decision(160.0, 10.0, 12.0, annex_f_limit_m=3.70)
    assert req and "3.704 m > (v/n0)_lim" in path[-1]
    req, path = ec.dynamic_analysis_decision(160.0, 10.0, 12.0)
    assert req and "Annex F" in path[-1] and "conservative" in path[-1]
    assert "within Figure 6.10's limits [8.000, 16.929]" in path[1]


def test_frequency_torsion_and_structure_branches():
    """n0 = 7.9 Hz < 8 Hz and 17 Hz > 16.93 Hz: required; n_T = 1.2 n0 exactly: required
    (the criterion is n_T > 1.2 n0), 1.21 n0 passes on to Annex F; a complex or continuous
    structure and a span outside 4-100 m: required."""
    for n0 in (7.9, 17.0):
        req, path = ec.dynamic_analysis_decision(160.0, 10.0, n0, annex_f_limit_m=99.0)
        assert req and "outside Figure 6.10" in path[-1]
    req, path = ec.dynamic_analysis_decision(
        160.0, 10.0, 12.0, torsion_hz=14.4, annex_f_limit_m=99.0
    )
    assert req and "<= 1.2 n0" in path[-1]
    req, _ = ec.dynamic_analysis_decision(160.0, 10.0, 12.0, torsion_hz=14.52, annex_f_limit_m=99.0)
    assert not req
    for structure in ("complex", "continuous"):
        req, path = ec.dynamic_analysis_decision(160.0, 10.0, 12.0, structure, annex_f_limit_m=99)
        assert req and structure in path[-1]
    req, path = ec.dynamic_analysis_decision(160.0, 3.0, 30.0, annex_f_limit_m=99.0)
    assert req and "outside Figure 6.10 (4-100 m)" in path[-1]


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(line_speed_kmh=-1.0), "line_speed_kmh"),
        (dict(structure="arch"), "structure"),
        (dict(n0_hz=0.0), "n0_hz"),
        (dict(annex_f_limit_m=-2.0), "annex_f_limit_m"),
    ],
)
def test_decision_bad_input_names_the_parameter(kwargs, name):
    args = dict(line_speed_kmh=160.0, span=10.0, n0_hz=12.0)
    args.update(kwargs)
    with pytest.raises(InvalidModelError, match=name):
        ec.dynamic_analysis_decision(**args)


def test_hslm_selection_table_6_4():
    assert ec.hslm_selection(6.9)[0] == ("HSLM-B",)
    assert ec.hslm_selection(7.0)[0] == ("HSLM-A",)
    assert ec.hslm_selection(20.0, "continuous")[0] == ("HSLM-A",)
    names, reason = ec.hslm_selection(6.5, "complex")
    assert names == ("HSLM-A", "HSLM-B") and "unverified" in reason


def test_maintenance_factors():
    """Carefully maintained: Phi2 with phi''/2; standard: Phi3 with phi'' (Annex C)."""
    assert ec.maintenance_factors(10.0) == (ec.dynamic_factor_Phi2(10.0), 0.5)
    assert ec.maintenance_factors(10.0, "standard") == (ec.dynamic_factor_Phi3(10.0), 1.0)
    with pytest.raises(InvalidModelError, match="maintenance"):
        ec.maintenance_factors(10.0, "poor")


def test_train_on_sleepers():
    """Each axle becomes 0.25 / 0.5 / 0.25 of its load at -a, 0, +a (shifted by a so the
    first force is at 0); the total load is kept; the vehicle data are dropped so that an
    interaction model refuses the train."""
    tr = mt.ice2(2)
    s = tr.on_sleepers(0.6)
    assert s.n_axles == 3 * tr.n_axles and s.total_load == pytest.approx(tr.total_load, 1e-14)
    np.testing.assert_allclose(s.axle_positions[1::3], tr.axle_positions + 0.6, atol=1e-9)
    np.testing.assert_allclose(s.axle_loads[0::3], 0.25 * tr.axle_loads)
    np.testing.assert_allclose(s.axle_loads[1::3], 0.5 * tr.axle_loads)
    assert all(v.data is None for v in s.vehicles)
    with pytest.raises(InvalidModelError, match="spacing"):
        tr.on_sleepers(2.0)  # ICE 2 bogies: 3 m axle base -> at most 1.5 m
    with pytest.raises(InvalidModelError):
        mt.simulate("erri-d214-10m", s, 50.0, model="RB2")


def test_lm71_on_sleepers_against_brute_force():
    """Midspan moment of a 10 m simply supported span under LM71 with the sleeper
    distribution (a = 0.6 m), against a brute-force search written here: the 12 forces
    (0.25/0.5/0.25 x 250 kN about each axle) and the 80 kN/m outside 3.2 m of the group
    centre, every centre on a 2 mm grid, the influence line x(L - x)/L-type closed form and
    the distributed load integrated in closed form.  The spread lowers the moment (a sharper
    peak is spread), by about 1 %."""
    L, xs, a = 10.0, 5.0, 0.6

    def eta(xi):
        xi = np.asarray(xi)
        on = (xi >= 0) & (xi <= L)
        return np.where(xi <= xs, xi * (L - xs) / L, xs * (L - xi) / L) * on

    def eta_integral(lo, hi):  # integral of eta over [lo, hi] within the span
        lo, hi = np.clip(lo, 0, L), np.clip(hi, 0, L)
        g = np.linspace(0, 1, 2001)
        xi = lo[:, None] + (hi - lo)[:, None] * g
        return np.trapezoid(eta(xi), xi, axis=1)

    offsets = (np.array([-2.4, -0.8, 0.8, 2.4])[:, None] + a * np.array([-1, 0, 1])).ravel()
    shares = np.tile([0.25, 0.5, 0.25], 4)
    c = np.arange(-4.0, L + 4.0, 2e-3)
    axles = (250e3 * shares * eta(c[:, None] + offsets)).sum(1)
    total_udl = 80e3 * eta_integral(np.array([0.0]), np.array([L]))[0]
    udl = total_udl - 80e3 * eta_integral(c - 3.2, c + 3.2)
    brute = (axles + udl).max()
    got = lm71_static("erri-d214-10m", [xs], "moment", sleepers=a)["value"][0]
    point = lm71_static("erri-d214-10m", [xs], "moment")["value"][0]
    assert got == pytest.approx(brute, rel=2e-5)  # the 2 mm centre grid and the quadratures
    assert 0.97 * point < got < point
    with pytest.raises(InvalidModelError, match="sleepers"):
        lm71_static("erri-d214-10m", [xs], "moment", sleepers=1.0)


def test_decision_boundaries():
    """The limits are inclusive where the code says "within" / "<=": V = 200 km/h is not
    "> 200"; L = 4 m and 100 m are in Figure 6.10's range (L = 4: [20, 33.62] Hz; L = 100:
    [1.541, 3.031] Hz); n0 exactly at a limit is within; v/n0 equal to (v/n0)_lim exempts.
    Small valid values (V = 0.5 km/h, n0 = 0.5 Hz, (v/n0)_lim = 0.5 m) are not errors.  Every
    path entry is a sentence with its numbers (1.2 n0 = 14.400 Hz for n0 = 12 Hz)."""
    req, path = ec.dynamic_analysis_decision(200.0, 10.0, 12.0, annex_f_limit_m=99.0)
    assert not req and path[0] == "V = 200 km/h <= 200 km/h"
    for L, n0 in ((4.0, 25.0), (100.0, 2.0)):
        assert not ec.dynamic_analysis_decision(160.0, L, n0, annex_f_limit_m=99.0)[0]
    lo, hi = ec.first_frequency_limits_hz(10.0)
    for n0 in (lo, hi):
        assert not ec.dynamic_analysis_decision(160.0, 10.0, n0, annex_f_limit_m=99.0)[0]
    ratio = 160.0 / 3.6 / 12.0
    assert not ec.dynamic_analysis_decision(160.0, 10.0, 12.0, annex_f_limit_m=ratio)[0]
    req, path = ec.dynamic_analysis_decision(0.5, 10.0, 0.5, annex_f_limit_m=0.5)
    assert req and "outside Figure 6.10" in path[-1]  # 0.5 Hz < 8 Hz
    req, path = ec.dynamic_analysis_decision(1.0, 10.0, 12.0, annex_f_limit_m=0.5)
    assert not req  # v/n0 = 0.023 m
    _, path = ec.dynamic_analysis_decision(160.0, 10.0, 12.0, torsion_hz=14.5, annex_f_limit_m=1)
    assert all(isinstance(p, str) and p for p in path)
    assert "n_T = 14.500 Hz > 1.2 n0 = 14.400 Hz" in path
    assert "assumed n_T > 1.2 n0" in ec.dynamic_analysis_decision(160.0, 10.0, 12.0)[1][2]


def test_selection_boundaries_and_messages():
    """Below 7 m (strictly) a complex structure gets HSLM-B as well; errors name the value
    and the choices."""
    assert ec.hslm_selection(7.0, "complex")[0] == ("HSLM-A",)
    assert ec.hslm_selection(6.99, "complex")[0] == ("HSLM-A", "HSLM-B")
    with pytest.raises(
        InvalidModelError,
        match=r"^structure='arch' is invalid: use one of simple, continuous, complex$",
    ):
        ec.hslm_selection(10.0, "arch")
    with pytest.raises(
        InvalidModelError,
        match=r"^maintenance='poor' is invalid: use 'careful' \(Phi2\) or 'standard' \(Phi3\)$",
    ):
        ec.maintenance_factors(10.0, "poor")
    with pytest.raises(InvalidModelError, match=r"^structure='arch' is invalid: use one of si"):
        ec.dynamic_analysis_decision(160.0, 10.0, 12.0, "arch")


def test_decision_edges_from_mutation_testing():
    """V = 0 and (v/n0)_lim = 0 are errors (both must be > 0), L = 100.5 m is outside Figure
    6.10, and the torsion branch says its numbers; messages name the fix."""
    with pytest.raises(InvalidModelError, match=r"^line_speed_kmh=0\.0 is invalid: give the line"):
        ec.dynamic_analysis_decision(0.0, 10.0, 12.0)
    with pytest.raises(InvalidModelError, match=r"^annex_f_limit_m=0\.0 is invalid: give \(v/n0\)"):
        ec.dynamic_analysis_decision(160.0, 10.0, 12.0, annex_f_limit_m=0.0)
    with pytest.raises(InvalidModelError, match=r"^n0_hz=-1\.0 is invalid: give the first natural"):
        ec.dynamic_analysis_decision(160.0, 10.0, -1.0)
    req, path = ec.dynamic_analysis_decision(160.0, 100.5, 2.0, annex_f_limit_m=99.0)
    assert req and path[-1].endswith("outside Figure 6.10 (4-100 m): dynamic analysis required")
    _, path = ec.dynamic_analysis_decision(160.0, 10.0, 12.0, torsion_hz=14.0, annex_f_limit_m=9)
    assert path[-1] == "n_T = 14.000 Hz <= 1.2 n0 = 14.400 Hz: dynamic analysis required"
    _, path = ec.dynamic_analysis_decision(160.0, 10.0, 12.0, annex_f_limit_m=9.0)
    assert path[-1].endswith(
        "(Annex F): dynamic analysis not required; the static analysis with Phi (6.4.5) covers "
        "the dynamic effects"
    )
