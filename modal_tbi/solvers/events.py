"""Axle events: the speed-independent sequence of axles reaching segment boundaries.

Axle j (a_j behind the first axle) reaches node x_b when the train has advanced a_j + x_b; the
sorted list of these train positions is the same at every speed, so the exact moving-force
solution and the fixed-step interaction solver share it across a whole sweep.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Events:
    """Speed-independent event list: axle `axle[e]` reaches node `node[e]` at train position `pos[e]`."""

    pos: FloatArray
    axle: NDArray[np.int_]
    seg_in: NDArray[np.int_]
    seg_out: NDArray[np.int_]
    occupied: NDArray[np.bool_]  # (n_ev, n_seg): segment holds an axle after the event


def build_events(axle_positions: FloatArray, nodes: FloatArray) -> Events:
    """Events of all axles at all segment boundaries, sorted by train position [m]."""
    a = np.asarray(axle_positions, dtype=float)
    nodes = np.asarray(nodes, dtype=float)
    n_seg = nodes.size - 1
    pos = (a[:, None] + nodes[None, :]).ravel()
    axle = np.repeat(np.arange(a.size), nodes.size)
    b = np.tile(np.arange(nodes.size), a.size)
    order = np.lexsort((-b, pos))  # ties: leaving a segment before entering the next one
    pos, axle, b = pos[order], axle[order], b[order]
    seg_in = np.where(b < n_seg, b, -1)
    seg_out = np.where(b >= 1, b - 1, -1)
    change = np.zeros((pos.size, n_seg), dtype=int)  # axles entering minus leaving
    e = np.arange(pos.size)
    change[e[seg_in >= 0], seg_in[seg_in >= 0]] += 1
    change[e[seg_out >= 0], seg_out[seg_out >= 0]] -= 1
    occupied = np.cumsum(change, axis=0) > 0
    return Events(pos=pos, axle=axle, seg_in=seg_in, seg_out=seg_out, occupied=occupied)
