"""The tiny CI variant of ``benchmarks/bench_multispan.py`` (so the multi-span benchmark
cannot rot): every case runs and reports its time, the mode counts the cases are built for
(one mode per span below 60 Hz; the fixed structure at the requested counts), and the
FE-imported ``ava-fe`` gives the peak of its closed-form twin ``ava`` (1e-6: the FE error)."""

from __future__ import annotations

import pytest

from tests.benchmarks._bench import run_tiny


def test_bench_multispan_tiny():
    doc = run_tiny("bench_multispan.py")
    for key in ("viaduct3_hslm_a", "viaduct10_hslm_a", "viaduct3_sim_ice2"):
        assert doc[key]["t_s"] > 0 and "meets_target" in doc[key]
    rows = doc["mf_cost_vs_modes"]["one_mode_per_span"]
    assert [r["n_modes"] for r in rows] == [r["n_spans"] for r in rows] == [1, 3]
    assert [r["n_modes"] for r in doc["mf_cost_vs_modes"]["fixed_structure"]] == [1, 3]
    peaks = {c["case"]: c["peak_acc_m_s2"] for c in doc["series_and_table"]}
    assert peaks["ava-fe"] == pytest.approx(peaks["ava"], rel=1e-6)
