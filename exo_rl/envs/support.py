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
from exo_rl.names import N_LEG

FloatArray = NDArray[np.float64]
# Floor of the hip's height above the sole in the strut direction, m: keeps the support
# force finite if a collapsing leg folds flat.
MIN_STRUT_HEIGHT_M = 0.2


@compiled
def support_torques(
    p: Record,
    qfrc_bias: FloatArray,
    qfrc_passive: FloatArray,
    site_xpos: FloatArray,
    xanchor: FloatArray,
    xaxis: FloatArray,
    contacts: FloatArray,
    tau: FloatArray,
) -> None:
    """Writes the support torque of each leg joint into ``tau``, N·m, flat side-major.

    Each foot on the floor carries an equal share W of the supported body weight (less the
    harness) as a force F along the line from its sole to its hip (the leg as a strut, as the
    ground reaction force of walking points roughly at the hip), so that its vertical part is
    W. The torques are τ = c(q, q̇) + g(q) - τ_passive - J_soleᵀ F over the leg joints: the
    generalised gravity and velocity forces less the passive ones (the exoskeleton's ankle
    spring and damper, the harness's lift; a wearer used to the device counters them), minus
    that of these forces. No leg joint moves both feet, and the column of a hinge in the sole's
    Jacobian is axis × (sole - anchor). Suspended (``carries_weight`` 0), only the first part.

    Args:
        p: the episode's record of :data:`exo_rl.envs.kernels.CONSTANTS` (the leg's dofs,
            joints and sites, ``carries_weight``, ``supported_weight_n``).
        qfrc_bias: MjData's qfrc_bias.
        qfrc_passive: its qfrc_passive.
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
