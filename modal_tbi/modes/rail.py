"""The rail path: the rails bend over the deck ends and every other kink of the deck line.

The deck-only model lets each wheel follow the deck itself: at a simply supported end of a
deflected deck the wheel path has a slope kink (rigid embankment -> rotating deck end), at a
moving end a jump (`modes.approach` bridges that one), and at the joints of a `SpanSeries`
both.  Wheels kept on the rail ride such kinks with a finite jump of their acceleration; a
wheel on a contact spring rings at the contact frequency, and for a whole train the deck
acceleration then grows with the contact stiffness (issue 14).  Real rails are continuous
beams: they cannot follow a kink.

Model
-----
The two rails of the track are one Euler–Bernoulli beam (bending stiffness EI) on a Winkler
layer of modulus k (rail pads, sleepers, ballast) whose base is the deck line ``w(x)``: the
deflection of the deck on the bridge, zero on the embankments.  Rails and layer are massless
and quasi-static (their own frequencies are far above the deck's), so the rail line ``r``
under a deck deflection ``w`` is ::

    EI r'''' + k r = k w,      l = (4 EI / k)^(1/4),

i.e. the convolution of w with the Hetenyi kernel ``(1/2l) exp(-|x|/l)(cos(x/l) + sin(|x|/l))``
(Hetenyi 1946, "Beams on elastic foundation", ch. II).  Each mode shape is thereby replaced on
the wheels' line by its rail image ``r_n``, with the deck's frequencies and modal masses (the
rails add neither mass nor stiffness to the deck).  By reciprocity a wheel load P on the rail
reaches the deck through the layer as the distribution ``P G(x - x_P)``, whose generalised
force is ``P r_n(x_P)``: the same image carries motion and load, so every solver (the exact
moving-force one included: the image is again an exponential sum per segment) runs on it
unchanged.  The rails' mass and bending stiffness are not added to the deck's (two 60E1 rails,
12.8 MN m^2, are 0.34 % of the ERRI 10 m beam's EI), and they couple the decks of a
`SpanSeries` only through the wheel path and the spread of the loads, not by a stiffness.
The deck's own response (outputs at the deck points, internal forces) stays on the deck
modes.

Solution: on every segment of the deck line the particular solution of a term ``C exp(lam x)``
of the shape is ``C exp(lam x) / (1 + (lam l)^4 / 4)`` (``lam^4 = beta^4`` for every term of a
beam segment), plus the four homogeneous solutions ``exp((+-1 +- i) x / l)``; on each
embankment the two decaying ones.  r, r', r'' and r''' are continuous at every node (the layer
force k (w - r) is bounded, so even a jump of w leaves r''' continuous), which fixes the
4 (n_seg + 1) real constants by one small linear solve per mode.  The embankment segments
end ``REACH l`` beyond the deck ends, where the image is below ``exp(-REACH) = 1.4e-9`` of its
value at the end (it is cut to zero there).

The rails' own deflection under a wheel (the travelling basin, stiffness ``2 k l`` per axle on
uniform support) is not part of the path: under a constant load it travels at constant depth;
its dynamic part is a spring in series with the wheel–rail contact (give the series value as
``contact_stiffness`` to include it).  Parameters: the rails' EI and the track modulus of
`modes.approach` (the modulus an assumption), through the same characteristic length l
(``approach_length``), taken equal on the deck and the embankments.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidModelError
from .approach import LineModes
from .base import ModeShapes

FloatArray = NDArray[np.float64]

#: the embankment segments end this many characteristic lengths beyond the deck ends
#: (the image there is below exp(-REACH) of its end value)
REACH = 6.5 * math.pi
#: slots of the exponential terms: the deck's three (oscillating and decaying from the
#: segment start, growing towards its end) and the decaying / growing homogeneous terms
AT_END = np.array([False, False, True, False, True])


def _deck_terms(deck: ModeShapes):
    """The deck's exp_terms as (lam, C) with slots (start, start, end)."""
    lam, C, at_end = deck.exp_terms()
    if lam.shape[2] != 3 or list(at_end) != [False, False, True]:  # pragma: no cover
        raise InvalidModelError("the rail path needs mode shapes as the deck segments' 3 terms")
    return lam, C


def _term_values(lam, C, ell, xi, order):
    """sum over a segment's terms of C lam^order exp(lam (xi - r_k)): complex (n_m,)."""
    r = np.where(AT_END[: lam.shape[-1]], ell, 0.0)
    return np.sum(C * lam**order * np.exp(lam * (xi - r)), axis=-1)


def rail_terms(deck: ModeShapes, length: float):
    """(lam, C, nodes) of the rail images of the deck shapes on the line
    ``[-REACH l, L + REACH l]`` shifted to start at 0 (5 slots per segment, `AT_END`)."""
    lam_d, C_d = _deck_terms(deck)
    n_m, n_seg, _ = lam_d.shape
    ell = float(length)
    X = REACH * ell
    deck_nodes = np.asarray(deck.nodes, float)
    nodes = np.concatenate([[0.0], deck_nodes + X, [deck_nodes[-1] + 2 * X]])
    p, q = (-1 + 1j) / ell, (1 + 1j) / ell
    lam = np.zeros((n_m, n_seg + 2, 5), complex)
    C = np.zeros((n_m, n_seg + 2, 5), complex)
    lam[:, 1:-1, :3] = lam_d
    C[:, 1:-1, :3] = C_d / (1.0 + (lam_d * ell) ** 4 / 4.0)  # the particular solution
    lam[:, :, 3], lam[:, :, 4] = p, q
    # unknowns (complex): E of the entry embankment, (D, E) of every deck segment, D of the
    # exit embankment; each as (Re, Im) columns
    slots = [(0, 4)] + [(s, k) for s in range(1, n_seg + 1) for k in (3, 4)] + [(n_seg + 1, 3)]
    n_u = 2 * len(slots)
    cols_at = [[c for c, (s, _) in enumerate(slots) if s in (j, j + 1)] for j in range(n_seg + 1)]
    lengths = np.diff(nodes)
    A = np.zeros((n_m, n_u, n_u))
    rhs = np.zeros((n_m, n_u))
    for j in range(n_seg + 1):  # node between segments j (left) and j + 1 (right)
        for order in range(4):
            row = 4 * j + order
            # known part: the particular terms, left minus right
            known = _term_values(lam[:, j], C[:, j], lengths[j], lengths[j], order)
            known -= _term_values(lam[:, j + 1], C[:, j + 1], lengths[j + 1], 0.0, order)
            rhs[:, row] = -known.real
            for col in cols_at[j]:
                s, k = slots[col]
                xi = lengths[s] if s == j else 0.0
                r = lengths[s] if AT_END[k] else 0.0
                z = lam[:, s, k] ** order * np.exp(lam[:, s, k] * (xi - r))
                sign = 1.0 if s == j else -1.0
                A[:, row, 2 * col] = sign * z.real  # Re(D z) = Re D Re z - Im D Im z
                A[:, row, 2 * col + 1] = -sign * z.imag
    sol = np.linalg.solve(A, rhs[..., None])[..., 0]
    for col, (s, k) in enumerate(slots):
        C[:, s, k] = sol[:, 2 * col] + 1j * sol[:, 2 * col + 1]
    return lam, C, nodes


@dataclass(frozen=True, eq=False)
class RailPath(LineModes):
    """The rail images of the deck's mode shapes (`ModeShapes` on the rail line; `length` is
    the characteristic length l of the rails on their support)."""

    reach = REACH

    @cached_property
    def _terms(self):
        return rail_terms(self.deck, self.length)

    @property
    def nodes(self) -> FloatArray:
        return self._terms[2]

    def _eval(self, x: ArrayLike, order: int) -> FloatArray:
        """Images (order 0) or their derivatives (1, 2) at rail-line positions: (n_m, n_x);
        zero beyond the line's ends."""
        xi = np.atleast_1d(np.asarray(x, dtype=float))
        lam, C, nodes = self._terms
        seg = np.clip(np.searchsorted(nodes, xi, side="right") - 1, 0, nodes.size - 2)
        local = xi - nodes[seg]
        ref = np.where(AT_END[None, :], np.diff(nodes)[seg][:, None], 0.0)  # (n_x, 5)
        lam_x, C_x = lam[:, seg, :], C[:, seg, :]  # (n_m, n_x, 5)
        val = np.sum(C_x * lam_x**order * np.exp(lam_x * (local[:, None] - ref)), axis=-1).real
        val[:, (xi < 0.0) | (xi > nodes[-1])] = 0.0
        return val

    def exp_terms(self):
        """The images as exponential sums: 5 slots per segment (`AT_END`)."""
        lam, C, _ = self._terms
        return lam, C, AT_END.copy()


def rail_path(ms: ModeShapes, length: float) -> RailPath:
    """The rail images of `ms` for rails of characteristic length `length` > 0 [m]."""
    if not length > 0:
        raise InvalidModelError(
            f"approach_length={length!r} with rail_bending: the rails need a characteristic "
            "length > 0 m (default 0.845 m)"
        )
    return RailPath(ms, float(length))
