"""The motor-sizing grid: a run's ``sizing`` section (read by :mod:`exo_rl.studies.sizing`)."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field, model_validator

from exo_rl.config.section import Count, Section


class SizingConfig(Section):
    """The motor-sizing grid of ``python -m exo_rl.studies.sizing`` (:mod:`exo_rl.studies.sizing`).

    Wearers span the statures the exoskeleton fits (paper Table 1, with ``env.wearer``'s table
    and sex) at the given body-mass indices; each is walked at every cadence and body-weight
    support, and the exoskeleton's share is computed for every strength of the impaired leg.
    """

    statures: Count = Field(
        3, ge=2, le=25, description="statures from the smallest to the largest that fits"
    )
    bmi_kg_m2: tuple[Annotated[float, Field(ge=15.0, le=45.0)], ...] = Field(
        (20.0, 25.0, 30.0),
        min_length=1,
        description="body-mass indices (mass = BMI x stature²), kg/m²; WHO: 18.5-25 normal, "
        "25-30 overweight, >= 30 obese",
    )
    cadence_steps_per_min: tuple[Annotated[float, Field(ge=40.0, le=160.0)], ...] = Field(
        (80.0, 100.0, 120.0), min_length=1, description="cadences, steps/min (refit: 97)"
    )
    body_weight_support: tuple[Annotated[float, Field(ge=0.0, le=0.9)], ...] = Field(
        (0.0, 0.2, 0.4), min_length=1, description="fractions of body weight the harness lifts"
    )
    strength: tuple[Annotated[float, Field(ge=0.0, le=1.0)], ...] = Field(
        (0.0, 0.3, 0.6, 1.0),
        min_length=1,
        description="strength of the impaired leg's hip and knee (fraction of the healthy "
        "peak torque, env.neural); the exoskeleton gives what the wearer cannot",
    )
    samples_per_cycle: Count = Field(500, ge=50, le=20_000, description="samples per gait cycle")
    workers: Count = Field(2, ge=1, le=64, description="processes computing the grid")

    @model_validator(mode="after")
    def _distinct_values(self) -> SizingConfig:
        for name in ("bmi_kg_m2", "cadence_steps_per_min", "body_weight_support", "strength"):
            values = getattr(self, name)
            if len(set(values)) != len(values):
                raise ValueError(f"sizing.{name} lists a value more than once: {list(values)}")
        return self
