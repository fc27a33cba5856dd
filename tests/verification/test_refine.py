"""Adaptive refinement in speed (issue 11): located maxima against independent references.

References: the closed form of a simply supported beam under moving forces
(`tests.references.moving_force`, Frýba 1999 ch. 1, written without the package), maximised in
time and in speed by scipy; and dense speed grids of the package's own solvers (the
refinement must find what a 0.1 km/h grid shows, at a fraction of its cost).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy import optimize, signal

import modal_tbi as mt
from modal_tbi.analysis import refine as rf
from tests.references.moving_force import EI, MU, L, train_acceleration

KMH = 3.6


def _reference_peak(axles, P, v, zeta, n_modes):
    """max over t of |a(L/2, t)| from the closed form: dense samples (1/20 of the highest
    period), then the maximum polished by a bounded scalar search on the sample's bracket."""
    f_hi = n_modes**2 * np.pi / (2 * L**2) * np.sqrt(EI / MU)
    T = (axles[-1] + L) / v + 3.0 / (np.pi / (2 * L**2) * np.sqrt(EI / MU))
    dt = 1.0 / (20 * f_hi)
    t = np.arange(0.0, T, dt)
    a = np.abs(train_acceleration(t, L / 2, axles, P, v, zeta, n_modes))
    i = int(np.argmax(a))

    def neg(tt):
        return -abs(train_acceleration(np.array([tt]), L / 2, axles, P, v, zeta, n_modes)[0])

    res = optimize.minimize_scalar(
        neg,
        bounds=(t[max(i - 1, 0)], t[min(i + 1, t.size - 1)]),
        method="bounded",
        options={"xatol": 1e-9},
    )
    return max(-res.fun, a[i])


def test_regular_train_resonance_speed_and_peak_match_the_closed_form():
    """20 axles at d = 15 m on the ERRI 10 m beam (3 modes, 1 %; L/d = 2/3 is no cancellation
    case): the k = 2 resonance near d f1 / 2 = 261.5 km/h.  The reference maximises the
    closed form's peak over speed with scipy (xatol 1e-5 km/h) from a 0.1 km/h scan.  The
    refined sweep from a 5 km/h grid must agree to 0.01 km/h in speed and 1e-4 in the peak
    (the issue's tolerances; closed form and package agree to ~1e-9, test_mf_closed_form)."""
    n_ax, d, P, zeta, n_modes = 20, 15.0, 170e3, 0.01, 3
    axles = np.arange(n_ax) * d
    b = mt.SimplySupportedBeam(L, EI, MU, zeta)
    tr = mt.regular_train(n_ax, d, P)
    v = np.arange(230.0, 290.0 + 1e-9, 5.0) / KMH
    r = mt.sweep(b, tr, v, n_modes=n_modes, refine=True)
    peak, speed, _ = r.best()
    # the reference: scan, then a bounded search on the scan's best bracket
    scan = np.arange(259.0, 264.0, 0.1) / KMH
    vals = np.array([_reference_peak(axles, P, s, zeta, n_modes) for s in scan])
    j = int(np.argmax(vals))
    assert 0 < j < scan.size - 1  # the resonance is inside the scan
    res = optimize.minimize_scalar(
        lambda s: -_reference_peak(axles, P, s, zeta, n_modes),
        bounds=(scan[j - 1], scan[j + 1]),
        method="bounded",
        options={"xatol": 1e-5 / KMH},
    )
    v_ref, a_ref = float(res.x), float(-res.fun)
    assert abs(speed - v_ref) * KMH <= 0.01
    assert peak == pytest.approx(a_ref, rel=1e-4)
    assert r.best(grid=True)[0] < peak  # the grid alone misses it


def test_ice2_5kmh_grid_refined_equals_a_0p1kmh_grid_at_a_fraction_of_its_cost():
    """ICE 2 on the ERRI 10 m beam (MF): the 5 km/h grid gives 24.71 m/s^2 at 310 km/h
    (-11 %); refined it gives the 0.1 km/h grid's maximum (27.67 m/s^2 near 307.2 km/h) to
    1e-4 (the dense grid itself lies within ~4e-5 below the true maximum: its step is
    0.1 km/h on a peak of ~3 km/h half-width), with fewer than 5 % of its speed evaluations."""
    coarse = np.arange(150.0, 350.0 + 1e-9, 5.0) / KMH
    dense = np.arange(150.0, 350.0 + 1e-9, 0.1) / KMH
    r = mt.sweep("erri-d214-10m", "ICE2", coarse, refine=True)
    d = mt.sweep("erri-d214-10m", "ICE2", dense)
    assert r.peak(grid=True) == pytest.approx(24.71, abs=0.01)
    assert r.peak() == pytest.approx(d.peak(), rel=1e-4)
    assert r.peak() >= d.peak() * (1 - 1e-6)  # the grid is a lower bound of the maximum
    assert abs(r.critical_speed() - d.critical_speed()) * KMH <= 0.1
    cost = coarse.size + r.info.extra["refine"]["n_evaluations"]
    assert cost < 0.05 * dense.size


def _distinct_maxima(y, floor):
    """Local maxima at least `floor` high that are distinct peaks, not ripples on a flank:
    topographic prominence at least 2 % of the curve's maximum (scipy.signal.find_peaks)."""
    i, _ = signal.find_peaks(y, height=floor, prominence=0.02 * y.max())
    return i


def _check_no_maximum_missed(bridge: str, trains: list[str]) -> None:
    """The 0.1 km/h grid's maximum of every curve (midspan acceleration and displacement per
    train, 150-350 km/h) is reached by the 1 km/h grid refined, to 1e-4; and every distinct
    peak of the dense grid (prominence >= 2 %) within 10 % of its curve's maximum (what the
    refinement's threshold selects) is matched by a refined maximum within 0.5 km/h, to
    1e-4 (the dense grid is a lower bound: matched means not below it by more than that)."""
    coarse = np.arange(150.0, 350.0 + 1e-9, 1.0) / KMH
    dense = np.arange(150.0, 350.0 + 1e-9, 0.1) / KMH
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = mt.sweep(bridge, trains, coarse, refine=True)
        d = mt.sweep(bridge, trains, dense)
    missed = []
    for name in r.train_names:
        for q in ("acceleration", "displacement"):
            y = d.envelope("MF", q, name)
            best = r.best("MF", q, name)[0]
            assert best >= y.max() * (1 - 1e-4), (bridge, name, q)
            found = r.refined_peaks("MF", q, name)
            for i in _distinct_maxima(y, rf.THRESHOLD * y.max()):
                near = [p.value for p in found if abs(p.speed - dense[i]) * KMH <= 0.5]
                ok = near and max(near) >= y[i] * (1 - 1e-4)
                ok = ok or (abs(r.best("MF", q, name)[1] - dense[i]) * KMH <= 0.5 and best >= y[i])
                if not ok:
                    missed.append((name, q, round(dense[i] * KMH, 1), y[i]))
    assert not missed, f"{bridge}: maxima of the 0.1 km/h grid not found: {missed}"


def test_no_maximum_of_a_dense_grid_is_missed_erri_10m():
    _check_no_maximum_missed("erri-d214-10m", ["HSLM-A", "ICE2"])


@pytest.mark.slow
@pytest.mark.parametrize("bridge", [b for b, _ in mt.list_bridges() if b != "erri-d214-10m"])
def test_no_maximum_of_a_dense_grid_is_missed_catalogue(bridge):
    _check_no_maximum_missed(bridge, ["HSLM-A", "ICE2"])


def test_interaction_refinement_matches_a_dense_local_grid():
    """SIM, ICE 2, ERRI 10 m beam: the maximum refined from a 5 km/h grid equals the maximum
    of a 0.02 km/h grid around it (same step in train position: the dense sweep includes the
    grid's lowest speed) to 1e-4, and is not below it by more than the search tolerance."""
    coarse = np.arange(150.0, 350.0 + 1e-9, 5.0) / KMH
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = mt.sweep("erri-d214-10m", "ICE2", coarse, ["SIM"], refine=True)
        peak, speed, _ = r.best("SIM")
        local = np.concatenate([[coarse[0]], speed + np.arange(-0.5, 0.5 + 1e-9, 0.02) / KMH])
        d = mt.sweep("erri-d214-10m", "ICE2", local, ["SIM"])
    y = d.envelope("SIM")[1:]
    assert peak == pytest.approx(y.max(), rel=1e-4)
    assert peak >= y.max() * (1 - 1e-4)
    assert r.peak("SIM", grid=True) < peak
    assert rf.SPEED_TOL_KMH == 0.01 and r.info.extra["refine"]["n_not_converged"] == 0
