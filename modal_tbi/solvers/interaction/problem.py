"""The coupled train–bridge interaction (TBI) problem: bridge modes + vehicle DOFs, no loss of contact.

Unknowns: modal coordinates ``q`` (n_m) and vehicle unit DOFs ``y`` (see `vehicles`).  While
wheel ``j`` is on the span its displacement follows the deck, ``u_j = phi(x_j) . q`` with
``x_j = v t - a_j``, so (constant speed)::

    u_j'  = phi . q' + v phi' . q
    u_j'' = phi . q'' + 2 v phi' . q' + v^2 phi'' . q        (convective terms: v phi', v^2 phi'')

Off the span wheels ride rigid ground (u_j = 0).

Track irregularities (`modal_tbi.excitation.Irregularity`, optional): the wheel displacement is
``w_j = u_j + r(x_j)`` on and off the span, so r, v r' and v^2 r'' add to the wheel's
displacement, velocity and acceleration (still no loss of contact: the wheels stay on the
rail).  The vehicles then start at rest ``lead_in`` ahead of the deck and run over the profile
on rigid ground until they reach it.  Substituting the constraint into the
bridge equations ``M_b q'' + C_b q' + K_b q = sum_j phi_j F_j`` and the unit equations gives
time-varying M, C, K (non-symmetric with the convective terms, which ``convective=False``
drops for comparison with codes that neglect them).  Vehicles start in static equilibrium on
rigid track with the first axle at the span entrance at t = 0.  Given deck modes with
phi(0) != 0 (a spring-supported beam) the wheel path jumps at the supports and the jump is not
given an impulse: the wheel takes the deck position when it enters.  The analyses avoid that
idealisation by default: they hand the solvers the modes continued over the track approaches
(`modal_tbi.modes.approach.TrackLine`, rails on an elastic foundation), on which the path is
continuous and "the span" is the whole line the wheels cross (the solvers need no change).

Two integrators behind one API:

- ``fixed-step`` (fast, for sweeps): the moving-force part of the response is the exact
  closed form of `moving_forces`; only the interaction part q~ = q - q_MF (driven by wheel
  inertia and suspension forces) is stepped, with the bridge modes propagated *exactly* for an
  interaction force linear over the step (first-order hold: no period error, whatever the
  step) and the vehicle units by average-acceleration Newmark.  The unknown of a step is the
  modal interaction force g_{k+1} (n_m values per speed): every state at k+1 is affine in it,
  so each step is one small n_m x n_m solve per speed.
  Steps are uniform in *train position* (ds), so the set of wheels on the span at a step is
  the same for every speed; the constant vehicle blocks ``K_u + a0 M_u + a1 C_u`` are inverted
  once, and only the few units with wheels on the span enter the condensed step equation.
  Vanishing vehicle masses give the MF result exactly.
- ``ivp``: `scipy.integrate.solve_ivp` (DOP853, tight tolerances) for one speed, restarted at
  every wheel entry/exit; the reference.

After the last wheel leaves, the bridge vibrates freely and its peak is found on the exact
modal free vibration (followed until its decaying bound falls below the peak).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from numpy.typing import NDArray

from ...errors import InvalidModelError, PlausibilityWarning
from ...excitation.track import Evaluator, Irregularity
from ...modes import ModeShapes
from ..peak_result import PeakResult
from .fixed_step import fixed_step
from .ivp import ivp
from .vehicles import VehicleSystem

FloatArray = NDArray[np.float64]


def _check_period(irr: Irregularity | None, vs: VehicleSystem, length: float) -> None:
    """Warn when a random profile repeats within the stretch a run covers (lead-in, train,
    line): the realisation is then periodic, not a sample of the spectrum."""
    period = getattr(getattr(irr, "profile", None), "period", math.inf)
    a = vs.axle_positions
    run = irr.lead_in + float(a[-1] - a[0]) + length if irr is not None else 0.0
    if period < run:
        warnings.warn(
            f"the random profile repeats every {period:.4g} m, less than the {run:.4g} m the "
            "run covers (lead-in, train, line): use more waves (n_waves)",
            PlausibilityWarning,
            stacklevel=3,
        )


class CoupledProblem:
    """A bridge (modes) and a train (vehicle system) ready to integrate."""

    def __init__(
        self,
        modes: ModeShapes,
        vehicles: VehicleSystem,
        zeta: FloatArray,
        convective: bool = True,
        irregularity: Irregularity | None = None,
        deck_start: float = 0.0,
        unilateral: bool = False,
    ) -> None:
        """`irregularity`: the track profile (None or smooth: none); `deck_start`: where the
        deck starts on the solvers' line (the track approach's length ahead of it, 0 without
        one) [m], the origin of the profile's coordinate; `unilateral`: the contact springs
        (`contact.with_contact_spring`) cannot pull, wheels lift off and land (``ivp`` only)."""
        if unilateral and vehicles.contact_stiffness is None:
            raise InvalidModelError(
                "unilateral contact needs a wheel-rail contact spring: give contact_stiffness"
            )
        self.unilateral = bool(unilateral)
        self.ms = modes
        self.irregularity = None if irregularity is None or irregularity.smooth else irregularity
        self.deck_start = float(deck_start)
        _check_period(self.irregularity, vehicles, modes.span)
        self.vs = vehicles
        self.zeta = np.asarray(zeta, dtype=float)
        self.conv = bool(convective)
        self.L = modes.span
        self.Mb = modes.modal_mass
        self.Cb = 2 * self.zeta * modes.omega * modes.modal_mass
        self.Kb = modes.omega**2 * modes.modal_mass

    def track(self, x_lo: float, x_hi: float) -> Evaluator | None:
        """r, r', r'' of the profile at positions of the solvers' line within [x_lo, x_hi]
        (`Irregularity.evaluator`), None on smooth track."""
        irr = self.irregularity
        if irr is None:
            return None
        ev = irr.evaluator(x_lo - self.deck_start, x_hi - self.deck_start)
        return lambda x: ev(np.asarray(x, dtype=float) - self.deck_start)

    @property
    def lead_in(self) -> float:
        """Track run ahead of the solvers' line before the first axle reaches it [m] (0 on
        smooth track: the vehicles start at rest at its start)."""
        irr = self.irregularity
        return 0.0 if irr is None else max(0.0, irr.lead_in - self.deck_start)

    def highest_frequency(self) -> float:
        """Highest frequency to resolve [Hz]: bridge modes and vehicle units on rigid track."""
        f = float(self.ms.f.max())
        if self.vs.n_units:
            f = max(f, float(np.nanmax(self.vs.frequencies_on_rigid_track())))
        return f

    def fixed_step(self, speeds: FloatArray, phi_obs: FloatArray, **options) -> PeakResult:
        """Fixed-step solution batched over speeds (`fixed_step.fixed_step`)."""
        return fixed_step(self, speeds, phi_obs, **options)

    def ivp(self, speed: float, phi_obs: FloatArray, **options) -> PeakResult:
        """Reference solution for one speed (`ivp.ivp`)."""
        return ivp(self, speed, phi_obs, **options)
