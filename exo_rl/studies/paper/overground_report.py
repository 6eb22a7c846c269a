"""Section 7 of the paper report: the wearer's own overground walk beside the OpenSim trial.

Not in the paper (its Adams runs hold the waist and drive the joints); exo_rl's env has the
wearer walk on its own, and issue 13 sets how closely that walk must look like the trial's:
the healthy wearer, overground, no harness, no exoskeleton torque
(:func:`exo_rl.studies.ground_reaction.measure`), v0's dynamics beside v1's.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from exo_rl.config.env import EnvConfig
from exo_rl.config.versions import VERSION_DEFAULTS
from exo_rl.evaluation.document import Table
from exo_rl.studies.ground_reaction import Measured, measure, plot_reactions

WALK_S = 8.0  # simulated walk, s (the first 2 s left out)
FIGURE = "ground_reactions.png"
# (figure key, what it is, issue 13's goal), per foot where the key has a {side}.
ROWS = (
    ("{side}_vertical_rms_bw", "vertical reaction, RMS from the trial's, {side} (BW)", "≤ 0.15"),
    ("{side}_vertical_peak_bw", "vertical peak, {side} (BW)", "≤ 1.3"),
    ("{side}_braking_peak_bw", "anterior: braking peak, {side} (BW)", "< 0"),
    ("{side}_propulsion_peak_bw", "anterior: propulsion peak, {side} (BW)", "> 0"),
    ("pelvis_speed_variation", "pelvis forward speed, ± of its mean over a stride", "≤ 0.10"),
    ("max_penetration_mm", "deepest foot penetration (mm)", ""),
    ("hip_peak_torque_ratio", "contact walk's peak hip torque / the trial's", "≤ 1.5"),
    ("knee_peak_torque_ratio", "contact walk's peak knee torque / the trial's", ""),
)


def _rows(by_version: Mapping[int, Measured]) -> list[list[str]]:
    out = []
    for key, label, goal in ROWS:
        for side in ("left", "right") if "{side}" in key else ("",):
            name = key.format(side=side)
            values = [f"{m.figures[name]:.3f}" for m in by_version.values()]
            out.append([label.format(side=side), goal, *values])
    return out


def overground_section(figures: Path, data_dir: Path | None) -> str:
    """The healthy wearer's overground walk against the trial, every env version."""
    title = "## 7. The wearer's own walk overground, beside the OpenSim trial"
    if data_dir is None:
        return f"{title}\n\nNo OpenSim trial found: the comparison needs its ground reactions."
    by_version: dict[int, Measured] = {
        v: measure(EnvConfig(version=v), data_dir, WALK_S) for v in VERSION_DEFAULTS
    }
    latest = max(by_version)
    plot_reactions(by_version[latest].walk, by_version[latest].trial, figures / FIGURE)
    trial = by_version[latest].figures
    header = ["figure", "goal", *(f"v{v}" for v in by_version)]
    return "\n\n".join(
        [
            title,
            "The default wearer (v0's and v1's dynamics: `exo_rl.config.versions`), healthy, "
            f"uncapped, overground without a harness and without exoskeleton torque, walks "
            f"{WALK_S:g} s with its controller at every physics step; its cycles start at the "
            "reference's heel strikes, the first 2 s left out; forces are the feet's contacts "
            "(`mj_contactForce`), in body weights. The trial's inverse-dynamics peaks: hip "
            f"{trial['trial_hip_peak_torque_nm']:.1f} N·m, knee "
            f"{trial['trial_knee_peak_torque_nm']:.1f} N·m. Goals are issue 13's. "
            "One version alone: `python -m exo_rl.studies.ground_reaction` (v1, "
            "`configs/base.yaml`) or `--config configs/v0.yaml`.",
            Table.of(header, _rows(by_version), markup="markdown").markdown(),
            f"![v{latest}'s ground reactions beside the trial's](figures/{FIGURE})",
            f"v{latest}'s vertical and anterior reactions of each foot over its cycle (mean ± "
            "SD), the trial's dashed; the pelvis's forward speed over the right foot's cycle.",
        ]
    )
