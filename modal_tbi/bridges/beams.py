"""Bridge models: simply supported and spring-supported (portal-frame equivalent) beams.

Both are Euler–Bernoulli beams of span L, bending stiffness EI, mass per length mu and modal
damping ratio zeta.  The spring-supported beam has at each support a vertical spring k_v, a
rotational spring k_phi and the mass of the frame wall with its soil, either lumped at the
support (``mass_length = 0``) or spread uniformly over ``mass_length`` from the support (the
published portal-frame models spread it over 0.1 m; see ``Support``).

Modes come from the segment-wise exact solution of ``modal_tbi.modes`` (closed-form sin/cos/
exp segments derived in ``derivations/beam_segment.py``); the simply supported beam uses its
closed form ``phi_n = sin(n pi x / L)``, ``omega_n = (n pi/L)^2 sqrt(EI/mu)``, ``M_n = mu L/2``
(``derivations/simply_supported.py``).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _limits
from .._generated import simply_supported as _ss
from .._validate import fraction, positive
from ..codes.en1991_2 import first_frequency_limits_hz, mode_cutoff_hz
from ..errors import InvalidModelError, bad_value
from ..modes import BeamChain, ModeSet, modes_of_chain

if TYPE_CHECKING:  # every bridge type (the package's union; its modules import this one)
    from . import Bridge as AnyBridge


def _damping(value: float) -> float:
    return fraction("damping_ratio", value, "0.01 for 1 %", "0.01 means 1 %")


@dataclass(frozen=True)
class Support:
    """Elastic support of a spring-supported beam end.

    Parameters
    ----------
    k_v : float
        Vertical spring stiffness [N/m]; ``math.inf`` = rigid.
    k_phi : float
        Rotational spring stiffness [N m/rad]; ``math.inf`` = clamped, 0 = pinned.
    mass : float
        Mass of the frame wall with its soil [kg] (0 allowed).
    mass_length : float
        Length over which `mass` is spread from the support [m]; 0 lumps it at the support.
    """

    k_v: float = math.inf
    k_phi: float = 0.0
    mass: float = 0.0
    mass_length: float = 0.0

    def __post_init__(self) -> None:
        for name in ("k_v", "k_phi", "mass", "mass_length"):
            v = getattr(self, name)
            try:
                fv = float(v)
            except (TypeError, ValueError):
                raise bad_value(name, v, "give a number >= 0 (SI units)") from None
            if math.isnan(fv) or fv < 0 or (name in ("mass", "mass_length") and math.isinf(fv)):
                raise bad_value(name, v, "give a finite number >= 0 (inf allowed for stiffness)")
            object.__setattr__(self, name, fv)


class ModalBridge:
    """What every bridge type shares: `modes` through the cache, by count, cut-off or the EN
    rule (a bridge type provides `_modes(n)` and `frequencies_below(fmax)`)."""

    def modes(
        self,
        n_modes: int | None = None,
        fmax: float | None = None,
        *,
        limits: _limits.Limits | None = None,
    ) -> ModeSet:
        """Modes by count, by cut-off [Hz], or by default the EN 1991-2 rule.

        The default includes every mode up to max(30 Hz, 1.5 f1, f3) (EN 1991-2, 6.4.6.5(3)).
        A count whose estimated memory exceeds `limits` (default `modal_tbi._limits`) is refused.
        """
        return _cached_modes(self, n_modes, fmax, _limits.resolve(limits))


class ChainBridge(ModalBridge):
    """A bridge whose modes come from a segment chain (`chain()`): the Wittrick–Williams
    count and the segment-wise exact modes."""

    if TYPE_CHECKING:  # given by each subclass (dataclass fields and a method)
        name: str
        damping_ratio: float

        def chain(self) -> BeamChain: ...

    def frequencies_below(self, fmax: float) -> int:
        """Number of modes with f < fmax [Hz] (Wittrick–Williams count, exact)."""
        return self.chain().count(2 * math.pi * fmax)

    def _modes(self, n: int) -> ModeSet:
        return modes_of_chain(self.chain(), n, self.damping_ratio, label=self.name)


@dataclass(frozen=True)
class SimplySupportedBeam(ModalBridge):
    """Simply supported Euler–Bernoulli beam.

    Parameters
    ----------
    span : float
        Span L [m].
    EI : float
        Bending stiffness [N m^2].
    mass_per_length : float
        Mass per unit length mu [kg/m].
    damping_ratio : float
        Modal damping ratio zeta [-] (fraction: 0.01 = 1 %), the same for every mode.
    name : str
        Label used in outputs.
    """

    span: float
    EI: float
    mass_per_length: float
    damping_ratio: float = 0.0
    name: str = ""
    source: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "span", positive("span", self.span, "m"))
        object.__setattr__(self, "EI", positive("EI", self.EI, "N m^2"))
        object.__setattr__(
            self, "mass_per_length", positive("mass_per_length", self.mass_per_length, "kg/m")
        )
        object.__setattr__(self, "damping_ratio", _damping(self.damping_ratio))

    def with_damping(self, damping_ratio: float) -> SimplySupportedBeam:
        """Copy with another damping ratio [-]."""
        return replace(self, damping_ratio=damping_ratio)

    def frequencies_below(self, fmax: float) -> int:
        """Number of modes with f <= fmax [Hz]."""
        w1 = float(_ss.ss_omega(1, self.span, self.EI, self.mass_per_length))
        return int(math.floor(math.sqrt(2 * math.pi * fmax / w1) * (1 + 1e-12)))

    def _modes(self, n: int) -> ModeSet:
        k = np.arange(1, n + 1, dtype=float)
        L, mu = self.span, self.mass_per_length
        omega = _ss.ss_omega(k, L, self.EI, mu)
        coeffs = np.zeros((n, 1, 4))
        coeffs[:, 0, 1] = 1.0
        return ModeSet(
            omega=np.asarray(omega, dtype=float),
            modal_mass=np.full(n, float(_ss.ss_modal_mass(1, L, mu))),
            damping_ratio=np.full(n, self.damping_ratio),
            nodes=np.array([0.0, L]),
            beta=(k * np.pi / L)[:, None],
            coeffs=coeffs,
            mass_per_length=np.array([mu]),
            label=self.name,
            bending_stiffness=np.array([float(self.EI)]),
        )


@dataclass(frozen=True)
class SpringSupportedBeam(ChainBridge):
    """Beam on vertical and rotational springs with end masses (portal-frame equivalent).

    Parameters
    ----------
    span : float
        Span L [m].
    EI : float
        Bending stiffness [N m^2].
    mass_per_length : float
        Mass per unit length of the deck mu [kg/m].
    damping_ratio : float
        Modal damping ratio zeta [-] (fraction).
    left, right : Support
        Springs and masses at x = 0 and x = L.
    name : str
        Label used in outputs.
    """

    span: float
    EI: float
    mass_per_length: float
    damping_ratio: float = 0.0
    left: Support = field(default_factory=Support)
    right: Support = field(default_factory=Support)
    name: str = ""
    source: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "span", positive("span", self.span, "m"))
        object.__setattr__(self, "EI", positive("EI", self.EI, "N m^2"))
        object.__setattr__(
            self, "mass_per_length", positive("mass_per_length", self.mass_per_length, "kg/m")
        )
        object.__setattr__(self, "damping_ratio", _damping(self.damping_ratio))
        for side in ("left", "right"):
            sup = getattr(self, side)
            if not isinstance(sup, Support):
                raise bad_value(
                    side, sup, "give a modal_tbi.Support(k_v, k_phi, mass, mass_length)"
                )
        if self.left.mass_length + self.right.mass_length >= self.span:
            raise bad_value(
                "mass_length",
                (self.left.mass_length, self.right.mass_length),
                f"the two spread lengths must be shorter than the span {self.span:g} m",
            )

    def with_damping(self, damping_ratio: float) -> SpringSupportedBeam:
        """Copy with another damping ratio [-]."""
        return replace(self, damping_ratio=damping_ratio)

    def chain(self) -> BeamChain:
        """Segment-wise description (end segments carry the spread masses)."""
        L, mu = self.span, self.mass_per_length
        nodes = [0.0]
        mus = []
        point = [0.0, 0.0]
        if self.left.mass > 0 and self.left.mass_length > 0:
            nodes.append(self.left.mass_length)
            mus.append(mu + self.left.mass / self.left.mass_length)
        else:
            point[0] = self.left.mass
        right_seg = self.right.mass > 0 and self.right.mass_length > 0
        if right_seg:
            nodes.append(L - self.right.mass_length)
        else:
            point[1] = self.right.mass
        mus.append(mu)
        nodes.append(L)
        if right_seg:
            mus.append(mu + self.right.mass / self.right.mass_length)
        return BeamChain(
            nodes=tuple(nodes),
            mass_per_length=tuple(mus),
            EI=self.EI,
            k_v=(self.left.k_v, self.right.k_v),
            k_phi=(self.left.k_phi, self.right.k_phi),
            point_mass=(point[0], point[1]),
        )


Bridge = SimplySupportedBeam | SpringSupportedBeam


#: bytes per (mode, grid point, segment) of the normalisation of segment-chain modes
#: (`modes.chain._normalise` evaluates every shape on max(2001, 40 beta L / pi) points;
#: measured with tracemalloc: 37 MB for 50 modes, 151 MB for 100, 602 MB for 200 on orrvik,
#: 3 segments; 8.5 MB for 40 modes of one segment)
_CHAIN_BYTES_PER_POINT_SEGMENT = 130.0
#: bytes per mode of the closed-form simply supported modes (a dozen float arrays)
_SS_BYTES_PER_MODE = 100.0


def mode_resources(bridge: Bridge, n: int) -> tuple[float, float]:
    """Estimated (memory [bytes], evaluations) of computing `n` modes of `bridge`.

    Segment chains: the normalisation grid of ``max(2001, 40 n + 1)`` points (beta_n L ~ n pi)
    times `n` shapes, each point ~130 bytes of temporaries per segment; closed form: 100
    bytes per mode.
    """
    if isinstance(bridge, SimplySupportedBeam):
        return _SS_BYTES_PER_MODE * n, float(n)
    b: Any = bridge  # also a modal table or a span series (duck-typed below)
    if hasattr(b, "fit_report"):  # a modal table: fitted once, at construction
        return 8.0 * n * b.x.size * 4, float(n)
    if hasattr(b, "decks") and not b.coupled:  # every deck computes n modes
        parts = [mode_resources(d, n) for d in b.decks]
        return sum(p[0] for p in parts), sum(p[1] for p in parts)
    n_grid = max(2001.0, 40.0 * n + 1.0)
    n_seg = bridge.chain().n_seg
    return _CHAIN_BYTES_PER_POINT_SEGMENT * n_seg * n * n_grid, float(n) * n_grid


def _check_mode_count(bridge: Bridge, parameter: str, value: object, n: int, limits) -> None:
    mem, ev = mode_resources(bridge, n)
    _limits.check(
        parameter,
        value,
        memory_bytes=mem,
        evaluations=ev,
        fix=f"{n} modes is too many, use fewer modes (n_modes or fmax; the EN 1991-2 rule "
        "is the default)",
        limits=limits,
    )


@functools.lru_cache(maxsize=256)
def _cached_modes(
    bridge: Bridge, n_modes: int | None, fmax: float | None, limits: _limits.Limits | None = None
) -> ModeSet:
    if n_modes is not None and fmax is not None:
        raise InvalidModelError("n_modes and fmax: give one of them, not both")
    if n_modes is not None:
        if isinstance(n_modes, bool) or int(n_modes) != n_modes or n_modes < 1:
            raise bad_value("n_modes", n_modes, "give a whole number >= 1")
        _check_mode_count(bridge, "n_modes", n_modes, int(n_modes), limits)
        return bridge._modes(int(n_modes))
    first = bridge._modes(3)
    if fmax is None:
        cutoff = _en_cutoff(bridge, first)
    else:
        cutoff = positive("fmax", fmax, "Hz")
        if cutoff < first.f[0]:
            raise bad_value(
                "fmax",
                fmax,
                f"it is below the first natural frequency f1 = {first.f[0]:.4g} Hz; "
                "raise the cut-off or give n_modes",
            )
    n = bridge.frequencies_below(cutoff * (1 + 1e-12))
    if fmax is None:
        n = max(n, _decks_en_count(bridge))
    if n > 3:
        _check_mode_count(bridge, "fmax", cutoff, n, limits)
    return first.subset(n) if n <= 3 else bridge._modes(n)


def _en_cutoff(bridge, first: ModeSet) -> float:
    """max(30 Hz, 1.5 f1, f3) of the structure; a series of independent decks: the largest
    of its decks' own cut-offs (each deck keeps the modes a single-span analysis gives it);
    decks coupled by springs: the larger of that and the coupled structure's own, so that a
    weak coupling keeps the modes of the independent decks (the rule on the structure alone
    would drop a short deck's second band, whose f3 lies far above the coupled f3).  The
    structure's own cut-off has not been found to exceed the decks' (a scan of 80 random
    series never had it higher): the max is a safeguard."""
    own = float(mode_cutoff_hz(first.f))
    if hasattr(bridge, "decks"):  # (a coupled series: see also `_decks_en_count`)
        decks = max(float(mode_cutoff_hz(d._modes(3).f)) for d in bridge.decks)
        return max(decks, own) if bridge.coupled else decks
    return own


def _decks_en_count(bridge) -> int:
    """A coupled series: the number of modes the EN rule gives its decks together (each at its
    own cut-off); 0 for any other bridge.  The coupling raises the frequencies of a band
    whose lowest member sits at a deck's f3 = cut-off, so a count at the cut-off alone would
    drop the band's raised members: the coupled series keeps as many modes as its decks."""
    if not getattr(bridge, "coupled", False):
        return 0
    return sum(
        d.frequencies_below(float(mode_cutoff_hz(d._modes(3).f)) * (1 + 1e-12))
        for d in bridge.decks
    )


def en_mode_rule(bridge: AnyBridge) -> tuple[int, float]:
    """(number of modes, cut-off [Hz]) of the EN 1991-2 rule max(30 Hz, 1.5 f1, f3)."""
    first = _cached_modes(bridge, 3, None)
    cutoff = _en_cutoff(bridge, first)
    return max(bridge.frequencies_below(cutoff * (1 + 1e-12)), _decks_en_count(bridge)), cutoff


#: single force of the static-deflection plausibility check [N] and the deflection bound
#: (span / `PLAUSIBLE_DEFLECTION_RATIO`)
PLAUSIBILITY_FORCE = 200e3
PLAUSIBLE_DEFLECTION_RATIO = 100.0
#: f1 is implausible below `F1_LOW_FACTOR` x the EN 1991-2 lower limit or above
#: `F1_HIGH_FACTOR` x the upper limit (Fig. 6.10, spans 4 to 100 m)
F1_LOW_FACTOR = 0.5
F1_HIGH_FACTOR = 2.0


def plausibility(bridge: AnyBridge, ms: ModeSet) -> list[str]:
    """Messages for a bridge that is most likely given in wrong units (empty: plausible).

    - f1 below half the EN 1991-2 lower limit or above twice the upper limit for its span
      (Fig. 6.10; checked for 4 m <= L <= 100 m only);
    - a static midspan deflection under a single 200 kN force at midspan above span/100, from
      the modes `ms` (sum of P phi_n(L/2)^2 / (M_n omega_n^2): a lower bound of the static
      deflection, within 1.5 % of it for a simply supported beam with one mode).
    """
    out = []
    spans = list(getattr(bridge, "spans", (bridge.span,)))
    i_long = int(np.argmax(spans))
    L = spans[i_long]  # the longest span of a continuous beam
    x_mid = float(np.sum(spans[:i_long])) + 0.5 * L
    f1 = float(ms.f[0])
    if 4.0 <= L <= 100.0:
        lo, up = first_frequency_limits_hz(L)
        if f1 < F1_LOW_FACTOR * lo or f1 > F1_HIGH_FACTOR * up:
            out.append(
                f"bridge {bridge.name or '(unnamed)'}: f1 = {f1:.3g} Hz is far outside the "
                f"EN 1991-2 band {lo:.3g}-{up:.3g} Hz for a {L:g} m span (Fig. 6.10): check the "
                "units of EI (N m^2) and of the mass (kg/m)"
            )
    phi_mid = ms.phi([x_mid])[:, 0]
    w = PLAUSIBILITY_FORCE * float(np.sum(phi_mid**2 / (ms.modal_mass * ms.omega**2)))
    if w > L / PLAUSIBLE_DEFLECTION_RATIO:
        out.append(
            f"bridge {bridge.name or '(unnamed)'}: a single {PLAUSIBILITY_FORCE / 1e3:g} kN "
            f"force at midspan deflects it {w * 1e3:.3g} mm, more than span/"
            f"{PLAUSIBLE_DEFLECTION_RATIO:g} = {L / PLAUSIBLE_DEFLECTION_RATIO * 1e3:.3g} mm: "
            "check the units of EI (N m^2, not kN m^2)"
        )
    return out
