"""The paper analysis: Ning et al. 2025's numbers beside exo_rl's (``python -m exo_rl.paper``)."""

from exo_rl.paper.analysis import (
    PAPER_SWING_LIMITS_NM,
    GaitFitRow,
    KinematicsExamples,
    TorqueRow,
    gait_fit_rows,
    kinematics_examples,
    torque_rows,
)

__all__ = [
    "PAPER_SWING_LIMITS_NM",
    "GaitFitRow",
    "KinematicsExamples",
    "TorqueRow",
    "gait_fit_rows",
    "kinematics_examples",
    "torque_rows",
]
