#!/usr/bin/env python
"""What the track approach (``modal_tbi.modes.approach``) changes on the catalogue portal frames,
and what it costs (issue 12: entry onto a deck whose end moves).

Usage::

    python benchmarks/bench_approach.py [--tiny] [--out FILE.json]

Prints ONE JSON document on stdout (progress on stderr):

* ``portal_frames``: for ``ava``, ``norra-kungsvagen`` and ``orrvik`` (spring-supported: their
  modes move the deck ends) under ICE 2 at 120:320:1 km/h, the peak midspan acceleration of MF,
  SIM and RB2 with the wheel path jumping onto the deck (``approach_length = 0``) and over
  approaches of l = 0.598, 0.845 (default) and 1.005 m (track moduli 400, 100, 50 MN/m^2 under
  two 60E1 rails), the change against the jump, the TBI / MF ratio and the sweep time (the
  approaches lengthen the line the wheels cross: the cost ratio);
* ``fits``: the additional damping dzeta of SIM (ERRI D214 highest peak, 150:350:1 km/h) with
  and without the approach;
* ``limit``: l -> 0 with the ``ivp`` reference (ICE 2's power car and two coaches on ``ava``
  at 227.5 km/h): MF tends to the jump model at first order; the interaction models do not
  converge to it (a massive wheel crossing a ramp of length ~l takes an impulse ~ m v delta / l).

``--tiny`` (CI variant, seconds): ``ava`` only, 21 speeds, l in (0, default), no fits, a short
limit series with the power car alone.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np
from _common import emit, loadavg, log  # noqa: E402  (benchmarks/ is on sys.path)

import modal_tbi as mt
from modal_tbi.modes.approach import RAILS_EI, characteristic_length

KMH = 3.6
MODELS = ("MF", "SIM", "RB2")


def _quiet(fn, *a, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*a, **kw)


def lengths(tiny: bool) -> dict[str, float]:
    out = {"jump": 0.0, "k100": characteristic_length(RAILS_EI, 100e6)}
    if not tiny:
        out.update(
            k400=characteristic_length(RAILS_EI, 400e6), k50=characteristic_length(RAILS_EI, 50e6)
        )
    return out


def portal_frames(tiny: bool) -> list[dict]:
    v = np.linspace(120, 320, 21 if tiny else 201) / KMH
    rows = []
    for bridge in ("ava",) if tiny else ("ava", "norra-kungsvagen", "orrvik"):
        base = None
        for label, ell in lengths(tiny).items():
            t0 = time.perf_counter()
            r = _quiet(mt.sweep, bridge, "ICE2", v, models=MODELS, approach_length=ell)
            t = time.perf_counter() - t0
            peaks = {m: float(np.max(r.envelope(m))) for m in MODELS}
            row = {
                "bridge": bridge,
                "approach": label,
                "approach_length_m": round(ell, 4),
                "t_s": round(t, 3),
                "peak_acc_m_s2": {m: round(p, 5) for m, p in peaks.items()},
                "peak_speed_kmh": {
                    m: round(float(v[np.argmax(r.envelope(m))] * KMH), 2) for m in MODELS
                },
                "tbi_over_mf": {m: round(peaks[m] / peaks["MF"], 4) for m in MODELS[1:]},
            }
            if base is None:
                base = row
            else:
                row["change_vs_jump_percent"] = {
                    m: round(100 * (peaks[m] / base["peak_acc_m_s2"][m] - 1), 2) for m in MODELS
                }
                row["cost_vs_jump"] = round(t / base["t_s"], 2)
            log(f"{bridge} {label}: {row['peak_acc_m_s2']} in {t:.2f} s")
            rows.append(row)
    return rows


def fits() -> list[dict]:
    from modal_tbi.studies.damping_fit import fit_additional_damping

    rows = []
    for bridge in ("ava", "norra-kungsvagen", "orrvik"):
        for label, ell in lengths(True).items():
            t0 = time.perf_counter()
            f = _quiet(fit_additional_damping, bridge, "ICE2", "SIM", approach_length=ell)
            d = f.to_dict()
            rows.append(
                {
                    "bridge": bridge,
                    "approach": label,
                    "delta_zeta_percent": d.get("delta_zeta_percent"),
                    "t_s": round(time.perf_counter() - t0, 2),
                }
            )
            log(f"fit {bridge} {label}: {rows[-1]}")
    return rows


def limit(tiny: bool) -> list[dict]:
    tr = (
        mt.Train("ICE2-1", mt.ice2().vehicles[:1])
        if tiny
        else mt.Train("ICE2-3", mt.ice2().vehicles[:3])
    )
    v = 227.5 / KMH
    ells = (0.845, 0.0) if tiny else (1.6, 0.845, 0.4, 0.2, 0.1, 0.05, 0.02, 0.01, 0.0)
    rows = []
    for ell in ells:
        row = {"approach_length_m": ell}
        for m in ("MF", "SIM") if tiny else ("MF", "SIM", "MM"):
            kw = {} if m == "MF" else {"method": "ivp"}
            r = _quiet(mt.simulate, "ava", tr, v, model=m, approach_length=ell, **kw)
            row[m] = round(r.peak_acceleration.value, 5)
        log(f"limit {row}")
        rows.append(row)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--tiny", action="store_true")
    ap.add_argument("--out")
    a = ap.parse_args()
    doc = {"machine": {"loadavg": loadavg()}, "tiny": a.tiny}
    doc["portal_frames"] = portal_frames(a.tiny)
    if not a.tiny:
        doc["fits"] = fits()
    doc["limit"] = limit(a.tiny)
    emit(doc, a.out)


if __name__ == "__main__":
    main()
