"""Units at the command line: speeds cross the CLI and the design files in km/h and are
converted once (issue 13: a double conversion passed every test, which checked row counts and
keys only); damping crosses it in percent.

The band cases give a band whose converted-twice version (v / 3.6 / 3.6) lies far outside it
(41-97 km/h for 150-350 km/h), and check speeds reported back in km/h against the band.  The
``--delta-zeta`` percent and the per-train speeds of the sweep text are checked against the API
for the same run (each test states its tolerance).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.cli import main

BRIDGE, TRAIN = "erri-d214-10m", "ICE2"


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


def test_cli_delta_zeta_is_percent_of_critical(capsys):
    """``--delta-zeta 0.5`` (percent) is the API's ``delta_zeta=0.005`` (fraction).

    Reference: the API result for the same passage (same code path after the unit conversion),
    so the two agree to round-off; rtol 1e-9 covers the one-ulp difference between 200 * KMH
    and 200 / 3.6. A wrong divisor (e.g. /101: dzeta 0.00495 instead of 0.005) changes the
    resonant peak by far more than 1e-9 (checked: the peaks with 0 and 0.5 % differ by > 1 %,
    asserted below, so the test is sensitive)."""
    doc = _run(capsys, "run", BRIDGE, TRAIN, "--speed", "200", "--delta-zeta", "0.5", "--json")
    ref = mt.simulate(BRIDGE, TRAIN, 200 / 3.6, delta_zeta=0.005).peak_acceleration.value
    none = mt.simulate(BRIDGE, TRAIN, 200 / 3.6, delta_zeta=0.0).peak_acceleration.value
    assert abs(none / ref - 1) > 1e-2
    assert doc["max_acc_ms2"] == pytest.approx(ref, rel=1e-9)


@pytest.mark.filterwarnings("ignore:.*widen the speed range")
def test_cli_sweep_text_per_train_critical_speeds_in_kmh(capsys):
    """The text output of ``sweep`` for a train set gives each train's critical speed in km/h.

    Reference: the API's ``critical_speed(model, train=name)`` [m/s] times 3.6 for the same
    sweep; the text has one decimal, so the tolerance is 0.051 km/h (half a unit of the last
    printed digit plus round-off). The header's band is the typed 200-300 km/h (exact: %g of
    200.0 and 300.0 after the km/h -> m/s -> km/h round trip, which %g's 6 digits absorb)."""
    import re

    rc = main(["sweep", BRIDGE, "HSLM-A", "--speeds", "200:300:50", "--models", "MF"])
    out, _ = capsys.readouterr()
    assert rc == 0
    from modal_tbi.units import KMH

    r = mt.sweep(BRIDGE, "HSLM-A", np.arange(200.0, 300.0 + 1e-9, 50.0) * KMH, models=["MF"])
    assert len(r.train_names) > 1
    seen = 0
    for name in r.train_names:
        m = re.search(rf"^\s+{re.escape(name)}\s+\S+ m/s\^2 at\s+([0-9.]+) km/h", out, re.M)
        assert m, f"no per-train line for {name}"
        assert float(m.group(1)) == pytest.approx(
            r.critical_speed("MF", train=name) * 3.6, abs=0.051
        )
        seen += 1
    assert seen == len(r.train_names)
    # the header gives the speed band in km/h as typed (200-300)
    assert re.search(r": 3 speeds 200-300 km/h, ", out), out.splitlines()[0]
