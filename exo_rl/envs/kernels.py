"""The environment's control step, compiled with numba: the orchestration of its parts.

Why compiled: one control step of :class:`exo_rl.envs.exo_assist.ExoAssistEnv` handles a few
dozen numbers (the reference gait at five times, the support feedforward, the servo targets,
the spasticity torques, the observation, the reward terms, the stop and collapse checks). In
Python, even on floats, that costs about 140 µs a step, 1.4 times the 5 × 2 ms of physics
it controls (``benchmarks/env_speed.py``); compiled, it costs a few µs, and what is left is the
call overhead of two kernels and of ``mj_step``.

Each part of the step is defined once, as a compiled function in the module named for it
(:mod:`exo_rl.envs.compiled`), and the kernels here call it; the tests check each against an
independent numpy oracle or MuJoCo (``tests/envs/test_kernels.py``):

=============================  ==========================================================
step part                      compiled definition
=============================  ==========================================================
reference angles, velocities   :func:`exo_rl.envs.reference.joint_reference`
as the wearer aims at it       :func:`exo_rl.envs.reference.wearer_reference` (its clock:
                               ``gait_time``, ``varied_reference``)
foot contacts                  :func:`exo_rl.envs.physics.foot_contacts`
support feedforward            :func:`exo_rl.envs.support.support_torques`
its centre of pressure         :func:`exo_rl.envs.support.centre_of_pressure`
residual action's base         :mod:`exo_rl.envs.feedforward`
servo targets                  :func:`exo_rl.envs.wearer_control.servo_target`
the knee's floor               :func:`exo_rl.envs.reference.floored_reference`
reflex torques                 :func:`exo_rl.envs.wearer_control.resistance_torque`
observation                    :func:`exo_rl.envs.observations.write_observation`
reward terms                   :data:`exo_rl.envs.rewards.TERMS` (one function per term)
reward                         :func:`exo_rl.envs.rewards.combine`
=============================  ==========================================================

Data (:mod:`exo_rl.envs.records`): what is fixed for an episode is one record of
:data:`CONSTANTS` (numba unboxes a
one-element structured array in one argument; a tuple of 40 arrays would cost about 7 µs per
call); what a step changes is one record of :data:`STATE`; the MuJoCo arrays are passed as the
views the bindings return, and the kernels write ``ctrl`` in place.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from exo_rl.config.reward import TERM_NAMES
from exo_rl.envs.compiled import Record, compiled
from exo_rl.envs.feedforward import motor_torques, observed_phase, residual_action, torque_action
from exo_rl.envs.observations import write_observation
from exo_rl.envs.physics import foot_contacts
from exo_rl.envs.records import DELAY_WIDTH
from exo_rl.envs.reference import gait_time, wearer_reference
from exo_rl.envs.rewards import (
    action_rate_l2,
    combine,
    design_limit_l1,
    design_limit_l2,
    effort_l2,
    healthy_harm_l2,
    toe_clearance_l1,
    toe_clearance_l2,
    tracking_exp,
    unused_capacity_l1,
)
from exo_rl.envs.support import centre_of_pressure, own_phase, support_torques
from exo_rl.envs.wearer_control import resistance_torque, servo_target
from exo_rl.names import JOINTS, MOTOR_JOINT, N_LEG, N_MOTOR, SIDES
from exo_rl.sim.builder import INSTABILITY_WARNINGS

# The terms observe() computes (the functions of rewards.TERMS), in the order _reward
# writes them, checked against the config's TERM_NAMES.
KERNEL_TERMS = (
    "tracking_exp",
    "design_limit_l1",
    "design_limit_l2",
    "effort_l2",
    "action_rate_l2",
    "unused_capacity_l1",
    "healthy_harm_l2",
    "toe_clearance_l1",
    "toe_clearance_l2",
)
if KERNEL_TERMS != TERM_NAMES:
    raise ImportError(f"kernels compute {KERNEL_TERMS}, the config weighs {TERM_NAMES}")
N_TERMS = len(KERNEL_TERMS)
# Layout of the terms output of observe(): the reward, the weighted terms, the raw terms (both
# in TERM_NAMES order), the torque of each exo motor (N·m), the wearer's gait time (s).
TOTAL, WEIGHTED, RAW, TORQUE = 0, 1, 1 + N_TERMS, 1 + 2 * N_TERMS
GAIT_TIME = TORQUE + N_MOTOR
TERMS_SIZE = GAIT_TIME + 1
# Status of a step (observe's return value; the detail is in STATE's "detail").
OK, WARNING, NON_FINITE, JOINT_STOP, COLLAPSE = 0, 1, 2, 3, 4


def physics_error(status: int, detail: int) -> str:
    """The name of the instability behind a failed step's status (``detail``: STATE's)."""
    if status == NON_FINITE:
        return "non-finite state"
    return str(INSTABILITY_WARNINGS[detail].name)


def failure(status: int, detail: int) -> str:
    """What failed (a joint beyond its stop, a collapse), or an empty string."""
    if status == JOINT_STOP:
        side, joint = divmod(detail, len(JOINTS))
        return f"joint_stop: {SIDES[side]} {JOINTS[joint]}"
    return "collapse" if status == COLLAPSE else ""


IntArray = NDArray[np.integer[Any]]
FloatArray = NDArray[np.float64]
Float32Array = NDArray[np.float32]
Records = NDArray[np.void]  # a one-record array of CONSTANTS or STATE


@compiled
def control(
    constants: Records,
    gait: FloatArray,
    clock: FloatArray,
    state: Records,
    action: NDArray[np.floating[Any]],
    base_phase: FloatArray,
    base_torque: FloatArray,
    last_obs: Float32Array,
    t: float,
    qpos: FloatArray,
    qvel: FloatArray,
    qfrc_bias: FloatArray,
    qfrc_passive: FloatArray,
    site_xpos: FloatArray,
    xanchor: FloatArray,
    xaxis: FloatArray,
    geom_xpos: FloatArray,
    sensordata: FloatArray,
    warning_number: IntArray,
    ctrl: FloatArray,
    delay_line: FloatArray,
) -> bool:
    """Writes the ctrl of one control step starting at time ``t`` (s); False on a NaN action.

    Reads the MjData arrays of the step's start state.

    With a base (``has_base``), the action is a residual: each entry adds to the base's action
    at the gait phase of ``last_obs`` (the observation the action answers;
    :mod:`exo_rl.envs.feedforward`, its table ``base_phase``, ``base_torque``), in float32, and
    the sum is clipped to [-1, 1]. The exo commands step towards the clipped action
    (rate-limited by ``max_delta``); the wearer's servos get their targets
    (:func:`exo_rl.envs.wearer_control.servo_target`) from the reference at the step's middle
    and the support feedforward at its start (kept in ``support_nm``, as the healthy servo's
    torque), the reflex motors the resistance torques
    (:func:`exo_rl.envs.wearer_control.resistance_torque`) in their ctrlrange. Records the
    warning counters that :func:`observe` compares against.

    The wearer's neural feedback (``delay_steps`` > 0) acts ``delay_s`` late: the support
    feedforward and the spasticity (a stretch reflex) are computed from the state sensed now
    (the support's clock-driven parts, its phase shares and centre of pressure, for the time
    they act) and reach the servos and reflex motors ``delay_steps`` control steps later,
    through ``delay_line`` (delay_steps, DELAY_WIDTH: support, then spasticity), which the
    episode's first values fill. The servos' own impedance (the muscles' intrinsic stiffness
    and damping) and the contracture (passive tissue) act without delay.
    """
    p: Record = constants[0]
    s: Record = state[0]
    for i in range(p.n_actions):
        if not math.isfinite(action[i]):
            return False
    if p.has_base:
        at = observed_phase(last_obs[p.obs_phase], last_obs[p.obs_phase + 1])
        torque = np.empty(N_MOTOR)
        motor_torques(base_phase, base_torque, at, torque)
        for i in range(p.n_actions):
            m = p.motor_of_action[i]
            base = torque_action(torque[m], p.design_limit[i], p.peak_torque[i])
            s.action[i] = residual_action(action[i], base)
    else:
        for i in range(p.n_actions):
            s.action[i] = min(max(float(action[i]), -1.0), 1.0)
    target = np.zeros(N_MOTOR)
    for i in range(p.n_actions):
        target[p.motor_of_action[i]] = s.action[i]
    for m in range(N_MOTOR):
        delta = target[m] - s.exo_cmd[m]
        delta = min(max(delta, -p.max_delta[m]), p.max_delta[m])
        s.exo_cmd[m] = s.exo_cmd[m] + delta
        ctrl[p.exo_actuator[m]] = s.exo_cmd[m]
    feedback = np.zeros(DELAY_WIDTH)  # support, then spasticity, as sensed now
    contacts = np.zeros(2)
    foot_contacts(sensordata, p.foot_floor_sensor, contacts)
    cop = np.empty((2, 3))
    tau_acts = gait_time(clock, p.period_s, t + p.delay_s)[0]
    centre_of_pressure(p, tau_acts, site_xpos, geom_xpos, cop)
    support_torques(
        p, tau_acts, qfrc_bias, qfrc_passive, cop, site_xpos, xanchor, xaxis, contacts, feedback
    )
    for k in range(N_LEG):
        feedback[N_LEG + k] = resistance_torque(
            qpos[p.qpos[k]],
            qvel[p.dof[k]],
            p.spasticity_gain[k],
            p.spasticity_threshold[k],
            p.spasticity_direction[k],
            -math.inf,
            math.inf,
            p.rom_stiffness,
        )
    acting = _delayed(p, s, delay_line, feedback)
    for k in range(N_LEG):
        s.support_nm[k] = acting[k]
    at_mid = gait_time(clock, p.period_s, t + 0.5 * p.dt_s)
    for k in range(N_LEG):
        q_ref, qd_ref = wearer_reference(gait, k, at_mid, p.reference_floor[k], p.floor_width)
        u = servo_target(q_ref, qd_ref, p.lead_s[k], acting[k], p.healthy_kp[k])
        ctrl[p.servo_actuator[k]] = u
        contracture = resistance_torque(
            qpos[p.qpos[k]],
            qvel[p.dof[k]],
            0.0,
            p.spasticity_threshold[k],
            p.spasticity_direction[k],
            p.rom_lo[k],
            p.rom_hi[k],
            p.rom_stiffness,
        )
        reflex = acting[N_LEG + k] + contracture
        ctrl[p.reflex_actuator[k]] = min(max(reflex, p.reflex_lo[k]), p.reflex_hi[k])
    for w in range(p.n_warnings):
        s.warnings_before[w] = warning_number[p.warning[w]]
    return True


@compiled
def _delayed(p: Record, s: Record, line: FloatArray, now: FloatArray) -> FloatArray:
    """What acts this step of the values ``now``: those of ``delay_steps`` steps ago.

    ``line`` is a ring of the last ``delay_steps`` values; the episode's first step fills it
    with its own. Without a delay, ``now`` itself.
    """
    if p.delay_steps == 0:
        return now
    if s.delay_filled == 0:
        for slot in range(p.delay_steps):
            line[slot, :] = now
        s.delay_filled = 1
    head = s.delay_head
    acting = line[head, :].copy()
    line[head, :] = now
    s.delay_head = (head + 1) % p.delay_steps
    return acting


@compiled
def first_observation(
    constants: Records,
    gait: FloatArray,
    clock: FloatArray,
    lookahead: FloatArray,
    low: Float32Array,
    high: Float32Array,
    t: float,
    qpos: FloatArray,
    qvel: FloatArray,
    xpos: FloatArray,
    sensordata: FloatArray,
    obs: Float32Array,
) -> None:
    """Writes the observation of a reset state (previous action 0) into ``obs``."""
    p: Record = constants[0]
    contacts, action = np.zeros(2), np.zeros(N_MOTOR)
    foot_contacts(sensordata, p.foot_floor_sensor, contacts)
    write_observation(
        p, gait, clock, lookahead, low, high, action, t, qpos, qvel, xpos, contacts, obs, True, obs
    )


@compiled
def _reward(
    p: Record,
    s: Record,
    gait: FloatArray,
    clock: FloatArray,
    t: float,
    qpos: FloatArray,
    geom_xpos: FloatArray,
    actuator_force: FloatArray,
    terms: FloatArray,
) -> None:
    """Writes the exo torques, the terms, the reward and the gait time (s) into ``terms``."""
    n = p.n_actions
    q, q_ref, error = np.empty(N_MOTOR), np.empty(N_MOTOR), np.empty(N_MOTOR)
    at = gait_time(clock, p.period_s, t)
    terms[GAIT_TIME] = at[0]
    for m in range(N_MOTOR):
        q[m] = qpos[p.qpos[MOTOR_JOINT[m]]]
        k = MOTOR_JOINT[m]
        q_ref[m] = wearer_reference(gait, k, at, p.reference_floor[k], p.floor_width)[0]
        terms[TORQUE + m] = actuator_force[p.exo_actuator[m]] * p.exo_gear[m]
        error[m] = q[m] - q_ref[m]
    torque = np.empty(n)  # of the actuated motors, in action order
    wearer, capacity = np.empty(n), np.empty(n)  # the wearer's servo at each one's joint
    for i in range(n):
        m = p.motor_of_action[i]
        torque[i] = terms[TORQUE + m]
        wearer[i] = actuator_force[p.servo_actuator[MOTOR_JOINT[m]]]  # gear 1 (episode.py)
        capacity[i] = p.servo_capacity[MOTOR_JOINT[m]]
    terms[RAW] = tracking_exp(q, q_ref, p.joint_weight, p.joint_weight_sum, p.sigma_sq)
    terms[RAW + 1] = design_limit_l1(torque, p.penalty_limit[:n])
    terms[RAW + 2] = design_limit_l2(torque, p.penalty_limit[:n])
    terms[RAW + 3] = effort_l2(torque, p.peak_torque[:n])
    terms[RAW + 4] = action_rate_l2(s.action[:n], s.previous_action[:n])
    terms[RAW + 5] = unused_capacity_l1(torque, p.peak_torque[:n], wearer, capacity)
    terms[RAW + 6] = healthy_harm_l2(error, p.harm_band, p.healthy_motor)
    toe, mid_swing = np.empty(len(SIDES)), np.zeros(len(SIDES))
    for side in range(len(SIDES)):
        toe[side] = geom_xpos[p.foot_geom[2 * side + 1], 2] - p.contact_radius
        phase = own_phase(p, at[0], side)
        if p.mid_swing[0] <= phase < p.mid_swing[1]:
            mid_swing[side] = 1.0
    terms[RAW + 7] = toe_clearance_l1(toe, mid_swing, p.clearance_margin)
    terms[RAW + 8] = toe_clearance_l2(toe, mid_swing, p.clearance_margin)
    raw, weighted = terms[RAW : RAW + N_TERMS], terms[WEIGHTED : WEIGHTED + N_TERMS]
    terms[TOTAL] = combine(raw, p.term_weight, weighted)


@compiled
def observe(
    constants: Records,
    gait: FloatArray,
    clock: FloatArray,
    lookahead: FloatArray,
    low: Float32Array,
    high: Float32Array,
    state: Records,
    t: float,
    qpos: FloatArray,
    qvel: FloatArray,
    xpos: FloatArray,
    geom_xpos: FloatArray,
    sensordata: FloatArray,
    actuator_force: FloatArray,
    warning_number: IntArray,
    previous: Float32Array,
    obs: Float32Array,
    terms: FloatArray,
) -> int:
    """After the physics of a step: status, observation, reward terms (see the module doc).

    Returns the status: OK, WARNING (a new instability warning; ``detail`` its position in
    ``warning``) or NON_FINITE (then nothing is written), else the observation and
    ``terms`` are written (``previous``, the step's last observation, moves the history on)
    and the status is JOINT_STOP (``detail`` the joint), COLLAPSE or OK.
    The step's action becomes the previous action.
    """
    p: Record = constants[0]
    s: Record = state[0]
    for w in range(p.n_warnings):
        if warning_number[p.warning[w]] > s.warnings_before[w]:
            s.detail = w
            return WARNING
    for i in range(qpos.shape[0]):
        if not math.isfinite(qpos[i]):
            return NON_FINITE
    for i in range(qvel.shape[0]):
        if not math.isfinite(qvel[i]):
            return NON_FINITE
    contacts = np.zeros(2)
    foot_contacts(sensordata, p.foot_floor_sensor, contacts)
    write_observation(
        p,
        gait,
        clock,
        lookahead,
        low,
        high,
        s.action,
        t,
        qpos,
        qvel,
        xpos,
        contacts,
        previous,
        False,
        obs,
    )
    _reward(p, s, gait, clock, t, qpos, geom_xpos, actuator_force, terms)
    for i in range(p.n_actions):
        s.previous_action[i] = s.action[i]
    for k in range(N_LEG):
        q = qpos[p.qpos[k]]
        if q < p.stop_lo[k] or q > p.stop_hi[k]:
            s.detail = k
            return JOINT_STOP
    if xpos[p.pelvis_body, 2] < p.collapse_height_m:
        return COLLAPSE
    return OK
