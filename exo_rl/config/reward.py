"""The reward's configuration: a weight per term and the terms' parameters.

The terms themselves are computed in :mod:`exo_rl.envs.rewards`; :data:`TERM_NAMES` is their
order, the fields of :class:`RewardWeights`.
"""

from __future__ import annotations

import difflib
import math

from pydantic import Field, model_validator

from exo_rl.config.section import Section

_MAX_WEIGHT = 1e4  # no reward weight needs more; larger ones swamp every other term


class RewardWeights(Section):
    """Weight of each reward term (:mod:`exo_rl.envs.rewards`), one field per term.

    The reward is Σ weight · term over these fields, in this order; the terms are >= 0, so
    penalties take negative weights and 0 switches a term off. A term a config leaves out keeps
    its default weight, like any other key (before these were typed fields, an omitted term
    weighed 0).
    """

    tracking_exp: float = Field(
        1.0, ge=-_MAX_WEIGHT, le=_MAX_WEIGHT, description="exp(-(error / sigma)²) joint tracking"
    )
    design_limit_l1: float = Field(
        -10.0,
        ge=-_MAX_WEIGHT,
        le=_MAX_WEIGHT,
        description="Σ relative excess over the design limits",
    )
    design_limit_l2: float = Field(
        -1.0,
        ge=-_MAX_WEIGHT,
        le=_MAX_WEIGHT,
        description="Σ squared relative excess over the limits",
    )
    effort_l2: float = Field(
        -0.01, ge=-_MAX_WEIGHT, le=_MAX_WEIGHT, description="mean squared torque / motor peak"
    )
    action_rate_l2: float = Field(
        -0.01, ge=-_MAX_WEIGHT, le=_MAX_WEIGHT, description="mean squared change of the action"
    )
    unused_capacity_l1: float = Field(
        0.0,
        ge=-_MAX_WEIGHT,
        le=_MAX_WEIGHT,
        description="assist as needed: device torque / peak × the wearer's unused capacity",
    )
    healthy_harm_l2: float = Field(
        0.0,
        ge=-_MAX_WEIGHT,
        le=_MAX_WEIGHT,
        description="do no harm: the healthy leg's error beyond do_no_harm_band_deg, squared",
    )
    toe_clearance_l1: float = Field(
        0.0,
        ge=-_MAX_WEIGHT,
        le=_MAX_WEIGHT,
        description="a swing toe lower than toe_clearance_margin_mm over the floor in mid-swing",
    )
    toe_clearance_l2: float = Field(
        0.0,
        ge=-_MAX_WEIGHT,
        le=_MAX_WEIGHT,
        description="toe_clearance_l1's shortfall squared: more per mm the lower the toe",
    )

    @model_validator(mode="before")
    @classmethod
    def _known_terms(cls, data: object) -> object:
        if isinstance(data, dict):
            known = tuple(cls.model_fields)
            unknown = sorted(str(name) for name in set(data) - set(known))
            if unknown:
                hints = []
                for name in unknown:
                    close = difflib.get_close_matches(name, known, n=1)
                    hints.append(f"{name!r}" + (f" (did you mean {close[0]!r}?)" if close else ""))
                raise ValueError(
                    f"unknown reward term(s) {', '.join(hints)}; known: {', '.join(known)}"
                )
        return data


# The reward terms, in the order the reward sums them (the fields of RewardWeights).
TERM_NAMES: tuple[str, ...] = tuple(RewardWeights.model_fields)


class RewardConfig(Section):
    """Reward weights by term name and the terms' parameters (:mod:`exo_rl.envs.rewards`)."""

    weights: RewardWeights = RewardWeights()
    tracking_sigma_deg: float = Field(
        1.0, ge=0.1, le=180.0, description="tracking error at which tracking_exp falls to 1/e, deg"
    )
    limit_headroom: float = Field(
        0.0,
        ge=0.0,
        le=0.5,
        description="fraction of each design limit kept free: the limit terms count the "
        "torque above (1 - headroom) x the limit, so that a wearer heavier or faster than "
        "those trained on still stays within the limits themselves (with the peaks above "
        "the limits; at the limits, the default, a headroom only taxes the last of the range)",
    )
    impaired_leg_weight: float = Field(
        2.0,
        ge=0.0,
        le=100.0,
        description="weight of the impaired leg's error against the healthy leg's 1",
    )

    do_no_harm_band_deg: tuple[float, float] = Field(
        (1.6, 3.6),
        description="(hip, knee) error the healthy leg shows unassisted, deg: healthy_harm_l2 "
        "counts the error beyond it (the zero baseline's healthy-leg RMSE on the specialist's "
        "wearer: 1.56 / 3.63 deg)",
    )

    toe_clearance_margin_mm: float = Field(
        15.0,
        gt=0.0,
        le=200.0,
        description="toe height over the floor in mid-swing below which toe_clearance_l1 "
        "and toe_clearance_l2 count, mm (healthy walkers keep about 13 mm, Winter 1992; the "
        "reference gait itself passes 9 mm over on de Leva's and Winter's bodies, 4 mm on "
        "OpenSim's)",
    )

    @model_validator(mode="after")
    def _positive_band(self) -> RewardConfig:
        if not all(0.0 < b <= 90.0 for b in self.do_no_harm_band_deg):
            raise ValueError(
                f"do_no_harm_band_deg must lie in (0, 90] deg, got {self.do_no_harm_band_deg}"
            )
        return self

    @property
    def toe_clearance_margin_m(self) -> float:
        """The toe clearance that costs nothing, m."""
        return self.toe_clearance_margin_mm / 1000.0

    @property
    def tracking_sigma_rad(self) -> float:
        """Tracking kernel width, rad."""
        return math.radians(self.tracking_sigma_deg)

    def term_weights(self) -> tuple[float, ...]:
        """The weights in :data:`TERM_NAMES` order."""
        return tuple(getattr(self.weights, name) for name in TERM_NAMES)
