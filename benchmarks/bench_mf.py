#!/usr/bin/env python
"""Benchmark of the exact moving-force (MF) speed sweep, with two hand-written baselines.

Usage::

    python benchmarks/bench_mf.py [--repeat N] [--tiny] [--out FILE.json]

Prints ONE JSON document on stdout (progress goes to stderr):

* ``cases``: ``modal_tbi.sweep(bridge, "HSLM-A", speeds)`` (all ten trains, 140:420:1 km/h,
  default EN 1991-2 mode rule, midspan) on ``erri-d214-10m`` and ``bryngean``.  The first call
  on each bridge is timed alone (``t_cold_s``: it also computes and caches the modes) and
  doubles as the warm-up; then ``--repeat`` calls give ``t_best_s`` and ``t_median_s``.  The
  target is the whole set on one bridge in under ``target_s`` = 1 s.
* ``baselines``: what a user might otherwise write, on a subset (HSLM-A1 and A7, ~10 speeds
  spread over the range, including each train's critical speed from the sweep), on the same
  modal equations ``q_n'' + 2 zeta_n omega_n q_n' + omega_n^2 q_n = F_n(t) / M_n`` with
  ``F_n(t) = sum_j P_j phi_n(v t - a_j)`` over the axles on the span:

  - ``solve_ivp-DOP853``: one ``scipy.integrate.solve_ivp`` call per train and speed (rtol
    1e-8, per-mode absolute tolerances, ``max_step`` = 1/(10 f_max)); the midspan acceleration
    is the ODE right-hand side evaluated on the dense output, sampled at 1/(40 f_max) and
    refined (41 points per sample interval) around the largest local maxima;
  - ``newmark-avg-acc``: fixed-step Newmark average acceleration (gamma = 1/2, beta = 1/4),
    dt = 1/(20 f_max); peaks taken on the samples.

  Both integrate from the first axle's entry to the last axle's exit plus a free-vibration
  tail of max(3 periods of f1, 0.5 s).  For each, the time per train x speed is compared with
  ours (``ours_t_per_run_s`` = best full-sweep time / (n_trains x n_speeds)), and the peaks
  with ``modal_tbi.sweep`` at the same speeds (max relative difference).

* ``deck_max``: the maximum over a 51-point deck grid per bridge: ``deck_max="envelope"``
  against the midspan sweep (time, peak traced memory; the deck maximum and where it is), and
  ``deck_max=True`` (every point searched) against the envelope search on a subset (HSLM-A1
  and A7, ~20 speeds), whose envelopes and positions must agree.

``--tiny`` (the CI variant, a few seconds): 3 trains (HSLM-A1..A3), 21 speeds, and the
baselines on HSLM-A1 at 2 speeds per bridge.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import time
import tracemalloc
from pathlib import Path

import numpy as np
import scipy
from _common import log  # noqa: E402  (benchmarks/ is on sys.path)
from scipy.integrate import solve_ivp

import modal_tbi

KMH = 3.6
TARGET_S = 1.0
BRIDGES = ("erri-d214-10m", "bryngean")
REPO = Path(__file__).resolve().parent.parent


# --------------------------------------------------------------------------------------------
# machine
# --------------------------------------------------------------------------------------------


def git_describe() -> str | None:
    try:
        out = subprocess.run(
            ["git", "describe", "--always", "--dirty"],
            cwd=REPO,
            capture_output=True,
            text=True,
            timeout=10,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode != 0:
        return None
    return out.stdout.strip() or None


def machine_info() -> dict:
    info = {
        "cpu_count": os.cpu_count(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "python": platform.python_version(),
        "platform": platform.platform(),
        "machine": platform.machine(),
        "modal_tbi": modal_tbi.__version__,
        "git": git_describe(),
        "sweep_workers": min(4, os.cpu_count() or 1),
    }
    try:
        info["loadavg_1_5_15_at_start"] = [round(x, 2) for x in os.getloadavg()]
    except OSError:  # pragma: no cover - not on every platform
        info["loadavg_1_5_15_at_start"] = None
    return info


# --------------------------------------------------------------------------------------------
# ours
# --------------------------------------------------------------------------------------------


def time_sweep(bridge: str, trains, speeds: np.ndarray, repeat: int):
    """Cold call (also the warm-up), then `repeat` timed calls."""
    t0 = time.perf_counter()
    res = modal_tbi.sweep(bridge, trains, speeds)
    t_cold = time.perf_counter() - t0
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = modal_tbi.sweep(bridge, trains, speeds)
        times.append(time.perf_counter() - t0)
    return res, t_cold, times


def _timed_peak_memory(fn):
    """(result, seconds, peak traced memory [MB]) of one call."""
    tracemalloc.start()
    t0 = time.perf_counter()
    res = fn()
    dt = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1] / 1e6
    tracemalloc.stop()
    return res, dt, peak


def deck_max_case(bridge: str, trains, speeds: np.ndarray, sub: tuple) -> dict:
    """The deck maximum (51 points): ``deck_max="envelope"`` vs the midspan sweep on the whole
    set, and vs ``deck_max=True`` (every point searched) on a subset `sub` = (trains, speeds),
    with the same envelope and position required."""
    out: dict = {"bridge": bridge, "n_speeds": int(speeds.size)}
    sweeps = {}
    for key, kw in (("midspan", {}), ("envelope", {"deck_max": "envelope"})):
        sweeps[key], out[f"t_{key}_s"], out[f"mem_{key}_mb"] = _timed_peak_memory(
            lambda kw=kw: modal_tbi.sweep(bridge, trains, speeds, **kw)
        )
    out["ratio_envelope_vs_midspan"] = out["t_envelope_s"] / out["t_midspan_s"]
    env = sweeps["envelope"]
    out["peak_acc_deck_ms2"] = env.peak()
    out["peak_acc_midspan_ms2"] = sweeps["midspan"].peak()
    i = int(np.argmax(env.envelope()))
    out["x_peak_acc_m"] = float(env.envelope_x()[i])
    sub_trains, sub_speeds = sub
    out["subset"] = {"trains": sub_trains, "n_speeds": int(sub_speeds.size)}
    for key, mode in (("all_points", True), ("envelope", "envelope")):
        res, t, mem = _timed_peak_memory(
            lambda mode=mode: modal_tbi.sweep(bridge, sub_trains, sub_speeds, deck_max=mode)
        )
        out["subset"][f"t_{key}_s"], out["subset"][f"mem_{key}_mb"] = t, mem
        sweeps[f"sub_{key}"] = res
    a, b = sweeps["sub_all_points"], sweeps["sub_envelope"]
    out["subset"]["ratio_all_points_vs_envelope"] = (
        out["subset"]["t_all_points_s"] / out["subset"]["t_envelope_s"]
    )
    out["subset"]["max_rel_diff_envelope"] = float(
        np.max(np.abs(a.envelope() - b.envelope()) / a.envelope())
    )
    out["subset"]["same_position"] = bool(np.array_equal(a.envelope_x(), b.envelope_x()))
    log(
        f"deck max {bridge}: envelope {out['t_envelope_s']:.2f} s vs midspan "
        f"{out['t_midspan_s']:.2f} s; subset all points {out['subset']['t_all_points_s']:.2f} s "
        f"vs envelope {out['subset']['t_envelope_s']:.2f} s"
    )
    return out


# --------------------------------------------------------------------------------------------
# baselines (written as a user would, on the same modal equations)
# --------------------------------------------------------------------------------------------


def modal_force(ms, P, a, L, v, t):
    """F_n(t) = sum_j P_j phi_n(v t - a_j) over the axles on the span: (n_modes,) [N]."""
    x = v * t - a
    on = (x >= 0.0) & (x <= L)
    if not on.any():
        return np.zeros(ms.n_modes)
    return ms.phi(x[on]) @ P[on]


def modal_force_many(ms, P, a, L, v, t, chunk=4096):
    """F_n at many times t: (n_t, n_modes) [N]."""
    out = np.zeros((t.size, ms.n_modes))
    for i0 in range(0, t.size, chunk):
        tc = t[i0 : i0 + chunk]
        x = v * tc[:, None] - a[None, :]
        on = (x >= 0.0) & (x <= L)
        it, ia = np.nonzero(on)
        if it.size == 0:
            continue
        w = ms.phi(x[it, ia]) * P[ia]  # (n_modes, K)
        for n in range(ms.n_modes):
            out[i0 : i0 + tc.size, n] = np.bincount(it, weights=w[n], minlength=tc.size)
    return out


def t_end_of(ms, train, L, v):
    return (float(train.axle_positions[-1]) + L) / v + max(3.0 / float(ms.f[0]), 0.5)


def refined_peak(f, t, y, dt, n_cand=8, n_fine=41):
    """max |f| near the largest local maxima of the samples y = f(t), refined on a fine grid."""
    ay = np.abs(y)
    if ay.size < 3:
        return float(ay.max())
    interior = np.flatnonzero((ay[1:-1] >= ay[:-2]) & (ay[1:-1] >= ay[2:])) + 1
    cand = np.concatenate([interior, [0, ay.size - 1]])
    cand = cand[np.argsort(ay[cand])[::-1][:n_cand]]
    best = float(ay.max())
    for i in cand:
        tf = np.linspace(max(t[i] - dt, t[0]), min(t[i] + dt, t[-1]), n_fine)
        best = max(best, float(np.abs(f(tf)).max()))
    return best


def run_solve_ivp(ms, zeta, phi_mid, train, L, v, rtol=1e-8, method="DOP853"):
    """Peak midspan |a| and |w| of one passage by solve_ivp on the modal equations."""
    w, M, n = ms.omega, ms.modal_mass, ms.n_modes
    a = np.asarray(train.axle_positions, dtype=float)
    P = np.asarray(train.axle_loads, dtype=float)
    f_max = float(ms.f.max())
    c, k = 2.0 * zeta * w, w * w

    def rhs(t, y):
        q, qd = y[:n], y[n:]
        return np.concatenate([qd, modal_force(ms, P, a, L, v, t) / M - c * qd - k * q])

    qs = P.max() / (M * k)  # static modal deflection under one axle [m]
    atol = 1e-3 * rtol * np.concatenate([qs, qs * w])
    t_end = t_end_of(ms, train, L, v)
    sol = solve_ivp(
        rhs,
        (0.0, t_end),
        np.zeros(2 * n),
        method=method,
        rtol=rtol,
        atol=atol,
        max_step=1.0 / (10.0 * f_max),
        dense_output=True,
    )
    if not sol.success:  # pragma: no cover
        raise RuntimeError(sol.message)

    def acc(t):
        y = sol.sol(t)
        q, qd = y[:n], y[n:]
        F = modal_force_many(ms, P, a, L, v, t).T
        return phi_mid @ (F / M[:, None] - c[:, None] * qd - k[:, None] * q)

    def disp(t):
        return phi_mid @ sol.sol(t)[:n]

    dt = 1.0 / (40.0 * f_max)
    t = np.arange(0.0, t_end, dt)
    pa = refined_peak(acc, t, acc(t), dt)
    pd = refined_peak(disp, t, disp(t), dt)
    return pa, pd


def run_newmark(ms, zeta, phi_mid, train, L, v):
    """Peak midspan |a| and |w| on the samples of a Newmark average-acceleration integration."""
    w, M, n = ms.omega, ms.modal_mass, ms.n_modes
    a = np.asarray(train.axle_positions, dtype=float)
    P = np.asarray(train.axle_loads, dtype=float)
    dt = 1.0 / (20.0 * float(ms.f.max()))
    t = np.arange(0.0, t_end_of(ms, train, L, v) + 0.5 * dt, dt)
    p = modal_force_many(ms, P, a, L, v, t) / M
    gamma, beta = 0.5, 0.25
    c, k = 2.0 * zeta * w, w * w
    khat = k + gamma / (beta * dt) * c + 1.0 / (beta * dt * dt)
    a1 = 1.0 / (beta * dt * dt) + gamma / (beta * dt) * c
    a2 = 1.0 / (beta * dt) + (gamma / beta - 1.0) * c
    a3 = (0.5 / beta - 1.0) + dt * (0.5 * gamma / beta - 1.0) * c
    u = np.zeros(n)
    ud = np.zeros(n)
    udd = p[0] - c * ud - k * u
    U = np.empty((t.size, n))
    A = np.empty((t.size, n))
    U[0], A[0] = u, udd
    for i in range(t.size - 1):
        un = (p[i + 1] + a1 * u + a2 * ud + a3 * udd) / khat
        du = un - u
        udn = (
            gamma / (beta * dt) * du
            + (1.0 - gamma / beta) * ud
            + dt * (1.0 - 0.5 * gamma / beta) * udd
        )
        uddn = du / (beta * dt * dt) - ud / (beta * dt) - (0.5 / beta - 1.0) * udd
        u, ud, udd = un, udn, uddn
        U[i + 1], A[i + 1] = u, udd
    return float(np.abs(A @ phi_mid).max()), float(np.abs(U @ phi_mid).max())


BASELINES = {"solve_ivp-DOP853": run_solve_ivp, "newmark-avg-acc": run_newmark}


def baseline_speeds(res, trains: list[str], n_base: int) -> np.ndarray:
    """Each baseline train's critical speed (from the sweep) plus speeds spread over the range [m/s]."""
    crit = [round(res.critical_speed(train=t) * KMH) for t in trains]
    fill = np.round(np.linspace(420.0, 140.0, max(n_base - len(set(crit)), 1)))
    kmh: list[float] = []
    for s in [*crit, *fill.tolist()]:
        if s not in kmh:
            kmh.append(float(s))
    return np.array(kmh) / KMH


def run_baselines(bridge: str, res, trains: list[str], n_base: int, ours_per_run: float):
    br = modal_tbi.load_bridge(bridge)
    ms = br.modes()
    zeta = ms.damping_ratio
    L = br.span
    phi_mid = ms.phi([0.5 * L])[:, 0]
    v = baseline_speeds(res, trains, n_base)
    ref = modal_tbi.sweep(bridge, trains, v)  # ours at the same speeds (midspan)
    ref_acc = ref.results["MF"].acceleration[:, 0, :]
    ref_disp = ref.results["MF"].displacement[:, 0, :]
    out = []
    for name, fn in BASELINES.items():
        t_total = 0.0
        rel_a, rel_d = [], []
        for it, tname in enumerate(trains):
            tr = modal_tbi.load_train(tname)
            for iv, vv in enumerate(v):
                t0 = time.perf_counter()
                pa, pd = fn(ms, zeta, phi_mid, tr, L, float(vv))
                dt = time.perf_counter() - t0
                t_total += dt
                ea = abs(pa - ref_acc[it, iv]) / ref_acc[it, iv]
                ed = abs(pd - ref_disp[it, iv]) / ref_disp[it, iv]
                rel_a.append(ea)
                rel_d.append(ed)
                log(
                    f"  {name:17s} {bridge:14s} {tname:8s} {vv * KMH:6.1f} km/h "
                    f"{dt:7.3f} s  acc {pa:9.4f} m/s2 (rel {ea:.1e})  disp rel {ed:.1e}"
                )
        n_runs = len(trains) * v.size
        t_per = t_total / n_runs
        out.append(
            {
                "name": name,
                "bridge": bridge,
                "trains": list(trains),
                "speeds_kmh": [round(float(s) * KMH, 6) for s in v],
                "n_runs": n_runs,
                "t_per_run_s": t_per,
                "ours_t_per_run_s": ours_per_run,
                "speedup": t_per / ours_per_run,
                "max_rel_diff_acc": float(max(rel_a)),
                "max_rel_diff_disp": float(max(rel_d)),
            }
        )
    return out


# --------------------------------------------------------------------------------------------
# main
# --------------------------------------------------------------------------------------------


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="timed repeats after the warm-up")
    ap.add_argument("--tiny", action="store_true", help="small CI variant (a few seconds)")
    ap.add_argument("--out", type=Path, help="also write the JSON to this file")
    args = ap.parse_args(argv)
    if args.repeat < 1:
        ap.error("--repeat must be >= 1")

    if args.tiny:
        trains: str | list[str] = ["HSLM-A1", "HSLM-A2", "HSLM-A3"]
        speeds_kmh = np.linspace(140.0, 420.0, 21)
        base_trains, n_base = ["HSLM-A1"], 2
    else:
        trains = "HSLM-A"
        speeds_kmh = np.arange(140.0, 421.0, 1.0)
        base_trains, n_base = ["HSLM-A1", "HSLM-A7"], 10
    speeds = speeds_kmh / KMH

    doc: dict = {"machine": machine_info(), "cases": [], "baselines": []}
    results = {}
    for bridge in BRIDGES:  # all sweeps first, so each cold call really is the first
        log(f"sweep {bridge}: {speeds.size} speeds, repeat {args.repeat}")
        res, t_cold, times = time_sweep(bridge, trains, speeds, args.repeat)
        results[bridge] = res
        n_tr = len(res.train_names)
        best = min(times)
        case = {
            "bridge": bridge,
            "train": res.train,
            "n_speeds": int(speeds.size),
            "n_trains": n_tr,
            "n_modes": res.info.n_modes,
            "f_max_hz": res.info.f_max_hz,
            "repeat": args.repeat,
            "t_cold_s": t_cold,
            "t_best_s": best,
            "t_median_s": statistics.median(times),
            "t_all_s": times,
            "target_s": TARGET_S,
            "meets_target": bool(best < TARGET_S),
            "peak_acc_ms2": res.peak("MF", "acceleration"),
            "critical_speed_kmh": round(res.critical_speed("MF", "acceleration") * KMH, 6),
            "peak_disp_m": res.peak("MF", "displacement"),
        }
        doc["cases"].append(case)
        log(
            f"  cold {t_cold:.3f} s, best {best:.3f} s, median {case['t_median_s']:.3f} s; "
            f"peak {case['peak_acc_ms2']:.4g} m/s2 at {case['critical_speed_kmh']:g} km/h"
        )
    if args.tiny:
        sub = (["HSLM-A1"], speeds[::5])
    else:
        sub = (["HSLM-A1", "HSLM-A7"], speeds[:: max(1, speeds.size // 20)])
    doc["deck_max"] = [deck_max_case(b, trains, speeds, sub) for b in BRIDGES]
    for case in doc["cases"]:
        bridge = case["bridge"]
        ours = case["t_best_s"] / (case["n_trains"] * case["n_speeds"])
        log(f"baselines {bridge}: {base_trains}, ours {ours * 1e3:.3f} ms per train x speed")
        doc["baselines"].extend(run_baselines(bridge, results[bridge], base_trains, n_base, ours))
    try:
        doc["machine"]["loadavg_1_5_15_at_end"] = [round(x, 2) for x in os.getloadavg()]
    except OSError:  # pragma: no cover
        doc["machine"]["loadavg_1_5_15_at_end"] = None

    text = json.dumps(doc, indent=2)
    if args.out is not None:
        args.out.write_text(text + "\n")
    print(text)
    return doc


if __name__ == "__main__":
    main()
