"""Statistics of Monte Carlo samples (realisations along axis 0): mean, standard deviation and
a fractile with confidence intervals, and the convergence of the mean in the number of samples.

- Mean: Student-t interval ``mean +- t_{(1+c)/2, N-1} s / sqrt(N)`` (exact for normal samples,
  asymptotically right for any finite variance).
- Standard deviation: chi-square interval ``s sqrt((N-1) / chi2_{(1+-c)/2, N-1})`` (normal
  samples).
- Fractile p: the sample quantile (numpy's default, linear between order statistics) and the
  distribution-free interval between two order statistics from the binomial distribution
  (scipy ``quantile_test``): NaN where N is too small for that confidence (for p = 0.95 and
  a two-sided 95 % interval the upper bound needs N >= 72).
- Convergence: the standard error of the mean falls as 1/sqrt(N); the mean is called converged
  when the half-width of its interval is below ``rtol`` of the mean.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import check_int
from ..errors import bad_value

FloatArray = NDArray[np.float64]

__all__ = ["SampleStatistics", "running_mean", "sample_statistics"]


@dataclass(frozen=True)
class SampleStatistics:
    """Statistics over the realisations, each array shaped like one sample.

    Attributes
    ----------
    n : int   number of realisations
    confidence : float   level of every interval
    mean, std : arrays   sample mean and standard deviation (ddof = 1)
    mean_low, mean_high : arrays   interval of the mean
    std_low, std_high : arrays   interval of the standard deviation
    p : float   the fractile's probability
    fractile, fractile_low, fractile_high : arrays   sample fractile and its interval (NaN
        where N is too small)
    """

    n: int
    confidence: float
    mean: FloatArray
    std: FloatArray
    mean_low: FloatArray
    mean_high: FloatArray
    std_low: FloatArray
    std_high: FloatArray
    p: float
    fractile: FloatArray
    fractile_low: FloatArray
    fractile_high: FloatArray

    def relative_half_width(self) -> FloatArray:
        """Half-width of the mean's interval over the mean (0 where both are 0)."""
        hw = 0.5 * (self.mean_high - self.mean_low)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.mean != 0, hw / np.abs(self.mean), 0.0)

    def converged(self, rtol: float = 0.02) -> NDArray[np.bool_]:
        """Where the mean is known to `rtol` at the interval's confidence."""
        return self.relative_half_width() <= rtol

    def to_dict(self) -> dict:
        names = ("mean", "std", "mean_low", "mean_high", "std_low", "std_high")
        out = {"n": self.n, "confidence": self.confidence, "p": self.p}
        for name in (*names, "fractile", "fractile_low", "fractile_high"):
            out[name] = np.asarray(getattr(self, name)).tolist()
        return out


def _probability(name: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < 1:
        raise bad_value(name, value, "give a probability between 0 and 1, e.g. 0.95")
    return float(value)


def sample_statistics(
    samples: ArrayLike, p: float = 0.95, confidence: float = 0.95
) -> SampleStatistics:
    """Statistics of `samples` (realisations along axis 0, at least 2; see the module
    docstring)."""
    from scipy import stats

    x = np.asarray(samples, dtype=float)
    p = _probability("fractile", p)
    c = _probability("confidence", confidence)
    if x.ndim == 0 or x.shape[0] < 2 or not np.all(np.isfinite(x)):
        raise bad_value(
            "samples", f"{x.shape[0] if x.ndim else 0} realisation(s)", "give >= 2 finite ones"
        )
    n = x.shape[0]
    mean, std = x.mean(axis=0), x.std(axis=0, ddof=1)
    half = stats.t.ppf(0.5 * (1 + c), n - 1) * std / np.sqrt(n)
    chi_hi, chi_lo = stats.chi2.ppf([0.5 * (1 + c), 0.5 * (1 - c)], n - 1)
    flat = x.reshape(n, -1)
    fr = np.quantile(flat, p, axis=0)
    lo, hi = np.empty_like(fr), np.empty_like(fr)
    for i in range(flat.shape[1]):
        ci = stats.quantile_test(flat[:, i], q=fr[i], p=p).confidence_interval(c)
        lo[i], hi[i] = ci.low, ci.high
    shape = x.shape[1:]
    return SampleStatistics(
        n=n,
        confidence=c,
        mean=mean,
        std=std,
        mean_low=mean - half,
        mean_high=mean + half,
        std_low=std * np.sqrt((n - 1) / chi_hi),
        std_high=std * np.sqrt((n - 1) / chi_lo),
        p=p,
        fractile=fr.reshape(shape),
        fractile_low=lo.reshape(shape),
        fractile_high=hi.reshape(shape),
    )


def running_mean(
    samples: ArrayLike, n_min: int = 2
) -> tuple[NDArray[np.int_], FloatArray, FloatArray]:
    """The mean and its standard error after the first N realisations, N = n_min ... N_total:
    returns (N, mean (n_N, ...), standard error (n_N, ...)); the error falls as 1/sqrt(N)."""
    x = np.asarray(samples, dtype=float)
    n_min = check_int(n_min, "n_min", 2, max(2, x.shape[0]), "give 2 ... number of realisations")
    counts = np.arange(1, x.shape[0] + 1).reshape((-1,) + (1,) * (x.ndim - 1))
    m = np.cumsum(x, axis=0) / counts
    m2 = np.cumsum(x * x, axis=0) / counts
    var = np.maximum(m2 - m * m, 0.0) * counts / np.maximum(counts - 1, 1)
    se = np.sqrt(var / counts)
    return np.arange(n_min, x.shape[0] + 1), m[n_min - 1 :], se[n_min - 1 :]
