"""Coupled train–bridge interaction (TBI): vehicle systems, the coupled problem and its two
integrators.

- `vehicles`: the vehicle side (MM, QC, SIM, RB1, RB2 built from the train's vehicle data);
- `problem`: `CoupledProblem`, a bridge's modes and a train's vehicle system, no loss of
  contact, convective terms switchable;
- `fixed_step`: the fast path batched over speeds (exact MF part + first-order-hold bridge
  propagation + Newmark vehicles), with its step rule and its speed chunking over processes;
- `ivp`: the `solve_ivp` reference for one speed.
"""

from ..peaks import PeakResult, TBIPeaks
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
