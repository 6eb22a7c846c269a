"""The wearer's support synergy: the joint torques that hold the body up on the feet.

Without a feedforward that carries the body weight, a PD servo of physiological bandwidth
cannot carry stance (the model's stability sweep shows the collapse). The wearer's controller
(:mod:`exo_rl.envs.wearer_control`) adds :func:`support_torques` to its servo targets: the joint
torque that balances gravity with the body weight (less the harness) carried by the feet on
the floor, an anti-gravity support synergy.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from exo_rl.envs.compiled import Record, compiled
from exo_rl.names import HALF_CYCLE, N_LEG

FloatArray = NDArray[np.float64]
# Floor of the hip's height above the sole in the strut direction, m: keeps the support
# force finite if a collapsing leg folds flat.
MIN_STRUT_HEIGHT_M = 0.2


@compiled
def own_phase(p: Record, t: float, side: int) -> float:
    """Foot ``side``'s own phase of the reference gait at gait time ``t``, in [0, 1).

    ``t`` is the wearer's gait time (:func:`exo_rl.envs.reference.gait_time`). The left foot
    runs half a cycle after the right.
    """
    lag = HALF_CYCLE if side == 0 else 0.0
    period: float = p.period_s
    return (t / period - lag) % 1.0


@compiled
def stance_share(phase: float, toe_off_phase: float) -> float:
    """The fraction of the supported weight on a leg at ``phase`` of its own cycle.

    1 in single stance, 0 in swing, linear over the two double supports: rising from 0 at
    heel strike to 1 at the other leg's toe-off (phase ``toe_off_phase - 0.5``), falling from
    1 at the other leg's heel strike (0.5) to 0 at toe-off. The two legs' shares add up to 1.
    """
    if phase >= toe_off_phase:
        return 0.0
    double = toe_off_phase - HALF_CYCLE
    rising = min(max(phase / double, 0.0), 1.0)
    falling = min(max((toe_off_phase - phase) / double, 0.0), 1.0)
    return min(rising, falling)


@compiled
def centre_of_pressure(
    p: Record, t: float, site_xpos: FloatArray, geom_xpos: FloatArray, cop: FloatArray
) -> None:
    """Writes where the support force of each foot acts at time ``t`` into ``cop`` (2, 3).

    ``sole`` (``p.rolling_cop`` 0): the foot's sole site, a fixed point under the ankle.
    ``rolling``: the centre of pressure of walking rolls from the heel to the toes over
    stance (the heel, ankle and forefoot rockers: Perry & Burnfield, *Gait Analysis*, 2nd
    ed., 2010, ch. 3). It runs on the line under the foot's heel and toe contact spheres
    (their lowest points), from under the heel at the foot's reference heel strike to under
    the toes at its reference toe-off, linear in the foot's own phase of the reference gait
    (the left foot half a cycle after the right), and stays under the toes in swing.
    """
    for side in range(2):
        if p.rolling_cop == 0:
            for j in range(3):
                cop[side, j] = site_xpos[p.sole_site[side], j]
            continue
        s = min(own_phase(p, t, side) / p.toe_off_phase, 1.0)
        heel, toe = geom_xpos[p.foot_geom[2 * side]], geom_xpos[p.foot_geom[2 * side + 1]]
        for j in range(3):
            cop[side, j] = heel[j] + s * (toe[j] - heel[j])
        cop[side, 2] -= p.contact_radius


@compiled
def support_torques(
    p: Record,
    t: float,
    qfrc_bias: FloatArray,
    qfrc_passive: FloatArray,
    cop: FloatArray,
    site_xpos: FloatArray,
    xanchor: FloatArray,
    xaxis: FloatArray,
    contacts: FloatArray,
    tau: FloatArray,
) -> None:
    """Writes the support torque of each leg joint into ``tau``, N·m, flat side-major.

    Each foot on the floor carries a share W of the supported body weight (less the harness):
    all of it alone; with the other foot on the floor too, half (``weight_share: equal``) or
    its :func:`stance_share` of the two at time ``t`` (``phase``). W acts as a force F at its
    centre of pressure ``cop`` (:func:`centre_of_pressure`) along the line from there to its
    hip (the leg as a strut, as the ground reaction force of walking points roughly at the
    hip), so that its vertical part is W. The torques are τ = c(q, q̇) + g(q) - τ_passive -
    J_copᵀ F over the leg joints: the generalised gravity and velocity forces less the passive
    ones (the exoskeleton's ankle spring and damper, the harness's lift; a wearer used to the
    device counters them), minus that of these forces. No leg joint moves both feet, and the
    column of a hinge in the cop's Jacobian is axis × (cop - anchor). Suspended
    (``carries_weight`` 0), only the first part.

    Args:
        p: the episode's record of :data:`exo_rl.envs.records.CONSTANTS` (the leg's dofs,
            joints and hip sites, ``carries_weight``, ``supported_weight_n``, the gait's period
            and toe-off, ``phase_share``).
        t: the wearer's gait time, s (for the phase shares).
        qfrc_bias: MjData's qfrc_bias.
        qfrc_passive: its qfrc_passive.
        cop: each foot's centre of pressure (left, right), world frame, shape (2, 3).
        site_xpos: its site_xpos.
        xanchor: its xanchor.
        xaxis: its xaxis.
        contacts: 1.0 where a foot is on the floor (left, right), shape (2,).
        tau: receives the torques, shape (6,).
    """
    for k in range(N_LEG):
        tau[k] = qfrc_bias[p.dof[k]] - qfrc_passive[p.dof[k]]
    n_stance = contacts[0] + contacts[1]
    if n_stance == 0.0 or p.carries_weight == 0:
        return
    weights = np.ones(2)
    if p.phase_share == 1 and n_stance == 2.0:
        for side in range(2):
            weights[side] = stance_share(own_phase(p, t, side), p.toe_off_phase)
        if weights[0] + weights[1] == 0.0:  # not in a walk's reference: halves
            weights[:] = 1.0
    for side in range(2):
        if contacts[side] == 0.0:
            continue
        others = weights[1 - side] * contacts[1 - side]
        share = p.supported_weight_n * weights[side] / (weights[side] + others)
        at, hip = cop[side], site_xpos[p.hip_site[side]]
        fx = share * ((hip[0] - at[0]) / max(hip[2] - at[2], MIN_STRUT_HEIGHT_M))
        fz = share
        for j in range(3):
            k = 3 * side + j
            axis, anchor = xaxis[p.joint[k]], xanchor[p.joint[k]]
            rx, ry, rz = at[0] - anchor[0], at[1] - anchor[1], at[2] - anchor[2]
            # F · (axis × r) with F = (fx, 0, fz).
            tau[k] -= fx * (axis[1] * rz - axis[2] * ry) + fz * (axis[0] * ry - axis[1] * rx)
