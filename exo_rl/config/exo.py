"""The exoskeleton's configuration: its motors and links, its passive ankle.

Part of the env's config (:class:`exo_rl.config.env.EnvConfig`: ``env.exo``, ``env.ankle``).
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import AfterValidator, Field, model_validator

from exo_rl.config.section import Drawn, Range, Section, check_range, within

# Bounds of the exoskeleton's numbers: motors of rehabilitation exoskeletons give tens of N·m
# (the paper sizes 60 / 40 N·m); 500 N·m is beyond any wearable joint. Parts weigh kilograms.
_MAX_TORQUE_NM = 500.0
_MIN_LINK_KG = 0.05
_MAX_PART_KG = 50.0
# The actuator and the loop as a device has them, each drawn per episode (a value or a range):
# a latency or a motor lag beyond 0.1 s, a drive friction beyond 20 N·m, is no assist device.
LatencyS = Annotated[Drawn, AfterValidator(within(0.0, 0.1))]
FrictionNm = Annotated[Drawn, AfterValidator(within(0.0, 20.0))]
RateLimit = Annotated[Drawn, AfterValidator(within(1.0, 1e6))]
# A command error beyond half the peak torque is no controller's.
NoiseFraction = Annotated[Drawn, AfterValidator(within(0.0, 0.5))]


class ExoConfig(Section):
    """The exoskeleton: motors and link masses.

    The peak is what a motor delivers at full command (the action scale); the design limit is
    the torque the device is sized for (the paper's 60 / 40 N·m). By default the peaks are the
    limits: the drive clamps its command there, as a device's current limit does, so no
    controller can go over them. Peaks above the limits (the motors' hardware peaks, 80 / 60
    N·m, in v0 and v1's results) leave the limits to the reward, which penalises the excess.
    """

    actuated: Literal["both", "impaired"] = Field(
        "both", description="motors on both legs, or on the impaired leg only"
    )
    hip_peak_torque_nm: float = Field(
        60.0, ge=1.0, le=_MAX_TORQUE_NM, description="hip motor peak (full command), N·m"
    )
    knee_peak_torque_nm: float = Field(
        40.0, ge=1.0, le=_MAX_TORQUE_NM, description="knee motor peak (full command), N·m"
    )
    hip_design_limit_nm: float = Field(
        60.0, ge=1.0, le=_MAX_TORQUE_NM, description="paper's hip sizing, N·m"
    )
    knee_design_limit_nm: float = Field(
        40.0, ge=1.0, le=_MAX_TORQUE_NM, description="paper's knee sizing, N·m"
    )
    torque_rate_limit_nm_per_s: RateLimit | None = Field(
        None, description="optional slew-rate limit of each motor's command, N·m/s"
    )
    latency_s: LatencyS = Field(
        0.0,
        description="sensor-to-torque latency: the command computed from an observation "
        "reaches the motors this long after it was sensed, s (rounded to physics steps)",
    )
    motor_time_constant_s: LatencyS = Field(
        0.0,
        description="first-order lag of each motor's torque behind its command (the torque "
        "loop's bandwidth is 1 / (2π × this)), s; 0: none",
    )
    joint_friction_nm: FrictionNm = Field(
        0.0, description="Coulomb friction of each motorised joint's drive, N·m"
    )
    command_noise: NoiseFraction = Field(
        0.0,
        description="standard deviation of a Gaussian error added to each motor's command, "
        "a fraction of its peak torque (a student's error against its teacher, for a policy "
        "trained or evaluated to bear it); 0: none",
    )
    command_noise_time_s: float = Field(
        0.0,
        ge=0.0,
        le=1.0,
        description="correlation time of the command error (first-order, the same standard "
        "deviation at every step), s; 0: white, drawn anew each control step",
    )
    # A link is a body of its own: it needs a mass (MuJoCo cannot move a massless body).
    thigh_link_kg: float = Field(
        1.5, ge=_MIN_LINK_KG, le=_MAX_PART_KG, description="thigh link with cuff and straps, kg"
    )
    shank_link_kg: float = Field(
        1.5, ge=_MIN_LINK_KG, le=_MAX_PART_KG, description="shank link with cuff and adjuster, kg"
    )
    foot_kg: float = Field(
        0.5, ge=_MIN_LINK_KG, le=_MAX_PART_KG, description="foot plate and ankle strut, kg"
    )
    hip_motor_kg: float = Field(
        1.2, ge=0.0, le=_MAX_PART_KG, description="hip actuator (on the waist frame), kg"
    )
    knee_motor_kg: float = Field(
        1.0, ge=0.0, le=_MAX_PART_KG, description="knee actuator (a point mass at the knee), kg"
    )

    @model_validator(mode="after")
    def _limits_within_peaks(self) -> ExoConfig:
        for joint in ("hip", "knee"):
            limit = getattr(self, f"{joint}_design_limit_nm")
            peak = getattr(self, f"{joint}_peak_torque_nm")
            if limit > peak:
                raise ValueError(
                    f"{joint}_design_limit_nm ({limit}) must not exceed "
                    f"{joint}_peak_torque_nm ({peak}): the motor could never reach its limit"
                )
        return self

    @property
    def motor_peaks_nm(self) -> tuple[float, float, float, float]:
        """Hardware peak of each motor [left hip, left knee, right hip, right knee], N·m."""
        return (self.hip_peak_torque_nm, self.knee_peak_torque_nm) * 2

    @property
    def motor_limits_nm(self) -> tuple[float, float, float, float]:
        """Design limit of each motor [left hip, left knee, right hip, right knee], N·m."""
        return (self.hip_design_limit_nm, self.knee_design_limit_nm) * 2


class AnkleConfig(Section):
    """The passive ankle of the exoskeleton (no motor): a spring-damper about neutral."""

    stiffness_nm_per_rad: float = Field(
        20.0, ge=0.0, le=2000.0, description="spring about 0°, N·m/rad"
    )
    damping_nm_s_per_rad: float = Field(
        1.0, ge=0.0, le=200.0, description="viscous damping, N·m·s/rad"
    )
    range_deg: Range = Field((-20.0, 45.0), description="dorsiflexion stops, deg (Table 3)")

    @model_validator(mode="after")
    def _valid_range(self) -> AnkleConfig:
        check_range("range_deg", self.range_deg, -90.0, 90.0)
        return self

    @property
    def range_rad(self) -> Range:
        """Dorsiflexion stops, rad."""
        return (math.radians(self.range_deg[0]), math.radians(self.range_deg[1]))
