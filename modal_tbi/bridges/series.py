"""A series of independent single-span decks one after another: `SpanSeries`.

The decks (simply supported or spring-supported spans, optionally different) share no
structure: the modes of the series are the union of the decks' modes, each zero outside its
own deck, sorted by frequency.  The series is one `ModeSet` along the whole track line
(x = 0 at the first deck's left support, the decks' segments one after another), so every
analysis runs on it unchanged: with moving forces each deck is its own modal problem (its
modes see only the axles on it), and in an interaction model the vehicles carry their state
from deck to deck: a vehicle leaving a resonating span enters the next one excited, which a
single-span analysis misses.  Adjacent deck ends are not coupled (no rail or ballast
continuity): an idealisation, stated.

Optionally (``coupling_k_v``, ``coupling_k_phi`` > 0) every pair of adjacent deck ends is
joined by a vertical and a rotational spring standing for the continuous rails and ballast
over the joint: also an idealisation (the springs' values are user inputs; the literature
gives no general value).  The series is then one segment chain with spring joints
(`modes.chain.Joint`: each deck end keeps its own bearing), whose exact modes span several
decks; a mode's damping ratio is the decks' ratios weighted by the mode's kinetic energy on
each deck (the decks' own damping, an assumption where they differ), and the EN 1991-2 mode
rule applies to the coupled structure.  With simply supported decks (rigid bearings) only the
rotational spring acts.  Static load effects (and so the design check) are not available for
a coupled series.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .._validate import at_least
from ..errors import bad_value
from ..modes import ModeSet
from ..modes.chain import BeamChain, Joint, modes_of_chain, segment_masses
from .beams import ModalBridge, SimplySupportedBeam, SpringSupportedBeam


@dataclass(frozen=True)
class SpanSeries(ModalBridge):
    """Independent decks one after another along the track.

    Parameters
    ----------
    decks : sequence of SimplySupportedBeam or SpringSupportedBeam
        The decks in the order the train meets them (at least one); each keeps its own
        span, stiffness, mass and damping.
    name : str
        Label used in outputs.
    coupling_k_v, coupling_k_phi : float
        Springs joining every pair of adjacent deck ends [N/m], [N m/rad] (module
        docstring); 0 (default): independent decks.
    """

    decks: tuple[SimplySupportedBeam | SpringSupportedBeam, ...]
    name: str = ""
    source: str = field(default="", compare=False)
    coupling_k_v: float = 0.0
    coupling_k_phi: float = 0.0

    def __post_init__(self) -> None:
        try:
            decks = tuple(self.decks)
        except TypeError:
            raise bad_value("decks", self.decks, "give a sequence of single-span bridges") from None
        if not decks:
            raise bad_value("decks", decks, "give at least one deck")
        for d in decks:
            if not isinstance(d, SimplySupportedBeam | SpringSupportedBeam):
                raise bad_value(
                    "decks",
                    type(d).__name__,
                    "each deck must be a SimplySupportedBeam or SpringSupportedBeam",
                )
        object.__setattr__(self, "decks", decks)
        for key in ("coupling_k_v", "coupling_k_phi"):
            fix = "give a finite spring stiffness >= 0 (0: no coupling)"
            object.__setattr__(self, key, at_least(key, getattr(self, key), 0.0, fix))
        if self.coupled:
            self._check_joint_masses()

    def _check_joint_masses(self) -> None:
        """A lumped end mass at a coupled joint has no place in the chain: refuse it."""
        for i, d in enumerate(self.decks):
            for side, at_joint in (("left", i > 0), ("right", i < len(self.decks) - 1)):
                sup = getattr(d, side, None)
                if at_joint and sup is not None and sup.mass > 0 and sup.mass_length == 0:
                    raise bad_value(
                        f"decks[{i}].{side}.mass",
                        f"{sup.mass:g} kg",
                        f"with a coupling an end mass at a joint must be spread: give "
                        f"{side}.mass_length > 0 (e.g. 0.1 m)",
                    )

    @property
    def coupled(self) -> bool:
        """True when adjacent deck ends are joined by springs."""
        return self.coupling_k_v > 0 or self.coupling_k_phi > 0

    @property
    def span(self) -> float:
        """Length of the series along the track [m]."""
        return float(sum(d.span for d in self.decks))

    @property
    def spans(self) -> tuple[float, ...]:
        return tuple(d.span for d in self.decks)

    @property
    def support_positions(self) -> np.ndarray:
        """x of every deck end [m] (a shared position between two decks), (n_decks + 1,)."""
        return np.concatenate([[0.0], np.cumsum(self.spans)])

    @property
    def damping_ratio(self) -> float:
        """The first deck's damping ratio (each deck keeps its own in the modes)."""
        return self.decks[0].damping_ratio

    def with_damping(self, damping_ratio: float) -> SpanSeries:
        """Copy with every deck's damping ratio set to `damping_ratio` [-]."""
        return replace(self, decks=tuple(d.with_damping(damping_ratio) for d in self.decks))

    def frequencies_below(self, fmax: float) -> int:
        """Number of modes with f below fmax [Hz]: the sum over the decks (the coupled
        chain's Wittrick–Williams count when coupled)."""
        if self.coupled:
            return self.chain().count(2 * math.pi * fmax)
        return int(sum(d.frequencies_below(fmax) for d in self.decks))

    def chain(self) -> BeamChain:
        """The decks as one segment chain with spring joints at the deck ends."""
        parts = [_deck_chain(d) for d in self.decks]
        nodes: list[float] = [0.0]
        mus: list[float] = []
        EIs: list[float] = []
        joints: list[Joint] = []
        for i, (c, off) in enumerate(zip(parts, self.support_positions[:-1], strict=True)):
            if i > 0:
                prev = parts[i - 1]
                joints.append(
                    Joint(
                        len(nodes) - 1,
                        self.coupling_k_v,
                        self.coupling_k_phi,
                        (prev.node_support(prev.n_seg)[0], prev.node_support(prev.n_seg)[1]),
                        (c.node_support(0)[0], c.node_support(0)[1]),
                    )
                )
            nodes.extend(float(x) + off for x in c.nodes[1:])
            mus.extend(c.mass_per_length)
            EIs.extend(c.EIs)
        first, last = parts[0], parts[-1]
        inner = len(nodes) - 2
        ends = (first.node_support(0), last.node_support(last.n_seg))
        return BeamChain(
            nodes=tuple(nodes),
            mass_per_length=tuple(mus),
            EI=tuple(EIs),
            k_v=(ends[0][0],) + (0.0,) * inner + (ends[1][0],),
            k_phi=(ends[0][1],) + (0.0,) * inner + (ends[1][1],),
            point_mass=(ends[0][2],) + (0.0,) * inner + (ends[1][2],),
            joints=tuple(joints),
        )

    def _coupled_modes(self, n: int) -> ModeSet:
        """The chain's modes, each damped by the decks' ratios weighted by its kinetic energy
        on each deck."""
        ms = modes_of_chain(self.chain(), n, 0.0, label=self.name)
        per_seg = segment_masses(ms)  # (n_modes, n_seg)
        zeta_seg = np.concatenate(
            [np.full(_deck_chain(d).n_seg, d.damping_ratio) for d in self.decks]
        )
        zeta = (per_seg @ zeta_seg) / per_seg.sum(axis=1)
        return ms.with_damping(zeta)

    def _modes(self, n: int) -> ModeSet:
        """The `n` lowest modes of the union (each deck's lowest `n` are enough)."""
        if self.coupled:
            return self._coupled_modes(n)
        sets = [d.modes(n_modes=n) for d in self.decks]
        offsets = self.support_positions[:-1]
        n_seg = [m.beta.shape[1] for m in sets]
        first = np.concatenate([[0], np.cumsum(n_seg)])
        rows = sorted(
            ((float(m.omega[i]), k, i) for k, m in enumerate(sets) for i in range(m.n_modes))
        )[:n]
        beta = np.ones((n, first[-1]))
        coeffs = np.zeros((n, first[-1], 4))
        out: dict[str, list[float]] = {"omega": [], "modal_mass": [], "damping_ratio": []}
        for j, (_, k, i) in enumerate(rows):
            m = sets[k]
            sl = slice(first[k], first[k + 1])
            beta[j] = m.beta[i].max()  # on the other decks (zero coefficients there)
            beta[j, sl] = m.beta[i]
            coeffs[j, sl] = m.coeffs[i]
            for key in out:
                out[key].append(float(getattr(m, key)[i]))
        nodes = np.concatenate(
            [[0.0]] + [m.nodes[1:] + off for m, off in zip(sets, offsets, strict=True)]
        )
        return ModeSet(
            omega=np.array(out["omega"]),
            modal_mass=np.array(out["modal_mass"]),
            damping_ratio=np.array(out["damping_ratio"]),
            nodes=nodes,
            beta=beta,
            coeffs=coeffs,
            mass_per_length=np.concatenate([m.mass_per_length for m in sets]),
            point_masses=tuple(
                (x + off, pm)
                for m, off in zip(sets, offsets, strict=True)
                for x, pm in m.point_masses
            ),
            label=self.name,
            bending_stiffness=np.concatenate([m.bending_stiffness for m in sets]),
        )


def _deck_chain(deck: SimplySupportedBeam | SpringSupportedBeam) -> BeamChain:
    """A deck as a segment chain (a simply supported deck: one segment on rigid bearings)."""
    if isinstance(deck, SpringSupportedBeam):
        return deck.chain()
    return BeamChain(
        nodes=(0.0, deck.span),
        mass_per_length=(deck.mass_per_length,),
        EI=deck.EI,
        k_v=(math.inf, math.inf),
        k_phi=(0.0, 0.0),
    )
