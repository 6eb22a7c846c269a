"""The wearer's own effort and the exoskeleton's share of it, from a recorded episode (numpy).

Assistance as rehabilitation needs it gives what the impaired leg lacks and leaves the rest to
the wearer: these numbers tell a device that helps from one that takes over. They read the
wearer's servo torques (:attr:`~exo_rl.evaluation.record.EpisodeRecord.wearer_torque_nm`,
the muscles of :mod:`exo_rl.envs.wearer_control`) beside the exoskeleton's, over the analysed
window of :mod:`exo_rl.evaluation.metrics`; ``<joint>`` is hip, knee or ankle::

    legs.<side>.effort.<joint>.rms_torque_nm       RMS of the wearer's servo torque, N·m
    legs.<side>.effort.<joint>.positive_work_j     Σ max(τ_wearer · q̇, 0) dt, J
    legs.<side>.effort.<joint>.positive_power_w    that work over the window's time, W
    legs.<side>.effort.<joint>.capacity_used       RMS torque / capacity (strength × the
                                                   healthy peak: what the joint can give)
    legs.<side>.effort.<joint>.peak_capacity_used  max |τ_wearer| / capacity
    legs.<side>.effort.rms_torque_nm               the leg's: √(Σ over joints of RMS²), N·m
    legs.<side>.effort.positive_work_j             Σ over joints, J
    legs.<side>.effort.positive_power_w            Σ over joints, W
    legs.<side>.<motor>.exo_share.<phase>          ∫|τ_exo| / ∫(|τ_exo| + |τ_wearer|) over
                                                   that phase's samples (all, stance, swing):
                                                   0 the wearer does it all, 1 the device
    legs.<side>.exo_share.<phase>                  the leg's: the same sums over both motorised
                                                   joints (hip and knee), so the joint with
                                                   the larger torques weighs more

The spasticity and contracture torques (``resistance_torque_nm``) are not the wearer's effort
(they resist it) and are left out of the share's denominator. How much the healthy leg's effort
changes against no assistance compares two policies on the same seeds: the report does it
(:mod:`exo_rl.evaluation.comparison`).
"""

from __future__ import annotations

import math

import numpy as np

from exo_rl.evaluation.cycles import BoolArray
from exo_rl.evaluation.record import EpisodeRecord, FloatArray
from exo_rl.evaluation.reductions import mean, ratio, rms
from exo_rl.names import JOINTS, MOTORISED_JOINTS

PHASES = ("all", "stance", "swing")  # of exo_share


def share(exo_nm: FloatArray, wearer_nm: FloatArray) -> float:
    """The exoskeleton's share of the active joint torque, ∫|τ_exo| / ∫(|τ_exo| + |τ_wearer|).

    NaN without samples or without any torque.
    """
    device = float(np.sum(np.abs(exo_nm)))
    return ratio(device, device + float(np.sum(np.abs(wearer_nm))))


def _joint_effort(record: EpisodeRecord, i: int, j: int, window: BoolArray) -> dict[str, float]:
    tau = record.wearer_torque_nm[window, i, j]
    capacity = float(record.wearer_capacity_nm[i, j])
    power = tau * record.qd[window, i, j]
    positive = np.maximum(power, 0.0)
    return {
        "rms_torque_nm": rms(tau),
        "positive_work_j": float(np.sum(positive)) * record.dt_s,
        "positive_power_w": mean(positive),
        "capacity_used": ratio(rms(tau), capacity),
        "peak_capacity_used": ratio(float(np.max(np.abs(tau))), capacity) if tau.size else math.nan,
    }


def leg_effort(record: EpisodeRecord, i: int, window: BoolArray) -> dict[str, object]:
    """``legs.<side>.effort`` of leg ``i`` (module docstring) over the samples of ``window``."""
    joints: dict[str, dict[str, float]] = {
        joint: _joint_effort(record, i, j, window) for j, joint in enumerate(JOINTS)
    }
    rms_values = [joints[joint]["rms_torque_nm"] for joint in JOINTS]
    return {
        **joints,
        "rms_torque_nm": math.sqrt(sum(x * x for x in rms_values)),
        "positive_work_j": sum(joints[joint]["positive_work_j"] for joint in JOINTS),
        "positive_power_w": sum(joints[joint]["positive_power_w"] for joint in JOINTS),
    }


def exo_shares(
    record: EpisodeRecord, i: int, window: BoolArray, stance: BoolArray
) -> tuple[dict[str, dict[str, float]], dict[str, float]]:
    """Leg ``i``'s shares: ``<motor>.exo_share.<phase>`` by motor, and the leg's ``exo_share``.

    The leg's sums both motorised joints' torques before dividing (module docstring).
    """
    phases = {"all": window, "stance": window & stance, "swing": window & ~stance}
    joints: list[int | slice] = [*range(len(MOTORISED_JOINTS)), slice(0, len(MOTORISED_JOINTS))]
    by_phase = [
        {
            phase: share(record.exo_torque_nm[mask, i, j], record.wearer_torque_nm[mask, i, j])
            for phase, mask in phases.items()
        }
        for j in joints
    ]
    return dict(zip(MOTORISED_JOINTS, by_phase[:-1], strict=True)), by_phase[-1]
