"""Result of `modal_tbi.load_effects`: bending moments, shears and deflections over speeds, with their
static values under the slowly moving train and the dynamic factors phi'_dyn."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import bad_value
from ..units import KMH_PER_MS

FloatArray = NDArray[np.float64]

QUANTITIES = ("moment", "shear", "deflection", "rotation")


@dataclass(frozen=True, eq=False)
class LoadEffects:
    """Largest |bending moment| and |shear| at the sections, per train and speed.

    Attributes
    ----------
    bridge, train : str
        Names (``train`` the set's name for an envelope).
    train_names : tuple of str
    speed : (n_v,) [m/s]
    sections : (n_s,) [m]
    summation : str
        ``"mode-acceleration"`` (static part exact, modes for the dynamic part) or
        ``"modal"`` (plain modal summation).
    moment, shear : (n_trains, n_v, n_s)
        max over time of |M| [N m] and |V| [N].
    deflection : (n_trains, n_v, n_s)
        max over time of |w| [m] (positive in the loads' direction).
    rotation : (n_trains, n_v, n_s)
        max over time of |dw/dx| [rad] (the end rotation at a support section).
    moment_static, shear_static, deflection_static, rotation_static : (n_trains, n_s)
        max over train positions of |M|, |V| of the static influence lines (the train moving
        slowly, EN 1991-2 6.4.6.5).
    n_modes : int
    info : dict
        Sampling and the modes used.
    """

    bridge: str
    train: str
    train_names: tuple[str, ...]
    speed: FloatArray
    sections: FloatArray
    summation: str
    moment: FloatArray
    shear: FloatArray
    moment_static: FloatArray
    shear_static: FloatArray
    n_modes: int
    info: dict[str, Any] = field(default_factory=dict)
    deflection: FloatArray | None = None
    deflection_static: FloatArray | None = None
    rotation: FloatArray | None = None
    rotation_static: FloatArray | None = None

    def dynamic_factor(self, quantity: str = "moment") -> FloatArray:
        """phi'_dyn = max |y_dyn| / max |y_stat| - 1 (EN 1991-2 6.4.6.5(3)), per train, speed
        and section: (n_trains, n_v, n_s); NaN where the static value is 0."""
        if quantity not in QUANTITIES:
            raise bad_value("quantity", quantity, f"use one of {', '.join(QUANTITIES)}")
        dyn, stat = getattr(self, quantity), getattr(self, f"{quantity}_static")
        if dyn is None:
            raise bad_value("quantity", quantity, "this result has no deflections")
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(stat[:, None, :] > 0, dyn / stat[:, None, :] - 1.0, np.nan)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (kN m, kN, km/h): per quantity the envelope over trains and
        speeds at each section, its train and speed, the static value and phi'_dyn."""
        out: dict[str, Any] = {
            "bridge": self.bridge,
            "train": self.train,
            "summation": self.summation,
            "n_modes": self.n_modes,
            "sections_m": self.sections.tolist(),
            "speeds_kmh": [round(float(v) * KMH_PER_MS, 9) for v in self.speed],
        }
        for q, scale, unit in (
            ("moment", 1e-3, "kNm"),
            ("shear", 1e-3, "kN"),
            ("deflection", 1e3, "mm"),
            ("rotation", 1e3, "mrad"),
        ):
            dyn = getattr(self, q)
            if dyn is None:
                continue
            stat = getattr(self, f"{q}_static")
            phi = self.dynamic_factor(q)
            rows = []
            for i, x in enumerate(self.sections):
                it, iv = np.unravel_index(int(np.nanargmax(dyn[:, :, i])), dyn.shape[:2])
                rows.append(
                    {
                        "x_m": float(x),
                        f"max_{unit}": float(dyn[it, iv, i] * scale),
                        f"static_{unit}": float(stat[it, i] * scale),
                        "phi_dyn": float(phi[it, iv, i]),
                        "train": self.train_names[it],
                        "speed_kmh": round(float(self.speed[iv]) * KMH_PER_MS, 9),
                    }
                )
            out[q] = rows
        out["info"] = dict(self.info)
        return out
