"""The track approach: a continuous wheel path from the embankment onto a deck whose end moves.

Where a mode moves the deck end (phi(0) != 0: spring supports, portal frames, an FE table with
flexible abutments) the wheel path of the deck-only model jumps from the rigid ground to the
deck.  A massive wheel cannot follow a jump; the constrained interaction models then have to
choose what stays continuous (modal velocities, momenta, the wheel's velocity), and the choice
moves the peaks by a few per cent.  The approach model removes the jump.

Model
-----
The track over the embankment is a massless beam (the rails) on a Winkler foundation (the
ballast and the embankment), joined to the deck end by a hinge (no moment: the same idealisation
as the kink of the wheel path at a simply supported end).  A deck-end displacement ``delta``
bends it into the classical semi-infinite solution (Hetenyi 1946, "Beams on elastic
foundation", ch. II) ::

    w(x) = delta exp(-|x| / l) cos(|x| / l),      l = (4 EI_rails / k_track)^(1/4)

for x measured from the deck end into the embankment; ``w(0) = delta``, ``w''(0) = 0``.  Every
mode shape is thereby continued over both approaches (the *track line*), with no mass and no
stiffness of its own (the approach modifies neither frequencies nor modal masses).  By
reciprocity the generalised force of a wheel load P standing on the approach is ``P w_n(x)``:
the same continued shape carries load and motion, so every solver runs unchanged on the track
line.  On the approach the shape is one complex exponential, ``Re(phi(end) exp((+-1 + i) x/l))``,
so the moving-force solution stays exact.

The continuation stops at the third zero of the cosine beyond the deck end (``x = 3.5 pi l``,
where ``|w| <= exp(-3.5 pi) = 1.7e-5 delta``): the path stays continuous there (w = 0), only its
slope has a kink of that relative size.  Coordinates of the track line start at the beginning
of the entry approach: a deck position x is ``x + lead`` on the track line.

Where no mode moves a deck end the continued shapes vanish on the approaches and the model is
the deck-only one exactly (the solvers are then given the deck modes, not the track line).
Only the two ends of the whole structure get approaches: the joints inside a `SpanSeries` of
decks whose ends move keep the jump (a track bridging two moving deck ends is not modelled),
and the load effects of `analysis.load_effects` (moments, shears, the design check's static
part) stay on the deck modes.

Parameters and sources: the rails' bending stiffness of a track of two 60E1 rails, EI =
2 x 210 GPa x 3038.3 cm^4 = 12.76 MN m^2 (second moment of area of the 60E1 profile,
EN 13674-1:2011, Annex A), and a track support modulus of 100 MN/m^2 per track.  The modulus is
an **assumption** (a mid value for ballasted track on an embankment; measured moduli range over
several times this): hence l = 0.845 m by default, a user input (``approach_length``), and the
sensitivity of the peaks to it is part of the verification.  ``approach_length = 0`` gives the
deck-only (jump) model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidModelError
from .base import ModeShapes

FloatArray = NDArray[np.float64]

#: bending stiffness of the two rails of a track, 2 x E I of a 60E1 rail [N m^2]
#: (I = 3038.3 cm^4, EN 13674-1:2011 Annex A; E = 210 GPa)
RAILS_EI = 2 * 210e9 * 3038.3e-8
#: track support modulus [N/m^2] per track: an assumption (see the module docstring)
TRACK_MODULUS = 100e6
#: the continuation ends at this multiple of l beyond each deck end (a zero of the cosine)
REACH = 3.5 * math.pi
#: a deck end "moves" when some shape there exceeds this fraction of its maximum
MOVING_END = 1e-9


def characteristic_length(
    rails_EI: float = RAILS_EI, track_modulus: float = TRACK_MODULUS
) -> float:
    """l = (4 EI / k)^(1/4) of a beam on a Winkler foundation [m]."""
    return float((4.0 * rails_EI / track_modulus) ** 0.25)


#: the default approach length l [m] (0.845 m)
DEFAULT_APPROACH_LENGTH = characteristic_length()


def check_approach_length(value: object) -> float:
    """The approach length as a float >= 0, or a one-line error naming the fix."""
    try:
        ell = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        ell = math.nan
    if not math.isfinite(ell) or ell < 0 or isinstance(value, bool):
        raise InvalidModelError(
            f"approach_length={value!r} is invalid: give the characteristic length of the track "
            f"approach in m (>= 0; default {DEFAULT_APPROACH_LENGTH:.3f} m, 0 = wheel path jumps "
            "onto the deck)"
        )
    return ell


def moving_ends(ms: ModeShapes) -> bool:
    """True if some mode moves a deck end (phi(0) or phi(L) != 0)."""
    L = ms.span
    ends = np.abs(ms.phi(np.array([0.0, L])))
    scale = np.abs(ms.phi(np.linspace(0.0, L, 65))).max(axis=1, keepdims=True)
    return bool(np.any(ends > MOVING_END * np.maximum(scale, 1e-300)))


@dataclass(frozen=True, eq=False)
class LineModes:
    """The deck's modes carried onto the wheels' line, which reaches `reach` x `length` beyond
    each deck end: what the track line (`TrackLine`) and the rail path (`modes.rail.RailPath`)
    share.  Frequencies, modal masses and damping are the deck's; a subclass gives the shapes
    (`_eval`, `exp_terms`) and its `reach`.

    Coordinates: ``xi = x + lead`` with x the deck coordinate; the deck is
    ``lead <= xi <= lead + deck.span``.
    """

    deck: ModeShapes
    length: float  # characteristic length l [m]

    #: the line reaches this multiple of `length` beyond each deck end
    reach = REACH

    @property
    def path_scale(self) -> float:
        """The length over which the wheel path bends [m] (l): the fixed-step solver keeps
        its step in train position below a quarter of it."""
        return self.length

    @property
    def lead(self) -> float:
        """Length of the line ahead of the deck [m] (reach x l)."""
        return self.reach * self.length

    # --- the ModeShapes protocol ------------------------------------------------------------
    @property
    def omega(self) -> FloatArray:
        return self.deck.omega

    @property
    def modal_mass(self) -> FloatArray:
        return self.deck.modal_mass

    @property
    def damping_ratio(self) -> FloatArray:
        return self.deck.damping_ratio

    @property
    def n_modes(self) -> int:
        return self.deck.n_modes

    @property
    def f(self) -> FloatArray:
        return self.deck.f

    @property
    def span(self) -> float:
        return self.deck.span + 2 * self.lead

    def _eval(self, x: ArrayLike, order: int) -> FloatArray:  # pragma: no cover - abstract
        raise NotImplementedError

    def phi(self, x: ArrayLike) -> FloatArray:
        return self._eval(x, 0)

    def dphi(self, x: ArrayLike) -> FloatArray:
        return self._eval(x, 1)

    def d2phi(self, x: ArrayLike) -> FloatArray:
        return self._eval(x, 2)

    def EI(self, x: ArrayLike) -> FloatArray:
        """Bending stiffness of the deck at line positions (0 off the deck)."""
        xi = np.atleast_1d(np.asarray(x, dtype=float))
        on = (xi >= self.lead) & (xi <= self.lead + self.deck.span)
        out = np.zeros(xi.shape)
        if np.any(on):
            out[on] = self.deck.EI(xi[on] - self.lead)
        return out

    def subset(self, n: int):
        return replace(self, deck=self.deck.subset(n))

    def select(self, mask: ArrayLike):
        return replace(self, deck=self.deck.select(mask))  # type: ignore[attr-defined]

    def with_damping(self, damping_ratio: ArrayLike):
        return replace(self, deck=self.deck.with_damping(damping_ratio))


@dataclass(frozen=True, eq=False)
class TrackLine(LineModes):
    """Mode shapes continued over the two track approaches (`ModeShapes` on the track line;
    `length` is the approach's characteristic length l)."""

    @property
    def nodes(self) -> FloatArray:
        X, L = self.lead, self.deck.span
        return np.concatenate([[0.0], np.asarray(self.deck.nodes, float) + X, [L + 2 * X]])

    def _eval(self, xi: ArrayLike, order: int) -> FloatArray:
        """Shapes (order 0) or their derivatives (1, 2) at track-line positions: (n_m, n_x)."""
        xi = np.atleast_1d(np.asarray(xi, dtype=float))
        X, L, ell = self.lead, self.deck.span, self.length
        x = xi - X
        deck_fn = (self.deck.phi, self.deck.dphi, self.deck.d2phi)[order]
        out = deck_fn(np.clip(x, 0.0, L))
        end0, end1 = self.deck.phi(np.array([0.0, L])).T  # (n_m,) each
        for mask, dist, sign, delta in ((x < 0, -x, -1.0, end0), (x > L, x - L, 1.0, end1)):
            if np.any(mask):
                u = dist[mask] / ell
                e = np.exp(-u)
                # d/dx = sign d/du / l of e^-u cos u
                g = (
                    e * np.cos(u),
                    sign * e * (-np.cos(u) - np.sin(u)) / ell,
                    e * 2.0 * np.sin(u) / ell**2,
                )[order]
                out[:, mask] = delta[:, None] * g[None, :]
        return out

    def exp_terms(self):
        """The deck's exponential terms with one segment per approach before and after:
        ``Re(phi(0) exp((1 + i)(xi - lead)/l))`` (referenced at the segment end, slot 2) and
        ``Re(phi(L) exp((-1 + i)(xi - lead - L)/l))`` (at its start, slot 1)."""
        lam, C, at_end = self.deck.exp_terms()
        if not (not at_end[0] and not at_end[1] and at_end[2]):  # pragma: no cover
            raise InvalidModelError("TrackLine needs exp_terms slots (start, start, end)")
        n_m = lam.shape[0]
        end0, end1 = self.deck.phi(np.array([0.0, self.deck.span])).T
        z = 1.0 / self.length
        lam_in = np.zeros((n_m, 1, 3), complex) + np.array([1j, -1, 1 + 1j]) * z
        lam_out = np.zeros((n_m, 1, 3), complex) + np.array([1j, -1 + 1j, 1]) * z
        C_in = np.zeros((n_m, 1, 3), complex)
        C_out = np.zeros((n_m, 1, 3), complex)
        C_in[:, 0, 2] = end0
        C_out[:, 0, 1] = end1
        return (
            np.concatenate([lam_in, lam, lam_out], axis=1),
            np.concatenate([C_in, C, C_out], axis=1),
            at_end,
        )


def track_line(ms: ModeShapes, approach_length: float) -> tuple[ModeShapes, float]:
    """The modes the solvers run on and the lead of the deck on them [m]: the track line with
    approaches of characteristic length `approach_length` where a deck end moves, else the
    deck modes themselves (lead 0)."""
    ell = check_approach_length(approach_length)
    if ell == 0.0 or not moving_ends(ms):
        return ms, 0.0
    tl = TrackLine(ms, ell)
    return tl, tl.lead
