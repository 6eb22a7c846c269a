"""The compiled step's data: the episode's constants and the step's state, as numpy records.

:data:`CONSTANTS` is what is fixed for an episode (written by
:func:`exo_rl.envs.episode.fill_constants`), :data:`STATE` what a step changes; the kernels of
:mod:`exo_rl.envs.kernels` read and write one record of each (numba unboxes a one-element
structured array in one argument).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from exo_rl.config.reward import TERM_NAMES
from exo_rl.envs.observations import N_FITTING
from exo_rl.names import N_LEG, N_MOTOR

MAX_WARNINGS = 8  # room for the instability warnings watched (sim.builder.INSTABILITY_WARNINGS)
DELAY_WIDTH = 2 * N_LEG  # one row of control()'s delay line: support, then spasticity
N_TERMS = len(TERM_NAMES)

_i8, _f8 = np.int64, np.float64
CONSTANTS = np.dtype(
    [
        # Addresses in the model (MuJoCo ids and qpos/dof addresses).
        ("qpos", _i8, (N_LEG,)),
        ("dof", _i8, (N_LEG,)),
        ("joint", _i8, (N_LEG,)),
        ("sole_site", _i8, (2,)),
        ("hip_site", _i8, (2,)),
        ("foot_geom", _i8, (4,)),  # contact spheres [left heel, left toe, right heel, toe]
        ("contact_radius", _f8),  # of the foot's contact spheres, m
        ("toe_off_phase", _f8),  # of the reference gait (stance: phase below it)
        ("rolling_cop", _i8),  # 1: support.centre_of_pressure rolls heel to toe
        ("phase_share", _i8),  # 1: two feet share the weight by support.stance_share
        ("foot_floor_sensor", _i8, (2,)),  # sensordata address of each foot's contact count
        ("pelvis_body", _i8),
        ("pelvis_tx_dof", _i8),  # -1 where the pelvis has no such slide
        ("pelvis_tz_dof", _i8),
        ("exo_actuator", _i8, (N_MOTOR,)),
        ("servo_actuator", _i8, (N_LEG,)),
        ("reflex_actuator", _i8, (N_LEG,)),
        ("warning", _i8, (MAX_WARNINGS,)),
        ("n_warnings", _i8),
        # The exoskeleton and its action.
        ("n_actions", _i8),
        ("motor_of_action", _i8, (N_MOTOR,)),
        ("max_delta", _f8, (N_MOTOR,)),  # largest change of a command per step (inf: none)
        ("has_base", _i8),  # 1: the action is a residual on the base torque (feedforward.py)
        ("exo_gear", _f8, (N_MOTOR,)),
        # The wearer.
        ("dt_s", _f8),
        ("period_s", _f8),
        ("lead_s", _f8, (N_LEG,)),
        ("healthy_kp", _f8, (N_LEG,)),
        ("reference_floor", _f8, (N_LEG,)),  # of the servos' reference, rad (-inf: none)
        ("floor_width", _f8),  # how gradually the reference bends onto it, rad
        ("delay_steps", _i8),  # the wearer's feedback delay, control steps (0: none)
        ("delay_s", _f8),  # the same, s
        ("carries_weight", _i8),  # 0 when suspended: no support feedforward
        ("supported_weight_n", _f8),
        ("spasticity_gain", _f8, (N_LEG,)),
        ("spasticity_threshold", _f8, (N_LEG,)),
        ("spasticity_direction", _f8, (N_LEG,)),
        ("rom_lo", _f8, (N_LEG,)),  # -inf / inf where the range is not reduced
        ("rom_hi", _f8, (N_LEG,)),
        ("rom_stiffness", _f8),
        ("reflex_lo", _f8, (N_LEG,)),
        ("reflex_hi", _f8, (N_LEG,)),
        # The reward (per action entry where a term is over the actuated motors).
        ("joint_weight", _f8, (N_MOTOR,)),
        ("joint_weight_sum", _f8),
        ("sigma_sq", _f8),
        ("design_limit", _f8, (N_MOTOR,)),
        ("penalty_limit", _f8, (N_MOTOR,)),  # the limit terms' threshold (less the headroom)
        ("peak_torque", _f8, (N_MOTOR,)),
        ("term_weight", _f8, (N_TERMS,)),
        ("servo_capacity", _f8, (N_LEG,)),  # each servo's force limit, N·m (unused_capacity)
        ("healthy_motor", _f8, (N_MOTOR,)),  # 1.0 at the healthy leg's motors (healthy_harm)
        ("harm_band", _f8, (N_MOTOR,)),  # the healthy leg's allowed error, rad (healthy_harm)
        ("mid_swing", _f8, (2,)),  # own phases of the reference's mid-swing (toe_clearance)
        ("clearance_margin", _f8),  # the toe clearance that costs nothing, m (toe_clearance)
        # Termination.
        ("stop_lo", _f8, (N_LEG,)),
        ("stop_hi", _f8, (N_LEG,)),
        ("collapse_height_m", _f8),  # -inf where the pelvis cannot collapse
        # Start of each observation part (observations.make_layout's order).
        ("obs_angle", _i8),
        ("obs_velocity", _i8),
        ("obs_pelvis_height", _i8),
        ("obs_pelvis_velocity", _i8),
        ("obs_phase", _i8),
        ("obs_reference", _i8),
        ("obs_contact", _i8),
        ("obs_action", _i8),
        ("obs_fitting", _i8),  # -1: no fitting part (observation.fitting false)
        ("n_fitting", _i8),  # 0 or N_FITTING
        ("fitting", _f8, (N_FITTING,)),  # the fitting's values (observations.FITTING)
        ("obs_history", _i8),  # -1: no history part (observation.history_steps 0)
        ("n_history", _i8),  # its blocks (past steps)
    ],
    align=True,
)
STATE = np.dtype(
    [
        ("exo_cmd", _f8, (N_MOTOR,)),  # normalised command of each motor
        ("action", _f8, (N_MOTOR,)),  # this step's clipped action (first n_actions entries)
        ("previous_action", _f8, (N_MOTOR,)),
        ("warnings_before", _i8, (MAX_WARNINGS,)),
        ("detail", _i8),  # of a failed step: the warning's position, or the joint
        ("delay_head", _i8),  # the delay line's slot read and written this step
        ("delay_filled", _i8),  # 1 once the delay line holds the episode's first values
        ("support_nm", _f8, (N_LEG,)),  # the support feedforward acting this step (healthy)
    ],
    align=True,
)


def new_constants() -> NDArray[np.void]:
    """A zeroed one-record array of :data:`CONSTANTS` (the env fills it by field name)."""
    return np.zeros(1, CONSTANTS)


def new_state() -> NDArray[np.void]:
    """A zeroed one-record array of :data:`STATE`."""
    return np.zeros(1, STATE)
