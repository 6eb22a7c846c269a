"""Section 1 of the paper report: the worked kinematics examples of the paper's section 2.3."""

from __future__ import annotations

import numpy as np

from exo_rl.evaluation.document import Table
from exo_rl.studies.paper.analysis import (
    EXAMPLE_LENGTHS_M,
    FK_EXAMPLE_PAPER,
    IK_EXAMPLE_PAPER_THETA,
    kinematics_examples,
)


def _deg(x: float) -> str:
    return f"{np.rad2deg(x):.4f}"


def kinematics_section() -> str:
    """Section 2.3's FK and IK worked examples, paper beside exo_rl."""
    k = kinematics_examples()
    fk = k.fk_pose
    fk_rows = [
        ["x (m)", f"{FK_EXAMPLE_PAPER[0]:.4f}", f"{fk[0, 3]:.4f}", f"{fk[0, 3]:.4f}"],
        ["y (m)", f"{FK_EXAMPLE_PAPER[1]:.4f}", f"{fk[1, 3]:.4f}", f"{k.fk_printed_eq2_y:.4f}"],
        [
            "foot angle (°)",
            _deg(FK_EXAMPLE_PAPER[2]),
            _deg(float(np.arctan2(fk[1, 0], fk[0, 0]))),
            _deg(float(np.arctan2(fk[1, 0], fk[0, 0]))),
        ],
    ]
    ik_rows = [
        [
            f"θ{i + 1} (°)",
            _deg(IK_EXAMPLE_PAPER_THETA[i]),
            _deg(k.ik_theta[i]),
            _deg(k.ik_eq6_printed_phi[i]),
            _deg(k.ik_eq6_consistent_phi[i]),
        ]
        for i in range(3)
    ]
    l1, l2, l3 = (v * 1000 for v in EXAMPLE_LENGTHS_M)
    return "\n\n".join(
        [
            "## 1. Kinematics: the worked examples of section 2.3",
            f"l1 = {l1:.0f} mm, l2 = {l2:.0f} mm, l3 = {l3:.0f} mm. "
            "Forward kinematics of θ = (90°, 0°, 30°):",
            Table.of(
                ["quantity", "paper", "exo_rl", "eq. 2 as printed"], fk_rows, markup="markdown"
            ).markdown(),
            "Inverse kinematics of the foot at (0.6867, 0.6725) m: exo_rl with the foot angle "
            "φ = 60° that the paper's own solution implies (positive knee branch); eq. 6 as "
            "printed, with the printed φ = 90° and with φ = 60°:",
            Table.of(
                ["angle", "paper", "exo_rl (φ = 60°)", "eq. 6, φ = 90°", "eq. 6, φ = 60°"],
                ik_rows,
                markup="markdown",
            ).markdown(),
            "Eq. 2 as printed drops l3 from y (NOTES item 1); the printed IK pose is not a "
            "rotation and φ = π/2 contradicts the solution (item 2); eq. 6 measures θ1 from "
            "another axis and misses θ1 by 30° even with the right φ (item 3). exo_rl's "
            "inverse is exact on both knee branches (tests: round trip to 1e-14 m).",
        ]
    )
