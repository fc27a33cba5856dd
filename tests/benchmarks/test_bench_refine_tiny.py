"""The tiny CI variant of ``benchmarks/bench_refine.py`` (so the refinement benchmark cannot
rot): ICE 2 on the ERRI 10 m beam (MF), 5 km/h grid refined against a 0.5 km/h grid."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def test_bench_refine_tiny():
    r = subprocess.run(
        [sys.executable, str(REPO / "benchmarks" / "bench_refine.py"), "--tiny"],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    doc = json.loads(r.stdout)
    assert doc["tiny"] is True and len(doc["cases"]) == 1
    c = doc["cases"][0]
    assert c["t_grid_s"] > 0 and c["t_dense_s"] > 0 and c["n_refine_evaluations"] > 0
    # the refined peak is at least the dense grid's (a lower bound), the grid's is below both
    assert c["refined_rel_diff_vs_dense"] >= -1e-6
    assert c["grid_rel_error"] < -0.05  # the 5 km/h grid misses the 307 km/h peak by ~11 %
    assert c["n_not_converged"] == 0
