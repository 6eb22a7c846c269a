"""The base of every configuration section, and the checks the sections share.

A section is a frozen pydantic model with strict keys (``extra="forbid"``) in which no number
may be infinite or NaN (``allow_inf_nan=False``): a physical quantity is never either. A
quantity that must be positive has a least value with a physical meaning (1 N·m of motor
torque, 0.1 Hz of bandwidth) rather than ``> 0``, which lets 5e-324 through to underflow.
"""

from __future__ import annotations

import math

from pydantic import BaseModel, ConfigDict

Range = tuple[float, float]


def check_range(name: str, value: Range, low: float, high: float) -> None:
    """Raises ValueError unless ``low <= value[0] <= value[1] <= high`` (finite)."""
    lo, hi = value
    if not (math.isfinite(lo) and math.isfinite(hi)) or not low <= lo <= hi <= high:
        raise ValueError(f"{name} must satisfy {low} <= low <= high <= {high}, got {value}")


def whole_multiple(value: float, base: float) -> bool:
    """Whether ``value`` is a whole multiple (at least 1) of ``base``, to rounding (1e-9)."""
    ratio = value / base
    return ratio >= 1.0 - 1e-9 and abs(ratio - round(ratio)) <= 1e-9 * ratio


class Section(BaseModel):
    """Base of every config section: strict keys, immutable, finite numbers."""

    model_config = ConfigDict(
        extra="forbid", frozen=True, validate_default=True, allow_inf_nan=False
    )
