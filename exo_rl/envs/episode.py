"""The per-episode constants of the compiled step: one record of :data:`records.CONSTANTS`.

:func:`fill_constants` writes what the kernels read of an episode (model addresses, the
wearer's gains and impairment, the exoskeleton's limits, the reward's weights, the
observation's layout) from the config, the episode's physics and its wearer controller.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from exo_rl.body.impairment import ROM_STIFFNESS_NM_PER_RAD
from exo_rl.config.env import EnvConfig
from exo_rl.config.section import fixed_number
from exo_rl.envs.compiled import Record
from exo_rl.envs.observations import N_FITTING, ObservationLayout
from exo_rl.envs.physics import Physics
from exo_rl.envs.reference import gait_clock
from exo_rl.envs.wearer_control import WearerController
from exo_rl.gait.reference import GaitReference
from exo_rl.names import JOINTS, MOTORISED_JOINTS, SIDES, actuated_motors, mid_swing_phases
from exo_rl.sim.builder import INSTABILITY_WARNINGS

FloatArray = NDArray[np.float64]
# Where each observation part starts, by its field in records.CONSTANTS.
OBS_FIELDS = {
    "joint_angle_rad": "obs_angle",
    "joint_velocity_rad_s": "obs_velocity",
    "pelvis_height_m": "obs_pelvis_height",
    "pelvis_velocity_m_s": "obs_pelvis_velocity",
    "gait_phase_sin_cos": "obs_phase",
    "reference_angle_rad": "obs_reference",
    "foot_contact": "obs_contact",
    "previous_action": "obs_action",
}


def reference_floors(cfg: EnvConfig) -> tuple[FloatArray, float]:
    """The floors of the wearer's reference (``neural.knee_floor_deg``, ``knee_floor_width_deg``).

    Returns each leg joint's floor, rad, flat side-major (-inf: none), and the width of the
    bend onto it, rad.
    """
    knee = cfg.neural.knee_floor_rad
    floors = [-math.inf if knee is None or j != "knee" else knee for j in JOINTS]
    return np.array(floors * len(SIDES)), math.radians(cfg.neural.knee_floor_width_deg)


def episode_clock(
    cfg: EnvConfig, period_s: float, start_s: float, rng: np.random.Generator
) -> FloatArray:
    """The wearer's strides of an episode starting at ``start_s`` (s) (:func:`gait_clock`).

    They cover its time limit, the observation's look-ahead, the feedback delay and a
    stride's margin.
    """
    ahead_s = max(cfg.observation.lookahead_s, default=0.0) + cfg.neural.feedback_delay_s
    until_s = start_s + cfg.sim.episode_duration_s + ahead_s + period_s
    gait = cfg.gait
    return gait_clock(period_s, until_s, gait.stride_time_cv, gait.amplitude_cv, rng)


def fill_constants(
    c: Record,
    cfg: EnvConfig,
    p: Physics,
    gait: GaitReference,
    wearer: WearerController,
    layout: ObservationLayout,
    *,
    has_base: bool,
) -> None:
    """Writes the episode's constants into ``c`` (a :data:`records.CONSTANTS` record).

    Args:
        c: the record.
        cfg: the env's config.
        p: the episode's physics (model, index, impairment).
        gait: the reference gait.
        wearer: the episode's wearer controller (its healthy gains).
        layout: the observation's layout.
        has_base: the action is a residual on a base torque.
    """
    impaired = SIDES.index(p.impairment.side)
    motor_of_action = list(actuated_motors(cfg.exo.actuated, p.impairment.side))
    exo = cfg.exo
    peak, limit = np.array(exo.motor_peaks_nm), np.array(exo.motor_limits_nm)
    joint_weight = np.ones((len(SIDES), len(MOTORISED_JOINTS)))
    joint_weight[impaired] = cfg.reward.impaired_leg_weight
    imp = [p.impairment.joint(side, joint) for side in SIDES for joint in JOINTS]
    index, model = p.index, p.model
    tol = cfg.termination.joint_stop_tolerance_rad
    lo, hi = p.joint_range
    rate_limit = exo.torque_rate_limit_nm_per_s
    if rate_limit is not None:
        rate_limit = fixed_number(rate_limit, "exo.torque_rate_limit_nm_per_s")
    reflex_lo, reflex_hi = model.actuator_ctrlrange[index.reflex_actuator.ravel()].T
    c["qpos"], c["dof"], c["joint"] = index.qpos.ravel(), index.dof.ravel(), p.leg_joints
    c["sole_site"], c["hip_site"] = p.sole_sites, p.hip_sites
    c["foot_geom"] = index.foot_geom.ravel()
    c["contact_radius"] = model.geom_size[index.foot_geom[0, 0], 0]
    c["toe_off_phase"] = gait.toe_off_phase
    c["rolling_cop"] = int(cfg.support.centre_of_pressure == "rolling")
    c["phase_share"] = int(cfg.support.weight_share == "phase")
    c["foot_floor_sensor"] = index.foot_floor_sensor
    c["pelvis_body"] = index.pelvis_body
    c["pelvis_tx_dof"] = -1 if index.pelvis_tx_dof is None else index.pelvis_tx_dof
    c["pelvis_tz_dof"] = -1 if index.pelvis_tz_dof is None else index.pelvis_tz_dof
    c["exo_actuator"] = index.exo_actuator.ravel()
    c["servo_actuator"] = index.human_actuator.ravel()
    servo_gear = model.actuator_gear[index.human_actuator.ravel(), 0]
    if not np.all(servo_gear == 1.0):  # the reward reads their actuator_force as torque
        raise ValueError(f"the wearer's servos must have gear 1, got {servo_gear}")
    c["servo_capacity"] = p.wearer_capacity_nm.ravel()
    healthy = np.zeros((len(SIDES), len(MOTORISED_JOINTS)))
    healthy[1 - impaired] = 1.0
    c["healthy_motor"] = healthy.ravel()
    c["harm_band"] = np.tile(np.radians(cfg.reward.do_no_harm_band_deg), len(SIDES))
    c["mid_swing"] = mid_swing_phases(gait.toe_off_phase)
    c["clearance_margin"] = cfg.reward.toe_clearance_margin_m
    c["reflex_actuator"] = index.reflex_actuator.ravel()
    c["n_warnings"] = len(INSTABILITY_WARNINGS)
    c["warning"][: len(INSTABILITY_WARNINGS)] = [int(w) for w in INSTABILITY_WARNINGS]
    c["n_actions"] = len(motor_of_action)
    c["motor_of_action"][: len(motor_of_action)] = motor_of_action
    c["has_base"] = int(has_base)
    c["max_delta"] = np.inf if rate_limit is None else rate_limit * cfg.sim.control_dt_s / peak
    c["exo_gear"] = model.actuator_gear[index.exo_actuator.ravel(), 0]
    c["dt_s"], c["period_s"] = cfg.sim.control_dt_s, gait.period_s
    c["lead_s"], c["healthy_kp"] = (
        p.quantities.servo_lead_s.ravel(),
        wearer.healthy_kp.ravel(),
    )
    c["reference_floor"], c["floor_width"] = wearer.reference_floor, wearer.floor_width
    c["delay_steps"] = round(cfg.neural.feedback_delay_s / cfg.sim.control_dt_s)
    c["delay_s"] = c["delay_steps"] * cfg.sim.control_dt_s
    c["carries_weight"] = int(index.mode != "suspended")
    c["supported_weight_n"] = p.supported_weight_n
    c["spasticity_gain"] = [j.spasticity_nm_s_per_rad for j in imp]
    c["spasticity_threshold"] = [j.spasticity_threshold_rad_s for j in imp]
    c["spasticity_direction"] = [j.spasticity_direction for j in imp]
    c["rom_lo"] = [-np.inf if j.rom_rad is None else j.rom_rad[0] for j in imp]
    c["rom_hi"] = [np.inf if j.rom_rad is None else j.rom_rad[1] for j in imp]
    c["rom_stiffness"] = ROM_STIFFNESS_NM_PER_RAD
    c["reflex_lo"], c["reflex_hi"] = reflex_lo, reflex_hi
    c["joint_weight"] = joint_weight.ravel()
    c["joint_weight_sum"] = float(np.sum(joint_weight))
    c["sigma_sq"] = cfg.reward.tracking_sigma_rad**2
    c["design_limit"][: len(motor_of_action)] = limit[motor_of_action]
    penalised = limit * (1.0 - cfg.reward.limit_headroom)
    c["penalty_limit"][: len(motor_of_action)] = penalised[motor_of_action]
    c["peak_torque"][: len(motor_of_action)] = peak[motor_of_action]
    c["term_weight"] = cfg.reward.term_weights()
    c["stop_lo"], c["stop_hi"] = (lo - tol).ravel(), (hi + tol).ravel()
    c["collapse_height_m"] = (
        -np.inf
        if index.mode == "suspended"
        else cfg.termination.collapse_height_fraction * p.quantities.standing_hip_height_m
    )
    for part, field in OBS_FIELDS.items():
        c[field] = layout.slices[part].start
    fitted = "fitting" in layout.slices
    c["obs_fitting"] = layout.slices["fitting"].start if fitted else -1
    c["n_fitting"] = N_FITTING if fitted else 0
    c["fitting"] = fitting_values(cfg, p, gait)
    remembers = "history" in layout.slices
    c["obs_history"] = layout.slices["history"].start if remembers else -1
    c["n_history"] = cfg.observation.history_steps if remembers else 0


def fitting_values(cfg: EnvConfig, p: Physics, gait: GaitReference) -> FloatArray:
    """The device's fitting settings of an episode, in the order of ``observations.FITTING``.

    Stature and mass as entered, the exoskeleton's thigh and shank links as adjusted to the
    wearer's segments, the stride time set (the reference gait's period), the harness's
    body-weight support (0 when suspended), the impaired side and whether the wearer walks
    overground.
    """
    w, seg = cfg.wearer, p.plan.segments
    bws = 0.0 if p.index.mode == "suspended" else p.body_weight_support
    values = (
        fixed_number(w.height_m, "wearer.height_m"),
        fixed_number(w.mass_kg, "wearer.mass_kg"),
        seg.thigh.length_m,
        seg.shank.length_m,
        gait.period_s,
        bws,
        1.0 if p.impairment.side == "left" else -1.0,
        1.0 if p.index.mode == "overground" else 0.0,
    )
    return np.array(values)
