"""Builds the MuJoCo model of the wearer + exoskeleton from the config (MjSpec, before compile).

:func:`build_spec` loads ``exo_rl/assets/scene.xml`` (which includes ``exo_leg.xml``) and writes
every physical parameter into the spec from :func:`exo_rl.sim.plan.model_plan`: segment
lengths, masses, centres of mass and inertias, the Table 1 joint stops, the ankle's
spring-damper, the actuators' gears, gains and limits, the support mode's pelvis joints and
body-weight support, the belt, contact and solver settings. Nothing is patched into the
compiled model afterwards (STYLE.md A5). :class:`ModelIndex` (in :mod:`exo_rl.sim.index`)
resolves every name the environment needs once; :func:`reference_pose` gives the reset state.
The choices of the physics settings are explained in ``exo_rl/assets/README.md``.
"""

from __future__ import annotations

import functools
import math
from importlib import resources

import mujoco

from exo_rl import names
from exo_rl.body.impairment import ImpairmentSample
from exo_rl.body.planar import PlanarBody
from exo_rl.config.env import EnvConfig
from exo_rl.config.section import fixed_number
from exo_rl.names import JOINTS, MOTORISED_JOINTS, SIDES, FootPoint, JointName, Side
from exo_rl.robot.dynamics import STANDARD_GRAVITY
from exo_rl.sim.plan import (
    HIP_RANGE_DEG,
    KNEE_RANGE_DEG,
    ModelPlan,
    model_plan,
)

SCENE_FILE = "scene.xml"  # in exo_rl/assets/, includes exo_leg.xml
IMU_THIGH_FRACTION = 0.5  # where a thigh's IMU sits, fraction of the thigh from the hip
# A contact sensor's (data, reduce, num): the force only (bit 1), summed over the contacts
# (netforce, 3) as one value, in the world frame (MuJoCo's contact sensor, intprm).
_NET_FORCE = (2, 3, 1)

INTEGRATORS = {
    "Euler": mujoco.mjtIntegrator.mjINT_EULER,
    "RK4": mujoco.mjtIntegrator.mjINT_RK4,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
}
# Solver: Newton converges in a few iterations on this small model (measured: see README);
# the caps are MuJoCo's defaults and are never reached. Elliptic friction cones model Coulomb
# friction exactly (pyramids approximate it); impratio 10 makes friction stiffer than the
# normal force so that a planted foot does not creep on the belt (MuJoCo's advice for
# elliptic cones).
SOLVER_ITERATIONS = 100
SOLVER_LS_ITERATIONS = 50
SOLVER_TOLERANCE = 1e-8
IMPRATIO = 10.0
# Joint stops (and v0's contacts): time constant 5 ms, critically damped: 2.5 timesteps at the
# default 2 ms, above MuJoCo's stability bound of 2 (and MuJoCo's refsafe flag raises it to 2
# timesteps should a coarser timestep be configured). In v0's stability sweep heel strikes sank
# 12-21 mm with 10 ms and 7-11 mm with 5 ms (a shod heel pad compresses about as much).
# solimp: impedance 0.95 -> 0.99 over the first 1 mm (1 mrad at a stop), stiffer than MuJoCo's
# default (0.9 -> 0.95), so that a foot under load or a joint at its stop yields little.
# The contacts' solref is the config's (sim.contact_time_constant_s, contact_damping_ratio), the
# heel's time constant sim.heel_time_constant_s where set; the foot spheres take precedence
# over the floor (geom priority), so that a contact has its sphere's solref, not a mix.
CONTACT_SOLIMP = (0.95, 0.99, 0.001, 0.5, 2.0)
LIMIT_SOLREF = (0.005, 1.0)
LIMIT_SOLIMP = (0.95, 0.99, 0.001, 0.5, 2.0)
_SIDE_SIGN = {"left": 1.0, "right": -1.0}  # +y is the wearer's left

# MuJoCo warnings that mean the simulation went unstable (or lost contacts it needed).
INSTABILITY_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_CONTACTFULL,
    mujoco.mjtWarning.mjWARN_CNSTRFULL,
)


class ModelBuildError(ValueError):
    """MuJoCo rejected the model built from a configuration (the message names its values)."""


def _describe(cfg: EnvConfig) -> str:
    w, s = cfg.wearer, cfg.support
    return (
        f"wearer {w.height_m} m / {w.mass_kg} kg ({w.table}, {w.sex}), support {s.mode} "
        f"(body_weight_support {s.body_weight_support}), timestep {cfg.sim.timestep_s} s, "
        f"integrator {cfg.sim.integrator}"
    )


def load_scene_spec() -> mujoco.MjSpec:
    """The unedited template (``exo_rl/assets/scene.xml`` with ``exo_leg.xml``) as a spec.

    A new copy each call (the builder edits it) of the template, parsed once per process.
    """
    return _scene_template().copy()


@functools.cache
def _scene_template() -> mujoco.MjSpec:
    with resources.as_file(resources.files("exo_rl").joinpath("assets", SCENE_FILE)) as path:
        return mujoco.MjSpec.from_file(str(path))


def _write_options(spec: mujoco.MjSpec, cfg: EnvConfig) -> None:
    opt = spec.option
    opt.timestep = cfg.sim.timestep_s
    opt.integrator = INTEGRATORS[cfg.sim.integrator]
    opt.gravity = (0.0, 0.0, -STANDARD_GRAVITY)  # the g of exo_rl.robot.dynamics
    opt.solver = mujoco.mjtSolver.mjSOL_NEWTON
    opt.iterations = SOLVER_ITERATIONS
    opt.ls_iterations = SOLVER_LS_ITERATIONS
    opt.tolerance = SOLVER_TOLERANCE
    opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    opt.impratio = IMPRATIO
    # the env detects divergence itself (warnings); MuJoCo must not reset the state silently
    opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET


def _set_inertial(body: mujoco.MjsBody, planar: PlanarBody) -> None:
    """Writes a link-frame body (x down the link, y anterior) as MuJoCo's inertial."""
    body.explicitinertial = True
    body.mass = planar.mass_kg
    body.ipos = (planar.y_m, 0.0, -planar.x_m)
    body.iquat = (1.0, 0.0, 0.0, 0.0)
    # only the sagittal moment (about y) acts in this planar model; equal moments on x and z
    # keep the tensor valid without ever entering the motion
    body.inertia = (planar.inertia_com_kgm2,) * 3


def _stretch(geom: mujoco.MjsGeom, length_m: float) -> None:
    """Makes a vertical capsule run from its body's origin down ``length_m`` (keeps x, y)."""
    x0, y0, _, x1, y1, _ = geom.fromto
    geom.fromto = (x0, y0, 0.0, x1, y1, -length_m)


def _write_joint(joint: mujoco.MjsJoint, range_rad: tuple[float, float]) -> None:
    joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
    joint.range = range_rad
    joint.solref_limit = LIMIT_SOLREF
    joint.solimp_limit = LIMIT_SOLIMP


def _write_thigh_and_shank(spec: mujoco.MjSpec, side: Side, plan: ModelPlan) -> None:
    seg = plan.segments
    l1, l2 = seg.thigh.length_m, seg.shank.length_m
    thigh = spec.body(names.body_name(side, "thigh"))
    thigh.pos = (0.0, _SIDE_SIGN[side] * seg.hip_width_m / 2.0, 0.0)
    _set_inertial(thigh, plan.thigh)
    _write_joint(spec.joint(names.joint_name(side, "hip")), _radians(HIP_RANGE_DEG))
    _stretch(spec.geom(names.segment_geom_name(side, "thigh")), l1)
    _stretch(spec.geom(names.exo_link_geom_name(side, "thigh")), l1)
    motor = spec.geom(names.exo_motor_geom_name(side, "knee"))
    motor.pos = (motor.pos[0], motor.pos[1], -l1)
    shank = spec.body(names.body_name(side, "shank"))
    shank.pos = (0.0, 0.0, -l1)
    _set_inertial(shank, plan.shank)
    _write_joint(spec.joint(names.joint_name(side, "knee")), _radians(KNEE_RANGE_DEG))
    _stretch(spec.geom(names.segment_geom_name(side, "shank")), l2)
    _stretch(spec.geom(names.exo_link_geom_name(side, "shank")), l2)


def _write_foot(spec: mujoco.MjSpec, side: Side, plan: ModelPlan, cfg: EnvConfig) -> None:
    feet, l3 = plan.foot_geometry, plan.foot_geometry.ankle_height_m
    foot = spec.body(names.body_name(side, "foot"))
    foot.pos = (0.0, 0.0, -plan.segments.shank.length_m)
    _set_inertial(foot, plan.foot)
    ankle = spec.joint(names.joint_name(side, "ankle"))
    _write_joint(ankle, cfg.ankle.range_rad)
    ankle.stiffness = (cfg.ankle.stiffness_nm_per_rad, 0.0, 0.0)
    ankle.springref = 0.0  # the spring pulls towards the neutral ankle
    ankle.damping = (cfg.ankle.damping_nm_s_per_rad, 0.0, 0.0)
    spec.site(names.site_name(side, "sole")).pos = (0.0, 0.0, -l3)
    for point in names.FOOT_POINTS:
        x, z = feet.sphere_centre(point)
        spec.site(names.site_name(side, point)).pos = (x, 0.0, -l3)
        sphere = spec.geom(names.foot_contact_geom_name(side, point))
        sphere.size = (feet.contact_radius_m, 0.0, 0.0)
        sphere.pos = (x, 0.0, z)
        _write_contact(sphere, cfg, point)
    mid_x, half_x = (feet.heel_x_m + feet.toe_x_m) / 2.0, (feet.toe_x_m - feet.heel_x_m) / 2.0
    plate = spec.geom(names.exo_link_geom_name(side, "foot"))
    plate.size = (half_x, plate.size[1], plate.size[2])
    plate.pos = (mid_x, 0.0, -l3 + plate.size[2])
    skin = spec.geom(names.segment_geom_name(side, "foot"))
    skin.size = (half_x, skin.size[1], skin.size[2])
    skin.pos = (mid_x, 0.0, -l3 + 2.0 * plate.size[2] + skin.size[2])


def _write_contact(geom: mujoco.MjsGeom, cfg: EnvConfig, point: FootPoint | None = None) -> None:
    """The contact parameters of the floor (``point`` None) or a foot's contact sphere."""
    # floor and feet carry the same friction (MuJoCo takes the priority geom's, else the larger)
    geom.friction = (cfg.sim.floor_friction, geom.friction[1], geom.friction[2])
    time_constant = cfg.sim.contact_time_constant_s
    if point == "heel" and cfg.sim.heel_time_constant_s is not None:
        time_constant = cfg.sim.heel_time_constant_s
    geom.solref = (time_constant, cfg.sim.contact_damping_ratio)
    geom.solimp = CONTACT_SOLIMP
    if point is not None:
        geom.priority = 1


def _write_pelvis(spec: mujoco.MjSpec, cfg: EnvConfig, plan: ModelPlan) -> None:
    pelvis = spec.body(names.PELVIS)
    pelvis.pos = (0.0, 0.0, plan.hip_height_m)
    pelvis.explicitinertial = True
    pelvis.mass = plan.pelvis_mass_kg
    pelvis.ipos = (0.0, 0.0, plan.pelvis_com_z_m)
    pelvis.inertia = (plan.pelvis_inertia_kgm2,) * 3
    # the harness: a constant upward force at the pelvis, no per-step Python (see README)
    pelvis.gravcomp = plan.body_weight_support_gravcomp
    mode = cfg.support.mode
    if mode != "overground":
        spec.delete(spec.joint(names.PELVIS_TX))  # fore-aft held (harness) or fixed
    if mode == "suspended":
        spec.delete(spec.joint(names.PELVIS_TZ))
    half_width = plan.segments.hip_width_m / 2.0
    for side in SIDES:
        motor = spec.geom(names.exo_motor_geom_name(side, "hip"))
        template_thigh_y = spec.body(names.body_name(side, "thigh")).pos[1]
        lateral = abs(motor.pos[1]) - abs(template_thigh_y)
        motor.pos = (motor.pos[0], _SIDE_SIGN[side] * (half_width + lateral), motor.pos[2])


def _write_floor(spec: mujoco.MjSpec, cfg: EnvConfig, plan: ModelPlan) -> None:
    floor = spec.geom(names.FLOOR)
    _write_contact(floor, cfg)
    belt_m_s = plan.walking_speed_m_s if cfg.support.mode == "treadmill" else 0.0
    # the treadmill belt: the floor's surface moves backward (-x) under the feet (surfacevel,
    # MuJoCo >= 3.11): friction drives the stance foot with no belt body, joint or actuator
    floor.surfacevel = (-belt_m_s, 0.0, 0.0, 0.0, 0.0, 0.0)


def _write_actuators(spec: mujoco.MjSpec, cfg: EnvConfig, plan: ModelPlan) -> None:
    for side in SIDES:
        for joint in JOINTS:
            _write_human(spec, side, joint, plan)
        for joint in MOTORISED_JOINTS:
            motor = spec.actuator(names.exo_actuator_name(side, joint))
            peak = getattr(cfg.exo, f"{joint}_peak_torque_nm")
            motor.gear = (peak, 0.0, 0.0, 0.0, 0.0, 0.0)
            motor.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            motor.ctrlrange = (-1.0, 1.0)


def _write_drives(spec: mujoco.MjSpec, cfg: EnvConfig) -> None:
    """The motors' torque lag (a first-order filter on the command) and the drives' friction.

    ``exo.motor_time_constant_s`` > 0 makes each exo motor's force follow its command through
    MuJoCo's exact first-order filter (``filterexact``: the activation is the lagged command);
    ``exo.joint_friction_nm`` is the motorised joints' Coulomb friction (``frictionloss``).
    """
    tau = fixed_number(cfg.exo.motor_time_constant_s, "exo.motor_time_constant_s")
    friction = fixed_number(cfg.exo.joint_friction_nm, "exo.joint_friction_nm")
    for side in SIDES:
        for joint in MOTORISED_JOINTS:
            spec.joint(names.joint_name(side, joint)).frictionloss = friction
            if tau > 0.0:
                motor = spec.actuator(names.exo_actuator_name(side, joint))
                motor.dyntype = mujoco.mjtDyn.mjDYN_FILTEREXACT
                motor.dynprm = (tau, *([0.0] * (len(motor.dynprm) - 1)))


def _write_device_sensors(spec: mujoco.MjSpec, plan: ModelPlan) -> None:
    """The device's IMUs (mid-thigh, on the cuff) and insoles (each foot's net floor force)."""
    obj, sensor = mujoco.mjtObj, mujoco.mjtSensor
    cuff = spec.geom(names.exo_link_geom_name(SIDES[0], "thigh"))
    for side in SIDES:
        thigh = spec.body(names.body_name(side, "thigh"))
        lateral = _SIDE_SIGN[side] * abs(cuff.fromto[1])
        pos = (0.0, lateral, -IMU_THIGH_FRACTION * plan.segments.thigh.length_m)
        site = names.thigh_imu_site_name(side)
        thigh.add_site(name=site, pos=pos, group=4)
        for name, kind in (
            (names.thigh_gyro_sensor_name(side), sensor.mjSENS_GYRO),
            (names.thigh_accelerometer_sensor_name(side), sensor.mjSENS_ACCELEROMETER),
        ):
            spec.add_sensor(name=name, type=kind, objtype=obj.mjOBJ_SITE, objname=site)
        spec.add_sensor(
            name=names.insole_sensor_name(side),
            type=sensor.mjSENS_CONTACT,
            objtype=obj.mjOBJ_BODY,
            objname=names.body_name(side, "foot"),
            reftype=obj.mjOBJ_GEOM,
            refname=names.FLOOR,
            intprm=_NET_FORCE,
        )


def _write_human(spec: mujoco.MjSpec, side: Side, joint: JointName, plan: ModelPlan) -> None:
    servo = plan.servos[side, joint]
    human = spec.actuator(names.human_actuator_name(side, joint))
    human.set_to_position(kp=servo.kp_nm_per_rad, kv=servo.kv_nm_s_per_rad)
    # ctrl is the servo's set point q_ref + (kv/kp) qd_ref (rad), not a normalised command
    human.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
    human.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    human.forcerange = (-servo.force_limit_nm, servo.force_limit_nm)
    reflex = spec.actuator(names.reflex_actuator_name(side, joint))
    reflex.gear = (1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    reflex.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    reflex.ctrlrange = (-servo.healthy_peak_nm, servo.healthy_peak_nm)


def _radians(range_deg: tuple[float, float]) -> tuple[float, float]:
    return math.radians(range_deg[0]), math.radians(range_deg[1])


def build_spec(
    cfg: EnvConfig, impairment: ImpairmentSample, plan: ModelPlan | None = None
) -> mujoco.MjSpec:
    """The model of one configuration and one episode's impairment, as an uncompiled spec.

    Args:
        cfg: the environment config (wearer, exo, ankle, neural, support, gait, sim).
        impairment: the episode's impairment (the strengths set the wearer's force limits).
        plan: their :func:`exo_rl.sim.plan.model_plan`, if already computed.

    Returns:
        The edited spec; :func:`compile_spec` compiles it.

    Raises:
        ExoskeletonFitError: if the wearer does not fit Table 1 (naming the dimension).
    """
    plan = plan or model_plan(cfg, impairment)
    spec = load_scene_spec()
    _write_options(spec, cfg)
    _write_pelvis(spec, cfg, plan)
    for side in SIDES:
        _write_thigh_and_shank(spec, side, plan)
        _write_foot(spec, side, plan, cfg)
    _write_actuators(spec, cfg, plan)
    _write_drives(spec, cfg)
    if cfg.observation.mode == "sensors":
        _write_device_sensors(spec, plan)
    _write_floor(spec, cfg, plan)
    return spec


def compile_spec(spec: mujoco.MjSpec, cfg: EnvConfig) -> mujoco.MjModel:
    """Compiles a spec built from ``cfg``.

    Raises:
        ModelBuildError: naming the configuration, if MuJoCo rejects the model.
    """
    try:
        return spec.compile()
    except ValueError as e:
        raise ModelBuildError(f"{_describe(cfg)} produced an invalid MuJoCo model: {e}") from e


def build_model(
    cfg: EnvConfig, impairment: ImpairmentSample, plan: ModelPlan | None = None
) -> mujoco.MjModel:
    """The compiled model of one configuration and one episode's impairment (and its plan).

    Raises:
        ExoskeletonFitError: if the wearer does not fit Table 1 (naming the dimension).
        ModelBuildError: if MuJoCo rejects the model (naming the configuration).
    """
    return compile_spec(build_spec(cfg, impairment, plan), cfg)
