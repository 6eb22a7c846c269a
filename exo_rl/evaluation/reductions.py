"""NaN-safe reductions of sample arrays: an empty array gives NaN, without a RuntimeWarning."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def mean(x: FloatArray) -> float:
    """Mean of ``x`` (NaN if empty)."""
    return float(np.mean(x)) if np.size(x) else math.nan


def rms(x: FloatArray) -> float:
    """Root mean square of ``x`` (NaN if empty)."""
    return float(np.sqrt(np.mean(np.square(x)))) if np.size(x) else math.nan


def peak_abs(x: FloatArray) -> float:
    """Largest ``|x|`` (NaN if empty)."""
    return float(np.max(np.abs(x))) if np.size(x) else math.nan


def ratio(num: float, den: float) -> float:
    """``num / den``, NaN unless ``den`` is positive and finite."""
    return num / den if den > 0.0 and math.isfinite(den) else math.nan
