"""The environment's control step, compiled with numba: wearer, observation, reward, failure.

Why compiled: one control step of :class:`exo_rl.envs.exo_assist.ExoAssistEnv` handles a few
dozen numbers (the reference gait at five times, the support feedforward, the servo targets,
the spasticity torques, the observation, four reward terms, the stop and collapse checks). In
Python, even on floats, that costs about 140 µs a step, 1.4 times the 5 × 2 ms of physics
it controls (``benchmarks/env_speed.py``); compiled, it costs a few µs, and what is left is the
call overhead of two kernels and of ``mj_step``.

The definitions stay where they are, in numpy, and the tests assert that these kernels give
their values (``tests/test_fast_paths.py``):

=============================  =====================================================
kernel part                    definition
=============================  =====================================================
reference angles, velocities   :meth:`exo_rl.gait.reference.GaitReference.state`
foot contacts                  :meth:`exo_rl.envs.physics.Physics.foot_contacts`
support feedforward            :meth:`exo_rl.envs.physics.Physics.support_torques`
servo targets, reflex torques  :meth:`exo_rl.envs.wearer_control.Wearer.command`
observation                    :meth:`exo_rl.envs.observations.ObservationLayout.build`
reward terms and reward        :func:`exo_rl.envs.rewards.compute_terms`,
:func:`~exo_rl.envs.rewards.combine` =============================
=====================================================

Data: what is fixed for an episode is one record of :data:`CONSTANTS` (numba unboxes a
one-element structured array in one argument; a tuple of 40 arrays would cost about 7 µs per
call); what a step changes is one record of :data:`STATE`; the MuJoCo arrays are passed as the
views the bindings return, and the kernels write ``ctrl`` in place.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, TypeVar, cast

import numba
import numpy as np
from numpy.typing import NDArray

from exo_rl.config.env import TERM_NAMES
from exo_rl.envs.physics import MIN_STRUT_HEIGHT_M
from exo_rl.gait.reference import GaitReference
from exo_rl.gait.series import FourierSeries
from exo_rl.names import JOINTS, MOTORISED_JOINTS, SIDES

N_LEG = len(SIDES) * len(JOINTS)  # leg joints, flat side-major [left hip, knee, ankle, right ...]
N_MOTOR = len(SIDES) * len(MOTORISED_JOINTS)  # exo motors [left hip, knee, right hip, knee]
# Position of each motor's joint among the leg joints.
MOTOR_JOINT = tuple(
    len(JOINTS) * s + JOINTS.index(j) for s in range(len(SIDES)) for j in MOTORISED_JOINTS
)
MAX_WARNINGS = 8  # room for the instability warnings watched (model.INSTABILITY_WARNINGS)
# Layout of the terms output of observe(): the reward, the weighted terms, the raw terms (both
# in rewards.TERM_NAMES order), the torque of each exo motor (N·m).
# The terms observe() computes, in its order: rewards.TERMS' (checked below).
KERNEL_TERMS = ("tracking_exp", "design_limit_l1", "design_limit_l2", "effort_l2", "action_rate_l2")
if KERNEL_TERMS != TERM_NAMES:
    raise ImportError(f"kernels compute {KERNEL_TERMS}, exo_rl.envs.rewards defines {TERM_NAMES}")
N_TERMS = len(KERNEL_TERMS)
TOTAL, WEIGHTED, RAW, TORQUE = 0, 1, 1 + N_TERMS, 1 + 2 * N_TERMS
TERMS_SIZE = TORQUE + N_MOTOR
# Status of a step (observe's return value; the detail is in STATE's "detail").
OK, WARNING, NON_FINITE, JOINT_STOP, COLLAPSE = 0, 1, 2, 3, 4

_i8, _f8 = np.int64, np.float64
CONSTANTS = np.dtype(
    [
        # Addresses in the model (MuJoCo ids and qpos/dof addresses).
        ("qpos", _i8, (N_LEG,)),
        ("dof", _i8, (N_LEG,)),
        ("joint", _i8, (N_LEG,)),
        ("sole_site", _i8, (2,)),
        ("hip_site", _i8, (2,)),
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
        ("exo_gear", _f8, (N_MOTOR,)),
        # The wearer.
        ("dt_s", _f8),
        ("period_s", _f8),
        ("lead_s", _f8, (N_LEG,)),
        ("healthy_kp", _f8, (N_LEG,)),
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
        ("peak_torque", _f8, (N_MOTOR,)),
        ("term_weight", _f8, (N_TERMS,)),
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
    ],
    align=True,
)
IntArray = NDArray[np.integer[Any]]
FloatArray = NDArray[np.float64]
Float32Array = NDArray[np.float32]
Records = NDArray[np.void]  # a one-record array of CONSTANTS or STATE
Record = Any  # one record inside a kernel (fields as attributes; numba types them)

_F = TypeVar("_F", bound=Callable[..., Any])


def _compiled(fn: _F) -> _F:
    """Numba's ``njit`` (cached on disk), typed for mypy as the function it compiles."""
    return cast(_F, numba.njit(cache=True)(fn))


def gait_coefficients(gait: GaitReference) -> FloatArray:
    """The gait as one row per leg joint: [ω, lag, a0, a_1..a_N, b_1..b_N].

    Rows are flat side-major (left hip, knee, ankle, right ...); the joint's angle at time t
    is the row's series at t - lag (lag T/2 on the left, as ``GaitReference.state``). A gait
    without an ankle series gets a zero row (the neutral ankle).
    """
    series: list[tuple[FourierSeries | None, float]] = []
    for side in SIDES:
        lag = 0.5 * gait.period_s if side == "left" else 0.0
        series += [(gait.hip, lag), (gait.knee, lag), (gait.ankle, lag)]
    order = max(s.order for s, _ in series if s is not None)
    rows = np.zeros((N_LEG, 3 + 2 * order))
    for k, (s, lag) in enumerate(series):
        rows[k, 0], rows[k, 1] = (gait.hip.omega if s is None else s.omega), lag
        if s is not None:
            rows[k, 2] = s.a0
            rows[k, 3 : 3 + s.order] = s.a
            rows[k, 3 + order : 3 + order + s.order] = s.b
    return rows


@_compiled
def _reference(gait: FloatArray, k: int, t: float) -> tuple[float, float]:
    """(angle, velocity) of leg joint ``k`` at time ``t`` from its row of ``gait``.

    The harmonics come from the angle-sum recurrence: one sine and one cosine per call.
    """
    omega = gait[k, 0]
    order = (gait.shape[1] - 3) // 2
    theta = omega * (t - gait[k, 1])
    c1, s1 = math.cos(theta), math.sin(theta)
    cn, sn = c1, s1
    q, qd = gait[k, 2], 0.0
    for n in range(1, order + 1):
        a, b = gait[k, 2 + n], gait[k, 2 + order + n]
        q += a * cn + b * sn
        qd += n * omega * (b * cn - a * sn)
        cn, sn = cn * c1 - sn * s1, sn * c1 + cn * s1
    return q, qd


@_compiled
def _foot_contacts(p: Record, sensordata: FloatArray, out: FloatArray) -> None:
    """out[side] = 1.0 where the foot's floor-contact sensor counts a contact, else 0.0."""
    for side in range(2):
        out[side] = 1.0 if sensordata[p.foot_floor_sensor[side]] > 0.0 else 0.0


@_compiled
def _support(
    p: Record,
    qfrc_bias: FloatArray,
    qfrc_passive: FloatArray,
    site_xpos: FloatArray,
    xanchor: FloatArray,
    xaxis: FloatArray,
    contacts: FloatArray,
    tau: FloatArray,
) -> None:
    """The support feedforward of each leg joint, N·m (Physics.support_torques).

    τ = bias - passive - J_soleᵀ F per leg joint; the hinge's column of the sole's Jacobian
    is axis × (sole - anchor).
    """
    for k in range(N_LEG):
        tau[k] = qfrc_bias[p.dof[k]] - qfrc_passive[p.dof[k]]
    n_stance = contacts[0] + contacts[1]
    if n_stance == 0.0 or p.carries_weight == 0:
        return
    share = p.supported_weight_n / n_stance
    for side in range(2):
        if contacts[side] == 0.0:
            continue
        sole, hip = site_xpos[p.sole_site[side]], site_xpos[p.hip_site[side]]
        fx = share * ((hip[0] - sole[0]) / max(hip[2] - sole[2], MIN_STRUT_HEIGHT_M))
        fz = share
        for j in range(3):
            k = 3 * side + j
            axis, anchor = xaxis[p.joint[k]], xanchor[p.joint[k]]
            rx, ry, rz = sole[0] - anchor[0], sole[1] - anchor[1], sole[2] - anchor[2]
            # F · (axis × r) with F = (fx, 0, fz).
            tau[k] -= fx * (axis[1] * rz - axis[2] * ry) + fz * (axis[0] * ry - axis[1] * rx)


@_compiled
def _resistance(p: Record, k: int, q: float, qd: float) -> float:
    """Spasticity and contracture torque of leg joint ``k`` (impairment.resistance_torques)."""
    tau = 0.0
    excess = abs(qd) - p.spasticity_threshold[k]
    stretching = p.spasticity_direction[k] * qd >= 0.0
    if p.spasticity_gain[k] > 0.0 and excess > 0.0 and stretching:
        tau -= math.copysign(p.spasticity_gain[k] * excess, qd)
    if q < p.rom_lo[k]:
        tau += p.rom_stiffness * (p.rom_lo[k] - q)
    elif q > p.rom_hi[k]:
        tau -= p.rom_stiffness * (q - p.rom_hi[k])
    return tau


@_compiled
def control(
    constants: Records,
    gait: FloatArray,
    state: Records,
    action: NDArray[np.floating[Any]],
    t: float,
    qpos: FloatArray,
    qvel: FloatArray,
    qfrc_bias: FloatArray,
    qfrc_passive: FloatArray,
    site_xpos: FloatArray,
    xanchor: FloatArray,
    xaxis: FloatArray,
    sensordata: FloatArray,
    warning_number: IntArray,
    ctrl: FloatArray,
) -> bool:
    """Writes the ctrl of one control step starting at time ``t`` (s); False on a NaN action.

    Reads the MjData arrays of the step's start state.

    The exo commands step towards the clipped action (rate-limited by ``max_delta``); the
    wearer's servo targets are u = q_ref + lead · q̇_ref + τ_support / kp_healthy at the
    step's middle, the reflex motors get the resistance torques in their ctrlrange
    (:class:`exo_rl.envs.wearer_control.Wearer`). Records the warning counters that :func:`observe`
    compares against.
    """
    p: Record = constants[0]
    s: Record = state[0]
    for i in range(p.n_actions):
        if not math.isfinite(action[i]):
            return False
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
    support = np.zeros(N_LEG)
    contacts = np.zeros(2)
    _foot_contacts(p, sensordata, contacts)
    _support(p, qfrc_bias, qfrc_passive, site_xpos, xanchor, xaxis, contacts, support)
    t_mid = t + 0.5 * p.dt_s
    for k in range(N_LEG):
        q_ref, qd_ref = _reference(gait, k, t_mid)
        ctrl[p.servo_actuator[k]] = q_ref + p.lead_s[k] * qd_ref + support[k] / p.healthy_kp[k]
        reflex = _resistance(p, k, qpos[p.qpos[k]], qvel[p.dof[k]])
        ctrl[p.reflex_actuator[k]] = min(max(reflex, p.reflex_lo[k]), p.reflex_hi[k])
    for w in range(p.n_warnings):
        s.warnings_before[w] = warning_number[p.warning[w]]
    return True


@_compiled
def _write_observation(
    p: Record,
    gait: FloatArray,
    lookahead: FloatArray,
    low: Float32Array,
    high: Float32Array,
    action: FloatArray,
    t: float,
    qpos: FloatArray,
    qvel: FloatArray,
    xpos: FloatArray,
    contacts: FloatArray,
    obs: Float32Array,
) -> None:
    """Writes the observation at time ``t`` into ``obs`` (float32, clipped into [low, high])."""
    values = np.zeros(obs.shape[0])
    for k in range(N_LEG):
        values[p.obs_angle + k] = qpos[p.qpos[k]]
        values[p.obs_velocity + k] = qvel[p.dof[k]]
    values[p.obs_pelvis_height] = xpos[p.pelvis_body, 2]
    if p.pelvis_tx_dof >= 0:
        values[p.obs_pelvis_velocity] = qvel[p.pelvis_tx_dof]
    if p.pelvis_tz_dof >= 0:
        values[p.obs_pelvis_velocity + 1] = qvel[p.pelvis_tz_dof]
    phase = 2.0 * math.pi * ((t / p.period_s) % 1.0)
    values[p.obs_phase], values[p.obs_phase + 1] = math.sin(phase), math.cos(phase)
    for i in range(lookahead.shape[0] + 1):
        ti = t if i == 0 else t + lookahead[i - 1]
        for m in range(N_MOTOR):
            values[p.obs_reference + N_MOTOR * i + m] = _reference(gait, MOTOR_JOINT[m], ti)[0]
    values[p.obs_contact], values[p.obs_contact + 1] = contacts[0], contacts[1]
    for i in range(p.n_actions):
        values[p.obs_action + i] = action[i]
    for i in range(obs.shape[0]):
        obs[i] = min(max(np.float32(values[i]), low[i]), high[i])


@_compiled
def first_observation(
    constants: Records,
    gait: FloatArray,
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
    _foot_contacts(p, sensordata, contacts)
    _write_observation(p, gait, lookahead, low, high, action, t, qpos, qvel, xpos, contacts, obs)


@_compiled
def observe(  # noqa: C901  (one loop per part, as in the definitions)
    constants: Records,
    gait: FloatArray,
    lookahead: FloatArray,
    low: Float32Array,
    high: Float32Array,
    state: Records,
    t: float,
    qpos: FloatArray,
    qvel: FloatArray,
    xpos: FloatArray,
    sensordata: FloatArray,
    actuator_force: FloatArray,
    warning_number: IntArray,
    obs: Float32Array,
    terms: FloatArray,
) -> int:
    """After the physics of a step: status, observation, reward terms (see the module doc).

    Returns the status: OK, WARNING (a new instability warning; ``detail`` its position in
    ``warning``) or NON_FINITE (then nothing is written), else the observation and
    ``terms`` are written and the status is JOINT_STOP (``detail`` the joint), COLLAPSE or OK.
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
    _foot_contacts(p, sensordata, contacts)
    _write_observation(p, gait, lookahead, low, high, s.action, t, qpos, qvel, xpos, contacts, obs)
    # Reward terms, each summed in index order (rewards.TERMS).
    weighted_sq = 0.0
    for m in range(N_MOTOR):
        err = qpos[p.qpos[MOTOR_JOINT[m]]] - _reference(gait, MOTOR_JOINT[m], t)[0]
        weighted_sq += p.joint_weight[m] * (err * err)
    for m in range(N_MOTOR):
        terms[TORQUE + m] = actuator_force[p.exo_actuator[m]] * p.exo_gear[m]
    limit_abs, limit_sq, effort_sq, rate_sq = 0.0, 0.0, 0.0, 0.0
    for i in range(p.n_actions):
        torque = terms[TORQUE + p.motor_of_action[i]]
        excess = abs(torque) - p.design_limit[i]
        excess = (excess if excess > 0.0 else 0.0) / p.design_limit[i]
        limit_abs += excess
        limit_sq += excess * excess
        ratio = torque / p.peak_torque[i]
        effort_sq += ratio * ratio
        delta = s.action[i] - s.previous_action[i]
        rate_sq += delta * delta
    terms[RAW] = math.exp(-(weighted_sq / p.joint_weight_sum) / p.sigma_sq)
    terms[RAW + 1] = limit_abs
    terms[RAW + 2] = limit_sq
    terms[RAW + 3] = effort_sq / p.n_actions
    terms[RAW + 4] = rate_sq / p.n_actions
    total = 0.0
    for j in range(N_TERMS):
        terms[WEIGHTED + j] = p.term_weight[j] * terms[RAW + j]
        total += terms[WEIGHTED + j]
    terms[TOTAL] = total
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


def new_constants() -> NDArray[np.void]:
    """A zeroed one-record array of :data:`CONSTANTS` (the env fills it by field name)."""
    return np.zeros(1, CONSTANTS)


def new_state() -> NDArray[np.void]:
    """A zeroed one-record array of :data:`STATE`."""
    return np.zeros(1, STATE)
