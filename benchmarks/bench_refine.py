#!/usr/bin/env python
"""Benchmark of the adaptive refinement in speed (`sweep(..., refine=True)`, issue 11).

Usage::

    python benchmarks/bench_refine.py [--tiny] [--out FILE.json]

Prints ONE JSON document on stdout (progress on stderr).  Every case is one bridge, train and
load model over 150-350 km/h, run three ways in the same process: the coarse grid, the coarse
grid refined, and a dense grid (the reference a user would otherwise need).  Reported per
case: the times (best of ``--repeat``), the speeds the refinement evaluated, the peaks and
critical speeds, the refined peak's relative difference from the dense grid's (the dense grid
is a lower bound of the maximum, short of it by about its step squared), and
``refine_cost_ratio`` = refinement time / coarse-grid time (what the refinement adds) and
``dense_cost_ratio`` = dense time / (coarse + refinement) (what it saves).

Cases: MF, ICE 2 on the ERRI 10 m beam, 5 and 1 km/h grids against 0.1 km/h; MF, HSLM-A on
the ERRI 10 m beam, 1 km/h against 0.1 km/h; SIM, ICE 2 on the ERRI 10 m beam, 5 km/h against
1 km/h.  ``--tiny`` (CI): the first case only, dense grid 0.5 km/h.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
import warnings

import numpy as np
from _common import emit, loadavg, log  # noqa: E402  (benchmarks/ is on sys.path)

import modal_tbi

KMH = 3.6
CASES = [
    ("erri-d214-10m", "ICE2", "MF", 5.0, 0.1),
    ("erri-d214-10m", "ICE2", "MF", 1.0, 0.1),
    ("erri-d214-10m", "HSLM-A", "MF", 1.0, 0.1),
    ("erri-d214-10m", "ICE2", "SIM", 5.0, 1.0),
]


def _timed(repeat: int, fn):
    best, out = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def run_case(bridge, train, model, step, dense_step, repeat):
    coarse = np.arange(150.0, 350.0 + 1e-9, step) / KMH
    dense = np.arange(150.0, 350.0 + 1e-9, dense_step) / KMH

    def sw(v, refine=False):
        return modal_tbi.sweep(bridge, train, v, [model], refine=refine)

    sw(coarse)  # warm-up (modes cached)
    t_grid, g = _timed(repeat, lambda: sw(coarse))
    t_ref, r = _timed(repeat, lambda: sw(coarse, True))
    t_dense, d = _timed(1, lambda: sw(dense))
    peak, speed, _ = r.best(model)
    info = r.info.extra["refine"]
    return {
        "bridge": bridge,
        "train": train,
        "model": model,
        "grid_step_kmh": step,
        "dense_step_kmh": dense_step,
        "n_grid_speeds": int(coarse.size) * len(r.train_names),
        "n_dense_speeds": int(dense.size) * len(r.train_names),
        "n_refine_evaluations": info["n_evaluations"],
        "n_refined_maxima": info["n_peaks"],
        "n_not_converged": info["n_not_converged"],
        "t_grid_s": t_grid,
        "t_refined_s": t_ref,
        "t_refinement_s": t_ref - t_grid,
        "t_dense_s": t_dense,
        "refine_cost_ratio": (t_ref - t_grid) / t_grid,
        "dense_cost_ratio": t_dense / t_ref,
        "grid_peak_ms2": g.peak(model),
        "grid_critical_speed_kmh": g.critical_speed(model) * KMH,
        "refined_peak_ms2": peak,
        "refined_critical_speed_kmh": speed * KMH,
        "dense_peak_ms2": d.peak(model),
        "dense_critical_speed_kmh": d.critical_speed(model) * KMH,
        "grid_rel_error": g.peak(model) / d.peak(model) - 1.0,
        "refined_rel_diff_vs_dense": peak / d.peak(model) - 1.0,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--tiny", action="store_true", help="CI variant (seconds)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", help="also write the JSON here")
    a = ap.parse_args()
    cases = [(*CASES[0][:4], 0.5)] if a.tiny else CASES
    doc = {
        "machine": {
            "cpu_count": os.cpu_count(),
            "python": platform.python_version(),
            "loadavg_1_5_15_at_start": loadavg(),
        },
        "tiny": a.tiny,
        "version": modal_tbi.__version__ if hasattr(modal_tbi, "__version__") else None,
        "speed_tol_kmh": modal_tbi.analysis.refine.SPEED_TOL_KMH,
        "peak_rtol": modal_tbi.analysis.refine.PEAK_RTOL,
        "cases": [],
    }
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for c in cases:
            log(f"refine: {c}")
            doc["cases"].append(run_case(*c, repeat=1 if a.tiny else a.repeat))
    doc["machine"]["loadavg_1_5_15_at_end"] = loadavg()
    emit(doc, a.out)


if __name__ == "__main__":
    main()
