"""Units: SI inside, conversions only at the boundary (CLI, config files, plots, tables).

`QUANTITIES` maps result attributes to ``(long_name, si_unit, display_unit, display_factor)``;
`plotting` and `to_xarray` read their labels from it.
"""

from __future__ import annotations

KMH_PER_MS = 3.6  # 1 m/s in km/h (multiply a speed in m/s by it to get km/h)
KMH = 1.0 / KMH_PER_MS  # 1 km/h in m/s
KN = 1.0e3  # 1 kN in N
MN = 1.0e6
TONNE = 1.0e3
MM = 1.0e-3
G = 9.81  # m/s^2, as used by EN 1991-2 and ERRI D214

QUANTITIES: dict[str, tuple[str, str, str, float]] = {
    "acceleration": ("vertical deck acceleration", "m/s^2", "m/s²", 1.0),
    "displacement": ("vertical deck displacement", "m", "mm", 1e3),
    "speed": ("train speed", "m/s", "km/h", KMH_PER_MS),
    "time": ("time", "s", "s", 1.0),
    "x": ("position along the deck", "m", "m", 1.0),
    "frequency": ("natural frequency", "Hz", "Hz", 1.0),
    "modal_mass": ("modal mass", "kg", "t", 1e-3),
}
