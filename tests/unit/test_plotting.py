"""Figures carry what a reader needs to trust them (issue 13's plot defects): damping and mode
set in titles, the governing train of a set marked, limit lines, excluded cases shown."""

from __future__ import annotations

import numpy as np

import modal_tbi as mt
from modal_tbi import plotting
from modal_tbi.studies.damping_curve import CurveResult


def _labels(ax):
    return [line.get_label() for line in ax.get_lines()]


def test_sweep_title_and_governing_train(mplcleanup):
    """The title states ζ (with the additional damping) and the mode set; with per_train the
    train with the largest peak is labelled as governing, the others are unlabelled."""
    s = mt.sweep("erri-d214-10m", "HSLM-A", np.arange(300, 421, 20.0) / 3.6, delta_zeta=0.003)
    ax = plotting.plot_sweep(s, per_train=True)
    title = ax.get_title()
    assert "ζ = 1.3 %" in title and "Δζ = 0.3 %" in title
    assert f"{s.info.n_modes} modes up to {s.info.f_max_hz:.1f} Hz" in title
    peaks = {n: s.envelope("MF", "acceleration", n).max() for n in s.train_names}
    governing = max(peaks, key=peaks.get)
    labelled = [lb for lb in _labels(ax) if "governing" in lb]
    assert labelled == [f"MF {governing} (governing)"]
    unlabelled = [lb for lb in _labels(ax) if lb.startswith("_")]
    assert len(unlabelled) >= len(s.train_names) - 1  # the other trains (+ the peak marker)


def test_passage_has_displacement_and_acceleration_with_limits(mplcleanup):
    """`plot_passage`: displacement panel (mm) and acceleration panel with ±3.5 and ±5 m/s²."""
    r = mt.simulate("erri-d214-10m", "ICE2", 250 / 3.6)
    axs = plotting.plot_passage(r)
    assert "displacement" in axs[0].get_ylabel() and "[mm]" in axs[0].get_ylabel()
    assert "acceleration" in axs[1].get_ylabel()
    levels = sorted(
        line.get_ydata()[0]
        for line in axs[1].get_lines()
        if len(set(line.get_ydata())) == 1 and len(line.get_ydata()) == 2
    )
    assert levels == [-5.0, -3.5, 3.5, 5.0]
    disp = axs[0].get_lines()[0].get_ydata()
    np.testing.assert_allclose(disp, r.displacement[0] * 1e3)


def test_damping_curve_shows_excluded_cases(mplcleanup):
    """Cases without a Δζ are drawn (crosses on the zero line) and counted, not dropped."""
    rows = []
    for L, f1, dz in ((6.0, 15.0, 0.4), (10.0, 9.0, None), (14.0, 7.0, 0.6), (18.0, 5.0, None)):
        rows.append(
            {"span_m": L, "f1_hz": f1, "delta_zeta_percent": dz, "train": "ICE2",
             "mass_kg_per_m": 15000.0}
        )  # fmt: skip
    curve = CurveResult(rows=tuple(rows), model="SIM", criterion="highest-peak")
    ax = plotting.plot_damping_curve(curve)
    assert "excluded (2)" in _labels(ax)
    assert "2 of 4 cases fitted" in ax.get_title()


def test_span_sweep_plot_has_limits_and_title(mplcleanup):
    rows = [
        {"span_m": 8.0, "f1_hz": 12.0, "train": "ICE2", "MF_peak_acc_ms2": 6.0},
        {"span_m": 12.0, "f1_hz": 9.0, "train": "ICE2", "MF_peak_acc_ms2": 4.0},
    ]
    axs = plotting.plot_span_sweep(rows)
    for ax in axs:
        assert {"3.5 m/s² ballasted", "5 m/s² direct fastening", "MF"} <= set(_labels(ax))
    assert "ICE2" in axs[0].figure._suptitle.get_text()
