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
    s = mt.analysis.setup(bridge, n_modes, None, 0.0, None, False)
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
    ],
)
def test_vectorised_event_pass_equals_the_loop(bridge, train, n_modes):
    args = _inputs(bridge, train, [30.0, 55.5, 97.2], n_modes)
    A, B = mfm._event_amplitudes(*args)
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
