#!/usr/bin/env python
"""Benchmark of the Monte Carlo over random track profiles (issue 14).

Usage::

    python benchmarks/bench_irregularity.py [--realisations N] [--workers W] [--tiny] [--out F]

Prints ONE JSON document on stdout (progress on stderr):

* ``one_realisation``: SIM, ICE 2 (14 cars), ERRI D214 10 m beam, 150-350 km/h at 2 km/h
  (101 speeds), one German low-disturbance profile (1-80 m, 1000 waves) against the same
  sweep on smooth track: times and their ratio (the cost of the profile: the lead-in run and
  the finer step that resolves the 1 m waves).
* ``monte_carlo``: `monte_carlo` with N realisations (default 100) on W worker processes
  (default 2): wall time, time per realisation, the target (<= 600 s for 100 on 2 cores) and
  the projection for a cluster of C cores (the realisations are independent tasks:
  ``N t_1 / C`` plus one realisation's time for the last wave).
* ``statistics``: the peak deck acceleration's mean, standard deviation and 95 % fractile at
  the worst speed, and the half-width of the mean's interval.

``--tiny``: 11 speeds, 3 cars, 3 realisations (a CI-sized smoke run).
"""

from __future__ import annotations

import argparse
import os
import time
import warnings

import numpy as np
from _common import emit, loadavg, log  # noqa: E402  (benchmarks/ is on sys.path)

import modal_tbi as mt
from modal_tbi.excitation.profiles import german_spectrum, random_profile
from modal_tbi.studies.monte_carlo import monte_carlo

KMH = 3.6
BRIDGE = "erri-d214-10m"


def _one(train, v) -> dict:
    prof = random_profile(german_spectrum("low"), (1.0, 80.0), 1000, seed=1)
    out = {}
    for label, irr in (("smooth", None), ("profile", prof)):
        t0 = time.perf_counter()
        mt.sweep(BRIDGE, train, v, models=("SIM",), irregularity=irr, workers=1, step_check=False)
        out[f"{label}_s"] = time.perf_counter() - t0
        log(f"  one sweep, {label}: {out[f'{label}_s']:.2f} s")
    out["ratio"] = out["profile_s"] / out["smooth_s"]
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--realisations", type=int, default=100)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--tiny", action="store_true")
    ap.add_argument("--out")
    a = ap.parse_args()
    warnings.simplefilter("ignore")
    n_speeds, n_real = (11, 3) if a.tiny else (101, a.realisations)
    train = mt.trains.ice2(n_carriages=1) if a.tiny else mt.load_train("ICE2")
    v = np.linspace(150.0, 350.0, n_speeds) / KMH
    doc = {"machine": {"cpus": os.cpu_count(), "loadavg": loadavg()}, "speeds": n_speeds}
    doc["one_realisation"] = _one(train, v)
    t0 = time.perf_counter()
    r = monte_carlo(
        BRIDGE, train, v, "SIM", "german-low", n_real, seed=0, workers=a.workers, progress=False
    )
    wall = time.perf_counter() - t0
    per = wall * a.workers / (n_real + 1)  # n_real profiles and the smooth run
    log(f"  Monte Carlo: {n_real} realisations on {a.workers} workers in {wall:.1f} s")
    doc["monte_carlo"] = {
        "realisations": n_real,
        "workers": a.workers,
        "wall_s": wall,
        "core_s_per_realisation": per,
        "target_s_100_on_2_cores": 600.0,
        "projected_100_on_2_cores_s": 101 * per / 2,
        "projected_cluster_s": {c: 1000 * per / c + per for c in (16, 64, 256)},
        "projected_cluster_note": "1000 realisations: N t_1 / C + t_1 (independent tasks)",
    }
    st = r.statistics("acceleration")
    i = int(np.argmax(st.fractile))
    doc["statistics"] = {
        "speed_kmh": float(v[i] * KMH),
        "smooth_m_s2": float(r.smooth["acceleration"][i]),
        "mean_m_s2": float(st.mean[i]),
        "std_m_s2": float(st.std[i]),
        "fractile_95_m_s2": float(st.fractile[i]),
        "mean_rel_half_width": float(st.relative_half_width()[i]),
        "load_ratio_mean": float(r.statistics("load_ratio").mean.max()),
    }
    doc["loadavg_end"] = loadavg()
    emit(doc, a.out)


if __name__ == "__main__":
    main()
