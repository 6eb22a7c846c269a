"""What the MuJoCo model is made of: bodies, masses, lengths and gains from the config (numpy).

:func:`model_plan` turns an :class:`~exo_rl.config.env.EnvConfig` and an episode's
:class:`~exo_rl.body.impairment.ImpairmentSample` into every number :mod:`exo_rl.sim.builder` writes
into the MJCF spec, so that the numbers can be checked without a simulator and the builder holds no
arithmetic of its own. Planar bodies use :mod:`exo_rl.body.anthropometry`'s link frames (x along the
link from its proximal joint, distal positive; y anterior), each in the frame of its own joint.

Per leg (all from :func:`exo_rl.body.anthropometry.segment_parameters` and the config's
:class:`~exo_rl.body.exo.ExoLinks`, so that with the ankle held at 0 thigh + shank + foot
equal :func:`~exo_rl.robot.legs.combined_leg` exactly):

* thigh body = human thigh + exo thigh link + knee motor (its housing, a point mass at the knee);
* shank body = human shank + exo shank link;
* foot body = human foot + exo foot plate (with its ankle-height strut).

The pelvis body carries the rest of the wearer (head, arms, trunk and pelvis: body mass minus
two legs) and the exoskeleton's waist parts: both hip motors and the waist frame
(:data:`EXO_WAIST_FRAME_KG`), so that the model's mass is the wearer's plus the exoskeleton's.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

from exo_rl.body import anthropometry as anth
from exo_rl.body.anthropometry import LegSegments, wearer_body
from exo_rl.body.exo import (
    ExoLinks,
    check_fits_exoskeleton,
    exo_foot_plate,
    exo_link_parts,
    exo_links,
)
from exo_rl.body.impairment import ImpairmentSample
from exo_rl.body.planar import PlanarBody, composite
from exo_rl.config.env import EnvConfig
from exo_rl.config.section import fixed_choice, fixed_number
from exo_rl.gait.reference import GaitReference, load_gait
from exo_rl.names import JOINTS, SIDES, JointName, Side
from exo_rl.robot.kinematics import dh_from_clinical, joint_positions, sagittal_from_dh
from exo_rl.robot.legs import leg_link_bodies

# Paper Table 1 (and Table 3): the exoskeleton's mechanical stops, clinical angles, degrees.
HIP_RANGE_DEG = (-30.0, 120.0)
KNEE_RANGE_DEG = (0.0, 120.0)

# Waist frame, battery and electronics of the exoskeleton, kg. No config field holds it yet
# (requested: exo.waist_frame_kg). Complete four-motor hip-knee devices weigh about 12-23 kg
# (see exo_rl.body.anthropometry) against 2 x 5.7 kg of default legs; 3 kg is a light frame.
EXO_WAIST_FRAME_KG = 3.0
# COM of head, arms and trunk above the hip joint centres / stature: Winter 2009 Table 4.1's
# HAT row (COM at 0.626 of the greater trochanter -> glenohumeral length, 0.288 H in Fig. 4.1),
# quoted from memory. The pelvis never rotates (every support mode holds it), so neither this
# nor the HAT inertia changes the motion; both only make the model's COM and picture honest.
HAT_COM_ABOVE_HIP_FRACTION = 0.18
# Radius of gyration of the pelvis body about its COM, m; dynamically irrelevant (no rotation).
PELVIS_RADIUS_OF_GYRATION_M = 0.25

# Foot contact spheres (shoe heel and toe under the exo foot plate), radius m. A geometry
# choice: small enough that the rolling radius barely shifts the contact point.
FOOT_CONTACT_RADIUS_M = 0.02
# Suspended mode: the feet stay this far above the floor in any posture at all, m.
SUSPENDED_CLEARANCE_M = 0.05
# A forcerange must satisfy lo < hi in MuJoCo; a joint of zero strength gets this, N·m (none).
ZERO_STRENGTH_FORCE_NM = 1e-9
# Least strength factor applied to a servo's gains, so that a fully paralysed joint (strength
# 0) keeps a well-defined, negligible servo instead of a zero gain (unitless).
MIN_SERVO_STRENGTH = 1e-6


@dataclass(frozen=True)
class FootGeometry:
    """Foot landmarks relative to the ankle joint centre, neutral ankle, m.

    Attributes:
        ankle_height_m: ankle → sole (D-H link 3, Table 1's "ankle height").
        heel_x_m: back of the heel, anterior coordinate (negative: behind the ankle). Gait2354's
            heel point scaled to the stature, as anthropometry places de Leva's foot.
        toe_x_m: tip of the toes: heel + Winter's heel-to-toe foot length 0.152 H (Fig. 4.1),
            for every table, as ankle height and hip width are.
        contact_radius_m: radius of the heel and toe contact spheres.
    """

    ankle_height_m: float
    heel_x_m: float
    toe_x_m: float
    contact_radius_m: float

    def sphere_centre(self, point: str) -> tuple[float, float]:
        """(anterior, superior) centre of the ``"heel"`` or ``"toe"`` sphere, m."""
        r = self.contact_radius_m
        x = self.heel_x_m + r if point == "heel" else self.toe_x_m - r
        return x, -(self.ankle_height_m - r)

    @property
    def reach_m(self) -> float:
        """Largest distance from the ankle to any point of the contact spheres, m."""
        return max(math.hypot(*self.sphere_centre(p)) for p in ("heel", "toe")) + (
            self.contact_radius_m
        )


@dataclass(frozen=True)
class ServoPlan:
    """The wearer's PD servo at one joint: torque = kp (ctrl - q) - kv q̇, clipped.

    Attributes:
        inertia_kgm2: distal inertia about the joint axis at the neutral posture, kg·m².
        kp_nm_per_rad: I ωn², N·m/rad.
        kv_nm_s_per_rad: 2 ζ I ωn, N·m·s/rad.
        force_limit_nm: strength × healthy peak, N·m (the servo's force range is ± this).
        healthy_peak_nm: peak_nm_per_kg × body mass, N·m (the reflex motor's control range).
    """

    inertia_kgm2: float
    kp_nm_per_rad: float
    kv_nm_s_per_rad: float
    force_limit_nm: float
    healthy_peak_nm: float


@dataclass(frozen=True)
class ModelPlan:
    """Every number the builder writes (SI units, radians).

    Attributes:
        segments: the wearer's scaled segments.
        thigh: thigh body in the hip frame.
        shank: shank body in the knee frame.
        foot: foot body in the ankle frame (x downward at neutral, y anterior).
        foot_geometry: foot landmarks.
        pelvis_mass_kg: HAT + hip motors + waist frame, kg.
        pelvis_com_z_m: pelvis COM height above the hip joint centres, m.
        pelvis_inertia_kgm2: pelvis moment of inertia (all three axes), kg·m².
        hip_height_m: pelvis body height above the floor: standing height (sole on the floor
            at the neutral posture), or in suspended mode the fixed height, m.
        servos: per (side, joint) the wearer's servo.
        walking_speed_m_s: belt speed in treadmill mode, m/s.
        body_weight_support_gravcomp: the pelvis's gravcomp, lifting the configured fraction
            of the whole model's weight (0 in suspended mode).
    """

    segments: LegSegments
    thigh: PlanarBody
    shank: PlanarBody
    foot: PlanarBody
    foot_geometry: FootGeometry
    pelvis_mass_kg: float
    pelvis_com_z_m: float
    pelvis_inertia_kgm2: float
    hip_height_m: float
    servos: dict[tuple[Side, JointName], ServoPlan]
    walking_speed_m_s: float
    body_weight_support_gravcomp: float

    @property
    def leg_mass_kg(self) -> float:
        """Mass of one leg (thigh + shank + foot bodies), kg."""
        return self.thigh.mass_kg + self.shank.mass_kg + self.foot.mass_kg

    @property
    def total_mass_kg(self) -> float:
        """Mass of the whole model, kg."""
        return self.pelvis_mass_kg + 2.0 * self.leg_mass_kg


def exo_mass_kg(cfg: EnvConfig) -> float:
    """Mass of the exoskeleton: two legs with their motors plus the waist frame, kg."""
    return 2.0 * exo_links(cfg.exo).leg_mass_kg + EXO_WAIST_FRAME_KG


def mass_breakdown(cfg: EnvConfig) -> dict[str, float]:
    """Masses of the model's parts, kg (keys say what each is; the values sum to the total).

    Raises:
        ExoskeletonFitError: if the wearer does not fit Table 1.
    """
    wearer = wearer_body(cfg.wearer)
    check_fits_exoskeleton(wearer)
    seg = anth.segment_parameters(wearer)
    exo = exo_links(cfg.exo)
    human_leg_kg = seg.thigh.mass_kg + seg.shank.mass_kg + seg.foot.mass_kg
    return {
        "wearer HAT (head, arms, trunk, pelvis)": wearer.mass_kg - 2.0 * human_leg_kg,
        "wearer legs (2 x thigh, shank, foot)": 2.0 * human_leg_kg,
        "exo hip motors (2, on the pelvis)": 2.0 * exo.hip_motor_kg,
        "exo waist frame (pelvis)": EXO_WAIST_FRAME_KG,
        "exo thigh links + knee motors (2)": 2.0 * (exo.thigh_link_kg + exo.knee_motor_kg),
        "exo shank links (2)": 2.0 * exo.shank_link_kg,
        "exo foot plates (2)": 2.0 * exo.foot_kg,
    }


def exo_leg_bodies(seg: LegSegments, exo: ExoLinks) -> tuple[PlanarBody, PlanarBody, PlanarBody]:
    """The exoskeleton's parts of one leg alone, as the model's bodies place them.

    Thigh link + knee motor (hip frame), shank link (knee frame), foot plate (ankle frame): with
    the ankle at 0 the shank and the foot together are link 2 of
    :func:`exo_rl.robot.legs.exo_only_leg` (the paper's unloaded run).
    """
    l1, l2, ankle_m = seg.thigh.length_m, seg.shank.length_m, seg.ankle_height_m
    thigh_parts, shank_parts = exo_link_parts(exo, l1, l2, ankle_m)
    return composite(thigh_parts), shank_parts[0], exo_foot_plate(exo, ankle_m)


def _shank_and_foot(seg: LegSegments, exo: ExoLinks) -> tuple[PlanarBody, PlanarBody]:
    """Shank (knee frame) and foot (ankle frame) bodies, placed as anthropometry places them."""
    shank, foot = seg.shank, seg.foot
    human_shank = PlanarBody(
        shank.mass_kg, shank.com_from_proximal_m, shank.com_offset_m, shank.inertia_com_kgm2
    )
    human_foot = PlanarBody(
        foot.mass_kg, seg.foot_com_below_ankle_m, seg.foot_com_forward_m, foot.inertia_com_kgm2
    )
    _, link, plate = exo_leg_bodies(seg, exo)
    return composite([human_shank, link]), composite([human_foot, plate])


def shifted(body: PlanarBody, dx_m: float) -> PlanarBody:
    """The same body in a frame whose origin lies ``dx_m`` further up the link (x + dx)."""
    return PlanarBody(body.mass_kg, body.x_m + dx_m, body.y_m, body.inertia_com_kgm2)


def inertia_about_origin(body: PlanarBody) -> float:
    """Moment of inertia about its frame's origin (parallel axis), kg·m²."""
    return body.inertia_com_kgm2 + body.mass_kg * (body.x_m**2 + body.y_m**2)


def _joint_inertias(
    plan_bodies: tuple[PlanarBody, PlanarBody, PlanarBody], l1: float, l2: float
) -> dict[JointName, float]:
    """Distal inertia about hip, knee and ankle with the leg straight, kg·m²."""
    thigh, shank, foot = plan_bodies
    foot_at_knee = shifted(foot, l2)
    below_knee = inertia_about_origin(shank) + inertia_about_origin(foot_at_knee)
    below_hip = (
        inertia_about_origin(thigh)
        + inertia_about_origin(shifted(shank, l1))
        + inertia_about_origin(shifted(foot_at_knee, l1))
    )
    return {"hip": below_hip, "knee": below_knee, "ankle": inertia_about_origin(foot)}


def _servos(
    cfg: EnvConfig, impairment: ImpairmentSample, inertias: dict[JointName, float]
) -> dict[tuple[Side, JointName], ServoPlan]:
    wn = 2.0 * math.pi * cfg.neural.natural_frequency_hz
    zeta = cfg.neural.damping_ratio
    out = {}
    for side in SIDES:
        for joint in JOINTS:
            inertia = inertias[joint]
            mass = cfg.wearer.mass_kg
            peak = getattr(cfg.neural, f"{joint}_peak_nm_per_kg") * mass
            limit = max(impairment.strength(side, joint) * peak, ZERO_STRENGTH_FORCE_NM)
            floor = getattr(cfg.neural, f"{joint}_stiffness_nm_per_rad_per_kg") * mass
            # Weakness scales what the wearer produces for a given error, not only its peak.
            strength = max(impairment.strength(side, joint), MIN_SERVO_STRENGTH)
            kp = max(inertia * wn**2, floor)
            kv = 2.0 * zeta * math.sqrt(kp * inertia)
            out[side, joint] = ServoPlan(inertia, strength * kp, strength * kv, limit, peak)
    return out


def foot_geometry(seg: LegSegments, height_m: float) -> FootGeometry:
    """Foot landmarks of a wearer of stature ``height_m`` (m); see :class:`FootGeometry`."""
    heel_x = anth.OPENSIM_HEEL_IN_TALUS_M[0] * height_m / anth.OPENSIM_STATURE_M
    return FootGeometry(
        ankle_height_m=seg.ankle_height_m,
        heel_x_m=heel_x,
        toe_x_m=heel_x + anth.WINTER_FOOT_LENGTH_FRACTION * height_m,
        contact_radius_m=FOOT_CONTACT_RADIUS_M,
    )


def reference_gait(cfg: EnvConfig) -> GaitReference:
    """The configured reference gait for the model (whose pelvis is always held upright).

    The preset, at the configured stride time if one is set, with the trial's pelvis tilt
    folded into the hip (:meth:`GaitReference.with_upright_pelvis`).
    """
    stride = cfg.gait.stride_time_s
    return _reference_gait(
        cfg.gait.preset, None if stride is None else fixed_number(stride, "gait.stride_time_s")
    )


@functools.lru_cache(maxsize=1024)
def _reference_gait(preset: str, stride_time_s: float | None) -> GaitReference:
    """:func:`reference_gait` of a preset and stride, computed once (a frozen reference)."""
    gait = load_gait(preset)
    if stride_time_s is not None:
        gait = gait.with_stride_time(stride_time_s)
    return gait.with_upright_pelvis()


def walking_speed_m_s(cfg: EnvConfig) -> float:
    """Belt / walking speed, m/s: the configured one, or the speed the gait implies.

    The implied speed is the mean backward speed of the right stance ankle relative to the hip,
    from the reference angles (ankle neutral) and the wearer's thigh and shank through
    :func:`exo_rl.robot.kinematics.joint_positions`, over ``cfg.support.implied_speed``'s part
    of stance: ``single_support`` (v2), from the left foot's toe off (phase toe-off - 0.5) to
    its heel strike (0.5), when the right foot alone is on the floor, flat or with its heel
    rising; ``heel_strike_to_toe_off`` (v0, v1), over the whole stance, which counts the ankle
    lifting and rolling forward over the toes in pre-swing and comes out about 12 % lower (0.86
    against 0.96 m/s for the default wearer and gait). A belt slower than the planted foot's
    reference leaves a tracking controller a stance bias (hip flexed, knee extended) on both
    legs: the reason for env v2 (:mod:`exo_rl.config.versions`).

    Raises:
        ExoskeletonFitError: if the wearer does not fit Table 1 (only when the speed is implied).
    """
    if cfg.support.walking_speed_m_s is not None:
        return cfg.support.walking_speed_m_s
    wearer = wearer_body(cfg.wearer)
    check_fits_exoskeleton(wearer)
    seg = anth.segment_parameters(wearer)
    gait = reference_gait(cfg)
    if cfg.support.implied_speed == "single_support":
        phases = (gait.toe_off_phase - 0.5, 0.5)
    else:
        phases = (0.0, gait.toe_off_phase)
    times = [phase * gait.period_s for phase in phases]
    q = gait.state(times, "right").q
    lengths = (seg.thigh.length_m, seg.shank.length_m, seg.ankle_height_m)
    ankle_x = sagittal_from_dh(joint_positions(dh_from_clinical(q[:, 0], q[:, 1]), lengths))
    return float((ankle_x[0, 2, 0] - ankle_x[1, 2, 0]) / (times[1] - times[0]))


def model_plan(cfg: EnvConfig, impairment: ImpairmentSample) -> ModelPlan:
    """Every number of the model for one configuration and one episode's impairment.

    Raises:
        ExoskeletonFitError: if the wearer does not fit Table 1 (naming the dimension).
    """
    wearer = wearer_body(cfg.wearer)
    check_fits_exoskeleton(wearer)
    seg = anth.segment_parameters(wearer)
    exo = exo_links(cfg.exo)
    thigh, _ = leg_link_bodies(wearer, exo)
    shank, foot = _shank_and_foot(seg, exo)
    feet = foot_geometry(seg, wearer.height_m)
    l1, l2 = seg.thigh.length_m, seg.shank.length_m
    hat_kg = wearer.mass_kg - 2.0 * (seg.thigh.mass_kg + seg.shank.mass_kg + seg.foot.mass_kg)
    pelvis_kg = hat_kg + 2.0 * exo.hip_motor_kg + EXO_WAIST_FRAME_KG
    # hip motors and waist frame sit at the hip joint centres' height
    com_z = hat_kg * HAT_COM_ABOVE_HIP_FRACTION * wearer.height_m / pelvis_kg
    suspended = fixed_choice(cfg.support.mode, "support.mode") == "suspended"
    reach = feet.reach_m + SUSPENDED_CLEARANCE_M if suspended else feet.ankle_height_m
    total_kg = pelvis_kg + 2.0 * (thigh.mass_kg + shank.mass_kg + foot.mass_kg)
    bws = fixed_number(cfg.support.body_weight_support, "support.body_weight_support")
    support = 0.0 if suspended else bws * total_kg / pelvis_kg
    return ModelPlan(
        segments=seg,
        thigh=thigh,
        shank=shank,
        foot=foot,
        foot_geometry=feet,
        pelvis_mass_kg=pelvis_kg,
        pelvis_com_z_m=com_z,
        pelvis_inertia_kgm2=pelvis_kg * PELVIS_RADIUS_OF_GYRATION_M**2,
        hip_height_m=l1 + l2 + reach,
        servos=_servos(cfg, impairment, _joint_inertias((thigh, shank, foot), l1, l2)),
        walking_speed_m_s=walking_speed_m_s(cfg),
        body_weight_support_gravcomp=support,
    )
