"""The base of every configuration section, and the checks the sections share.

A section is a frozen pydantic model with strict keys (``extra="forbid"``) in which no number
may be infinite or NaN (``allow_inf_nan=False``): a physical quantity is never either. A
quantity that must be positive has a least value with a physical meaning (1 N·m of motor
torque, 0.1 Hz of bandwidth) rather than ``> 0``, which lets 5e-324 through to underflow.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Annotated

from pydantic import BaseModel, BeforeValidator, ConfigDict


def _whole_number(value: object) -> object:
    """Reads numeric strings for integer fields: PyYAML reads ``1e6`` as the string "1e6".

    Integral values become ints; anything else is passed on unchanged so that pydantic reports
    it (a fraction as "got a number with a fractional part", text as "unable to parse").
    """
    if not isinstance(value, str):
        return value
    text = value.strip()
    try:
        return int(text)
    except ValueError:
        pass
    try:
        number = float(text)
    except ValueError:
        return value
    return int(number) if number.is_integer() else number


Count = Annotated[int, BeforeValidator(_whole_number)]
"""An integer field that also accepts integral floats and numeric strings (``1e6``, "2048")."""

Range = tuple[float, float]
# A quantity drawn per episode: a fixed value, or a range [lo, hi] sampled uniformly
# (exo_rl.config.draw); a range [x, x] is that value.
Drawn = float | Range


def drawn_bounds(value: Drawn) -> Range:
    """The least and largest value a fixed value or a range can draw."""
    return (value, value) if isinstance(value, float | int) else (value[0], value[1])


def fixed_number(value: Drawn | None, key: str) -> float:
    """``value`` as one episode's number; ValueError naming ``key`` if it is a range or None.

    Models, gaits and bodies are built from one episode's config
    (:func:`exo_rl.config.draw.draw_env`), never from a range.
    """
    if isinstance(value, float | int):
        return float(value)
    raise ValueError(
        f"{key} is {value!r}: one episode's number is needed here; draw the episode's config "
        "first (exo_rl.config.draw.draw_env or centre_env)"
    )


def fixed_choice(value: str | tuple[str, ...], key: str) -> str:
    """``value`` as one episode's choice; ValueError naming ``key`` if it is a list."""
    if isinstance(value, str):
        return value
    raise ValueError(
        f"{key} is {list(value)}: one episode's choice is needed here; draw the episode's "
        "config first (exo_rl.config.draw.draw_env or centre_env)"
    )


def within(low: float, high: float) -> Callable[[Drawn], Drawn]:
    """A check that every value a drawn quantity can take lies in [low, high].

    For ``Annotated[Drawn, AfterValidator(within(low, high))]``: the error names the key.
    """

    def check(value: Drawn) -> Drawn:
        lo, hi = drawn_bounds(value)
        if not (math.isfinite(lo) and math.isfinite(hi)) or not low <= lo <= hi <= high:
            shown = value if isinstance(value, float | int) else list(value)
            raise ValueError(
                f"got {shown}; expected a number in [{low}, {high}], or a range [low, high] "
                f"with {low} <= low <= high <= {high}"
            )
        return value

    return check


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
