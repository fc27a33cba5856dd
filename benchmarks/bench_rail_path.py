#!/usr/bin/env python
"""What the rail path (``rail_bending=True``, ``modal_tbi.modes.rail``) changes, what it costs,
and the contact-spring convergence it makes possible (issue 14).

Usage::

    python benchmarks/bench_rail_path.py [--tiny] [--out FILE.json]

Prints ONE JSON document on stdout (progress on stderr):

* ``peaks``: the ERRI 10 m beam, Bryngean and the 3 x 10 m series under ICE 2 at 150:400:2
  km/h (MF, SIM), the peak deck acceleration on the deck-only path and on the rail path for
  track moduli 400, 100 (default) and 50 MN/m^2 under two 60E1 rails (the modulus is an
  assumption: this is its sensitivity), the change against the deck-only path and the sweep
  time;
* ``hslm``: the HSLM-A envelope (MF, 100:420:1 km/h) on the ERRI beam with and without the
  rail path: peak and time (the cost of the 5-term images in the exact solver);
* ``contact``: ICE 2 at 304 km/h (the SIM resonance) on the ERRI beam, the peak of SIM with
  contact springs of the Hertz value (170 kN), 1.5e9, 1.5e10 and 1.5e11 N/m against the
  constrained model, on both paths, at 10 and 40 steps per period, with the run times.

``--tiny`` (CI variant, seconds): the ERRI beam only, 21 speeds, the default modulus, one
spring.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np
from _common import emit, loadavg, log  # noqa: E402  (benchmarks/ is on sys.path)

import modal_tbi as mt
from modal_tbi.modes.approach import RAILS_EI, characteristic_length
from modal_tbi.solvers.interaction.contact import hertz_stiffness

KMH = 3.6
MODELS = ("MF", "SIM")


def _quiet(fn, *a, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*a, **kw)


def _timed(fn, *a, **kw):
    t0 = time.perf_counter()
    r = _quiet(fn, *a, **kw)
    return r, time.perf_counter() - t0


def peaks(tiny: bool) -> list[dict]:
    v = np.linspace(150, 400, 21 if tiny else 126) / KMH
    moduli = (100e6,) if tiny else (400e6, 100e6, 50e6)
    rows = []
    for bridge in ("erri-d214-10m",) if tiny else ("erri-d214-10m", "bryngean", "series-3x10m"):
        deck, t_deck = _timed(mt.sweep, bridge, "ICE2", v, models=MODELS)
        base = {m: deck.peak(m) for m in MODELS}
        row = {"bridge": bridge, "deck_only": {"peak_m_s2": base, "t_s": round(t_deck, 3)}}
        for k in moduli:
            ell = characteristic_length(RAILS_EI, k)
            r, t = _timed(
                mt.sweep, bridge, "ICE2", v, models=MODELS, rail_bending=True, approach_length=ell
            )
            row[f"rail_k{k / 1e6:g}MN"] = {
                "approach_length_m": round(ell, 4),
                "peak_m_s2": {m: round(r.peak(m), 5) for m in MODELS},
                "change_pct": {m: round(100 * (r.peak(m) / base[m] - 1), 3) for m in MODELS},
                "t_s": round(t, 3),
                "cost_ratio": round(t / t_deck, 3),
            }
        log(f"{bridge}: {row}")
        rows.append(row)
    return rows


def hslm(tiny: bool) -> dict:
    v = np.arange(100, 421, 8 if tiny else 1) / KMH
    out = {}
    for rb in (False, True):
        r, t = _timed(mt.sweep, "erri-d214-10m", "HSLM-A", v, models=("MF",), rail_bending=rb)
        out["rail" if rb else "deck_only"] = {"peak_m_s2": round(r.peak("MF"), 5), "t_s": t}
    out["cost_ratio"] = round(out["rail"]["t_s"] / out["deck_only"]["t_s"], 3)
    return out


def contact(tiny: bool) -> list[dict]:
    v = [304 / KMH]
    springs = {"hertz": hertz_stiffness(170e3)}
    if not tiny:
        springs.update({"1.5e9": 1.5e9, "1.5e10": 1.5e10, "1.5e11": 1.5e11})
    rows = []
    for rb in (False, True):
        for spp in (10,) if tiny else (10, 40):
            kw = dict(models=("SIM",), rail_bending=rb, steps_per_period=spp, step_check=False)
            ref, t_ref = _timed(mt.sweep, "erri-d214-10m", "ICE2", v, **kw)
            row = {
                "path": "rail" if rb else "deck_only",
                "steps_per_period": spp,
                "constrained_m_s2": round(ref.peak("SIM"), 5),
                "t_constrained_s": round(t_ref, 3),
            }
            for name, k in springs.items():
                r, t = _timed(mt.sweep, "erri-d214-10m", "ICE2", v, contact_stiffness=k, **kw)
                row[name] = {
                    "k_N_per_m": k,
                    "peak_m_s2": round(r.peak("SIM"), 5),
                    "vs_constrained_pct": round(100 * (r.peak("SIM") / ref.peak("SIM") - 1), 3),
                    "t_s": round(t, 3),
                }
            log(f"contact: {row}")
            rows.append(row)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tiny", action="store_true", help="CI variant (seconds)")
    ap.add_argument("--out", help="also write the JSON document to this file")
    a = ap.parse_args()
    doc = {
        "benchmark": "rail_path",
        "tiny": a.tiny,
        "load_before": loadavg(),
        "peaks": peaks(a.tiny),
        "hslm": hslm(a.tiny),
        "contact": contact(a.tiny),
        "load_after": loadavg(),
    }
    emit(doc, a.out)


if __name__ == "__main__":
    main()
