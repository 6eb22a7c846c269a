"""Reward terms of the assist task: named compiled functions, weighted by config by name.

Every term is >= 0 and dimensionless; the reward is Σ weight[name] · term[name]
(:func:`combine`), so penalties take negative weights (:class:`exo_rl.config.env.RewardConfig`).
The environment reports each weighted term as ``info["reward_<name>"]`` and each raw term as
``info["raw_<name>"]``; the weighted terms add up to the reward exactly.

These functions are the definitions, and they are what runs: the environment's step
(:func:`exo_rl.envs.kernels.observe`) calls each of them, compiled (:mod:`exo_rl.envs.compiled`),
on the angles, torques and actions of the step. The arrays over the exoskeleton's motors hold
the actuated ones only, in action order.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from exo_rl.config.reward import TERM_NAMES
from exo_rl.envs.compiled import compiled

FloatArray = NDArray[np.float64]


@compiled
def tracking_exp(
    q: FloatArray, q_ref: FloatArray, weight: FloatArray, weight_sum: float, sigma_sq: float
) -> float:
    """exp(-Σ w_j e_j² / (σ² Σ w_j)): 1 on the reference, 1/e at an RMS error of σ. In (0, 1].

    Args:
        q: hip and knee angles of both legs, rad, shape (4,) (left hip, left knee, right ...).
        q_ref: the reference angles, rad, shape (4,).
        weight: weight w_j of each angle's error (the impaired leg's are larger), shape (4,).
        weight_sum: Σ w_j.
        sigma_sq: σ², the squared kernel width, rad².
    """
    weighted_sq = 0.0
    for j in range(q.shape[0]):
        err = q[j] - q_ref[j]
        weighted_sq += weight[j] * (err * err)
    return math.exp(-(weighted_sq / weight_sum) / sigma_sq)


@compiled
def _relative_excess(torque: float, limit: float) -> float:
    """max(0, |τ| - limit) / limit."""
    excess = abs(torque) - limit
    return (excess if excess > 0.0 else 0.0) / limit


@compiled
def design_limit_l1(torque: FloatArray, design_limit: FloatArray) -> float:
    """Σ max(0, |τ| - limit) / limit: zero within the design limits, linear beyond. >= 0.

    Unlike :func:`design_limit_l2` its slope does not vanish at the limit, so that a policy
    gains nothing by riding just above it.

    Args:
        torque: torque each motor delivers, N·m, shape (k,).
        design_limit: the torques above which it counts, N·m, shape (k,): the design limits
            (60 / 40 N·m by default) less the reward's ``limit_headroom``.
    """
    total = 0.0
    for i in range(torque.shape[0]):
        total += _relative_excess(torque[i], design_limit[i])
    return total


@compiled
def design_limit_l2(torque: FloatArray, design_limit: FloatArray) -> float:
    """Σ (max(0, |τ| - limit) / limit)²: zero within the design limits, growing beyond. >= 0.

    Args:
        torque: torque each motor delivers, N·m, shape (k,).
        design_limit: the torques above which it counts (as in :func:`design_limit_l1`), N·m.
    """
    total = 0.0
    for i in range(torque.shape[0]):
        excess = _relative_excess(torque[i], design_limit[i])
        total += excess * excess
    return total


@compiled
def effort_l2(torque: FloatArray, peak_torque: FloatArray) -> float:
    """Mean (τ / peak)²: exoskeleton effort, 0 when idle, 1 at full peak on every motor.

    Args:
        torque: torque each motor delivers, N·m, shape (k,).
        peak_torque: their hardware peaks, N·m, shape (k,).
    """
    n: int = torque.shape[0]
    total = 0.0
    for i in range(n):
        ratio = torque[i] / peak_torque[i]
        total += ratio * ratio
    return total / n


@compiled
def action_rate_l2(action: FloatArray, previous_action: FloatArray) -> float:
    """Mean (a_t - a_{t-1})²: smoothness of the exoskeleton command, in [0, 4].

    Args:
        action: normalised action of this step, shape (k,).
        previous_action: that of the previous step, shape (k,).
    """
    n: int = action.shape[0]
    total = 0.0
    for i in range(n):
        delta = action[i] - previous_action[i]
        total += delta * delta
    return total / n


@compiled
def unused_capacity_l1(
    torque: FloatArray,
    peak_torque: FloatArray,
    wearer_torque: FloatArray,
    capacity: FloatArray,
) -> float:
    """Mean |τ_exo| / peak × (1 - |τ_wearer| / capacity)₊: help the wearer did not need. In [0, 1].

    Assist as needed: the device's torque counts in proportion to the share of the joint's own
    capacity (strength × healthy peak) the wearer leaves unused at that moment, so that it
    costs nothing where the wearer's servo is at its limit and most where the wearer is
    idle and the device does the work.

    Args:
        torque: torque each actuated motor delivers, N·m, shape (k,).
        peak_torque: their hardware peaks, N·m, shape (k,).
        wearer_torque: the wearer's servo torque at each motor's joint, N·m, shape (k,).
        capacity: what that servo can give, N·m, shape (k,).
    """
    n: int = torque.shape[0]
    total = 0.0
    for i in range(n):
        used = abs(wearer_torque[i]) / capacity[i]
        unused = 1.0 - used if used < 1.0 else 0.0
        total += abs(torque[i]) / peak_torque[i] * unused
    return total / n


@compiled
def healthy_harm_l2(error: FloatArray, band: FloatArray, healthy: FloatArray) -> float:
    """Mean over the healthy leg's joints of (max(|e| - band, 0) / band)². >= 0.

    Do no harm: the healthy leg's tracking error beyond what it shows unassisted (``band``,
    the reward's ``do_no_harm_band_deg``) costs, quadratically in units of that band.

    Args:
        error: q - q_ref at each motor's joint, rad, shape (4,) [left hip, knee, right ...].
        band: the error allowed at each, rad, shape (4,).
        healthy: 1.0 at the healthy leg's joints, 0.0 at the impaired leg's, shape (4,).
    """
    total, count = 0.0, 0.0
    for j in range(error.shape[0]):
        if healthy[j] > 0.0:
            excess = abs(error[j]) - band[j]
            if excess > 0.0:
                total += (excess / band[j]) ** 2
            count += 1.0
    return total / count if count > 0.0 else 0.0


@compiled
def toe_clearance_l1(toe_height: FloatArray, mid_swing: FloatArray, margin: float) -> float:
    """Σ over the legs in mid-swing of (1 - h / margin)₊: a toe passing low over the floor. >= 0.

    A swing foot's toes catching the floor is how the wearers of this model fall (every fall
    of the held-out suite follows a toe touching the floor in mid-swing; README, "The
    device's view"), and a trip is the commonest fall after stroke. The term costs nothing
    while the toe stays ``margin`` above the floor, 1 at a toe on the floor, linearly in
    between (a little more where the toe presses into it).

    Args:
        toe_height: height of each foot's toe (the lowest point of its contact sphere) above
            the floor, m, shape (2,) [left, right].
        mid_swing: 1.0 for a leg in the middle of its reference swing
            (:data:`exo_rl.names.MID_SWING` of the time from toe-off to heel strike), else
            0.0, shape (2,).
        margin: the clearance that costs nothing, m (the reward's
            ``toe_clearance_margin_mm``).
    """
    total = 0.0
    for side in range(toe_height.shape[0]):
        if mid_swing[side] > 0.0:
            short = 1.0 - toe_height[side] / margin
            if short > 0.0:
                total += short
    return total


@compiled
def toe_clearance_l2(toe_height: FloatArray, mid_swing: FloatArray, margin: float) -> float:
    """Σ over the legs in mid-swing of ((1 - h / margin)₊)²: a toe passing low, squared. >= 0.

    :func:`toe_clearance_l1`'s shortfall squared. At weight 1.5 w it pays for a millimetre of
    lift what the linear term at weight w pays, where the toe passes at 2/3 of the margin (10
    mm of 15), and more the lower the toe passes (at 4 mm of 15, 2.2 times as much): a wearer
    whose reference leaves the toe little room is paid more for each millimetre of lift than
    one whose reference clears the floor, where the linear term pays all wearers alike.

    Args:
        toe_height: height of each foot's toe above the floor, m, shape (2,) [left, right].
        mid_swing: 1.0 for a leg in the middle of its reference swing, else 0.0, shape (2,).
        margin: the clearance that costs nothing, m (the reward's
            ``toe_clearance_margin_mm``, shared with :func:`toe_clearance_l1`).
    """
    total = 0.0
    for side in range(toe_height.shape[0]):
        if mid_swing[side] > 0.0:
            short = 1.0 - toe_height[side] / margin
            if short > 0.0:
                total += short * short
    return total


@compiled
def combine(raw: FloatArray, weight: FloatArray, weighted: FloatArray) -> float:
    """The reward: writes weighted[j] = weight[j] · raw[j] and returns their sum.

    The sum runs in term order, so that it equals the weighted terms added up in that order
    exactly.

    Args:
        raw: the raw terms in :data:`TERMS` order.
        weight: their weights (0 for a term that does not count).
        weighted: receives the weighted terms.
    """
    total = 0.0
    for j in range(raw.shape[0]):
        weighted[j] = weight[j] * raw[j]
        total += weighted[j]
    return total


TERMS: dict[str, Callable[..., float]] = {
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
if tuple(TERMS) != TERM_NAMES:
    raise ImportError(f"exo_rl.envs.rewards defines {tuple(TERMS)}, the config weighs {TERM_NAMES}")
