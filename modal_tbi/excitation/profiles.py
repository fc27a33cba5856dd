"""Vertical track profiles r(x) (issue 14, first part): deterministic shapes, sampled
(measured) profiles and random profiles from spectral densities, each with r, r' and r''.

Sign: like every displacement of the interaction models (downward, with the loads), r is
positive downward: a dip of the rail is r > 0.  Every profile is defined for all x; outside
its data it is 0 (a sampled profile, a dip, the rise of a step) or continues its formula.

Not yet connected to the interaction solvers (the coupling w_j = deck + r(x_j) is the next
part of issue 14).

Derivatives: exact for the analytic profiles (sinusoid, cosine dip, cosine step, random sums
of cosines); a sampled profile takes them from a C2 cubic spline through the samples (stated
in `SampledProfile`; a spline through a sharp sampled shape changes curvature-driven results,
so give the exact derivatives when they are known).

Random profiles: ``r(x) = sum_k a_k cos(Omega_k x + phi_k)`` over N wavenumbers evenly spaced
inside a wavelength band, phases uniform on [0, 2 pi) from a seed, amplitudes
``a_k = sqrt(2 S(Omega_k) dOmega)``: the *one-sided* convention, variance = integral of S over
the band (`band_variance`).  This is the random-phase method (Shinozuka & Jan 1972); its
realised variance equals the midpoint sum of S exactly, whatever the seed.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import check_int, finite, positive
from ..errors import InvalidModelError, PlausibilityWarning, bad_value

FloatArray = NDArray[np.float64]

_CHUNK = 4_000_000  # values of the (points x waves) work array of a random profile
#: a sampled profile whose end values exceed this fraction of its largest value warns (it is
#: 0 beyond its stations: a step in the wheel path)
END_STEP = 0.05

__all__ = [
    "CosineDip",
    "CosineStep",
    "FRA_CLASSES",
    "GERMAN_LEVELS",
    "Profile",
    "RandomProfile",
    "SampledProfile",
    "Sinusoid",
    "ZeroProfile",
    "band_variance",
    "fra_spectrum",
    "german_spectrum",
    "random_profile",
]


class Profile:
    """A vertical track profile: ``r(x)``, ``dr(x)``, ``d2r(x)`` for arrays of x [m]."""

    name: str = "profile"

    def r(self, x: ArrayLike) -> FloatArray:  # pragma: no cover - interface
        raise NotImplementedError

    def dr(self, x: ArrayLike) -> FloatArray:  # pragma: no cover - interface
        raise NotImplementedError

    def d2r(self, x: ArrayLike) -> FloatArray:  # pragma: no cover - interface
        raise NotImplementedError


@dataclass(frozen=True)
class ZeroProfile(Profile):
    """Smooth track: r = 0."""

    name: str = "smooth"

    def r(self, x: ArrayLike) -> FloatArray:
        return np.zeros_like(np.asarray(x, dtype=float))

    dr = r
    d2r = r


@dataclass(frozen=True)
class Sinusoid(Profile):
    """``r = amplitude sin(2 pi x / wavelength + phase)`` [m]."""

    amplitude: float
    wavelength: float
    phase: float = 0.0
    name: str = "sinusoid"

    def __post_init__(self) -> None:
        finite("amplitude", self.amplitude, "m")
        finite("phase", self.phase, "rad")
        positive("wavelength", self.wavelength, "m")

    @property
    def _k(self) -> float:
        return 2.0 * math.pi / self.wavelength

    def r(self, x: ArrayLike) -> FloatArray:
        return self.amplitude * np.sin(self._k * np.asarray(x, dtype=float) + self.phase)

    def dr(self, x: ArrayLike) -> FloatArray:
        k = self._k
        return self.amplitude * k * np.cos(k * np.asarray(x, dtype=float) + self.phase)

    def d2r(self, x: ArrayLike) -> FloatArray:
        return -(self._k**2) * self.r(x)


@dataclass(frozen=True)
class CosineDip(Profile):
    """An isolated dip (``depth`` > 0) or bump (< 0) of one cosine wave over ``length`` from
    ``start``: ``r = depth (1 - cos(2 pi s / length)) / 2``, s = x - start in [0, length];
    C1 (r' continuous), r'' jumps by ``+-2 pi^2 depth / length^2`` at both ends."""

    depth: float
    length: float
    start: float = 0.0
    name: str = "cosine dip"

    def __post_init__(self) -> None:
        finite("depth", self.depth, "m")
        finite("start", self.start, "m")
        positive("length", self.length, "m")

    def _s(self, x: ArrayLike) -> tuple[FloatArray, NDArray[np.bool_]]:
        s = np.asarray(x, dtype=float) - self.start
        return s, (s >= 0.0) & (s <= self.length)

    def r(self, x: ArrayLike) -> FloatArray:
        s, on = self._s(x)
        return np.where(on, 0.5 * self.depth * (1 - np.cos(2 * np.pi * s / self.length)), 0.0)

    def dr(self, x: ArrayLike) -> FloatArray:
        s, on = self._s(x)
        k = 2 * np.pi / self.length
        return np.where(on, 0.5 * self.depth * k * np.sin(k * s), 0.0)

    def d2r(self, x: ArrayLike) -> FloatArray:
        s, on = self._s(x)
        k = 2 * np.pi / self.length
        return np.where(on, 0.5 * self.depth * k**2 * np.cos(k * s), 0.0)


@dataclass(frozen=True)
class CosineStep(Profile):
    """A step of ``height`` reached over a cosine transition of ``length`` from ``start``
    (a ramp with rounded ends: C1); a sharp step is the limit ``length`` -> 0, which a wheel
    cannot follow (the transition length must be given)."""

    height: float
    length: float
    start: float = 0.0
    name: str = "cosine step"

    def __post_init__(self) -> None:
        finite("height", self.height, "m")
        finite("start", self.start, "m")
        positive("length", self.length, "m (a transition length > 0)")

    def _parts(self, x: ArrayLike):
        s = np.asarray(x, dtype=float) - self.start
        on = (s >= 0.0) & (s <= self.length)
        return s, on, np.pi / self.length

    def r(self, x: ArrayLike) -> FloatArray:
        s, on, k = self._parts(x)
        ramp = 0.5 * self.height * (1 - np.cos(k * s))
        return np.where(on, ramp, np.where(s > self.length, self.height, 0.0))

    def dr(self, x: ArrayLike) -> FloatArray:
        s, on, k = self._parts(x)
        return np.where(on, 0.5 * self.height * k * np.sin(k * s), 0.0)

    def d2r(self, x: ArrayLike) -> FloatArray:
        s, on, k = self._parts(x)
        return np.where(on, 0.5 * self.height * k**2 * np.cos(k * s), 0.0)


@dataclass(frozen=True, eq=False)
class SampledProfile(Profile):
    """A profile given at stations ``x`` (ascending) with values ``r`` [m], e.g. measured.

    r, r', r'' from a C2 cubic spline through the samples (scipy ``CubicSpline``, not-a-knot
    ends) unless ``dr``/``d2r`` samples are given (then linear interpolation of those, exact at
    the stations).  Zero outside [x_0, x_n].
    """

    x: ArrayLike
    values: ArrayLike
    dr_values: ArrayLike | None = None
    d2r_values: ArrayLike | None = None
    name: str = "sampled profile"
    _spline: Callable = field(init=False, repr=False)

    def __post_init__(self) -> None:
        from scipy.interpolate import CubicSpline

        x = np.asarray(self.x, dtype=float)
        v = np.asarray(self.values, dtype=float)
        if x.ndim != 1 or x.size < 4 or v.shape != x.shape:
            raise bad_value(
                "x", f"{x.size} station(s)", "give >= 4 stations and one value per station"
            )
        if (self.dr_values is None) != (self.d2r_values is None):
            raise bad_value("dr_values", "one of dr, d2r", "give both derivatives or neither")
        for label in ("dr_values", "d2r_values"):
            given = getattr(self, label)
            if given is None:
                continue
            arr = np.asarray(given, dtype=float)
            if arr.shape != x.shape or not np.all(np.isfinite(arr)):
                raise bad_value(
                    label, f"{arr.size} values", f"give {x.size} finite values, one per station"
                )
            object.__setattr__(self, label, arr)
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(v))):
            raise bad_value("values", "NaN/inf", "all stations and values must be finite")
        if np.any(np.diff(x) <= 0):
            i = int(np.flatnonzero(np.diff(x) <= 0)[0])
            raise bad_value("x", x[i + 1], f"stations must ascend (station {i + 1} <= {i})")
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "values", v)
        object.__setattr__(self, "_spline", CubicSpline(x, v))
        scale = float(np.abs(v).max())
        ends = max(abs(float(v[0])), abs(float(v[-1])))
        if scale > 0 and ends > END_STEP * scale:
            warnings.warn(
                f"{self.name}: the profile is 0 outside its stations but ends at "
                f"{ends:.3g} m ({ends / scale:.0%} of its largest value): the wheels meet a step "
                "there; taper the ends or extend the stations",
                PlausibilityWarning,
                stacklevel=3,
            )

    def _inside(self, x: ArrayLike) -> tuple[FloatArray, NDArray[np.bool_]]:
        xx = np.asarray(x, dtype=float)
        xs = cast(FloatArray, self.x)  # an array after __post_init__
        return xx, (xx >= xs[0]) & (xx <= xs[-1])

    def _eval(self, x: ArrayLike, order: int, given) -> FloatArray:
        xx, on = self._inside(x)
        if given is not None:
            vals = np.interp(xx, cast(FloatArray, self.x), np.asarray(given, dtype=float))
        else:
            vals = self._spline(xx, order)
        return np.where(on, vals, 0.0)

    def r(self, x: ArrayLike) -> FloatArray:
        return self._eval(x, 0, None)

    def dr(self, x: ArrayLike) -> FloatArray:
        return self._eval(x, 1, self.dr_values)

    def d2r(self, x: ArrayLike) -> FloatArray:
        return self._eval(x, 2, self.d2r_values)


# --------------------------------------------------------------------------------------------
# Spectral densities (one-sided, m^2 / (rad/m), wavenumber Omega in rad/m)
# --------------------------------------------------------------------------------------------

#: German high-speed track spectra ("low"/"high disturbance"), vertical profile: (A_v
#: [m^2 rad/m], Omega_c, Omega_r [rad/m]), as used e.g. by Claus & Schiehlen (1998) and in
#: Zhai's vehicle-track dynamics, usually traced to ORE/ERRI B176 (attribution not checked
#: against the primary source); one-sided, as in TTB-2D (Cantero 2022, A04_Options.m), whose
#: sigma over 3-25 m, 0.9843 mm, the tests reproduce
GERMAN_LEVELS = {"low": (4.032e-7, 0.8246, 0.0206), "high": (10.80e-7, 0.8246, 0.0206)}

#: FRA track classes 1 ... 6, vertical profile: A_v [cm^2 rad/m] (Omega_c = 0.8245 rad/m, k =
#: 0.25), as in Garg & Dukkipati (1984) via Berawi (FEUP thesis) and TTB-2D ("FRA version 2");
#: read one-sided (the primary source's convention not checked)
FRA_CLASSES = {1: 1.2107, 2: 1.0181, 3: 0.6816, 4: 0.5376, 5: 0.2095, 6: 0.0339}
FRA_OMEGA_C = 0.8245
FRA_K = 0.25


def german_spectrum(level: str = "low") -> Callable[[ArrayLike], FloatArray]:
    """``S(Omega) = A_v Omega_c^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2))`` of the
    German high-speed track, ``level`` ``"low"`` or ``"high"`` disturbance [m^2/(rad/m)]."""
    if level not in GERMAN_LEVELS:
        raise bad_value("level", level, f"use one of {', '.join(GERMAN_LEVELS)}")
    av, oc, orr = GERMAN_LEVELS[level]

    def S(omega: ArrayLike) -> FloatArray:
        w2 = np.asarray(omega, dtype=float) ** 2
        return av * oc**2 / ((w2 + orr**2) * (w2 + oc**2))

    return S


def fra_spectrum(track_class: int) -> Callable[[ArrayLike], FloatArray]:
    """``S(Omega) = k A_v Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2))`` of FRA track class
    1 ... 6 (A_v in cm^2 rad/m converted to m^2 rad/m) [m^2/(rad/m)]."""
    c = check_int(track_class, "track_class", 1, 6, "FRA track classes are 1 to 6")
    av = FRA_CLASSES[c] * 1e-4

    def S(omega: ArrayLike) -> FloatArray:
        w2 = np.asarray(omega, dtype=float) ** 2
        return FRA_K * av * FRA_OMEGA_C**2 / (w2 * (w2 + FRA_OMEGA_C**2))

    return S


def _band(wavelengths: tuple[float, float]) -> tuple[float, float]:
    lo, hi = (positive("wavelengths", w, "m") for w in wavelengths)
    if not lo < hi:
        raise bad_value("wavelengths", wavelengths, "give (shortest, longest) wavelength, in m")
    return 2 * math.pi / hi, 2 * math.pi / lo  # wavenumber band [rad/m]


def band_variance(S: Callable[[ArrayLike], FloatArray], wavelengths: tuple[float, float]) -> float:
    """Variance [m^2] of a profile with one-sided density S over the wavelength band:
    ``integral of S(Omega) dOmega`` between 2 pi / longest and 2 pi / shortest."""
    from scipy.integrate import quad

    a, b = _band(wavelengths)
    return float(quad(lambda w: float(S(w)), a, b, limit=200, epsabs=0.0, epsrel=1e-10)[0])


@dataclass(frozen=True, eq=False)
class RandomProfile(Profile):
    """``r(x) = sum_k a_k cos(Omega_k x + phi_k)`` (see the module docstring)."""

    omega: FloatArray
    amplitude: FloatArray
    phase: FloatArray
    name: str = "random profile"

    def _sum(self, x: ArrayLike, fn, weights: FloatArray) -> FloatArray:
        """``sum_k weights_k fn(Omega_k x + phi_k)``, in chunks of x that keep the (points x
        waves) work array below `_CHUNK` values (~32 MB)."""
        xx = np.asarray(x, dtype=float)
        flat = xx.ravel()
        out = np.empty(flat.size)
        step = max(1, _CHUNK // max(1, self.omega.size))
        for i in range(0, flat.size, step):
            arg = np.multiply.outer(flat[i : i + step], self.omega) + self.phase
            out[i : i + step] = fn(arg) @ weights
        return out.reshape(xx.shape)

    def r(self, x: ArrayLike) -> FloatArray:
        return self._sum(x, np.cos, self.amplitude)

    def dr(self, x: ArrayLike) -> FloatArray:
        return self._sum(x, np.sin, -self.amplitude * self.omega)

    def d2r(self, x: ArrayLike) -> FloatArray:
        return self._sum(x, np.cos, -self.amplitude * self.omega**2)

    @property
    def period(self) -> float:
        """Length after which the sum repeats [m]: 2 pi / the wavenumber spacing (evenly
        spaced wavenumbers), about n_waves times the shortest wavelength."""
        if self.omega.size < 2:
            return math.inf
        return 2.0 * math.pi / float(self.omega[1] - self.omega[0])

    @property
    def variance(self) -> float:
        """The realisation's variance over a long distance, ``sum a_k^2 / 2`` [m^2]."""
        return float(np.sum(self.amplitude**2) / 2)


def random_profile(
    S: Callable[[ArrayLike], FloatArray],
    wavelengths: tuple[float, float] = (1.0, 80.0),
    n_waves: int = 2000,
    seed: int | np.random.Generator | None = None,
    name: str = "random profile",
) -> RandomProfile:
    """A random profile of one-sided density `S` over the wavelength band (random-phase sum).

    Parameters
    ----------
    S : callable
        One-sided spectral density S(Omega) [m^2/(rad/m)], e.g. `german_spectrum("low")`.
    wavelengths : (float, float)
        Shortest and longest wavelength [m] (default 1 ... 80 m).
    n_waves : int
        Number of cosines, evenly spaced in wavenumber at the midpoints of N equal
        sub-intervals of the band.
    seed : int, numpy Generator or None
        Random phases (the same seed gives the same profile).
    """
    a, b = _band(wavelengths)
    n = check_int(n_waves, "n_waves", 2, 10**6, "give a whole number of waves, 2 ... 1e6")
    d_omega = (b - a) / n
    omega = a + d_omega * (np.arange(n) + 0.5)
    s = np.asarray(S(omega), dtype=float)
    if s.shape != omega.shape or not np.all(np.isfinite(s)) or np.any(s < 0):
        raise InvalidModelError(
            "S: the spectral density must return one finite value >= 0 per wavenumber"
        )
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    phase = rng.uniform(0.0, 2.0 * np.pi, n)
    return RandomProfile(omega, np.sqrt(2.0 * s * d_omega), phase, name=name)
