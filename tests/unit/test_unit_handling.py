"""Speeds cross the CLI and the design files in km/h and are converted once (issue 13: a
double conversion passed every test, which checked row counts and keys only).

Each case gives a band whose converted-twice version (v / 3.6 / 3.6) lies far outside it
(41-97 km/h for 150-350 km/h), and checks speeds reported back in km/h against the band.
"""

from __future__ import annotations

import json

import numpy as np

from modal_tbi.cli import main


def _run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    assert rc == 0, err
    return json.loads(out)


def test_damping_curve_band_in_kmh(capsys):
    """`damping-curve --speeds 250:350:50`: every row's critical speeds lie in 250-350 km/h
    (converted twice they would be 69-97 km/h)."""
    doc = _run(
        capsys,
        "damping-curve",
        "--spans",
        "10",
        "--frequencies",
        "1",
        "--masses",
        "15000",
        "--speeds",
        "250:350:50",
        "--workers",
        "1",
        "--json",
    )
    (row,) = doc["rows"]
    for key in ("critical_speed_kmh", "critical_speed_tbi_kmh"):
        assert 250.0 - 1e-6 <= row[key] <= 350.0 + 1e-6


def test_span_sweep_band_in_kmh(capsys):
    """`span-sweep --speeds 200:300:50`: critical speeds on that grid, in km/h."""
    doc = _run(
        capsys, "span-sweep", "--spans", "9", "--models", "MF", "--speeds", "200:300:50",
        "--workers", "1", "--json",
    )  # fmt: skip
    crit = doc["rows"][0]["MF_critical_speed_kmh"]
    assert min(abs(crit - s) for s in (200.0, 250.0, 300.0)) < 1e-6


def test_screening_design_band_in_kmh(capsys, tmp_path):
    """A design file's `speeds_kmh = "250:350:50"`: the runs' critical speeds are grid speeds of
    that band in km/h (not 69-97 km/h)."""
    design = tmp_path / "d.toml"
    design.write_text(
        'bridge = "erri-d214-10m"\ntrain = "ICE2"\nspeeds_kmh = "250:350:50"\n'
        'response = "acceleration"\nworkers = 1\n'
        '[[factor]]\nname = "EI"\nparameter = "EI"\nrelative = 0.1\n'
        '[[factor]]\nname = "zeta"\nparameter = "damping_ratio"\nlow = 0.01\nhigh = 0.02\n'
    )
    doc = _run(capsys, "screen", str(design), "--json")
    speeds = np.asarray(doc["critical_speeds_kmh"])
    assert speeds.size == 4
    assert np.all(np.min(np.abs(speeds[:, None] - [250.0, 300.0, 350.0]), axis=1) < 1e-6)
