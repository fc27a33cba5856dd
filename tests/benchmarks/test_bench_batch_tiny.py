"""The tiny CI variant of ``benchmarks/bench_batch.py`` (so the scaling benchmark cannot
rot): 2 damping-curve analyses serial and on 1 and 2 local processes, trivial-task overhead."""

from __future__ import annotations

from tests.benchmarks._bench import run_tiny


def test_bench_batch_tiny():
    doc = run_tiny("bench_batch.py")
    assert doc["tiny"] is True and doc["n_analyses"] == 2
    assert set(doc["curve"]) == {"serial", "processes-1", "processes-2"}
    for name, c in doc["curve"].items():
        assert c["t_wall_s"] > 0 and c["same_rows"] is True, name
        assert doc["overhead"][name]["t_per_task_s"] > 0
