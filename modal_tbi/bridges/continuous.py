"""Continuous multi-span Euler–Bernoulli beams: `ContinuousBeam`.

A deck of n spans over n + 1 supports, each span with its own EI and mass per length, each
support a `Support` (vertical spring k_v, rotational spring k_phi, lumped mass; ``k_v = inf``
rigid, ``k_phi = inf`` clamped, ``k_v = k_phi = 0`` a free end: an overhang).  Modes come from
the same segment-wise exact solution as the spring-supported beam (`modes.BeamChain`: the
intermediate supports are point conditions of the chain, ``derivations/beam_segment.py``),
whose frequencies the Wittrick–Williams count finds without missing or duplicating one (the
clamped-segment term J0 of every segment between rigid supports included).  The default mode
set is the EN 1991-2 rule, every mode up to max(30 Hz, 1.5 f1, f3): for a long viaduct tens of
modes.

Positions are measured from the first support (x = 0) to the last (x = sum of the spans).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .._validate import positive
from ..errors import bad_value
from ..modes import BeamChain
from .beams import ChainBridge, Support, _damping

PINNED = Support(k_v=math.inf, k_phi=0.0)


def _per_span(name: str, value, n: int, unit: str) -> tuple[float, ...]:
    values = np.atleast_1d(np.asarray(value, dtype=float)) if value is not None else np.array([])
    if values.size == 1:
        values = np.repeat(values, n)
    if values.size != n:
        raise bad_value(name, value, f"give one value or one per span ({n} spans) in {unit}")
    return tuple(positive(name, float(v), unit) for v in values)


@dataclass(frozen=True)
class ContinuousBeam(ChainBridge):
    """A continuous beam over several spans on rigid or elastic supports.

    Parameters
    ----------
    spans : sequence of float
        Span lengths [m], first to last (at least one).
    EI : float or sequence of float
        Bending stiffness [N m^2]: one value or one per span.
    mass_per_length : float or sequence of float
        Mass per length [kg/m]: one value or one per span.
    damping_ratio : float
        Modal damping ratio zeta [-] (fraction), the same for every mode.
    supports : sequence of Support, optional
        One per support (n_spans + 1), first to last; default rigid pinned supports.  A
        support's `mass` is lumped at it (``mass_length`` must be 0).
    name : str
        Label used in outputs.
    """

    spans: tuple[float, ...]
    EI: float | tuple[float, ...]
    mass_per_length: float | tuple[float, ...]
    damping_ratio: float = 0.0
    supports: tuple[Support, ...] = ()
    name: str = ""
    source: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        try:
            spans = tuple(float(s) for s in np.atleast_1d(np.asarray(self.spans, dtype=float)))
        except (TypeError, ValueError):
            raise bad_value(
                "spans", self.spans, "give the span lengths in m, e.g. [20, 25, 20]"
            ) from None
        if not spans:
            raise bad_value("spans", self.spans, "give at least one span length in m")
        n = len(spans)
        object.__setattr__(self, "spans", tuple(positive("spans", s, "m") for s in spans))
        for key, unit in (("EI", "N m^2"), ("mass_per_length", "kg/m")):
            values = _per_span(key, getattr(self, key), n, unit)
            object.__setattr__(self, key, values[0] if len(set(values)) == 1 else values)
        object.__setattr__(self, "damping_ratio", _damping(self.damping_ratio))
        supports = tuple(self.supports) or (PINNED,) * (n + 1)
        if len(supports) != n + 1:
            raise bad_value(
                "supports", len(supports), f"give one Support per support ({n + 1} for {n} spans)"
            )
        for s in supports:
            if not isinstance(s, Support):
                raise bad_value("supports", s, "every entry must be a modal_tbi.Support")
            if s.mass_length > 0:
                raise bad_value(
                    "mass_length", s.mass_length, "a continuous beam lumps support masses: use 0"
                )
        object.__setattr__(self, "supports", supports)
        if _mechanism(self):
            raise bad_value(
                "supports",
                "(free)",
                "the beam is a mechanism (it can move as a rigid body): give at least two "
                "vertical supports or a clamped one",
            )

    @property
    def span(self) -> float:
        """Length of the deck from the first to the last support [m]."""
        return float(sum(self.spans))

    @property
    def n_spans(self) -> int:
        return len(self.spans)

    @property
    def support_positions(self) -> np.ndarray:
        """x of every support [m], shape (n_spans + 1,)."""
        return np.concatenate([[0.0], np.cumsum(self.spans)])

    def span_EI(self) -> np.ndarray:
        return np.broadcast_to(np.asarray(self.EI, dtype=float), (self.n_spans,)).copy()

    def span_mass(self) -> np.ndarray:
        return np.broadcast_to(
            np.asarray(self.mass_per_length, dtype=float), (self.n_spans,)
        ).copy()

    def scaled(self, mass: float = 1.0, stiffness: float = 1.0) -> ContinuousBeam:
        """Copy with every span's mass per length and EI multiplied by the factors."""
        return replace(
            self,
            EI=tuple(float(v) * stiffness for v in self.span_EI()),
            mass_per_length=tuple(float(v) * mass for v in self.span_mass()),
        )

    def with_damping(self, damping_ratio: float) -> ContinuousBeam:
        """Copy with another damping ratio [-]."""
        return replace(self, damping_ratio=damping_ratio)

    def chain(self) -> BeamChain:
        """Segment-wise description: one segment per span, a support at every node."""
        return BeamChain(
            nodes=tuple(float(x) for x in self.support_positions),
            mass_per_length=tuple(float(m) for m in self.span_mass()),
            EI=tuple(float(e) for e in self.span_EI()),
            k_v=tuple(s.k_v for s in self.supports),
            k_phi=tuple(s.k_phi for s in self.supports),
            point_mass=tuple(s.mass for s in self.supports),
        )


def _mechanism(beam: ContinuousBeam) -> bool:
    """True when the supports cannot hold the beam: fewer than two vertical restraints
    (springs count) and no rotational one."""
    vertical = sum(s.k_v > 0 for s in beam.supports)
    rotational = sum(s.k_phi > 0 for s in beam.supports)
    return vertical == 0 or (vertical == 1 and rotational == 0)
