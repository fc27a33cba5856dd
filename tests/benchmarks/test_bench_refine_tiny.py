"""The tiny CI variant of ``benchmarks/bench_refine.py`` (so the refinement benchmark cannot
rot): ICE 2 on the ERRI 10 m beam (MF), 5 km/h grid refined against a 0.5 km/h grid."""

from __future__ import annotations

from tests.benchmarks._bench import run_tiny


def test_bench_refine_tiny():
    doc = run_tiny("bench_refine.py")
    assert doc["tiny"] is True and len(doc["cases"]) == 1
    c = doc["cases"][0]
    assert c["t_grid_s"] > 0 and c["t_dense_s"] > 0 and c["n_refine_evaluations"] > 0
    # the refined peak is at least the dense grid's (a lower bound), the grid's is below both
    assert c["refined_rel_diff_vs_dense"] >= -1e-6
    assert c["grid_rel_error"] < -0.05  # the 5 km/h grid misses the 307 km/h peak by ~11 %
    assert c["n_not_converged"] == 0
