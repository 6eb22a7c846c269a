"""Every MJCF name used from Python (``exo_rl/assets/exo_leg.xml`` and ``scene.xml``).

Nothing in ``exo_rl`` writes a model name as a string literal elsewhere: it uses these constants
and helpers, so that a rename happens in one place and in the XML. Conventions: sides are
``"left"`` (+y) and ``"right"`` (-y); one joint per degree of freedom, named after its clinical
motion (``right_knee_flexion``); a joint's actuators share its stem with a prefix telling who
drives it (``exo_``: the exoskeleton's motor, ``human_``: the wearer's muscles, ``reflex_``:
the impairment torques the env computes); every other element carries a descriptive suffix.

Pure Python (no mujoco import), at the bottom of the dependency graph like ``config``.
"""

from __future__ import annotations

from collections.abc import Collection
from typing import Literal

Side = Literal["left", "right"]
JointName = Literal["hip", "knee", "ankle"]
Segment = Literal["thigh", "shank", "foot"]
FootPoint = Literal["heel", "toe"]
LegSite = Literal["hip", "knee", "ankle", "sole", "heel", "toe"]

SIDES: tuple[Side, Side] = ("left", "right")
JOINTS: tuple[JointName, JointName, JointName] = ("hip", "knee", "ankle")
MOTORISED_JOINTS: tuple[JointName, JointName] = ("hip", "knee")  # the exoskeleton's motors
SEGMENTS: tuple[Segment, Segment, Segment] = ("thigh", "shank", "foot")
FOOT_POINTS: tuple[FootPoint, FootPoint] = ("heel", "toe")
LEG_SITES: tuple[LegSite, ...] = ("hip", "knee", "ankle", "sole", "heel", "toe")

N_LEG = len(SIDES) * len(JOINTS)  # leg joints, flat side-major [left hip, knee, ankle, right ...]
N_MOTOR = len(SIDES) * len(MOTORISED_JOINTS)  # exo motors [left hip, knee, right hip, knee]
HALF_CYCLE = 0.5  # the left leg runs half a gait cycle after the right
# Mid-swing, as fractions of the swing time from toe-off: where the toe passes lowest over the
# floor (the clinical toe clearance looks there, and the reward's toe_clearance_l1)
MID_SWING = (0.25, 0.75)


def mid_swing_phases(toe_off_phase: float) -> tuple[float, float]:
    """The leg's own phases (fractions of its cycle from heel strike) that :data:`MID_SWING` spans.

    ``toe_off_phase``: the reference's toe-off, fraction of the cycle (swing the rest of it).
    """
    swing = 1.0 - toe_off_phase
    return toe_off_phase + MID_SWING[0] * swing, toe_off_phase + MID_SWING[1] * swing


# Position of each motor's joint among the leg joints.
MOTOR_JOINT: tuple[int, ...] = tuple(
    len(JOINTS) * s + JOINTS.index(j) for s in range(len(SIDES)) for j in MOTORISED_JOINTS
)


def actuated_motors(actuated: Literal["both", "impaired"], impaired_side: Side) -> tuple[int, ...]:
    """The exoskeleton motors the actions drive: all four, or the impaired leg's two.

    Positions among the motors [left hip, left knee, right hip, right knee].
    """
    n = len(MOTORISED_JOINTS)
    sides = range(len(SIDES)) if actuated == "both" else (SIDES.index(impaired_side),)
    return tuple(n * s + j for s in sides for j in range(n))


# Clinical motion of each joint, positive direction (MuJoCo qpos is the clinical angle).
JOINT_MOTIONS: dict[JointName, str] = {
    "hip": "hip_flexion",
    "knee": "knee_flexion",
    "ankle": "ankle_dorsiflexion",
}

# Model name (the <mujoco model=...> of scene.xml).
MODEL = "exo_rl_scene"

# Bodies and elements of the trunk.
PELVIS = "pelvis"
PELVIS_TX = "pelvis_tx"  # fore-aft slide (overground only)
PELVIS_TZ = "pelvis_tz"  # vertical slide (treadmill and overground)
PELVIS_GEOM = "pelvis_visual"
EXO_WAIST_FRAME = "exo_waist_frame"

# Scene.
FLOOR = "floor"  # the ground; in treadmill mode its surface moves (the belt)
FLOOR_TEXTURE = "floor_texture"
FLOOR_MATERIAL = "floor_material"
KEY_LIGHT = "key_light"
SIDE_CAMERA = "side_view"

# Default classes (exo_leg.xml).
CLASS_MAIN = "exo_leg"
CLASS_HUMAN = "human"
CLASS_EXO = "exo"
CLASS_VISUAL = "visual"
CLASS_COLLISION = "collision"


def _require(value: str, choices: Collection[str], what: str) -> None:
    if value not in choices:
        raise ValueError(f"{what} must be one of {tuple(choices)}, got {value!r}")


def _check_side(side: str) -> None:
    _require(side, SIDES, "side")


def _stem(side: Side, joint: JointName) -> str:
    _check_side(side)
    _require(joint, JOINTS, "joint")
    return f"{side}_{JOINT_MOTIONS[joint]}"


def body_name(side: Side, segment: Segment) -> str:
    """Leg body, e.g. ``right_shank``."""
    _check_side(side)
    _require(segment, SEGMENTS, "segment")
    return f"{side}_{segment}"


def joint_name(side: Side, joint: JointName) -> str:
    """Hinge of one joint, e.g. ``right_knee_flexion``; its qpos is the clinical angle (rad)."""
    return _stem(side, joint)


def exo_actuator_name(side: Side, joint: JointName) -> str:
    """Exoskeleton motor, e.g. ``exo_right_knee_flexion`` (hip and knee only)."""
    if joint not in MOTORISED_JOINTS:
        raise ValueError(f"the exoskeleton has motors at {MOTORISED_JOINTS} only, got {joint!r}")
    return f"exo_{_stem(side, joint)}"


def human_actuator_name(side: Side, joint: JointName) -> str:
    """The wearer's muscles at one joint (a PD servo), e.g. ``human_left_ankle_dorsiflexion``."""
    return f"human_{_stem(side, joint)}"


def reflex_actuator_name(side: Side, joint: JointName) -> str:
    """Impairment torque at one joint (a plain motor, gear 1), e.g. ``reflex_left_knee_flexion``."""
    return f"reflex_{_stem(side, joint)}"


def site_name(side: Side, point: LegSite) -> str:
    """Leg landmark site, e.g. ``right_sole`` (the D-H point O3) or ``left_heel``."""
    _check_side(side)
    _require(point, LEG_SITES, "point")
    return f"{side}_{point}"


def foot_contact_geom_name(side: Side, point: FootPoint) -> str:
    """Contact sphere under the heel or the toe, e.g. ``right_toe_contact``."""
    _check_side(side)
    _require(point, FOOT_POINTS, "point")
    return f"{side}_{point}_contact"


def foot_floor_sensor_name(side: Side) -> str:
    """Contact sensor of a foot on the floor (scene.xml), e.g. ``right_foot_floor_contact``."""
    return f"{body_name(side, 'foot')}_floor_contact"


def thigh_imu_site_name(side: Side) -> str:
    """The IMU on a thigh cuff (observation.mode sensors), e.g. ``right_thigh_imu``."""
    return f"{body_name(side, 'thigh')}_imu"


def thigh_gyro_sensor_name(side: Side) -> str:
    """Its gyroscope, e.g. ``right_thigh_gyro``."""
    return f"{body_name(side, 'thigh')}_gyro"


def thigh_accelerometer_sensor_name(side: Side) -> str:
    """Its accelerometer, e.g. ``right_thigh_accelerometer``."""
    return f"{body_name(side, 'thigh')}_accelerometer"


def insole_sensor_name(side: Side) -> str:
    """The net contact force of a foot on the floor (its insole), e.g. ``right_insole``."""
    _check_side(side)
    return f"{side}_insole"


def segment_geom_name(side: Side, segment: Segment) -> str:
    """Visual geom of the wearer's segment, e.g. ``right_thigh_visual``."""
    return f"{body_name(side, segment)}_visual"


def exo_link_geom_name(side: Side, segment: Segment) -> str:
    """Exoskeleton part on a segment: ``exo_right_thigh_link``, ``exo_right_foot_plate``."""
    part = "plate" if segment == "foot" else "link"
    return f"exo_{body_name(side, segment)}_{part}"


def exo_motor_geom_name(side: Side, joint: JointName) -> str:
    """Housing of an exoskeleton motor, e.g. ``exo_right_hip_motor``."""
    if joint not in MOTORISED_JOINTS:
        raise ValueError(f"the exoskeleton has motors at {MOTORISED_JOINTS} only, got {joint!r}")
    _check_side(side)
    return f"exo_{side}_{joint}_motor"


def drive_sensor_name(side: Side, joint: JointName) -> str:
    """Force sensor of a joint drive (:mod:`exo_rl.studies.driven`), e.g. ``drive_right_knee``."""
    _check_side(side)
    _require(joint, JOINTS, "joint")
    return f"drive_{side}_{joint}"


def com_sensor_name(side: Side, segment: Segment) -> str:
    """Centre-of-mass position sensor of a segment (added by :mod:`exo_rl.studies.driven`)."""
    return f"{body_name(side, segment)}_com"
