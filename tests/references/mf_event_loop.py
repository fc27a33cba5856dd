"""The moving-force amplitudes by the plain event-by-event loop (the package's algorithm
before it was vectorised over events, kept as the reference of `solvers.moving_forces`).

One pass over the sorted events: the homogeneous amplitude X is propagated (phase and decay)
between events and, when axle j enters (leaves) a segment, absorbs minus (plus) the particular
state of its terms there; the particular amplitudes are summed over the axles on each segment
at every event.
"""

from __future__ import annotations

import numpy as np


def event_amplitudes(ev, terms, a, P, v, s, mu, CH):
    """A (n_ev, n_v, n_m) and B (n_ev, n_v, n_m, n_k), as `moving_forces._event_amplitudes`."""

    def homogeneous(d0, v0):  # Re K = d0, Re(s K) = v0
        return d0 + 1j * (s.real * d0 - v0) / s.imag

    def jump(z, idx):
        chz = CH[:, :, idx] * z[None]
        return homogeneous(chz.real.sum(-1), (chz * mu[:, :, idx]).real.sum(-1))

    n_ev = ev.pos.size
    n_m, n_k = terms.lam.shape
    A = np.empty((n_ev, v.size, n_m), dtype=complex)
    B = np.empty((n_ev, v.size, n_m, n_k), dtype=complex)
    X = np.zeros((v.size, n_m), dtype=complex)
    on = [set() for _ in terms.of_seg]
    prev = ev.pos[0]
    for e in range(n_ev):
        X = X * np.exp(s * ((ev.pos[e] - prev) / v)[:, None])
        prev = ev.pos[e]
        j, so, si = ev.axle[e], ev.seg_out[e], ev.seg_in[e]
        if so >= 0:
            X = X + jump(P[j] * terms.z_out[:, terms.of_seg[so]], terms.of_seg[so])
            on[so].discard(int(j))
        if si >= 0:
            X = X - jump(P[j] * terms.z_in[:, terms.of_seg[si]], terms.of_seg[si])
            on[si].add(int(j))
        A[e] = X
        Y = np.zeros((n_m, n_k), dtype=complex)
        for sg, axles in enumerate(on):
            idx = terms.of_seg[sg]
            for jj in axles:
                Y[:, idx] += P[jj] * np.exp(
                    terms.lam[:, idx] * (ev.pos[e] - a[jj] - terms.ref[idx])
                )
        B[e] = CH * Y[None]
    return A, B
