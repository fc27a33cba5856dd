"""The tiny CI variant of ``benchmarks/bench_tbi.py`` (so the TBI benchmark cannot rot).

Runs ``python benchmarks/bench_tbi.py --tiny --repeat 1`` (3-car ICE 2, 11 speeds, solve_ivp on
one speed) and checks the JSON shape, that the fixed-step path agrees with the solve_ivp
reference within 0.5 % on peak acceleration (the issue's requirement; measured ~3e-3 at
250 km/h and ~5e-4 at resonance with the default 10 steps per period) and that the fast path
is faster than the reference per speed (a ratio, not an absolute time).
"""

from __future__ import annotations

from tests.benchmarks._bench import run_tiny


def test_bench_tbi_tiny():
    doc = run_tiny("bench_tbi.py", "--repeat", "1", timeout=600)
    models = {s["model"] for s in doc["sweeps"]}
    assert {"MF", "SIM", "RB2"} <= models
    for s in doc["sweeps"]:
        assert s["t_best_s"] > 0 and s["peak_acc_ms2"] > 0
    for c in doc["ivp_vs_fixed"]:
        assert c["max_abs_rel_diff_acc"] < 5e-3, c
        assert c["speed_ratio_ivp_over_fixed"] > 1, c
    assert "convergence" in doc
