"""Coupled train–bridge interaction (TBI): vehicle systems, the coupled problem and its two
integrators.

- ``vehicles``: the vehicle side: MM, QC, SIM, RB1, RB2 (articulated rakes too) from vehicle data
- ``problem``: `CoupledProblem`: modes + vehicle system, no loss of contact, track profile
- ``contact``: a linear wheel–rail contact spring under every wheel (bilateral)
- ``fixed_step``: the fast path batched over speeds (exact MF part, FOH bridge, Newmark vehicles)
- ``ivp``: the `solve_ivp` reference for one speed
- ``_tracking``: what the integrators keep while stepping: running peaks, contact, histories
- ``_compiled``: the fixed-step time loop as an optional numba kernel (numpy stays reference)
"""

from ..peak_result import PeakResult, TBIPeaks
from .fixed_step import fixed_step, fixed_step_sweep, foh_coefficients
from .ivp import ivp
from .problem import CoupledProblem
from .vehicles import VehicleSystem

__all__ = [
    "CoupledProblem",
    "PeakResult",
    "TBIPeaks",
    "VehicleSystem",
    "fixed_step",
    "fixed_step_sweep",
    "foh_coefficients",
    "ivp",
]
