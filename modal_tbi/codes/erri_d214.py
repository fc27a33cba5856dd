"""ERRI D214 (1999) conventions used by the additional-damping studies.

References
----------
ERRI D214/RP 9, Rail bridges for speeds > 200 km/h, Final report, European Rail Research
Institute, Utrecht, 1999: the additional damping was calibrated on the highest resonance peak
between 150 and 350 km/h.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .._numeric import grid
from ..units import KMH_PER_MS

#: the speed band of the ERRI D214 additional-damping calibration [km/h]
SPEED_BAND_KMH = (150.0, 350.0)


def band_speeds(step_kmh: float = 1.0) -> NDArray[np.float64]:
    """The ERRI band 150–350 km/h at `step_kmh`, both ends included, in m/s."""
    return grid(*SPEED_BAND_KMH, step_kmh) / KMH_PER_MS
