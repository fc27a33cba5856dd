"""`PeakResult`: the one result type of every solver (moving forces, fixed-step and ivp
interaction): peaks and their times per speed and output point, plus the interaction outputs
(contact ratio, car-body acceleration) where the vehicle model has them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from .peaks import PeakSearch

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class PeakResult:
    """Peaks of one vehicle model over a set of speeds: the result type of every solver.

    Attributes
    ----------
    acceleration, displacement : (n_v, n_obs)   max |a| [m/s^2], max |w| [m] at the points
    acceleration_time, displacement_time : (n_v, n_obs)   time of the maxima [s]
    min_contact_ratio : (n_v,) or None   min over time and on-span wheels of F_j / P_j [-]
        (interaction models; None for moving forces)
    min_contact_axle : (n_v,) int or None   axle index of that minimum
    min_contact_x : (n_v,) or None   its position on the span [m]
    max_body_acc : (n_v,) or None   peak car-body (sprung mass) acceleration [m/s^2] while the
        car has a wheel on the span (within a step)
    max_load_ratio : (n_v, n_axles) or None   largest dynamic wheel-load ratio |F_j - P_j| / P_j
        (Delta Q / Q) of every axle while it is on the span [-] (interaction models)
    separations : tuple of dict or None   unilateral contact (``ivp``): every lift-off of a
        wheel, {"axle", "t_start", "t_end" (None: in the air at the end), "duration_s",
        "x_start_m"}
    n_steps : int   time steps (fixed-step), right-hand-side evaluations (ivp), 0 (exact MF)
    dt : (n_v,) or None   time step per speed [s] (None for the exact MF solution)
    history : dict or None   time histories (single-speed runs): "t", "q", "qdd", "y", "ydd",
        "contact" (n_w, n_t) while the train is on the span, and the bridge state when the last
        wheel leaves: "t_exit", "q_exit", "qd_exit" (interaction models)
    """

    acceleration: FloatArray
    displacement: FloatArray
    acceleration_time: FloatArray
    displacement_time: FloatArray
    min_contact_ratio: FloatArray | None = None
    min_contact_axle: NDArray[np.int_] | None = None
    min_contact_x: FloatArray | None = None
    max_body_acc: FloatArray | None = None
    max_load_ratio: FloatArray | None = None
    separations: tuple[dict, ...] | None = None
    n_steps: int = 0
    dt: FloatArray | None = None
    history: dict | None = field(default=None)

    @classmethod
    def from_search(cls, found: dict[int, PeakSearch]) -> PeakResult:
        """The moving-force result from `peaks` (orders 0 and 2)."""
        return cls(
            acceleration=found[2].value,
            displacement=found[0].value,
            acceleration_time=found[2].time,
            displacement_time=found[0].time,
        )


#: the name the interaction solvers used for `PeakResult`
TBIPeaks = PeakResult
