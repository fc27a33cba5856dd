"""The tiny CI variant of ``benchmarks/bench_curve.py`` (so the damping-curve benchmark cannot rot).

Runs ``python benchmarks/bench_curve.py --tiny`` (3 bridges x ICE2, SIM, 21 speeds; ~5-10 s)
and checks the JSON shape, that the times are positive and that all 3 analyses came back.
"""

from __future__ import annotations

from tests.benchmarks._bench import run_tiny


def test_bench_curve_tiny():
    doc = run_tiny("bench_curve.py")
    for key in ("machine", "tiny", "curve", "serial", "t_total_s", "speeds_kmh"):
        assert key in doc, key
    assert doc["tiny"] is True
    m = doc["machine"]
    assert m["cpu_count"] >= 1 and m["workers"] >= 1
    assert "loadavg_1_5_15_at_start" in m and "loadavg_1_5_15_at_end" in m
    c = doc["curve"]
    for key in (
        "n_analyses",
        "t_wall_s",
        "analyses_per_s",
        "t_per_analysis_s",
        "meets_target",
        "n_resonance_in_band",
        "n_fitted",
        "fits",
        "per_train",
    ):
        assert key in c, key
    assert c["n_analyses"] == 3
    assert c["t_wall_s"] > 0 and c["t_per_analysis_s"] > 0
    assert c["analyses_per_s"] > 0
    assert c["meets_target"] is None  # not judged on the tiny case
    assert 0 <= c["n_fitted"] <= c["n_analyses"]
    assert c["fits"]["n_cases"] == 3
    s = doc["serial"]
    assert s["n_analyses"] == 2
    assert s["t_s"] > 0 and s["t_per_analysis_s"] > 0 and s["parallel_speedup"] > 0
    assert doc["t_total_s"] > 0
