"""Bending moments, shears and deflections under moving forces: `load_effects`
(mode-acceleration method).

Mode n obeys ``q_n'' + 2 zeta_n w_n q_n' + w_n^2 q_n = F_n / M_n``, so
``q_n = F_n / (M_n w_n^2) - (q_n'' + 2 zeta_n w_n q_n') / w_n^2``.  Summed over *all* modes the
first term is the static response to the loads where they are, so the moment
``M = -EI sum phi_n'' q_n`` is exactly

    M(x, t) = M_stat(x, t) + EI sum_n phi_n''(x) (q_n'' + 2 zeta_n w_n q_n') / w_n^2,

and the truncated sum converges fast: the static part, which plain modal summation needs many
modes for (the moment under a point load has a kink), is the exact influence line
(`bridges.statics`); the modes carry only the dynamic part.  The shear likewise with
phi_n''', the deflection with phi_n.  ``summation="modal"`` gives the plain summation ``M = -EI sum phi_n'' q_n`` for
comparison (it converges like 1/n at a loaded section).

The response is sampled uniformly in train position (``ds``: ``samples_per_period`` samples
per period of the highest mode at the lowest speed, at most L / 200) and at every position
where an axle is at a section (the static moment's kinks, the shear's jumps), so that the
static part is exact at every sample, its maximum among them, and the same for all speeds;
then over the free vibration after the last axle leaves (3 periods of f1).  The maxima are the largest samples: for a sinusoid at the
highest mode sampled 20 times per period, at most 1.2 % low (1 - cos(pi / 20)); the moments
and shears are dominated by the first mode, sampled far more densely.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace
from pathlib import Path
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike

from ..bridges import Bridge, load_bridge
from ..bridges.statics import deflection_lines, influence_lines
from ..codes import en1991_2 as ec
from ..errors import bad_value
from ..results.load_effects import LoadEffects
from ..solvers.moving_forces import solve_modal
from ..trains import Train, TrainSet
from .options import AnalysisOptions, refuse_unused, resolve_options
from .setup import check_speeds, setup, train_list

METHODS = ("mode-acceleration", "modal")
TAIL_PERIODS = 3.0
#: samples per block of the dynamic evaluation (memory: ~100 bytes per sample and mode)
_BLOCK = 200_000


def load_effects(
    bridge: Bridge | str | Path,
    train: Train | TrainSet | str | Path,
    speeds: ArrayLike,
    sections: ArrayLike | None = None,
    options: AnalysisOptions | None = None,
    *,
    summation: str = "mode-acceleration",
    history_samples_per_period: float = 20.0,
    **option_fields: Any,
) -> LoadEffects:
    """Largest bending moment and shear at `sections` under moving forces, per train and
    speed, with their static values (the slow passage) and the dynamic factors phi'_dyn.

    Parameters
    ----------
    bridge, train, speeds
        As in `sweep` (speeds in m/s).
    sections : array_like, optional
        Sections [m] (default midspan).
    options : AnalysisOptions, optional
        Its `n_modes` / `fmax` (default: the EN 1991-2 rule), `delta_zeta` and `workers`
        (threads over the trains, default min(4, CPUs)) are used; the sections replace its
        `points`.
    summation : {"mode-acceleration", "modal"}
        Mode-acceleration (static correction, the default) or plain modal summation.
    history_samples_per_period : float
        Samples of the passage per period of the highest mode at the lowest speed (>= 8).
    **option_fields
        Fields of `AnalysisOptions` given as keywords.
    """
    if "method" in option_fields:  # the summation's old name: not the solver's `method`
        raise bad_value(
            "method",
            option_fields["method"],
            f"load_effects chooses its summation with summation= ({', '.join(METHODS)})",
        )
    o = resolve_options(options, option_fields, "load_effects")
    why = "runs moving forces at the sections (the sections replace points)"
    refuse_unused(o, ("n_modes", "fmax", "delta_zeta", "workers", "limits"), "load_effects", why)
    if summation not in METHODS:
        raise bad_value("summation", summation, f"use one of {', '.join(METHODS)}")
    spp = history_samples_per_period
    if not (isinstance(spp, int | float) and spp >= 8):
        raise bad_value("history_samples_per_period", spp, "use at least 8 (default 20)")
    # (any array_like of sections: AnalysisOptions checks and converts them)
    s = setup(bridge, replace(o, points=cast(Any, sections), deck_max=False))
    name, trains = train_list(train)
    v = check_speeds(speeds)
    ms, L = s.modes, s.modes.span
    x = s.x_obs
    EI = ms.EI(x)[:, None]  # (n_s, 1)
    shapes = {"moment": ms.d2phi(x).T * EI, "shear": ms.d3phi(x).T * EI}  # (n_s, n_m) x EI
    shapes["deflection"] = -ms.phi(x).T  # w = sum phi q: the same form with -phi
    shapes["rotation"] = -ms.dphi(x).T  # w' likewise
    ds = min(float(v.min()) / (spp * float(ms.f.max())), L / 200.0)
    out = {q: np.zeros((len(trains), v.size, x.size)) for q in shapes}
    stat = {q: np.zeros((len(trains), x.size)) for q in shapes}

    def one(it: int) -> None:
        a, P = trains[it].axle_positions, trains[it].axle_loads
        s_end = float(a[-1]) + L
        # uniform in train position, plus every position with an axle at a section (where
        # the static moment has its kinks and the shear its jumps)
        kinks = (a[None, :] + x[:, None]).ravel()
        pos = np.union1d(np.arange(0.0, s_end + 0.5 * ds, ds), kinks[kinks <= s_end])
        static = _static(s.bridge, x, a, P, pos)  # (n_s, n_pos) each
        for q in shapes:
            stat[q][it] = np.abs(static[q]).max(axis=1)
        sol = solve_modal(ms, a, P, v, s.zeta)
        for iv in range(v.size):
            peak = _dynamic_peaks(sol, iv, pos, ds, static, shapes, s.zeta, ms, summation)
            for q in shapes:
                out[q][it, iv] = peak[q]

    n_workers = min(o.workers or min(4, os.cpu_count() or 1), len(trains))
    if n_workers > 1:  # trains on threads: the compiled evaluation releases the GIL
        with ThreadPoolExecutor(max_workers=n_workers) as ex:
            list(ex.map(one, range(len(trains))))
    else:
        for it in range(len(trains)):
            one(it)
    return LoadEffects(
        bridge=s.bridge.name,
        train=name,
        train_names=tuple(t.name for t in trains),
        speed=v,
        sections=x,
        summation=summation,
        moment=out["moment"],
        shear=out["shear"],
        moment_static=stat["moment"],
        shear_static=stat["shear"],
        deflection=out["deflection"],
        deflection_static=stat["deflection"],
        rotation=out["rotation"],
        rotation_static=stat["rotation"],
        n_modes=ms.n_modes,
        info={
            "ds_m": ds,
            "samples_per_period": spp,
            "tail_periods": TAIL_PERIODS,
            "f_max_hz": float(ms.f.max()),
            "delta_zeta": o.delta_zeta,
        },
    )


def _static(bridge, x, a, P, pos) -> dict[str, np.ndarray]:
    """Static moment, shear and deflection at the sections (n_s, n_pos) for the train at
    positions `pos` (first axle's distance past the span entrance; axles off the span carry
    nothing)."""
    xa = pos[:, None] - a[None, :]  # (n_pos, n_ax) axle positions on the deck
    on = (xa >= 0) & (xa <= bridge.span)
    k, j = np.nonzero(on)
    Mi, Vi = influence_lines(bridge, x, xa[k, j])  # (n_s, n_on)
    Wi, Ri = deflection_lines(bridge, x, xa[k, j])
    out = {}
    for q, infl in (("moment", Mi), ("shear", Vi), ("deflection", Wi), ("rotation", Ri)):
        total = np.zeros((x.size, pos.size))
        np.add.at(total.T, k, (infl * P[j][None, :]).T)
        out[q] = total
    return out


def _dynamic_peaks(sol, iv, pos, ds, static, shapes, zeta, ms, summation) -> dict[str, np.ndarray]:
    """max |M|, |V| over the forced samples (uniform in train position) and the free tail, for
    speed `iv` (n_s,) each."""
    v = float(sol.speeds[iv])
    pe = sol.events.pos
    ie = np.clip(np.searchsorted(pe, pos, side="right") - 1, 0, pe.size - 1)
    tau = (pos - pe[ie]) / v
    w = ms.omega
    dt = ds / v
    t_tail = np.arange(dt, TAIL_PERIODS / float(ms.f[0]) + dt, dt)
    tau_tail = (pos[-1] - pe[-1]) / v + t_tail  # the free vibration (last interval)
    peak = {q: np.zeros(shapes[q].shape[0]) for q in shapes}
    for part_ie, part_tau, with_static in ((ie, tau, True), (None, tau_tail, False)):
        n = part_tau.size
        for lo in range(0, n, _BLOCK):
            sl = slice(lo, min(n, lo + _BLOCK))
            iev = np.full(sl.stop - sl.start, pe.size - 1) if part_ie is None else part_ie[sl]
            q0, q1, q2 = sol.evaluate(np.full(iev.size, iv), iev, part_tau[sl], (0, 1, 2))
            if summation == "modal":
                modal = -q0  # M = -EI sum phi'' q
            else:
                modal = (q2 + 2 * zeta * w * q1) / w**2  # M - M_stat = EI sum phi'' (...)
            for q, shp in shapes.items():
                y = modal @ shp.T  # (n, n_s)
                if with_static and summation != "modal":
                    y = y + static[q][:, sl].T
                peak[q] = np.maximum(peak[q], np.abs(y).max(axis=0))
    return peak


LM71_QUANTITIES = ("deflection", "rotation", "moment", "shear")


def lm71_static(
    bridge: Bridge | str | Path,
    sections: ArrayLike | None = None,
    quantity: str = "deflection",
    *,
    alpha: float = 1.0,
    n_grid: int = 4001,
    sleepers: float | None = None,
) -> dict[str, np.ndarray]:
    """Static extreme of a load effect under Load Model 71 x alpha (EN 1991-2 6.3.2), per
    section: the four axles placed anywhere along the track (on and partly off the span) and
    the distributed load wherever it increases the effect (where the influence line has the
    sign of the extreme), outside the group's 6.4 m.  The extreme of larger magnitude of the
    two signs is returned, signed.

    Returns ``{"value": (n_s,), "group_centre_m": (n_s,)}``: deflection [m] and rotation [rad]
    positive in the load's direction / with dw/dx, moment [N m] sagging positive, shear [N].
    The influence lines come from `bridges.statics`; the distributed load is integrated on
    `n_grid` points by the trapezoidal rule (relative error ~1e-7 at 4001).  `sleepers` (a
    sleeper spacing a [m], e.g. 0.6) spreads each axle load over three sleepers, 0.25 / 0.5 /
    0.25 at -a, 0, +a (EN 1991-2 6.3.6.1(1)).
    """
    if quantity not in LM71_QUANTITIES:
        raise bad_value("quantity", quantity, f"use one of {', '.join(LM71_QUANTITIES)}")
    if not (isinstance(alpha, int | float) and 0 < alpha <= 2):
        raise bad_value("alpha", alpha, "give the classification factor (1.0, 1.33, ...)")
    br = load_bridge(bridge)
    L = br.span
    x = np.atleast_1d(np.asarray([0.5 * L] if sections is None else sections, dtype=float))
    xi = np.linspace(0.0, L, int(n_grid))
    lines = deflection_lines if quantity in ("deflection", "rotation") else influence_lines
    eta = lines(br, x, xi)[0 if quantity in ("deflection", "moment") else 1]  # (n_s, n_grid)
    offsets = np.asarray(ec.LM71_AXLE_OFFSETS_M)
    shares = np.ones(offsets.size)
    if sleepers is not None:
        if not (isinstance(sleepers, int | float) and 0 < sleepers < 0.8):
            raise bad_value("sleepers", sleepers, "give the sleeper spacing in m (0 < a < 0.8)")
        offsets = (offsets[:, None] + float(sleepers) * np.array([-1.0, 0.0, 1.0])).ravel()
        shares = np.tile(ec.SLEEPER_SHARES, 4)
    half = ec.LM71_GROUP_HALF_LENGTH_M
    centres = np.linspace(offsets[0], L - offsets[0], int(n_grid))  # the group on the span
    value = np.zeros(x.size)
    where = np.zeros(x.size)
    for i in range(x.size):
        c = np.union1d(centres, x[i] - offsets)  # every axle once exactly at the section
        best = None
        for sign in (1.0, -1.0):
            part = np.clip(sign * eta[i], 0.0, None)
            cum = np.concatenate([[0.0], np.cumsum(0.5 * (part[1:] + part[:-1]) * np.diff(xi))])
            window = np.interp(np.clip(c + half, 0, L), xi, cum) - np.interp(
                np.clip(c - half, 0, L), xi, cum
            )
            udl = ec.LM71_UDL_N_PER_M * (cum[-1] - window)
            axles = ec.LM71_AXLE_N * np.interp(
                c[:, None] + offsets, xi, sign * eta[i], left=0, right=0
            )
            total = axles @ shares + udl  # the effect's magnitude with this sign
            k = int(np.argmax(total))
            if best is None or total[k] > best[0]:
                best = (total[k], sign, c[k])
        assert best is not None  # both signs tried
        value[i], where[i] = alpha * best[1] * best[0], best[2]
    return {"value": value, "group_centre_m": where}
