"""The impaired leg's configuration: per joint, what an episode draws its impairment from.

:func:`exo_rl.body.impairment.sample_impairment` draws one episode's impairment from it.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from exo_rl.config.section import Drawn, Range, Section, check_range, drawn_bounds


class JointImpairmentConfig(Section):
    """Impairment of one joint of the impaired leg; ranges are sampled uniformly per episode.

    A range (x, x) fixes the value.
    """

    strength: Range = Field(
        (1.0, 1.0), description="fraction of healthy strength (scales torque and its peak), 0-1"
    )
    spasticity_nm_s_per_rad: Range = Field(
        (0.0, 0.0), description="velocity-dependent resistance above the threshold, N·m·s/rad"
    )
    spasticity_threshold_deg_s: float = Field(
        60.0,
        ge=0.0,
        le=2000.0,
        description="stretch velocity above which spasticity resists, deg/s",
    )
    spasticity_direction: Literal["both", "flexion", "extension"] = Field(
        "both",
        description="the motion that stretches the spastic muscles and is resisted: 'flexion' "
        "for spastic extensors (e.g. the quadriceps of a stiff-knee gait), 'extension' for "
        "spastic flexors, 'both' for both groups",
    )
    rom_deg: tuple[Drawn, Drawn] | None = Field(
        None,
        description="reduced range of motion [lo, hi] (clinical), deg, each bound a number or "
        "a range drawn per episode (e.g. [0, [30, 50]]: a knee stiff at 30-50 deg of flexion)",
    )

    @model_validator(mode="after")
    def _valid(self) -> JointImpairmentConfig:
        check_range("strength", self.strength, 0.0, 1.0)
        check_range("spasticity_nm_s_per_rad", self.spasticity_nm_s_per_rad, 0.0, 1e3)
        if self.rom_deg is not None:
            (lo_a, lo_b), (hi_a, hi_b) = (drawn_bounds(b) for b in self.rom_deg)
            check_range("rom_deg", (min(lo_a, hi_a), max(lo_b, hi_b)), -180.0, 180.0)
            if not lo_b < hi_a:
                raise ValueError(
                    f"rom_deg {list(self.rom_deg)}: every lower bound drawn must lie below "
                    "every upper bound drawn"
                )
        return self


class ImpairmentConfig(Section):
    """The impaired leg (stroke-like hemiparesis by default: weak knee and ankle, spastic knee)."""

    side: Literal["left", "right", "random"] = "left"
    hip: JointImpairmentConfig = JointImpairmentConfig(strength=(0.6, 0.6))
    knee: JointImpairmentConfig = JointImpairmentConfig(
        strength=(0.3, 0.3), spasticity_nm_s_per_rad=(0.5, 0.5)
    )
    ankle: JointImpairmentConfig = JointImpairmentConfig(strength=(0.3, 0.3))


def without_impairment(cfg: ImpairmentConfig) -> ImpairmentConfig:
    """``cfg`` with every joint at full strength, without spasticity or a reduced range.

    The side is kept, so that the legs keep their roles: the healthy reference of the
    evaluation reports (:func:`exo_rl.evaluation.runner.healthy_reference`).
    """
    healthy = JointImpairmentConfig(
        strength=(1.0, 1.0), spasticity_nm_s_per_rad=(0.0, 0.0), rom_deg=None
    )
    return ImpairmentConfig(side=cfg.side, hip=healthy, knee=healthy, ankle=healthy)
