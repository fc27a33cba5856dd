"""The tiny CI variant of ``benchmarks/bench_irregularity.py`` (so the Monte Carlo benchmark
cannot rot): every part runs and reports positive times and finite statistics."""

from __future__ import annotations

import math

from tests.benchmarks._bench import run_tiny


def test_bench_irregularity_tiny():
    doc = run_tiny("bench_irregularity.py")
    one = doc["one_realisation"]
    assert one["smooth_s"] > 0 and one["profile_s"] > 0
    mc = doc["monte_carlo"]
    assert mc["realisations"] == 3 and mc["wall_s"] > 0
    st = doc["statistics"]
    assert math.isfinite(st["mean_m_s2"]) and st["std_m_s2"] > 0
