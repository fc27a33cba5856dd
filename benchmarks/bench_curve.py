#!/usr/bin/env python
"""Benchmark of the additional-damping curve: a bridge family x trains, SIM, on local processes.

Usage::

    python benchmarks/bench_curve.py [--tiny] [--workers N] [--numpy] [--out FILE.json]

Prints ONE JSON document on stdout (progress goes to stderr):

* ``curve``: ``modal_tbi.studies.damping_curve.damping_curve(fam, trains=("ICE2", "Eurostar"), model="SIM",
  speeds=v, workers=N)`` with ``fam = bridge_family(np.arange(5, 30, 1.0), n_frequencies=2,
  masses=(10000, 20000))`` (100 simply supported bridges: spans 5..29 m, 2 first frequencies
  between the EN limits, 2 masses per length), speeds 150:350:1 km/h (201 speeds, in m/s), so
  200 (bridge, train) analyses.  Wall time ``t_wall_s``, ``n_analyses``,
  ``analyses_per_s``, ``t_per_analysis_s`` (wall / n), ``n_resonance_in_band``,
  ``n_fitted`` (finite dzeta), the ``fits`` dict of `fit_definitions` (by span, lower bound by
  f1, ratios), a per-train summary of dzeta.  Target: under 300 s on a 2-core machine
  (``target_s``, ``meets_target``; null in ``--tiny``).
* ``serial``: the first 2 analyses of the case run again with ``executor="serial"`` (in this
  process, no pool): ``t_per_analysis_s`` and ``parallel_speedup`` = serial time per analysis /
  parallel wall time per analysis.
* ``machine``: cpu_count, workers, versions, load average at the start and at the end.  The
  times are wall-clock on a possibly shared machine: read them with the load average.

``--numpy``: the numpy reference paths (``modal_tbi.solvers._compiled.ENABLED = False``), to
compare with the default (compiled kernels where numba is installed); ``compiled`` in the
document says which ran.

``--tiny`` (CI variant, < 20 s): 3 bridges (spans 8, 15, 25 m, 1 frequency, 15 t/m) x ICE2,
speeds 150:350:10 km/h (21 speeds).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time
import warnings
from pathlib import Path

import numpy as np
import scipy
from _common import loadavg, log  # noqa: E402  (benchmarks/ is on sys.path)

import modal_tbi
from modal_tbi.solvers import _compiled
from modal_tbi.studies.damping_curve import bridge_family, damping_curve

KMH = 3.6
TARGET_S = 300.0  # full case, >= 100 bridges x 2 trains, SIM, 201 speeds, 2-core machine
N_SERIAL = 2


def default_workers() -> int:
    """The pool size `run_tasks` uses when `workers` is not given."""
    return min(4, os.cpu_count() or 1)


def machine_info(workers: int) -> dict:
    return {
        "cpu_count": os.cpu_count(),
        "workers": workers,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "python": platform.python_version(),
        "platform": platform.platform(),
        "machine": platform.machine(),
        "modal_tbi": modal_tbi.__version__,
        "loadavg_1_5_15_at_start": loadavg(),
    }


def finite(x) -> float | None:
    """JSON-safe float: None for None / nan / inf."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def clean(obj):
    """Recursively replace nan / inf by None so the document is strict JSON."""
    if isinstance(obj, dict):
        return {k: clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [clean(v) for v in obj]
    if isinstance(obj, float | np.floating):
        return finite(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def case_setup(tiny: bool):
    if tiny:
        fam = bridge_family([8.0, 15.0, 25.0], n_frequencies=1, masses=(15_000.0,))
        trains = ("ICE2",)
        speeds_kmh = np.arange(150.0, 351.0, 10.0)
    else:
        fam = bridge_family(np.arange(5, 30, 1.0), n_frequencies=2, masses=(10_000.0, 20_000.0))
        trains = ("ICE2", "Eurostar")
        speeds_kmh = np.arange(150.0, 351.0, 1.0)
    return fam, trains, speeds_kmh


def per_train(rows) -> dict:
    out = {}
    for t in sorted({r["train"] for r in rows}):
        sel = [r for r in rows if r["train"] == t]
        dz = np.array(
            [np.nan if r["delta_zeta_percent"] is None else r["delta_zeta_percent"] for r in sel],
            dtype=float,
        )
        ok = np.isfinite(dz)
        out[t] = {
            "n_analyses": len(sel),
            "n_resonance_in_band": int(sum(bool(r["resonance_in_band"]) for r in sel)),
            "n_fitted": int(ok.sum()),
            "delta_zeta_percent_min": finite(dz[ok].min()) if ok.any() else None,
            "delta_zeta_percent_median": finite(np.median(dz[ok])) if ok.any() else None,
            "delta_zeta_percent_max": finite(dz[ok].max()) if ok.any() else None,
            "n_negative": int((dz[ok] < 0).sum()),
        }
    return out


def run_curve(fam, trains, speeds, **kw):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        t0 = time.perf_counter()
        res = damping_curve(fam, trains=trains, model="SIM", speeds=speeds, progress=False, **kw)
        t = time.perf_counter() - t0
    return res, t, len(caught)


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tiny", action="store_true", help="small variant (< 20 s)")
    ap.add_argument("--workers", type=int, help="worker processes (default min(4, cpu_count))")
    ap.add_argument("--out", type=Path, help="also write the JSON to this file")
    ap.add_argument(
        "--numpy",
        action="store_true",
        help="run the numpy reference paths (compiled kernels off; the workers are forked)",
    )
    args = ap.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        ap.error("--workers must be >= 1")
    _compiled.ENABLED = not args.numpy
    workers = args.workers or default_workers()

    fam, trains, speeds_kmh = case_setup(args.tiny)
    speeds = speeds_kmh / KMH
    n = len(fam) * len(trains)
    t_start = time.perf_counter()
    doc: dict = {
        "machine": machine_info(workers),
        "tiny": bool(args.tiny),
        "model": "SIM",
        "compiled": bool(_compiled.default()),
        "trains": list(trains),
        "n_bridges": len(fam),
        "spans_m": sorted({b["span_m"] for b in fam}),
        "masses_kg_per_m": sorted({b["mass_kg_per_m"] for b in fam}),
        "n_frequencies_per_span": len({b["f1_hz"] for b in fam}) // len({b["span_m"] for b in fam}),
        "speeds_kmh": [float(speeds_kmh[0]), float(speeds_kmh[-1]), int(speeds_kmh.size)],
    }

    log(f"curve: {len(fam)} bridges x {len(trains)} trains = {n} analyses, {workers} workers")
    res, t_wall, n_warn = run_curve(fam, trains, speeds, workers=workers)
    rows = list(res.rows)
    n_res = int(sum(bool(r["resonance_in_band"]) for r in rows))
    n_fit = int(np.isfinite(res.column("delta_zeta_percent")).sum())
    n_modes = sorted({int(r["n_modes"]) for r in rows if r.get("n_modes") is not None})
    doc["curve"] = {
        "n_analyses": len(rows),
        "t_wall_s": t_wall,
        "analyses_per_s": len(rows) / t_wall,
        "t_per_analysis_s": t_wall / len(rows),
        "target_s": TARGET_S,
        "meets_target": None if args.tiny else bool(t_wall < TARGET_S),
        "n_resonance_in_band": n_res,
        "n_fitted": n_fit,
        "n_modes_used": n_modes,
        "n_warnings": n_warn,
        "per_train": per_train(rows),
        "fits": res.fits,
    }
    log(
        f"  {t_wall:.1f} s wall, {len(rows) / t_wall:.2f} analyses/s, "
        f"{n_res} with a resonance in the band, {n_fit} fitted"
    )

    sub_b = fam[:1] if len(trains) >= N_SERIAL else fam[:N_SERIAL]
    sub_t = trains[:N_SERIAL] if len(trains) >= N_SERIAL else trains
    n_s = len(sub_b) * len(sub_t)
    log(f"serial: {n_s} analyses ({sub_b[0]['name']}, {', '.join(sub_t)}), executor='serial'")
    res_s, t_serial, _ = run_curve(sub_b, sub_t, speeds, executor="serial")
    t_per_s = t_serial / len(res_s.rows)
    doc["serial"] = {
        "n_analyses": len(res_s.rows),
        "bridges": [b["name"] for b in sub_b],
        "trains": list(sub_t),
        "t_s": t_serial,
        "t_per_analysis_s": t_per_s,
        "parallel_t_per_analysis_s": doc["curve"]["t_per_analysis_s"],
        "parallel_speedup": t_per_s / doc["curve"]["t_per_analysis_s"],
    }
    log(
        f"  {t_per_s:.2f} s per analysis serial vs "
        f"{doc['curve']['t_per_analysis_s']:.2f} s wall per analysis in parallel"
    )

    doc["machine"]["loadavg_1_5_15_at_end"] = loadavg()
    doc["t_total_s"] = time.perf_counter() - t_start
    doc = clean(doc)
    text = json.dumps(doc, indent=2, allow_nan=False)
    if args.out is not None:
        args.out.write_text(text + "\n")
    print(text)
    return doc


if __name__ == "__main__":
    main()
