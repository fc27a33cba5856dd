"""The tiny CI variant of ``benchmarks/bench_mf.py``: JSON shape, accuracy and speed *ratio*.

Runs ``python benchmarks/bench_mf.py --tiny --repeat 1`` in a subprocess (so stdout must be
exactly one JSON document) and checks:

* every documented key is present, times are positive and finite;
* the ``solve_ivp-DOP853`` baseline reproduces the peaks of ``modal_tbi.sweep`` within
  ``RTOL_PEAK = 1e-3`` relative.  Origin of the tolerance: the baseline integrates the same
  modal equations with ``rtol = 1e-8`` (per-mode ``atol`` 1e-11 of a one-axle static
  deflection) and takes its peak on the dense output sampled at 1/(40 f_max), refined on a
  41-point grid around the largest local maxima, so its own error on the peak is about
  (pi / 800)^2 / 2 ~ 1e-5 (sampling) plus ~1e-7 (integration); it measures ~1e-7.  ``sweep``
  is exact up to round-off and Newton polishing.  1e-3 leaves two decades of margin and still
  catches any real modelling mismatch (a wrong modal mass, force or damping shows at the
  percent level near resonance);
* ours is faster per train x speed than the ``solve_ivp`` baseline (a ratio, never an
  absolute time, because the CI machine may be loaded).

The Newmark baseline is only checked for shape: with dt = T_min/20 its peaks are expected to be
off by a few percent (more at a sharp, lightly damped resonance), which the benchmark reports.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCRIPT = REPO / "benchmarks" / "bench_mf.py"
RTOL_PEAK = 1e-3

CASE_KEYS = {
    "bridge",
    "train",
    "n_speeds",
    "n_trains",
    "n_modes",
    "t_cold_s",
    "t_best_s",
    "t_median_s",
    "target_s",
    "meets_target",
    "peak_acc_ms2",
    "critical_speed_kmh",
}
BASELINE_KEYS = {
    "name",
    "bridge",
    "n_runs",
    "t_per_run_s",
    "ours_t_per_run_s",
    "speedup",
    "max_rel_diff_acc",
    "max_rel_diff_disp",
}


@pytest.fixture(scope="module")
def doc() -> dict:
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), "--tiny", "--repeat", "1"],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)  # nothing but the JSON on stdout


def _positive(x) -> bool:
    return isinstance(x, float | int) and math.isfinite(x) and x > 0


def test_machine(doc):
    m = doc["machine"]
    assert m["cpu_count"] is None or m["cpu_count"] >= 1
    assert isinstance(m["numpy"], str)
    assert "git" in m


def test_cases(doc):
    cases = doc["cases"]
    assert {c["bridge"] for c in cases} == {"erri-d214-10m", "bryngean"}
    for c in cases:
        assert CASE_KEYS <= set(c), CASE_KEYS - set(c)
        assert c["n_trains"] == 3 and c["n_speeds"] == 21 and c["n_modes"] >= 1
        for k in ("t_cold_s", "t_best_s", "t_median_s", "peak_acc_ms2"):
            assert _positive(c[k]), (k, c[k])
        assert c["t_best_s"] <= c["t_median_s"]
        assert c["target_s"] == 1.0
        assert c["meets_target"] == (c["t_best_s"] < c["target_s"])
        assert 140.0 <= c["critical_speed_kmh"] <= 420.0


def test_baselines(doc):
    base = doc["baselines"]
    names = {(b["name"], b["bridge"]) for b in base}
    for bridge in ("erri-d214-10m", "bryngean"):
        assert ("solve_ivp-DOP853", bridge) in names
        assert ("newmark-avg-acc", bridge) in names
    for b in base:
        assert BASELINE_KEYS <= set(b), BASELINE_KEYS - set(b)
        assert b["n_runs"] >= 1
        for k in ("t_per_run_s", "ours_t_per_run_s", "speedup"):
            assert _positive(b[k]), (k, b[k])
        assert math.isclose(b["speedup"], b["t_per_run_s"] / b["ours_t_per_run_s"])
        assert b["max_rel_diff_acc"] >= 0 and b["max_rel_diff_disp"] >= 0


def test_solve_ivp_agrees_and_is_slower(doc):
    ivp = [b for b in doc["baselines"] if b["name"] == "solve_ivp-DOP853"]
    assert ivp
    for b in ivp:
        assert b["max_rel_diff_acc"] < RTOL_PEAK, b
        assert b["max_rel_diff_disp"] < RTOL_PEAK, b
        assert b["t_per_run_s"] > b["ours_t_per_run_s"], b  # speedup > 1


def test_deck_max_envelope_agrees(doc):
    """The deck-maximum cases: the envelope search and the every-point search give the same
    deck maximum (the same exact solution: 1e-12) at the same point; the deck maximum is not
    below the midspan one (midspan is a grid point)."""
    for case in doc["deck_max"]:
        for k in ("t_midspan_s", "t_envelope_s", "mem_midspan_mb", "mem_envelope_mb"):
            assert _positive(case[k]), (k, case)
        assert case["peak_acc_deck_ms2"] >= case["peak_acc_midspan_ms2"] * (1 - 1e-12)
        sub = case["subset"]
        assert sub["max_rel_diff_envelope"] < 1e-12, case
        assert sub["same_position"], case


def test_bench_ab_runs_and_agrees(tmp_path):
    """benchmarks/bench_ab.py runs (tree against itself, one round, the MF case): JSON with
    both timings, the same computed value, and each process importing the tree it was given."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    out = subprocess.run(
        [
            sys.executable,
            str(root / "benchmarks" / "bench_ab.py"),
            "--a",
            str(root),
            "--b",
            str(root),
            "--rounds",
            "1",
            "--cases",
            "hslm_a_envelope",
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    case = json.loads(out.stdout)["cases"]["hslm_a_envelope"]
    assert case["same_value"] and case["a_best_s"] > 0 and case["b_best_s"] > 0
    assert case["module_a"].startswith(str(root))
