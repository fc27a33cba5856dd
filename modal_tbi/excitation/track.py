"""A profile as the interaction solvers apply it: lead-in, taper and fast evaluation.

`Irregularity` wraps a `Profile` with what a simulation needs besides the shape:

- **Lead-in**: the vehicles start at rest in static equilibrium with the first axle
  ``lead_in`` metres before the deck (deck coordinate x = -lead_in) and run over the profile
  on rigid ground until they reach it, so they arrive excited.  The profile is faded in by a
  raised cosine over the first half of the lead-in (r = 0 before x = -lead_in, the full
  profile from x = -lead_in / 2 on: r and r' are continuous, r'' jumps at both ends of the
  fade by pi^2 r / (2 l_f^2), l_f = lead_in / 2 -- 2e-3 r at the default 100 m, so the start
  gives the vehicles no step or kink).  Rear vehicles run longer on the
  profile before they reach the deck (the train's length more).  Default 100 m: about 1.2 s at
  300 km/h, several e-folding times of car-body bounce at 20 % of critical damping (1 Hz).
- **Evaluation**: a random profile is a sum of thousands of cosines, too costly to evaluate at
  every wheel and step.  `Irregularity.evaluator` tabulates r, r', r'' exactly on a uniform grid
  over the stretch a run needs and interpolates between the nodes with the quintic Hermite
  polynomial of those three values (scipy ``BPoly.from_derivatives``), sixth order: at 16
  nodes per shortest wavelength (the default) measured 6e-10 of the largest r, 8e-8 of the
  largest r' and 4e-6 of the largest r'' (German high, 1-80 m).  The analytic shapes
  (sinusoid, dip, step) and sampled profiles are evaluated directly.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import positive
from ..errors import bad_value
from .profiles import Profile, RandomProfile, SampledProfile, ZeroProfile

FloatArray = NDArray[np.float64]

__all__ = [
    "DEFAULT_LEAD_IN",
    "NO_VEHICLE",
    "Irregularity",
    "as_irregularity",
    "describe",
    "shortest_wavelength",
]

#: the default lead-in ahead of the deck [m] (see the module docstring)
DEFAULT_LEAD_IN = 100.0
#: the fix of a profile given to moving forces alone
NO_VEHICLE = (
    "moving forces have no vehicle to follow a track profile: use an interaction model "
    "(MM, QC, SIM, RB1, RB2)"
)
#: tabulation nodes per shortest wavelength of a random profile
NODES_PER_WAVELENGTH = 16.0

Evaluator = Callable[[FloatArray], tuple[FloatArray, FloatArray, FloatArray]]


def shortest_wavelength(profile: Profile) -> float:
    """The shortest wavelength [m] a profile contains, which the time step must resolve:
    a sinusoid's wavelength, a dip's or step's length, ``2 pi / Omega_max`` of a random
    profile, twice the finest station spacing of a sampled one; inf for smooth track."""
    if isinstance(profile, ZeroProfile):
        return math.inf
    if isinstance(profile, RandomProfile):
        return 2.0 * math.pi / float(np.max(profile.omega))
    if isinstance(profile, SampledProfile):
        return 2.0 * float(np.min(np.diff(profile.x)))
    for attr in ("wavelength", "length"):
        if hasattr(profile, attr):
            return float(getattr(profile, attr))
    return math.inf  # pragma: no cover - a user's Profile without a scale


def _fade(x: FloatArray, x0: float, length: float):
    """Raised-cosine fade w(x) from 0 at x0 to 1 at x0 + length, and w', w''."""
    s = np.clip((x - x0) / length, 0.0, 1.0)
    on = (x > x0) & (x < x0 + length)
    k = math.pi / length
    w = 0.5 * (1.0 - np.cos(math.pi * s))
    dw = np.where(on, 0.5 * k * np.sin(math.pi * s), 0.0)
    d2w = np.where(on, 0.5 * k * k * np.cos(math.pi * s), 0.0)
    return w, dw, d2w


@dataclass(frozen=True, eq=False)
class Irregularity:
    """A track profile applied at every wheel, with the lead-in ahead of the deck.

    Attributes
    ----------
    profile : Profile
        r(x) in deck coordinates (x = 0 at the deck's start, positive downward).
    lead_in : float
        Length of track run before the first axle reaches the deck [m] (> 0).
    """

    profile: Profile
    lead_in: float = DEFAULT_LEAD_IN

    def __post_init__(self) -> None:
        if not isinstance(self.profile, Profile):
            raise bad_value(
                "irregularity", type(self.profile).__name__, "give a Profile or a profile file"
            )
        positive("lead_in", self.lead_in, "m")
        shortest = shortest_wavelength(self.profile)
        if math.isfinite(shortest) and 0.5 * self.lead_in < shortest:  # a sharp fade
            raise bad_value(
                "lead_in",
                self.lead_in,
                f"the profile is faded in over half the lead-in, which must be at least its "
                f"shortest wavelength ({shortest:.4g} m): give lead_in >= {2 * shortest:.4g} m",
            )

    @property
    def smooth(self) -> bool:
        return isinstance(self.profile, ZeroProfile)

    @property
    def shortest_wavelength(self) -> float:
        """[m] (`shortest_wavelength`; the fade is at least that long, so it adds no
        shorter wave)."""
        return shortest_wavelength(self.profile)

    def _faded(self, x: FloatArray, r: FloatArray, dr: FloatArray, d2r: FloatArray):
        w, dw, d2w = _fade(x, -self.lead_in, 0.5 * self.lead_in)
        return w * r, w * dr + dw * r, w * d2r + 2 * dw * dr + d2w * r

    def at(self, x: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """r, r', r'' at deck positions x (faded in over the lead-in), evaluated exactly."""
        xx = np.asarray(x, dtype=float)
        p = self.profile
        return self._faded(xx, p.r(xx), p.dr(xx), p.d2r(xx))

    def evaluator(self, x_lo: float, x_hi: float) -> Evaluator:
        """r, r', r'' for positions within [x_lo, x_hi] (deck coordinates): exact for the
        analytic and sampled profiles, quintic Hermite on a uniform table for random ones
        (see the module docstring); outside the stretch the end values are held."""
        if not isinstance(self.profile, RandomProfile):
            return self.at
        from scipy.interpolate import BPoly

        lo = max(x_lo, -self.lead_in)  # nothing before the fade starts
        hi = max(x_hi, lo + 1e-9)
        h = self.shortest_wavelength / NODES_PER_WAVELENGTH
        n = max(2, int(math.ceil((hi - lo) / h)) + 1)
        xs = np.linspace(lo, hi, n)
        r, dr, d2r = self.at(xs)
        poly = BPoly.from_derivatives(xs, np.stack([r, dr, d2r], axis=1))
        d1, d2 = poly.derivative(1), poly.derivative(2)

        def evaluate(x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
            xx = np.clip(np.asarray(x, dtype=float), lo, hi)
            before = np.asarray(x) < lo  # r = 0 ahead of the fade
            y0, y1, y2 = (np.where(before, 0.0, f(xx)) for f in (poly, d1, d2))
            return y0, y1, y2

        return evaluate


def as_irregularity(value, lead_in: float | None = None) -> Irregularity | None:
    """The irregularity an analysis was given: None (smooth track), an `Irregularity`, a
    `Profile` or a profile file (``.toml`` or ``.csv``, `modal_tbi.excitation.io`); `lead_in`
    [m] replaces the default (or the given Irregularity's) lead-in."""
    if value is None:
        if lead_in is not None:
            raise bad_value("lead_in", lead_in, "a lead-in needs a track profile: give one")
        return None
    if isinstance(value, Irregularity):
        return value if lead_in is None else Irregularity(value.profile, lead_in)
    if not isinstance(value, Profile):
        from .io import load_profile

        value = load_profile(value)
    return Irregularity(value, DEFAULT_LEAD_IN if lead_in is None else lead_in)


def describe(irr: Irregularity | None) -> dict | None:
    """What a run's info records of its irregularity (None on smooth track)."""
    if irr is None:
        return None
    p = irr.profile
    doc = {"profile": p.name, "type": type(p).__name__, "lead_in_m": irr.lead_in}
    doc["shortest_wavelength_m"] = irr.shortest_wavelength
    if isinstance(p, RandomProfile):
        doc["std_m"] = math.sqrt(p.variance)
        doc["n_waves"] = int(p.omega.size)
    return doc
