"""The speed refinement's search (`analysis.refine`) on synthetic curves, and its contract in
`sweep`, `SweepResult`, the JSON document and the CLI (issue 11)."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.analysis import refine as rf
from modal_tbi.cli import main
from modal_tbi.solvers.peaks import PeakResult

KMH = 3.6
TOL = rf.SPEED_TOL_KMH / KMH


def _fake(f):
    """An `evaluate` whose acceleration at the one output point is f(v) (displacement f/10)."""
    calls = []

    def evaluate(v):
        calls.append(np.asarray(v).size)
        y = f(np.asarray(v, dtype=float))[:, None]
        z = np.zeros_like(y)
        return PeakResult(
            acceleration=y, displacement=y / 10, acceleration_time=z, displacement_time=z
        )

    return evaluate, calls


def _run(f, v, candidates=(), threshold=rf.THRESHOLD):
    candidates = np.asarray(candidates, dtype=float)
    evaluate, calls = _fake(f)
    grid = evaluate(v)
    calls.clear()
    cvs = rf.curves(np.array([5.0]), None)
    found, evals = rf.refine(
        evaluate, v, grid, cvs, np.array([5.0]), "T", candidates, threshold=threshold
    )
    return [p for p in found if p.quantity == "acceleration"], calls


def lorentz(v0, w, h=1.0):
    return lambda v: h / (1 + ((v - v0) / w) ** 2)


def test_sharp_peak_between_grid_speeds_is_located():
    """A peak of half-width 0.5 km/h at 307.173 km/h, grid 5 km/h: located to 0.01 km/h and
    1e-4, in a few batched calls (one solver call per iteration)."""
    v0 = 307.173 / KMH
    f = lorentz(v0, 0.5 / KMH)
    v = np.arange(150, 351, 5.0) / KMH
    found, calls = _run(f, v)
    top = max(found, key=lambda p: p.value)
    assert abs(top.speed - v0) <= TOL
    assert top.value == pytest.approx(1.0, rel=1e-4)
    assert top.value >= f(np.array([top.grid_speed]))[0]
    assert top.converged and len(calls) <= rf.MAX_ITER


def test_two_peaks_inside_one_bracket_are_both_located():
    """Two humps 1.8 km/h apart inside one 2 km/h grid bracket (as HSLM-A3 on the ERRI 10 m
    beam near 348 km/h): the first fill shows both and each gets its bracket."""
    f1, f2 = lorentz(347.7 / KMH, 0.4 / KMH, 1.0), lorentz(349.5 / KMH, 0.4 / KMH, 1.02)

    def f(v):
        return np.maximum(f1(v), f2(v))

    v = np.arange(340.0, 356.0, 2.0) / KMH
    found, _ = _run(f, v)
    speeds = sorted(p.speed * KMH for p in found)
    assert any(abs(s - 347.7) < 0.01 for s in speeds)
    assert any(abs(s - 349.5) < 0.01 for s in speeds)


def test_maximum_at_the_range_end_stays_there():
    """A curve rising to the last speed: the maximum is the last grid value (an edge)."""
    v = np.arange(150, 351, 5.0) / KMH
    found, _ = _run(lambda x: x, v)
    assert len(found) == 1 and found[0].speed == v[-1] and found[0].value == v[-1]


def test_hidden_peak_at_a_resonance_candidate_is_found():
    """A narrow peak between two grid speeds on a rising flank (a 'shoulder': no grid local
    maximum): found only through the resonance candidate there; without it, missed."""
    v0 = 340.4 / KMH
    hidden = lorentz(v0, 0.3 / KMH, 3.0)

    def g(v):
        return np.maximum(v * (2.0 / (350 / KMH)), hidden(v))

    v = np.arange(150, 351, 5.0) / KMH
    without, _ = _run(g, v)
    assert all(abs(p.speed - v0) > 1 / KMH for p in without)
    found, _ = _run(g, v, candidates=[340.3 / KMH])
    top = max(found, key=lambda p: p.value)
    assert abs(top.speed - v0) <= TOL and top.value == pytest.approx(3.0, rel=1e-4)


def test_threshold_selects_the_maxima_refined():
    """Two separate broad peaks (half-width 10 km/h), 1.0 and 0.5: the default threshold (0.9)
    refines the top one only (the lower one's grid value and rise stay far below 0.9);
    threshold 0 refines both."""

    def f(v):
        return lorentz(200 / KMH, 10 / KMH, 0.5)(v) + lorentz(300 / KMH, 10 / KMH, 1.0)(v)

    v = np.arange(150, 351, 2.5) / KMH
    top, _ = _run(f, v)
    both, _ = _run(f, v, threshold=0.0)
    assert [round(p.speed * KMH) for p in top] == [300]
    assert [round(p.speed * KMH) for p in both] == [200, 300]


def test_vertex_of_three_points():
    """The refinement's parabola through three unequally spaced speeds (`_numeric`)."""
    from modal_tbi._numeric import parabola_vertex

    x = np.array([1.0, 2.0, 4.0])
    y = -((x - 2.3) ** 2) + 5.0
    xv, yv = parabola_vertex(x, y)
    assert xv == pytest.approx(2.3) and yv == pytest.approx(5.0)
    flat = parabola_vertex(x, np.array([1.0, 1.0, 1.0]))
    assert flat == (2.0, 1.0)


def test_resonance_speeds_of_a_train():
    """d f_n / k inside the range: ICE 2 (d = 26.4 m) on the ERRI 10 m beam includes
    26.4 * f1 / 3 (the 307 km/h resonance)."""
    s = mt.analysis.setup("erri-d214-10m", mt.AnalysisOptions())
    c = rf.resonance_speeds(mt.ice2(), s.modes, 150 / KMH, 350 / KMH)
    assert np.any(np.isclose(c, 26.4 * s.modes.f[0] / 3))
    assert np.all((c > 150 / KMH) & (c < 350 / KMH))
    assert rf.resonance_speeds(mt.regular_train(1, 1.0, 1e5), s.modes, 1.0, 100.0).size == 0


V5 = np.arange(150, 351, 5.0) / KMH


def test_sweep_contract_grid_arrays_unchanged_and_peaks_refined():
    """refine=True leaves every grid array as without it; peak, critical_speed and the JSON
    peaks are the refined ones (the grid's beside them); refined_peaks holds the issue's keys."""
    g = mt.sweep("erri-d214-10m", "ICE2", V5)
    r = mt.sweep("erri-d214-10m", "ICE2", V5, refine=True)
    for q in ("acceleration", "displacement", "acceleration_time", "displacement_time"):
        np.testing.assert_array_equal(getattr(r.results["MF"], q), getattr(g.results["MF"], q))
    assert not g.refined and r.refined and g.refined_peaks() == ()
    assert r.peak() > g.peak() and r.peak(grid=True) == g.peak()
    assert r.critical_speed(grid=True) == g.critical_speed()
    doc = json.loads(json.dumps(r.to_dict()))
    m = doc["results"]["MF"]
    assert m["peak_acc_ms2"] == r.peak() and m["grid_peak_acc_ms2"] == g.peak()
    assert m["critical_speed_kmh"] == pytest.approx(r.critical_speed() * KMH, abs=1e-8)
    assert m["peak_disp_m"] == r.peak(quantity="displacement")
    assert m["max_acc_ms2"] == g.to_dict()["results"]["MF"]["max_acc_ms2"]
    assert {"train", "point_m", "speed_kmh", "acc_ms2"} <= set(m["refined_peaks"][0])
    assert {"train", "point_m", "speed_kmh", "disp_m"} <= set(m["refined_peaks_disp"][0])
    top = max(m["refined_peaks"], key=lambda p: p["acc_ms2"])
    assert top["acc_ms2"] == m["peak_acc_ms2"] and top["train"] == "ICE2"
    assert doc["info"]["refine"]["speed_tol_kmh"] == 0.01
    assert "refined_peaks" not in g.to_dict()["results"]["MF"]


def test_refined_envelope_per_train_and_deck():
    """A set on the deck grid: per-train refined peaks (JSON per_train), the deck's maximum
    one curve whose position is reported."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = mt.sweep("erri-d214-10m", ["HSLM-A1", "HSLM-A2"], V5, deck_max="envelope", refine=True)
    doc = r.to_dict()["results"]["MF"]
    for name in ("HSLM-A1", "HSLM-A2"):
        pk, v, _ = r.best("MF", "acceleration", name)
        assert doc["per_train"][name]["peak_acc_ms2"] == pk
        assert pk >= np.nanmax(r.envelope("MF", "acceleration", name))
    deck = [p for p in r.refined_peaks() if p.deck]
    assert deck and all(0.0 <= p.point_m <= 10.0 for p in deck)
    assert doc["x_peak_acc_m"] == pytest.approx(r.best()[2])


@pytest.mark.parametrize(
    "kwargs, word",
    [
        ({"refine": "yes"}, "refine="),
        ({"refine": True, "refine_threshold": 2}, "refine_threshold="),
        ({"refine": True, "refine_threshold": True}, "refine_threshold="),
    ],
)
def test_bad_refine_arguments(kwargs, word):
    with pytest.raises(mt.InvalidModelError, match=word):
        mt.sweep("erri-d214-10m", "ICE2", V5, **kwargs)


def test_cli_refine_flags(capsys):
    """sweep --refine prints the refined peak and the grid's; --json carries refined_peaks;
    fit-damping refines by default and --no-refine keeps the grid's peaks."""
    assert main(["sweep", "erri-d214-10m", "ICE2", "--speeds", "150:350:5", "--refine"]) == 0
    out = capsys.readouterr().out
    assert "27.67 m/s^2 at 307.2 km/h" in out and "the grid's peak: 24.71" in out
    assert main(["sweep", "erri-d214-10m", "ICE2", "--speeds", "150:350:5", "--json"]) == 0
    assert "refined_peaks" not in capsys.readouterr().out
    args = ["fit-damping", "erri-d214-10m", "ICE2", "--speeds", "300:315:5", "--json"]
    assert main(args) == 0
    ref = json.loads(capsys.readouterr().out)
    assert main([*args, "--no-refine"]) == 0
    grid = json.loads(capsys.readouterr().out)
    assert ref["info"]["refined"] is True and grid["info"]["refined"] is False
    assert ref["peak_mf_ms2"] > grid["peak_mf_ms2"]
    assert grid["critical_speed_kmh"] in (300.0, 305.0, 310.0, 315.0)


def test_refined_maxima_in_files_and_plot(tmp_path, mplcleanup):
    """NetCDF (``refined_peaks_json``) and NPZ metadata carry the refined maxima; the plot
    marks them and annotates the refined peak."""
    pytest.importorskip("xarray")
    r = mt.sweep("erri-d214-10m", "ICE2", V5, refine=True)
    ds = r.to_xarray()
    doc = json.loads(ds.attrs["refined_peaks_json"])
    assert doc["MF"]["refined_peaks"] == r.to_dict()["results"]["MF"]["refined_peaks"]
    r.write(tmp_path / "s.npz")
    with np.load(tmp_path / "s.npz") as z:
        meta = json.loads(str(z["meta"]))
    assert meta["refined_peaks"]["MF"]["refined_peaks_disp"]
    ax = r.plot()
    marks = [ln for ln in ax.lines if ln.get_gid() == "refined_peaks"]
    assert len(marks) == 1
    assert max(marks[0].get_ydata()) == pytest.approx(r.peak())
    assert any("27.7 at 307 km/h" in t.get_text() for t in ax.texts)


def test_undersampled_sharp_peak_is_refined_through_its_rise():
    """A sharp peak (half-width 0.2 km/h, 1.2) between grid speeds whose grid value is only
    ~0.6 next to a broad one of 1.0: its grid value is below the threshold, its grid value plus
    its rise over the lower neighbour is not, so it is refined and is the curve's maximum."""
    sharp, broad = lorentz(300.2 / KMH, 0.2 / KMH, 1.2), lorentz(250 / KMH, 20 / KMH, 1.0)

    def f(v):
        return np.maximum(sharp(v), broad(v))

    v = np.arange(150, 351, 1.0) / KMH
    assert f(v).max() < 1.01 and 0.5 < f(np.array([300 / KMH]))[0] < 0.9 * f(v).max()
    found, _ = _run(f, v)
    top = max(found, key=lambda p: p.value)
    assert abs(top.speed - 300.2 / KMH) <= TOL and top.value == pytest.approx(1.2, rel=1e-4)


def test_maximum_just_beyond_a_bracket_end_is_found():
    """A secondary hump (0.92 at 230.8 km/h) just below the low end of the bracket of the grid
    maximum (232 km/h, 1 km/h grid) and no grid maximum of its own: the fill shows the end
    above its inner neighbour, and the search looks beyond it (as HSLM-A10 on yang-wu-2001)."""
    main, side = lorentz(232.1 / KMH, 0.5 / KMH, 1.0), lorentz(230.8 / KMH, 0.3 / KMH, 0.92)

    def f(v):
        return np.maximum(main(v), side(v))

    v = np.arange(220, 245, 1.0) / KMH
    y = f(v)
    assert not (y[11] > y[10] and y[11] >= y[12])  # 231 km/h is no grid maximum
    found, _ = _run(f, v)
    near = [p for p in found if abs(p.speed - 230.8 / KMH) <= TOL]
    assert near and near[0].value == pytest.approx(0.92, rel=1e-4)


def test_every_reported_maximum_is_a_local_maximum():
    """A resonance candidate on the flank of a peak (nothing hidden there): its bracket ends
    at its end and is dropped, not reported; every reported maximum is a local one."""
    f = lorentz(300 / KMH, 5 / KMH, 1.0)
    v = np.arange(150, 351, 2.5) / KMH
    found, _ = _run(f, v, candidates=[296.2 / KMH])
    d = 0.05 / KMH
    for p in found:
        assert f(np.array([p.speed - d, p.speed + d])).max() <= p.value, p
    assert len(found) == 1


def test_refine_with_unsorted_repeated_and_few_speeds():
    """Descending speeds with a repeat refine as the sorted set; one or two speeds are
    accepted (nothing to bracket between: the grid's values)."""
    v = V5[::-1]
    r = mt.sweep("erri-d214-10m", "ICE2", np.r_[v, v[3]], refine=True)
    s = mt.sweep("erri-d214-10m", "ICE2", V5, refine=True)
    assert r.peak() == pytest.approx(s.peak(), rel=1e-12)
    assert r.critical_speed() == pytest.approx(s.critical_speed(), rel=1e-12)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        one = mt.sweep("erri-d214-10m", "ICE2", V5[:1], refine=True)
        two = mt.sweep("erri-d214-10m", "ICE2", V5[:2], refine=True)
    assert one.peak() == one.peak(grid=True)
    assert two.peak() >= two.peak(grid=True)


def test_refine_every_deck_point_and_two_models():
    """deck_max=True (every grid point searched) refines the deck's maximum like the envelope
    search; with MF and SIM in one sweep each model is refined and reduction_vs_mf compares
    the refined peaks."""
    v = np.arange(290.0, 321.0, 5.0) / KMH
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a = mt.sweep("erri-d214-10m", "ICE2", v, deck_max=True, refine=True)
        e = mt.sweep("erri-d214-10m", "ICE2", v, deck_max="envelope", refine=True)
        m = mt.sweep("erri-d214-10m", "ICE2", v, ["MF", "SIM"], refine=True)
    assert a.peak() == pytest.approx(e.peak(), rel=1e-9)
    assert a.best()[2] == pytest.approx(e.best()[2])
    doc = m.to_dict()["results"]
    assert doc["SIM"]["reduction_vs_mf"] == pytest.approx(1 - m.peak("SIM") / m.peak("MF"))
    assert m.peak("SIM") > m.peak("SIM", grid=True) and m.peak("MF") > m.peak("MF", grid=True)
