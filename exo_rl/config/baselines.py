"""The analytic baselines' configuration (``baselines`` of a run config) and their names.

The baselines are the controllers every policy is compared with (:mod:`exo_rl.control`):
``zero`` (no torque), ``lagrange`` (the reference gait's inverse dynamics, feedforward),
``lagrange_pd`` (plus PD feedback on the reference), ``phase_profile`` (a torque curve over
the gait cycle, scaled by the wearer's mass, in the style of published devices) and
``impedance_privileged`` (the impaired joints' missing servo stiffness and damping: it is told
the impairment, which no device knows, so it is a reference, not a competitor; the reports
leave it out of "the best baseline").
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from exo_rl.config.section import Section

BaselineName = Literal["zero", "lagrange", "lagrange_pd", "phase_profile", "impedance_privileged"]
BASELINE_NAMES: tuple[BaselineName, ...] = (
    "zero",
    "lagrange",
    "lagrange_pd",
    "phase_profile",
    "impedance_privileged",
)
# Baselines told what a device cannot know (the impairment): never "the best baseline".
PRIVILEGED_BASELINES: frozenset[str] = frozenset({"impedance_privileged"})


class LagrangeConfig(Section):
    """The Lagrange feedforward baseline: inverse dynamics of the reference gait."""

    equations: Literal["corrected", "paper"] = Field(
        "corrected", description="the paper's eqs. 19-20 as printed, or corrected"
    )
    share: float = Field(
        1.0,
        ge=0.0,
        le=1.0,
        description="fraction of the Lagrange torque the exoskeleton supplies, 0-1",
    )
    phases: Literal["all", "swing"] = Field(
        "all", description="assist through the whole gait cycle, or in swing only"
    )


class PDConfig(Section):
    """Gains of the PD feedback on the reference gait (the ``lagrange_pd`` baseline).

    The defaults are the best of ``python sweep.py --config configs/sweeps/baselines.yaml
    --workers 1`` (200 TPE trials on 4 validation episodes of the default config, rounded to 3
    digits); before it, 100 / 60 N·m/rad and 5 / 3 N·m·s/rad by hand (``configs/v0.yaml`` keeps
    those).
    """

    hip_kp_nm_per_rad: float = Field(2888.0, ge=0.0, description="hip stiffness, N·m/rad")
    knee_kp_nm_per_rad: float = Field(1495.0, ge=0.0, description="knee stiffness, N·m/rad")
    hip_kd_nm_s_per_rad: float = Field(1.60, ge=0.0, description="hip damping, N·m·s/rad")
    knee_kd_nm_s_per_rad: float = Field(19.5, ge=0.0, description="knee damping, N·m·s/rad")


# Each bump's defaults: (joint, direction) -> (peak N·m/kg, peak time %, width %), the best of
# ``python sweep.py --config configs/sweeps/profile.yaml --workers 1`` (200 TPE trials on 4
# validation episodes of the default config, 2026-12-24, rounded to 3 digits; objective 5.67 =
# hip 1.50° + knee 4.17°). Before it, by hand from the normative moments' timing: hip flexion
# 0.2 at 60 % (width 30), extension 0.2 at 10 % (30); knee flexion 0.1 at 90 % (20),
# extension 0.2 at 12 % (25).
_BUMPS: dict[tuple[str, str], tuple[float, float, float]] = {
    ("hip", "flexion"): (1.27, 61.6, 46.0),
    ("hip", "extension"): (0.106, 33.3, 15.2),
    ("knee", "flexion"): (0.294, 7.38, 18.7),
    ("knee", "extension"): (1.21, 18.6, 42.2),
}
PROFILE_JOINTS = ("hip", "knee")


def _magnitude(joint: str, direction: str) -> float:
    return Field(
        _BUMPS[joint, direction][0],
        ge=0.0,
        le=3.0,
        description=f"{joint} {direction} bump's peak per body mass, N·m/kg",
    )


def _peak(joint: str, direction: str) -> float:
    return Field(
        _BUMPS[joint, direction][1],
        ge=0.0,
        le=100.0,
        description=f"when the {joint} {direction} bump peaks, % of the leg's cycle (heel "
        "strike 0)",
    )


def _width(joint: str, direction: str) -> float:
    return Field(
        _BUMPS[joint, direction][2],
        gt=0.0,
        le=100.0,
        description=f"the {joint} {direction} bump's width (zero to zero), % of the cycle",
    )


class ProfileConfig(Section):
    """The ``phase_profile`` baseline: a torque curve over each leg's cycle, on the impaired leg.

    The published devices' style (hip and knee assistance as a fixed curve of the gait phase,
    scaled to the wearer; e.g. Ding Y. et al., Sci. Robot. 3(15): eaar5438, 2018, for the hip):
    each joint's torque is mass × (flexion bump - extension bump) at the leg's phase, each bump
    a raised cosine, on the impaired leg only (the side the clinician enters; the fitting's).
    The sweep's first guess followed the timing of the normative hip and knee moments
    (extension in loading response, hip flexion from pre-swing, the knee's flexor moment in
    terminal swing; Winter D.A., Biomechanics and Motor Control of Human Movement, 4th ed.,
    2009); the defaults are the tuned ones of ``configs/sweeps/profile.yaml`` (with the budget
    of the Lagrange + PD's gains; README "Sweeps"): hip flexion from pre-swing through swing,
    knee extension through loading response and mid-stance.
    """

    hip_flexion_nm_per_kg: float = _magnitude("hip", "flexion")
    hip_flexion_peak_percent: float = _peak("hip", "flexion")
    hip_flexion_width_percent: float = _width("hip", "flexion")
    hip_extension_nm_per_kg: float = _magnitude("hip", "extension")
    hip_extension_peak_percent: float = _peak("hip", "extension")
    hip_extension_width_percent: float = _width("hip", "extension")
    knee_flexion_nm_per_kg: float = _magnitude("knee", "flexion")
    knee_flexion_peak_percent: float = _peak("knee", "flexion")
    knee_flexion_width_percent: float = _width("knee", "flexion")
    knee_extension_nm_per_kg: float = _magnitude("knee", "extension")
    knee_extension_peak_percent: float = _peak("knee", "extension")
    knee_extension_width_percent: float = _width("knee", "extension")

    def bump(self, joint: str, direction: str) -> tuple[float, float, float]:
        """(peak N·m/kg, peak time %, width %) of a joint's flexion or extension bump."""
        prefix = f"{joint}_{direction}"
        return (
            getattr(self, f"{prefix}_nm_per_kg"),
            getattr(self, f"{prefix}_peak_percent"),
            getattr(self, f"{prefix}_width_percent"),
        )


class BaselinesConfig(Section):
    """The analytic controllers a policy is compared with (and the residual policy's base)."""

    lagrange: LagrangeConfig = LagrangeConfig()
    pd: PDConfig = PDConfig()
    profile: ProfileConfig = ProfileConfig()
    phase: Literal["simulator", "estimated"] = Field(
        "simulator",
        description="the gait phase and reference angles the baselines read: the simulator's "
        "(the observation's), or estimated as a device would (exo_rl.control.estimated_phase)",
    )
