"""Series of independent decks (issue 12, second part): `SpanSeries`.

References: a one-deck series is the deck (same modes, same responses, to rounding); the
modes of a series are the union of its decks' modes, each zero off its deck, each deck keeping
its own EN 1991-2 cut-off; with moving forces each deck is its own modal problem, so the
exact MF response on deck 2 equals that of deck 2 alone (the train's positions shifted; the
closed-form solution: 1e-9); the interaction models carry the vehicles' state from deck to
deck: the fixed-step path against solve_ivp (restarted at every wheel entry and exit with the
vehicle state continuous) within the package's 0.5 %; the mode-acceleration moments on deck 2
against deck 2 alone (the sampling grids differ: 1e-5)."""

from __future__ import annotations

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.errors import InvalidModelError
from modal_tbi.units import KMH

D1 = mt.SimplySupportedBeam(10.0, 3.8e9, 1e4, 0.01, name="d1")
D2 = mt.SimplySupportedBeam(12.0, 5e9, 1.1e4, 0.015, name="d2")
V = np.array([200.0, 280.0, 340.0]) * KMH


def test_one_deck_series_is_the_deck():
    s = mt.SpanSeries([D1])
    a, b = s.modes(), D1.modes()
    np.testing.assert_allclose(a.f, b.f, rtol=1e-14)
    np.testing.assert_allclose(a.modal_mass, b.modal_mass, rtol=1e-14)
    x = np.linspace(0, 10, 11)
    np.testing.assert_allclose(a.phi(x), b.phi(x), atol=1e-14)
    for m in ("MF", "RB2"):
        ra = mt.sweep(s, "ICE2", V, models=(m,)).results[m].acceleration
        rb = mt.sweep(D1, "ICE2", V, models=(m,)).results[m].acceleration
        np.testing.assert_allclose(ra, rb, rtol=1e-10)


def test_modes_are_the_union_of_the_decks():
    s = mt.SpanSeries([D1, D2, D1])
    ms = s.modes()
    own = np.sort(np.concatenate([D1.modes().f, D2.modes().f, D1.modes().f]))
    np.testing.assert_allclose(ms.f, own, rtol=1e-12)  # each deck with its own EN cut-off
    ends = s.support_positions
    for i in range(ms.n_modes):
        on = [
            np.abs(ms.phi(np.linspace(a, b, 101))[i]).max()
            for a, b in zip(ends[:-1], ends[1:], strict=True)
        ]
        assert sorted(on)[-1] == pytest.approx(1.0) and sorted(on)[-2] == 0.0


def test_moving_forces_deck_by_deck():
    s = mt.SpanSeries([D1, D2])
    r = mt.sweep(s, "ICE2", V, points=[16.0], fmax=100.0).results["MF"]
    alone = mt.sweep(D2, "ICE2", V, points=[6.0], fmax=100.0).results["MF"]
    np.testing.assert_allclose(r.acceleration, alone.acceleration, rtol=1e-9)
    np.testing.assert_allclose(r.displacement, alone.displacement, rtol=1e-9)


def test_vehicles_carry_their_state_from_deck_to_deck():
    s = mt.SpanSeries([D1, D1])
    x = [15.0]  # the second deck's midspan
    tr = mt.Train("ICE2-1", mt.ice2().vehicles[:1])  # the power car alone (the cost of ivp)
    fixed = mt.simulate(s, tr, 300 * KMH, model="RB2", points=x)
    ivp = mt.simulate(s, tr, 300 * KMH, model="RB2", points=x, method="ivp")
    assert fixed.peak_acceleration.value == pytest.approx(ivp.peak_acceleration.value, rel=5e-3)


def test_load_effects_on_the_second_deck():
    s = mt.SpanSeries([D1, D2])
    f = float(s.modes().f.max())
    a = mt.load_effects(s, "ICE2", V, sections=[16.0]).moment
    b = mt.load_effects(D2, "ICE2", V, sections=[6.0], fmax=f).moment
    np.testing.assert_allclose(a, b, rtol=1e-5)


def test_bad_input():
    with pytest.raises(InvalidModelError, match="decks"):
        mt.SpanSeries([])
    with pytest.raises(InvalidModelError, match="decks"):
        mt.SpanSeries([mt.ContinuousBeam([10, 10], 1e9, 1e4)])
    with pytest.raises(InvalidModelError, match="bridge"):
        mt.check(mt.SpanSeries([D1, D2]), 250.0 * KMH)


def test_series_toml(tmp_path):
    """type = "series": catalogue names, a file relative to the series file, and an inline
    table; the decks are those bridges; a continuous deck or a stray field is a data error."""
    (tmp_path / "d2.toml").write_text(
        'name = "d2"\ntype = "simply-supported"\nspan_m = 12.0\nEI_Nm2 = 5e9\n'
        "mass_kg_per_m = 1.1e4\ndamping_percent = 1.5\n"
    )
    p = tmp_path / "series.toml"
    p.write_text(
        'name = "three"\ntype = "series"\ndecks = ["erri-d214-10m", "d2.toml"]\nsource = "test"\n'
    )
    s = mt.load_bridge(p)
    assert isinstance(s, mt.SpanSeries) and s.spans == (10.0, 12.0) and s.name == "three"
    assert s.decks[1] == D2.__class__(12.0, 5e9, 1.1e4, 0.015, name="d2")
    inline = tmp_path / "inline.toml"
    inline.write_text(
        'type = "series"\n[[decks]]\ntype = "simply-supported"\nspan_m = 10.0\n'
        "EI_Nm2 = 3.80312e9\nmass_kg_per_m = 1e4\ndamping_percent = 1.0\n"
        '[[decks]]\ntype = "simply-supported"\nspan_m = 12.0\nEI_Nm2 = 5e9\n'
        "mass_kg_per_m = 1.1e4\ndamping_percent = 1.5\n"
    )
    s2 = mt.load_bridge(inline)
    np.testing.assert_allclose(s2.modes().f, s.modes().f, rtol=1e-12)
    bad = tmp_path / "bad.toml"
    bad.write_text('type = "series"\ndecks = ["sbd-three-span"]\n')
    with pytest.raises(mt.DataFileError, match="single span"):
        mt.load_bridge(bad)
    bad.write_text('type = "series"\ndecks = ["erri-d214-10m"]\nspan_m = 3\n')
    with pytest.raises(mt.DataFileError, match="not for type"):
        mt.load_bridge(bad)
