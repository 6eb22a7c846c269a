"""Confidence intervals of means over training seeds, and of ratios over paired episodes.

A trained policy's number is a draw over its training seed: its headline is the mean over
several seeds with the 95 % interval of that mean (Student's t); a difference between two
policies comes with the interval of the difference (Welch's, the two policies' seeds
independent). A baseline without a seed (an analytic controller: the same on every run) has
no spread: its difference to a policy takes the policy's interval.

A ratio of two policies' mean RMSE over the same evaluation seeds (the same wearers, episode
by episode) comes with a paired bootstrap interval (:func:`ratio_interval`: scipy's BCa over
the episodes, resampled in pairs): a mean over a few episodes is often set by one stumble.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence

import numpy as np
from scipy import stats

CONFIDENCE = 0.95
RESAMPLES = 10_000  # bootstrap resamples of a ratio's interval


def mean_interval(values: Sequence[float], confidence: float = CONFIDENCE) -> tuple[float, float]:
    """(mean, half-width of its ``confidence`` interval) of the finite values.

    The half-width is NaN with fewer than two values, (NaN, NaN) without any.
    """
    x = np.asarray([v for v in values if math.isfinite(v)], dtype=np.float64)
    if x.size == 0:
        return math.nan, math.nan
    if x.size < 2:
        return float(x.mean()), math.nan
    t = float(stats.t.ppf(0.5 + confidence / 2.0, x.size - 1))
    return float(x.mean()), t * float(x.std(ddof=1)) / math.sqrt(x.size)


def difference_interval(
    a: Sequence[float], b: Sequence[float], confidence: float = CONFIDENCE
) -> tuple[float, float]:
    """(mean(a) - mean(b), half-width of its interval): Welch's t for two sets of seeds.

    A set of one value is a fixed number (a baseline): the difference takes the other's
    interval alone. NaN half-width when neither set has two values.
    """
    x = np.asarray([v for v in a if math.isfinite(v)], dtype=np.float64)
    y = np.asarray([v for v in b if math.isfinite(v)], dtype=np.float64)
    if x.size == 0 or y.size == 0:
        return math.nan, math.nan
    diff = float(x.mean() - y.mean())
    va = float(x.var(ddof=1)) / x.size if x.size > 1 else 0.0
    vb = float(y.var(ddof=1)) / y.size if y.size > 1 else 0.0
    if x.size < 2 and y.size < 2:
        return diff, math.nan
    if va + vb == 0.0:
        return diff, 0.0
    # Welch-Satterthwaite degrees of freedom (a fixed set contributes none)
    terms = [v**2 / (n - 1) for v, n in ((va, x.size), (vb, y.size)) if n > 1]
    dof = (va + vb) ** 2 / sum(terms)
    t = float(stats.t.ppf(0.5 + confidence / 2.0, dof))
    return diff, t * math.sqrt(va + vb)


def _ratio_of_means(a: np.ndarray, b: np.ndarray, axis: int = -1) -> np.ndarray:
    return np.asarray(a.mean(axis=axis) / b.mean(axis=axis))


def ratio_interval(
    a: Sequence[float], b: Sequence[float], confidence: float = CONFIDENCE, seed: int = 0
) -> tuple[float, float, float]:
    """(mean(a) / mean(b), low, high): the ratio and its paired bootstrap interval.

    ``a[i]`` and ``b[i]`` are one episode's values under two policies (the same seed); pairs
    where either is not finite are left out. The interval is scipy's BCa over
    :data:`RESAMPLES` resamples of the pairs, from ``seed`` (reproducible). NaN bounds with
    fewer than two pairs or where BCa cannot be computed; the ratio itself at both bounds
    when every pair has that ratio.
    """
    x, y = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if x.shape != y.shape:
        raise ValueError(f"ratio_interval: {x.size} values against {y.size}: pairs expected")
    keep = np.isfinite(x) & np.isfinite(y)
    x, y = x[keep], y[keep]
    if x.size == 0 or y.sum() <= 0.0:
        return math.nan, math.nan, math.nan
    ratio = float(_ratio_of_means(x, y))
    if x.size < 2:
        return ratio, math.nan, math.nan
    if np.allclose(x, ratio * y, rtol=1e-12, atol=0.0):
        return ratio, ratio, ratio
    with warnings.catch_warnings():  # BCa's failure is its NaN bounds, said in the docstring
        warnings.simplefilter("ignore", (stats.DegenerateDataWarning, RuntimeWarning))
        result = stats.bootstrap(
            (x, y),
            _ratio_of_means,
            paired=True,
            vectorized=True,
            n_resamples=RESAMPLES,
            confidence_level=confidence,
            method="BCa",
            rng=np.random.default_rng(seed),
        )
    low, high = result.confidence_interval
    return ratio, float(low), float(high)
