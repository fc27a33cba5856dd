"""The tiny CI variant of ``benchmarks/bench_approach.py`` (so the approach report cannot rot):
every case runs, the default approach changes the peaks of ``ava`` (whose mode 1 moves the
deck end by 0.69 of its maximum), and the l -> 0 series reports MF and SIM (the full run adds
MM; the convergence is verified in tests/verification/test_approach.py)."""

from __future__ import annotations

from tests.benchmarks._bench import run_tiny


def test_bench_approach_tiny():
    doc = run_tiny("bench_approach.py")
    rows = {r["approach"]: r for r in doc["portal_frames"]}
    assert set(rows) == {"jump", "k100"}
    assert all(abs(c) > 0.01 for c in rows["k100"]["change_vs_jump_percent"].values())
    assert rows["k100"]["t_s"] > 0
    assert [r["approach_length_m"] for r in doc["limit"]] == [0.845, 0.0]
    assert all(r[m] > 0 for r in doc["limit"] for m in ("MF", "SIM"))
