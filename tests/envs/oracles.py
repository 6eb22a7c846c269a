"""Independent numpy definitions of the environment's compiled step functions (test oracles).

The environment runs one compiled definition of each step computation (the table in
``exo_rl/envs/kernels.py``); these are second, separately written definitions that the tests
hold them against: numpy on named inputs where the compiled functions loop over addresses,
MuJoCo's own functions where it has them (``mj_applyFT`` for the support feedforward; the
contact list for the feet's contacts is read in ``test_kernels.py``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from exo_rl import names
from exo_rl.body.impairment import ROM_STIFFNESS_NM_PER_RAD, JointImpairment
from exo_rl.config.env import NeuralConfig
from exo_rl.envs.observations import ObservationLayout
from exo_rl.envs.physics import Physics
from exo_rl.envs.support import MIN_STRUT_HEIGHT_M
from exo_rl.envs.wearer_control import WearerController
from exo_rl.gait.reference import GaitReference
from exo_rl.names import JOINTS, SIDES
from exo_rl.sim.pose import reference_angles

FloatArray = NDArray[np.float64]
Float32Array = NDArray[np.float32]
_X, _Z = 0, 2  # components of a world position: anterior, superior (the sagittal plane)


# --- reward (exo_rl.envs.rewards) ---------------------------------------------------------


@dataclass(frozen=True)
class RewardInputs:
    """What the terms see at one policy step (SI units, clinical signs).

    Attributes:
        q: hip and knee angles of both legs, rad, shape (4,) (left hip, left knee, right ...).
        q_ref: the reference angles, rad, shape (4,).
        joint_weights: weight of each angle's error (the impaired leg's are larger), shape (4,).
        tracking_sigma_rad: kernel width of :func:`tracking_exp`, rad.
        exo_torque_nm: torque the exoskeleton motors deliver, N·m, shape (k,).
        design_limit_nm: their design limits (60 / 40 N·m by default), shape (k,).
        peak_torque_nm: their hardware peaks, shape (k,).
        action: normalised action of this step, shape (k,).
        previous_action: that of the previous step, shape (k,).
        wearer_torque_nm: the wearer's servo torque at each motor's joint, shape (k,).
        capacity_nm: what those servos can give, shape (k,).
        harm_band_rad: the healthy leg's allowed error at each of the 4 joints, shape (4,).
        healthy: 1.0 at the healthy leg's 4 joints, else 0.0, shape (4,).
        toe_height_m: each foot's toe above the floor (left, right), m, shape (2,).
        mid_swing: 1.0 for a leg in the middle of its reference swing, else 0.0, shape (2,).
        clearance_margin_m: the toe clearance that costs nothing, m.
    """

    q: FloatArray
    q_ref: FloatArray
    joint_weights: FloatArray
    tracking_sigma_rad: float
    exo_torque_nm: FloatArray
    design_limit_nm: FloatArray
    peak_torque_nm: FloatArray
    action: FloatArray
    previous_action: FloatArray
    wearer_torque_nm: FloatArray
    capacity_nm: FloatArray
    harm_band_rad: FloatArray
    healthy: FloatArray
    toe_height_m: FloatArray
    mid_swing: FloatArray
    clearance_margin_m: float


def tracking_exp(x: RewardInputs) -> float:
    """exp(-Σ w_j e_j² / (σ² Σ w_j)): 1 on the reference, 1/e at an RMS error of σ. In (0, 1]."""
    err = x.q - x.q_ref
    mean_sq = float(np.dot(x.joint_weights, err * err) / np.sum(x.joint_weights))
    return math.exp(-mean_sq / x.tracking_sigma_rad**2)


def design_limit_l1(x: RewardInputs) -> float:
    """Σ max(0, |τ| - limit) / limit: zero within the design limits, linear beyond. >= 0."""
    excess = np.maximum(np.abs(x.exo_torque_nm) - x.design_limit_nm, 0.0) / x.design_limit_nm
    return float(np.sum(excess))


def design_limit_l2(x: RewardInputs) -> float:
    """Σ (max(0, |τ| - limit) / limit)²: zero within the design limits, growing beyond. >= 0."""
    excess = np.maximum(np.abs(x.exo_torque_nm) - x.design_limit_nm, 0.0) / x.design_limit_nm
    return float(np.dot(excess, excess))


def effort_l2(x: RewardInputs) -> float:
    """Mean (τ / peak)²: exoskeleton effort, 0 when idle, 1 at full peak on every motor."""
    ratio = x.exo_torque_nm / x.peak_torque_nm
    return float(np.dot(ratio, ratio) / ratio.size)


def action_rate_l2(x: RewardInputs) -> float:
    """Mean (a_t - a_{t-1})²: smoothness of the exoskeleton command, in [0, 4]."""
    delta = x.action - x.previous_action
    return float(np.dot(delta, delta) / delta.size)


def unused_capacity_l1(x: RewardInputs) -> float:
    """Mean |τ_exo| / peak × (1 - |τ_wearer| / capacity), the last clipped at 0."""
    unused = np.clip(1.0 - np.abs(x.wearer_torque_nm) / x.capacity_nm, 0.0, None)
    return float(np.mean(np.abs(x.exo_torque_nm) / x.peak_torque_nm * unused))


def healthy_harm_l2(x: RewardInputs) -> float:
    """Mean over the healthy joints of (max(|e| - band, 0) / band)²."""
    healthy = x.healthy > 0.0
    if not np.any(healthy):
        return 0.0
    excess = np.maximum(np.abs(x.q - x.q_ref) - x.harm_band_rad, 0.0) / x.harm_band_rad
    return float(np.mean(excess[healthy] ** 2))


def toe_clearance_l1(x: RewardInputs) -> float:
    """Σ over the legs in mid-swing of (1 - toe height / margin), the negative parts left out."""
    short = np.clip(1.0 - x.toe_height_m / x.clearance_margin_m, 0.0, None)
    return float(np.sum(short[x.mid_swing > 0.0]))


def toe_clearance_l2(x: RewardInputs) -> float:
    """Σ over the legs in mid-swing of (1 - toe height / margin)², the negative parts left out."""
    short = np.clip(1.0 - x.toe_height_m / x.clearance_margin_m, 0.0, None)
    return float(np.sum(short[x.mid_swing > 0.0] ** 2))


TERMS: dict[str, Callable[[RewardInputs], float]] = {
    "tracking_exp": tracking_exp,
    "design_limit_l1": design_limit_l1,
    "design_limit_l2": design_limit_l2,
    "effort_l2": effort_l2,
    "action_rate_l2": action_rate_l2,
    "unused_capacity_l1": unused_capacity_l1,
    "healthy_harm_l2": healthy_harm_l2,
    "toe_clearance_l1": toe_clearance_l1,
    "toe_clearance_l2": toe_clearance_l2,
}


def compute_terms(x: RewardInputs) -> dict[str, float]:
    """Every raw term by name."""
    return {name: term(x) for name, term in TERMS.items()}


def combine(
    terms: Mapping[str, float], weights: Mapping[str, float]
) -> tuple[float, dict[str, float]]:
    """The reward and its weighted terms (terms without a weight count 0)."""
    weighted = {name: weights.get(name, 0.0) * value for name, value in terms.items()}
    total = 0.0
    for value in weighted.values():
        total += value
    return total, weighted


# --- observation (exo_rl.envs.observations) -----------------------------------------------


def build_observation(layout: ObservationLayout, parts: Mapping[str, FloatArray]) -> Float32Array:
    """Concatenates the parts in layout order and clips them into the bounds (float32)."""
    if parts.keys() != layout.slices.keys():
        missing = set(layout.slices) - set(parts)
        extra = set(parts) - set(layout.slices)
        raise ValueError(f"observation parts differ: missing {missing}, unexpected {extra}")
    flat = np.concatenate([np.ravel(parts[name]) for name in layout.slices]).astype(np.float32)
    if flat.size != layout.size:
        raise ValueError(f"observation has {flat.size} values, layout expects {layout.size}")
    return np.clip(flat, layout.low, layout.high)


# --- wearer (exo_rl.envs.wearer_control, exo_rl.envs.support) -----------------------------


def resistance_torque(impairment: JointImpairment, q: float, qd: float) -> float:
    """Spasticity and contracture torque of one joint, N·m (clinical sign, flexion positive)."""
    tau = 0.0
    excess = abs(qd) - impairment.spasticity_threshold_rad_s
    stretching = impairment.spasticity_direction * qd >= 0.0
    if impairment.spasticity_nm_s_per_rad > 0.0 and excess > 0.0 and stretching:
        tau -= math.copysign(impairment.spasticity_nm_s_per_rad * excess, qd)
    if impairment.rom_rad is not None:
        lo, hi = impairment.rom_rad
        if q < lo:
            tau += ROM_STIFFNESS_NM_PER_RAD * (lo - q)
        elif q > hi:
            tau -= ROM_STIFFNESS_NM_PER_RAD * (q - hi)
    return tau


def floored_reference(
    q: FloatArray, qd: FloatArray, floor: float, width: float
) -> tuple[FloatArray, FloatArray]:
    """The reference bent onto ``floor`` (rad): floor + w ln(1 + e^z), q̇ e^z / (1 + e^z)."""
    z = (np.asarray(q) - floor) / width
    return floor + width * np.logaddexp(0.0, z), np.asarray(qd) * np.exp(z - np.logaddexp(0.0, z))


def gait_time(clock: FloatArray, period_s: float, t: float) -> tuple[float, float, float, float]:
    """(τ, dτ/dt, a, da/dt) of the wearer's strides ``clock`` (rows start, time, amplitude).

    τ runs one nominal period per stride, a blends a stride's amplitude to the next's.
    """
    if len(clock) == 0:
        return t, 1.0, 1.0, 0.0
    for i, (start, stride, amplitude) in enumerate(clock):
        if start <= t < start + stride:
            following = clock[i + 1][2] if i + 1 < len(clock) else amplitude
            u = (t - start) / stride
            tau = period_s * i + period_s * u
            return (
                tau,
                period_s / stride,
                amplitude + (following - amplitude) * u,
                (following - amplitude) / stride,
            )
    end = clock[-1][0] + clock[-1][1]
    assert t >= end
    return period_s * len(clock) + t - end, 1.0, clock[-1][2], 0.0


def reference(
    gait: GaitReference, clock: FloatArray, t: float, neural: NeuralConfig | None = None
) -> tuple[FloatArray, FloatArray]:
    """Reference (q, qd) (2, 3) as the wearer aims at it: GaitReference at τ of its clock,
    scaled about the means of its series by the amplitude, velocities by the chain rule, the
    knee floored by ``neural``'s floor (None: no floor)."""
    tau, rate, a, a_rate = gait_time(clock, gait.period_s, t)
    q, qd = reference_angles(gait, tau)
    mean = np.array([gait.hip.a0, gait.knee.a0, 0.0 if gait.ankle is None else gait.ankle.a0])
    q, qd = mean + a * (q - mean), a * qd * rate + a_rate * (q - mean)
    if neural is not None and neural.knee_floor_deg is not None:
        knee = JOINTS.index("knee")
        q[:, knee], qd[:, knee] = floored_reference(
            q[:, knee],
            qd[:, knee],
            math.radians(neural.knee_floor_deg),
            math.radians(neural.knee_floor_width_deg),
        )
    return q, qd


def wearer_command(
    wearer: WearerController,
    t: float,
    q: FloatArray,
    qd: FloatArray,
    support_nm: FloatArray,
    neural: NeuralConfig,
) -> tuple[FloatArray, FloatArray]:
    """Servo targets (rad) and reflex torques (N·m) at time ``t``, arrays (2, 3) [side, joint].

    ``q``, ``qd`` and ``support_nm`` are the joint angles, velocities and support torques,
    shape (2, 3); ``neural`` the config's (its knee floor).
    """
    q_ref, qd_ref = reference(wearer.gait, wearer.clock, t, neural)
    target = q_ref + wearer.servo_lead_s * qd_ref + np.asarray(support_nm) / wearer.healthy_kp
    reflex = np.array(
        [
            [
                resistance_torque(wearer.impairment.joint(side, joint), q[i, j], qd[i, j])
                for j, joint in enumerate(JOINTS)
            ]
            for i, side in enumerate(SIDES)
        ]
    )
    return target, reflex


def centre_of_pressure(physics: Physics, t: float) -> FloatArray:
    """Each foot's centre of pressure (2, 3): its sole site, or rolling from under the heel
    sphere at the foot's reference heel strike to under the toe sphere at its toe-off."""
    d = physics.data
    if physics.cfg.support.centre_of_pressure == "sole":
        return np.asarray(d.site_xpos[physics.sole_sites])
    gait, out = physics.gait, np.empty((2, 3))
    for side in range(2):
        own = float(gait.phase(t)) - (0.5 if side == 0 else 0.0)
        s = min((own % 1.0) / gait.toe_off_phase, 1.0)
        heel, toe = (d.geom_xpos[g] for g in physics.index.foot_geom[side])
        radius = physics.model.geom_size[physics.index.foot_geom[side, 0], 0]
        out[side] = heel + s * (toe - heel) - np.array([0.0, 0.0, radius])
    return out


def support_shares(physics: Physics, contacts: FloatArray, t: float) -> FloatArray:
    """Each foot's share of the supported weight, N, (2,): all of it on a foot alone; two feet
    halves, or (``weight_share: phase``) by the reference phase over double support."""
    weight, on = physics.supported_weight_n, np.ravel(contacts) > 0.0
    if on.sum() < 2 or physics.cfg.support.weight_share == "equal":
        return np.where(on, weight / max(on.sum(), 1), 0.0)
    gait = physics.gait
    own = np.mod(float(gait.phase(t)) - np.array([0.5, 0.0]), 1.0)
    double = gait.toe_off_phase - 0.5
    rising, falling = own / double, (gait.toe_off_phase - own) / double
    w = np.where(own < gait.toe_off_phase, np.clip(np.minimum(rising, falling), 0.0, 1.0), 0.0)
    return weight * w / w.sum() if w.sum() > 0 else np.full(2, weight / 2)


def support_by_applyft(
    physics: Physics, contacts: FloatArray, cop: FloatArray, t: float
) -> FloatArray:
    """The support feedforward, N·m, shape (2, 3), with MuJoCo's mj_applyFT for J_copᵀ F."""
    model, d, dof = physics.model, physics.data, physics.index.dof
    tau = d.qfrc_bias[dof] - d.qfrc_passive[dof]
    stance = np.flatnonzero(np.ravel(contacts))
    if stance.size == 0 or physics.index.mode == "suspended":
        return np.asarray(tau)
    shares = support_shares(physics, contacts, t)
    qfrc = np.zeros(model.nv)  # Σ J_soleᵀ F over the feet on the floor
    for side in stance:
        sole = cop[side]
        strut = d.site_xpos[physics.hip_sites[side]] - sole
        force = shares[side] * np.array([strut[_X] / max(strut[_Z], MIN_STRUT_HEIGHT_M), 0.0, 1.0])
        body = int(model.site_bodyid[physics.sole_sites[side]])
        mujoco.mj_applyFT(model, d, force, np.zeros(3), sole, body, qfrc)
    return np.asarray(tau - qfrc[dof])


def exo_torques(physics: Physics) -> NDArray[np.float64]:
    """Torques the exoskeleton motors deliver, N·m, shape (2, 2) [side, (hip, knee)].

    A motor's actuator_force is gain · ctrl in actuator space; its joint torque is gear ·
    actuator_force (the exo motors' gear is their hardware peak, N·m).
    """
    motors = physics.index.exo_actuator
    return np.asarray(physics.data.actuator_force[motors] * physics.model.actuator_gear[motors, 0])


def servo_torques(physics: Physics) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The wearer's servo torques and their limits, N·m, each shape (2, 2) [side, (hip, knee)].

    Looked up by actuator name: gear · actuator_force, and the force range's upper bound.
    """
    torque, limit = np.zeros((2, 2)), np.zeros((2, 2))
    for s, side in enumerate(names.SIDES):
        for j, joint in enumerate(names.MOTORISED_JOINTS):
            name = names.human_actuator_name(side, joint)
            actuator = physics.model.actuator(name)
            torque[s, j] = physics.data.actuator(name).force[0] * actuator.gear[0]
            limit[s, j] = actuator.forcerange[1]
    return torque, limit
