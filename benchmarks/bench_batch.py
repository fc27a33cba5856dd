#!/usr/bin/env python
"""Scaling of the batch runner (`studies.runner.run_tasks`): local processes and dask.

Usage::

    python benchmarks/bench_batch.py [--tiny] [--out FILE.json]

Prints ONE JSON document on stdout (progress on stderr):

* ``curve``: one damping-curve family (``bridge_family`` of spans 8..22 m step 2, one
  frequency, 15 t/m: 8 bridges x ICE 2, SIM, 150:350:2 km/h, the default speed refinement)
  run with ``executor="serial"``, local processes (``workers`` 1 and 2) and a
  ``distributed.LocalCluster`` of 1 and 2 single-threaded worker processes.  Per run the wall
  time and the speed-up against the serial run; all runs must give the same rows.
* ``overhead``: ``run_tasks`` over ``n`` trivial tasks (a dict back) on the same executors:
  the cost per task of scheduling, pickling and the checkpoint-free bookkeeping, which with
  the per-analysis time projects the speed-up on a larger cluster:
  ``speedup(W) ~ W / (1 + W * overhead / t_analysis)`` for W workers on enough tasks.
* ``largest_sweep``: the peak resident memory (``ru_maxrss``) of a fresh process running the
  family's largest sweep (22 m span, 101 speeds, SIM, refined), and without it (the import).

``--tiny`` (CI): 2 bridges, 21 speeds, 20 trivial tasks, local processes only.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
import warnings

import numpy as np
from _common import emit, loadavg, log  # noqa: E402  (benchmarks/ is on sys.path)

from modal_tbi.studies.damping_curve import bridge_family, damping_curve
from modal_tbi.studies.runner import run_tasks

KMH = 3.6


def _trivial(task: dict) -> dict:
    return {"key": task["key"], "value": task["i"] * 2}


def _curve(fam, v, **run):
    t = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = damping_curve(fam, trains=("ICE2",), model="SIM", speeds=v, progress=False, **run)
    dt = time.perf_counter() - t
    dz = sorted((r["key"], r["delta_zeta_percent"]) for r in res.rows)
    return dt, dz


def _executors(tiny: bool):
    out = [("serial", {"executor": "serial"}, None)]
    out += [(f"processes-{w}", {"workers": w}, None) for w in (1, 2)]
    if not tiny:
        out += [(f"dask-{w}", None, w) for w in (1, 2)]
    return out


def _with_dask(n_workers: int, fn):
    from distributed import LocalCluster

    os.environ["PYTHONWARNINGS"] = "ignore"  # the workers' accuracy warnings: not measured here

    with LocalCluster(
        n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        return fn(cluster.scheduler_address)


def _rss_of(code: str) -> float:
    """Peak resident memory [MiB] of a fresh Python process running `code`."""
    prog = f"{code}\nimport resource; print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)"
    out = subprocess.run(
        [sys.executable, "-c", prog], capture_output=True, text=True, check=True
    ).stdout
    return int(out.split()[-1]) / 1024.0  # Linux: KiB


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--tiny", action="store_true")
    ap.add_argument("--out")
    a = ap.parse_args()
    spans = [8.0, 15.0] if a.tiny else list(np.arange(8.0, 22.1, 2.0))
    fam = bridge_family(spans, 1, [15000.0], "prestressed-concrete")
    v = np.arange(150.0, 350.0 + 1e-9, 10.0 if a.tiny else 2.0) / KMH
    n_trivial = 20 if a.tiny else 200
    doc = {
        "machine": {"cpu_count": os.cpu_count(), "loadavg_1_5_15_at_start": loadavg()},
        "tiny": a.tiny,
        "n_analyses": len(fam),
        "n_speeds": int(v.size),
        "curve": {},
        "overhead": {},
    }
    ref = None
    for name, run, dask_workers in _executors(a.tiny):
        log(f"curve: {name}")
        if dask_workers is None:
            dt, dz = _curve(fam, v, **run)
        else:
            dt, dz = _with_dask(dask_workers, lambda addr: _curve(fam, v, executor=addr))
        ref = dz if ref is None else ref
        doc["curve"][name] = {"t_wall_s": dt, "same_rows": dz == ref}
        tasks = [{"key": f"t{i}", "i": i} for i in range(n_trivial)]
        t = time.perf_counter()
        if dask_workers is None:
            run_tasks(tasks, _trivial, progress=False, **run)
        else:
            _with_dask(
                dask_workers,
                lambda addr, tasks=tasks: run_tasks(tasks, _trivial, progress=False, executor=addr),
            )
        doc["overhead"][name] = {"t_per_task_s": (time.perf_counter() - t) / n_trivial}
    t_serial = doc["curve"]["serial"]["t_wall_s"]
    for c in doc["curve"].values():
        c["speedup_vs_serial"] = t_serial / c["t_wall_s"]
    doc["t_per_analysis_serial_s"] = t_serial / len(fam)
    if not a.tiny:
        L = max(spans)
        code = (
            "import warnings, numpy as np, modal_tbi as mt\n"
            "from modal_tbi.studies.damping_curve import bridge_family, _beam\n"
            "warnings.simplefilter('ignore')\n"
            f"b = _beam(bridge_family([{L}], 1, [15000.0])[0])\n"
            "mt.sweep(b, 'ICE2', np.arange(150, 351, 2.0) / 3.6, ['SIM'], refine=True, "
            "workers=1, n_modes=3)"
        )
        doc["largest_sweep"] = {
            "span_m": L,
            "peak_rss_mib": _rss_of(code),
            "import_rss_mib": _rss_of("import modal_tbi"),
        }
    doc["machine"]["loadavg_1_5_15_at_end"] = loadavg()
    emit(doc, a.out)


if __name__ == "__main__":
    main()
