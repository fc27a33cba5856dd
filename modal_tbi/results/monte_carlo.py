"""The result of a Monte Carlo study over random track profiles (`studies.monte_carlo`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import _json
from ..errors import bad_value
from ..stats.montecarlo import SampleStatistics, running_mean, sample_statistics
from ..units import KMH_PER_MS

FloatArray = NDArray[np.float64]

__all__ = ["QUANTITIES", "MonteCarloResult"]

#: the peaks kept per realisation and speed: JSON name, unit
QUANTITIES = {
    "acceleration": "m/s^2",  # deck, largest over the output points
    "displacement": "m",
    "body_acceleration": "m/s^2",  # car bodies while on the deck (QC, RB1, RB2)
    "load_ratio": "-",  # Delta Q / Q, largest over the axles on the deck
    "min_contact_ratio": "-",
}


@dataclass(frozen=True, eq=False)
class MonteCarloResult:
    """Peaks of one train and vehicle model over N random track profiles and the speeds.

    Attributes
    ----------
    bridge, train, model, spectrum : str
    seed : int   the realisation i's profile comes from ``SeedSequence(seed, spawn_key=(i,))``
    speed : (n_v,) [m/s]
    samples : dict   quantity (`QUANTITIES`) -> (N, n_v) array (absent: the model has none)
    smooth : dict   quantity -> (n_v,) the same run on smooth track
    static_displacement : float   largest static deflection at the output points under the
        train [m] (the reference of the irregularity allowance phi'')
    phi_double_prime : (n_v,)   EN 1991-2 Annex C phi'' of the deck at each speed
    info : dict   run metadata (profile band, lead-in, modes, confidence, fractile, ...)
    """

    bridge: str
    train: str
    model: str
    spectrum: str
    seed: int
    speed: FloatArray
    samples: dict[str, FloatArray]
    smooth: dict[str, FloatArray]
    static_displacement: float
    phi_double_prime: FloatArray
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def n_realisations(self) -> int:
        return int(next(iter(self.samples.values())).shape[0])

    def _check(self, quantity: str) -> None:
        if quantity not in self.samples:
            raise bad_value("quantity", quantity, f"use one of {', '.join(self.samples)}")

    def statistics(self, quantity: str = "acceleration") -> SampleStatistics:
        """Mean, standard deviation and fractile per speed with their intervals (the study's
        fractile and confidence)."""
        self._check(quantity)
        p, c = self.info.get("fractile", 0.95), self.info.get("confidence", 0.95)
        return sample_statistics(self.samples[quantity], p, c)

    def convergence(self, quantity: str = "acceleration"):
        """Running mean and standard error of the largest value over the speeds of each
        realisation, after N = 2 ... realisations: (N, mean, standard error)."""
        self._check(quantity)
        x = self.samples[quantity]
        worst = x.min(axis=1) if quantity == "min_contact_ratio" else x.max(axis=1)
        return running_mean(worst)

    def contribution(self, quantity: str = "acceleration") -> FloatArray:
        """The irregularity's mean contribution per speed: mean over the profiles minus the
        smooth-track value."""
        self._check(quantity)
        return self.samples[quantity].mean(axis=0) - self.smooth[quantity]

    def irregularity_increase(self) -> FloatArray:
        """The simulated counterpart of phi'' per speed: (fractile of the peak displacement
        over the profiles - smooth peak) / static displacement (EN 1991-2 Annex C expresses
        the irregularities' dynamic increment relative to the static load effect)."""
        st = self.statistics("displacement")
        return (st.fractile - self.smooth["displacement"]) / self.static_displacement

    def phi_double_prime_check(self, weight: float | None = None) -> dict[str, Any]:
        """The Annex C allowance against the simulation: ``weight * phi''`` (default the
        study's: 0.5 for carefully maintained track, 1 for standard maintenance) beside the
        simulated increase, at every speed, and whether the allowance covers it (None for a
        series of decks, which has no one determinant length)."""
        w = self.info.get("phi_double_prime_weight", 0.5) if weight is None else float(weight)
        sim = self.irregularity_increase()
        allowance = w * self.phi_double_prime
        if not np.all(np.isfinite(allowance)):  # a series of decks: no one L_Phi
            return {
                "weight": w,
                "allowance": allowance,
                "simulated": sim,
                "conservative": None,
                "worst_speed_kmh": None,
            }
        return {
            "weight": w,
            "allowance": allowance,
            "simulated": sim,
            "conservative": bool(np.all(allowance >= sim)),
            "worst_speed_kmh": float(self.speed[int(np.argmax(sim - allowance))] * KMH_PER_MS),
        }

    def to_dict(self) -> dict[str, Any]:
        """The `monte-carlo --json` document (speeds in km/h)."""
        doc: dict[str, Any] = {
            "bridge": self.bridge,
            "train": self.train,
            "model": self.model,
            "spectrum": self.spectrum,
            "seed": self.seed,
            "n_realisations": self.n_realisations,
            "speeds_kmh": (self.speed * KMH_PER_MS).tolist(),
            "static_displacement_m": self.static_displacement,
            "phi_double_prime": self.phi_double_prime.tolist(),
            "quantities": {},
        }
        for q in self.samples:
            st = self.statistics(q)
            doc["quantities"][q] = {
                "unit": QUANTITIES[q],
                "smooth": self.smooth[q].tolist(),
                "samples": self.samples[q].tolist(),
                **st.to_dict(),
            }
        chk = self.phi_double_prime_check()
        doc["phi_double_prime_check"] = {k: np.asarray(v).tolist() for k, v in chk.items()}
        doc["info"] = self.info
        return doc

    def write(self, path: str | Path) -> Path:
        """Write by extension: ``.json`` (`to_dict`) or ``.npz`` (the sample arrays and the
        JSON document as ``meta``)."""
        p = Path(path)
        suf = p.suffix.lower()
        if suf == ".json":
            p.write_text(_json.dumps(self.to_dict(), indent=1))
        elif suf == ".npz":
            arrays: dict[str, Any] = {f"{q}_samples": a for q, a in self.samples.items()}
            arrays |= {f"{q}_smooth": a for q, a in self.smooth.items()}
            np.savez(p, speed=self.speed, meta=np.array(_json.dumps(self.to_dict())), **arrays)
        else:
            raise bad_value("path", str(p), "write a Monte Carlo result to .json or .npz")
        return p

    def plot(self, quantity: str = "acceleration", ax=None):
        """The band of the peaks over speed (`plotting.plot_monte_carlo`)."""
        from ..plotting import plot_monte_carlo

        return plot_monte_carlo(self, quantity, ax=ax)
