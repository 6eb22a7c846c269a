"""Confidence intervals of means over training seeds (Student's t; pure numpy and scipy).

A trained policy's number is a draw over its training seed: its headline is the mean over
several seeds with the 95 % interval of that mean; a difference between two policies comes
with the interval of the difference (Welch's, the two policies' seeds independent). A
baseline without a seed (an analytic controller: the same on every run) has no spread: its
difference to a policy takes the policy's interval.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy import stats

CONFIDENCE = 0.95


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
