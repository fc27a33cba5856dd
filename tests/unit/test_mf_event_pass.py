"""The vectorised event pass of the moving-force solver equals the plain event loop
(`tests.references.mf_event_loop`) to rounding, on a one-segment and a three-segment
(spring-supported) bridge, and over many accumulation blocks (high modes, long train).

Tolerance 1e-10 of the largest amplitude: both sum the same terms in another order (the
blocked cumulative sum rescales by at most exp(_BLOCK_DECAY) = e^50 inside a block)."""

from __future__ import annotations

import numpy as np
import pytest

import modal_tbi as mt
from modal_tbi.solvers import moving_forces as mfm
from modal_tbi.solvers.events import build_events
from tests.references.mf_event_loop import event_amplitudes


def _inputs(bridge, train, speeds, n_modes=None):
    s = mt.analysis.setup(bridge, mt.AnalysisOptions(n_modes=n_modes))
    tr = mt.load_train(train)
    v = np.asarray(speeds, dtype=float)
    zeta = s.zeta
    terms = mfm._active_terms(s.modes)
    wd = s.modes.omega * np.sqrt(1 - zeta**2)
    sv = np.broadcast_to(-zeta * s.modes.omega + 1j * wd, (v.size, terms.lam.shape[0])).copy()
    mu = terms.lam[None] * v[:, None, None]
    om = s.modes.omega
    H = 1 / (mu**2 + (2 * zeta * om)[None, :, None] * mu + (om**2)[None, :, None])
    CH = terms.C[None] * H / s.modes.modal_mass[None, :, None]
    ev = build_events(tr.axle_positions, s.modes.nodes)
    return ev, terms, tr.axle_positions, tr.axle_loads, v, sv, mu, CH


@pytest.mark.parametrize(
    "bridge, train, n_modes",
    [
        ("erri-d214-10m", "ICE2", None),
        ("orrvik", "HSLM-A1", None),
        ("ava", "ICE2", 6),
        ("erri-d214-10m", "ICE2-24", 12),
        ("sbd-three-span", "HSLM-A1", None),
        ("series-3x10m", "ICE2", None),
    ],
)
def test_vectorised_event_pass_equals_the_loop(bridge, train, n_modes):
    args = _inputs(bridge, train, [30.0, 55.5, 97.2], n_modes)
    ev, terms, a, P, v, s, mu, CH = args
    A = mfm._accumulate(mfm._jumps(ev, terms, P, s, mu, CH), ev.pos, v, s)
    B = CH[None] * mfm._particular(ev, terms, a, P)[:, None]  # per term, before merging
    A0, B0 = event_amplitudes(*args)
    assert np.max(np.abs(A - A0)) <= 1e-10 * np.max(np.abs(A0))
    assert np.max(np.abs(B - B0)) <= 1e-10 * np.max(np.abs(B0))


def test_many_accumulation_blocks_are_exercised():
    """12 modes of the 10 m beam (f12 ~ 1.4 kHz) under the 667 m ICE 2-24 at 30 m/s: the decay
    over the passage is far beyond exp(_BLOCK_DECAY), so the amplitudes are carried across
    blocks (the case above compares them with the loop)."""
    ev, terms, a, P, v, s, mu, CH = _inputs("erri-d214-10m", "ICE2-24", [30.0], 12)
    decay = float(np.max(-s.real)) * (ev.pos[-1] - ev.pos[0]) / 30.0
    assert decay > 20 * mfm._BLOCK_DECAY


@pytest.mark.parametrize("bridge", ["sbd-three-span", "ava", "series-3x10m"])
def test_merged_terms_give_the_per_term_response(bridge):
    """Terms of one exponent summed over segments (`solve_modal`) give the response of the
    terms kept apart (the per-segment amplitudes summed at evaluation): to rounding, at
    samples spread over the passage; and fewer terms (three per distinct section)."""
    ev, terms, a, P, v, s, mu, CH = _inputs(bridge, "HSLM-A1", [30.0, 55.5, 97.2])
    ms = mt.analysis.setup(bridge, mt.AnalysisOptions()).modes
    tr = mt.load_train("HSLM-A1")
    sol = mfm.solve_modal(ms, tr.axle_positions, tr.axle_loads, v, ms.damping_ratio)
    assert sol.B.shape[-1] < terms.lam.shape[1]
    A = mfm._accumulate(mfm._jumps(ev, terms, P, s, mu, CH), ev.pos, v, s)
    B = CH[None] * mfm._particular(ev, terms, a, P)[:, None]  # (n_ev, n_v, n_m, n_k)
    rng = np.random.default_rng(3)
    ie = rng.integers(0, ev.pos.size - 1, 400)
    iv = rng.integers(0, v.size, 400)
    tau = rng.uniform(0, 1, 400) * np.diff(ev.pos)[ie] / v[iv]
    for p in (0, 2):
        ref = (A[ie, iv] * s[iv] ** p * np.exp(s[iv] * tau[:, None])).real
        active = ev.occupied[ie][:, terms.seg]  # (N, n_k)
        z = mu[iv] * tau[:, None, None]
        part = np.where(active[:, None, :], B[ie, iv] * mu[iv] ** p * np.exp(z), 0.0)
        ref = ref + part.real.sum(-1)
        got = sol.evaluate(iv, ie, tau, (p,), compiled=False)[0]
        assert np.max(np.abs(got - ref)) <= 1e-9 * np.max(np.abs(ref))


def _two_portal_frames():
    ava = mt.load_bridge("ava")
    return mt.SpanSeries([ava, ava], name="two-ava")


@pytest.mark.parametrize("bridge", ["sbd-three-span", "ava", "ava-fe", "two-ava"])
def test_interval_bounds_hold_and_prune(bridge):
    """The interval bounds of the peak search (`peaks._interval_bounds`: moduli, and the end
    values + d^2/32 max |y''| where y^(p) is continuous) are at least the response's maximum
    on every forced interval (checked on 40 samples per interval, the exact solution), for
    displacement and acceleration, on a continuous deck, a portal frame (phi(0) != 0: the
    accelerations jump when an axle enters), its FE table and two portal frames in a row (a
    jump at the joint); and on the continuous deck they prune: the median bound is within 3x
    the interval's maximum at the side spans (the moduli alone: 11x there)."""
    import importlib

    pk = importlib.import_module("modal_tbi.solvers.peaks")  # the module, not the function

    br = _two_portal_frames() if bridge == "two-ava" else mt.load_bridge(bridge)
    ms = br.modes()
    tr = mt.load_train("HSLM-A1")
    v = np.array([180.0, 250.0]) / 3.6
    sol = mfm.solve_modal(ms, tr.axle_positions, tr.axle_loads, v, ms.damping_ratio)
    sp = getattr(br, "support_positions", np.array([0.0, br.span]))
    phi = np.ascontiguousarray(ms.phi(sp[:-1] + 0.5 * np.diff(sp)).T)
    grid = pk._grid(sol, 8.0)
    _, _, mids = pk._coarse_lower_bound(sol, phi, (0, 2), grid)
    bounds = pk._interval_bounds(sol, phi, (0, 2), grid.dur, mids)
    # the compiled one-pass kernel (`_compiled.interval_moduli`) is the numpy reference
    if mt.solvers._compiled.default():
        from dataclasses import replace

        ref = pk._interval_bounds(replace(sol, compiled=False), phi, (0, 2), grid.dur, mids)
        fast = pk._interval_bounds(replace(sol, compiled=True), phi, (0, 2), grid.dur, mids)
        for p in (0, 2):
            np.testing.assert_allclose(fast[p], ref[p], rtol=1e-12, atol=1e-300)
    n_ev = sol.events.pos.size
    u = np.linspace(0.0, 1.0, 40)
    for iv in range(v.size):
        ie = np.repeat(np.arange(n_ev - 1), u.size)
        tau = np.tile(u, n_ev - 1) * grid.dur[iv, ie]
        vals = sol.evaluate(np.full(ie.size, iv), ie, tau, (0, 2), compiled=False)
        for p, q in zip((0, 2), vals, strict=True):
            y = np.abs(q @ phi.T).reshape(n_ev - 1, u.size, -1).max(axis=1)
            b = bounds[p][iv, :-1]
            assert np.all(b >= y * (1 - 1e-9) - 1e-15 * y.max()), (bridge, p, iv)
            if bridge == "sbd-three-span" and p == 0:
                side = y[:, [0, 2]] > 1e-3 * y.max()
                assert np.median((b[:, [0, 2]] / np.maximum(y[:, [0, 2]], 1e-300))[side]) < 3


@pytest.mark.parametrize(
    "bridge, train, n_modes",
    [("erri-d214-10m", "ICE2-24", 12), ("sbd-three-span", "HSLM-A1", None)],
)
def test_compiled_accumulation_equals_the_blocked_sum(bridge, train, n_modes):
    """The compiled recurrence A[e] = A[e-1] e^{s dt} + J[e] (`_compiled.accumulate`) equals
    the numpy blocked cumulative sum (`_accumulate`, the reference) to 1e-10 of the largest
    amplitude, over many blocks (12 modes of the 10 m beam under ICE 2-24: see above)."""
    from modal_tbi.solvers import _compiled

    if not _compiled.default():
        pytest.skip("numba not installed")
    ev, terms, a, P, v, s, mu, CH = _inputs(bridge, train, [30.0, 55.5, 97.2], n_modes)
    J = mfm._jumps(ev, terms, P, s, mu, CH)
    ref = mfm._accumulate(J, ev.pos, v, s)
    t = np.ascontiguousarray((ev.pos - ev.pos[0])[:, None] / v[None, :])
    got = _compiled.accumulate(J, t, np.ascontiguousarray(s))
    assert np.max(np.abs(got - ref)) <= 1e-10 * np.max(np.abs(ref))
