"""The tiny CI variant of ``benchmarks/bench_startup.py`` (so the start-up benchmark cannot
rot): whole processes of ``import modal_tbi`` and a small sweep run in both variants (numba
where installed, and numba hidden) and report their figures; no timing is asserted here."""

from __future__ import annotations

from tests.benchmarks._bench import run_tiny


def test_bench_startup_tiny():
    doc = run_tiny("bench_startup.py", timeout=600)
    assert doc["tiny"] is True and doc["runs"] == 1 and doc["cpus"] >= 1
    assert doc["a"] == doc["b"]  # both default to this checkout
    assert doc["modules"]["a"].endswith("modal_tbi/__init__.py")
    assert set(doc["cases"]) == {"import", "main_job"}
    want = {"numba", "no_numba"} if doc["numba"] else {"no_numba"}
    for case in doc["cases"].values():
        assert set(case["variants"]) == want
        for v in case["variants"].values():
            for side in ("a", "b"):
                assert len(v[side]["times_s"]) == 1
                assert 0 < v[side]["best_s"] <= v[side]["median_s"]
                assert v[side]["cpu_best_s"] > 0
            assert v["ratio_b_over_a"] > 0
            assert v["same_output"] is True  # the same tree printed the same sweep
