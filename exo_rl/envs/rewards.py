"""Reward terms of the assist task: named pure functions, weighted by config under the same names.

Every term is >= 0 and dimensionless; the reward is Σ weight[name] · term[name], so penalties
take negative weights (:class:`exo_rl.config.env.RewardConfig`). The environment reports each
weighted term as ``info["reward_<name>"]`` and each raw term as ``info["raw_<name>"]``; the
weighted terms add up to the reward exactly.

The named functions are the definitions. The environment's step computes all of them and the
reward at once, compiled (:func:`exo_rl.envs.kernels.observe`); a test asserts that it gives
the same values.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from exo_rl.config.env import TERM_NAMES

FloatArray = NDArray[np.float64]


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


def tracking_exp(x: RewardInputs) -> float:
    """exp(-Σ w_j e_j² / (σ² Σ w_j)): 1 on the reference, 1/e at an RMS error of σ. In (0, 1]."""
    err = x.q - x.q_ref
    mean_sq = float(np.dot(x.joint_weights, err * err) / np.sum(x.joint_weights))
    return math.exp(-mean_sq / x.tracking_sigma_rad**2)


def design_limit_l1(x: RewardInputs) -> float:
    """Σ max(0, |τ| - limit) / limit: zero within the design limits, linear beyond. >= 0.

    Unlike :func:`design_limit_l2` its slope does not vanish at the limit, so that a policy
    gains nothing by riding just above it.
    """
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


TERMS: dict[str, Callable[[RewardInputs], float]] = {
    "tracking_exp": tracking_exp,
    "design_limit_l1": design_limit_l1,
    "design_limit_l2": design_limit_l2,
    "effort_l2": effort_l2,
    "action_rate_l2": action_rate_l2,
}
if tuple(TERMS) != TERM_NAMES:
    raise ImportError(f"exo_rl.envs.rewards defines {tuple(TERMS)}, the config weighs {TERM_NAMES}")


def compute_terms(x: RewardInputs) -> dict[str, float]:
    """Every raw term by name."""
    return {name: term(x) for name, term in TERMS.items()}


def combine(
    terms: Mapping[str, float], weights: Mapping[str, float]
) -> tuple[float, dict[str, float]]:
    """The reward and its weighted terms (terms without a weight count 0).

    Returns:
        (total, weighted) with total == sum(weighted.values()) exactly (same summation order).
    """
    weighted = {name: weights.get(name, 0.0) * value for name, value in terms.items()}
    total = 0.0
    for value in weighted.values():
        total += value
    return total, weighted
