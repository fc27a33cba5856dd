"""The tiny CI variant of ``benchmarks/bench_rail_path.py`` (so the benchmark cannot rot):
every part runs and reports positive times and finite peaks."""

from __future__ import annotations

import math

from tests.benchmarks._bench import run_tiny


def test_bench_rail_path_tiny():
    doc = run_tiny("bench_rail_path.py")
    (row,) = doc["peaks"]
    assert row["bridge"] == "erri-d214-10m" and row["deck_only"]["t_s"] > 0
    assert math.isfinite(row["rail_k100MN"]["change_pct"]["SIM"])
    assert doc["hslm"]["rail"]["t_s"] > 0 and doc["hslm"]["cost_ratio"] > 0
    assert {r["path"] for r in doc["contact"]} == {"rail", "deck_only"}
    assert all(math.isfinite(r["hertz"]["vs_constrained_pct"]) for r in doc["contact"])
