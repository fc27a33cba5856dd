#!/usr/bin/env python
"""Benchmark of the bridges beyond one span (issue 12): continuous viaducts, series, tables.

Usage::

    python benchmarks/bench_multispan.py [--rounds N] [--tiny] [--out FILE.json]

Prints ONE JSON document on stdout (progress on stderr); best of ``--rounds`` (default 2) of
each case, in this process (the sweeps' own worker threads, 2 cores here), compiled kernels.

* ``viaduct3_hslm_a``: ``sweep("sbd-three-span", "HSLM-A", 140:420:1 km/h)`` (10 trains x
  281 speeds, the EN 1991-2 modes, every midspan): target 1 s;
* ``viaduct10_hslm_a``: a 10-span continuous viaduct (10 x 20 m, the section of
  ``sbd-three-span``, pinned supports, 1 %), every mode up to 30 Hz, HSLM-A at 281 speeds,
  every midspan: target 5 s;
* ``viaduct3_sim_ice2``: ``sweep("sbd-three-span", "ICE2", 150:350:1 km/h, models=("SIM",))``
  (201 speeds, fixed step): target 10 s;
* ``mf_cost_vs_modes``: ICE 2 at 141 speeds on n-span continuous beams whose spans put one
  mode per span below 60 Hz (n = 1, 3, 10, 30: 1, 3, 10, 30 modes; output at the first
  midspan), ``t_s`` and ``t_per_mode_s``; and the same 30-span beam with 1, 3, 10, 30 modes
  (``n_modes``: the structure, hence the event count, fixed);
* ``series_and_table``: HSLM-A at 281 speeds on the catalogue series ``series-3x10m``, on
  the same three decks coupled by rotational springs of 1e8 N m/rad at their ends (one
  chain with spring joints) and on the FE-imported ``ava-fe`` against its closed-form twin
  ``ava`` (same EN modes).

``--tiny`` (CI variant, seconds): 21 speeds, HSLM-A1 and A7, n = 1, 3 spans, 1 round.
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np
from _common import best_time, emit, loadavg, log  # noqa: E402  (benchmarks/ is on sys.path)

import modal_tbi as mt

KMH = 3.6
SBD = mt.load_bridge("sbd-three-span")


def _sweep(bridge, train, speeds_kmh, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return mt.sweep(bridge, train, np.asarray(speeds_kmh) / KMH, **kw)


def viaduct(n_spans: int, span: float) -> mt.ContinuousBeam:
    return mt.ContinuousBeam(
        [span] * n_spans, SBD.EI, SBD.mass_per_length, 0.01, name=f"viaduct-{n_spans}x{span:g}m"
    )


def one_mode_per_span(n: int) -> mt.ContinuousBeam:
    """Equal pinned spans with f1 = 20 Hz: the first band of n modes lies between 20 Hz and
    the clamped-clamped limit (4.730 / pi)^2 x 20 = 45.4 Hz, the next band from 80 Hz on;
    the cut-off is set at 60 Hz (n modes, counted: 1, 3, 10, 30)."""
    L = 10.0
    mu = 10_000.0
    EI = mu * (2 * np.pi * 20.0 * L**2 / np.pi**2) ** 2
    return mt.ContinuousBeam([L] * n, EI, mu, 0.01, name=f"band-{n}")


def case(name: str, fn, rounds: int, target: float | None = None, **extra) -> dict:
    log(f"{name} ...")
    t, r = best_time(fn, rounds)
    doc = {"case": name, "t_s": round(t, 4), **extra}
    if target is not None:
        doc.update(target_s=target, meets_target=bool(t <= target))
    if hasattr(r, "info"):
        doc["n_modes"] = int(r.info.n_modes)
        doc["peak_acc_m_s2"] = float(r.peak())
    return doc


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--tiny", action="store_true")
    ap.add_argument("--out")
    a = ap.parse_args()
    rounds = 1 if a.tiny else a.rounds
    hslm = "HSLM-A1" if a.tiny else "HSLM-A"
    v281 = np.linspace(140, 420, 21 if a.tiny else 281)
    v201 = np.linspace(150, 350, 21 if a.tiny else 201)
    v141 = np.linspace(140, 420, 11 if a.tiny else 141)
    doc = {"machine": {"loadavg": loadavg()}, "tiny": a.tiny}
    doc["viaduct3_hslm_a"] = case(
        "viaduct3_hslm_a", lambda: _sweep(SBD, hslm, v281), rounds, target=1.0
    )
    v10 = viaduct(3 if a.tiny else 10, 20.0)
    doc["viaduct10_hslm_a"] = case(
        "viaduct10_hslm_a",
        lambda: _sweep(v10, hslm, v281, fmax=30.0),
        rounds,
        target=5.0,
        n_spans=v10.n_spans,
    )
    doc["viaduct3_sim_ice2"] = case(
        "viaduct3_sim_ice2",
        lambda: _sweep(SBD, "ICE2", v201, models=("SIM",)),
        rounds,
        target=10.0,
    )
    rows = []
    for n in (1, 3) if a.tiny else (1, 3, 10, 30):
        b = one_mode_per_span(n)
        c = case(f"band-{n}", lambda b=b: _sweep(b, "ICE2", v141, fmax=60.0, points=[5.0]), rounds)
        c.update(n_spans=n, t_per_mode_s=round(c["t_s"] / c["n_modes"], 5))
        rows.append(c)
    fixed = one_mode_per_span(3 if a.tiny else 30)
    by_count = []
    for m in (1, 3) if a.tiny else (1, 3, 10, 30):
        c = case(
            f"fixed-{m}", lambda m=m: _sweep(fixed, "ICE2", v141, n_modes=m, points=[5.0]), rounds
        )
        c.update(n_spans=fixed.n_spans, t_per_mode_s=round(c["t_s"] / m, 5))
        by_count.append(c)
    doc["mf_cost_vs_modes"] = {"one_mode_per_span": rows, "fixed_structure": by_count}
    doc["series_and_table"] = [
        case(f"{b}", lambda b=b: _sweep(b, hslm, v281), rounds)
        for b in ("series-3x10m", "ava-fe", "ava")
    ]
    erri = mt.load_bridge("erri-d214-10m")
    coupled = mt.SpanSeries((erri,) * 3, coupling_k_phi=1e8, name="series-3x10m-coupled-1e8")
    doc["series_and_table"].append(case(coupled.name, lambda: _sweep(coupled, hslm, v281), rounds))
    emit(doc, a.out)


if __name__ == "__main__":
    main()
