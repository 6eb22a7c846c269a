"""Sections 3 and 4 of the paper report: the swing leg's torques and the trial's own check.

Section 3: the two-link swing leg's torques along the gait (the paper's section 3.1, Fig. 12),
for every anthropometric table and refit order; section 4: the same torques beside OpenSim's
inverse dynamics of the trial.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from exo_rl.body.anthropometry import PAPER_WEARER, TABLES, WearerBody, segment_parameters
from exo_rl.body.exo import DEFAULT_EXO, ExoskeletonFitError, check_fits_exoskeleton
from exo_rl.evaluation.document import Table
from exo_rl.gait.reference import load_gait
from exo_rl.robot.dynamics import gait_torques
from exo_rl.studies.paper.analysis import (
    ID_FILE,
    PAPER_STANCE_RANGES_NM,
    PAPER_SWING_LIMITS_NM,
    OrderRow,
    TorqueRow,
    order_rows,
    paper_model_leg,
    torque_rows,
    trial_id_rows,
)

SENSITIVITY_ORDERS = (4, 5, 6, 7, 8)

FIGURE_DPI = 120
PERCENT = 100.0


def _leg_markdown(wearer: WearerBody) -> str:
    legs = {"human": paper_model_leg(wearer, None), "human+exo": paper_model_leg(wearer)}
    fields = ("m1", "l1", "lc1", "i1", "m2", "lc2", "i2")
    units = ("kg", "m", "m", "kg·m²", "kg", "m", "kg·m²")
    body = [
        [f"{f} ({u})", *(f"{getattr(leg, f):.4f}" for leg in legs.values())]
        for f, u in zip(fields, units, strict=True)
    ]
    return Table.of(["TwoLinkLeg", *legs], body, markup="markdown").markdown()


def _torque_markdown(rows: Sequence[TorqueRow]) -> str:
    body = [
        [
            r.gait,
            r.equations,
            r.load,
            f"{r.swing_peak_nm[0]:.1f}",
            f"{r.swing_peak_nm[1]:.1f}",
            f"{r.stance_peak_nm[0]:.1f}",
            f"{r.stance_peak_nm[1]:.1f}",
            "yes" if r.within_limits else "**no**",
        ]
        for r in rows
    ]
    hip, knee = PAPER_SWING_LIMITS_NM["hip"], PAPER_SWING_LIMITS_NM["knee"]
    return Table.of(
        [
            "gait",
            "equations",
            "load",
            "swing hip (N·m)",
            "swing knee (N·m)",
            "stance hip (N·m)",
            "stance knee (N·m)",
            f"swing ≤ {hip:.0f} / {knee:.0f} N·m",
        ],
        body,
        markup="markdown",
    ).markdown()


def _table_sensitivity_markdown() -> str:
    gait = load_gait()
    body = []
    for table in TABLES:
        wearer = WearerBody(PAPER_WEARER.height_m, PAPER_WEARER.mass_kg, PAPER_WEARER.sex, table)
        try:
            check_fits_exoskeleton(wearer)
            fits = "yes"
        except ExoskeletonFitError as err:
            fits = f"no: {str(err).split(':', 1)[1].split('(pass')[0].strip()}"
        seg = segment_parameters(wearer)
        peaks = [
            gait_torques(paper_model_leg(wearer, exo, check_fit=False), gait).peak_abs("swing")
            for exo in (None, DEFAULT_EXO)
        ]
        body.append(
            [
                table,
                f"{1000 * seg.thigh.length_m:.0f} / {1000 * seg.shank.length_m:.0f}",
                fits,
                *(f"{p[0]:.1f} / {p[1]:.1f}" for p in peaks),
            ]
        )
    return Table.of(
        [
            "table",
            "thigh / shank (mm)",
            "fits Table 1",
            "swing peaks, human (N·m)",
            "swing peaks, human+exo (N·m)",
        ],
        body,
        markup="markdown",
    ).markdown()


def _order_markdown(rows: Sequence[OrderRow]) -> str:
    body = [
        [
            str(r.order),
            f"{r.rmse_deg[0]:.3f} / {r.rmse_deg[1]:.3f}",
            f"{r.swing_peak_nm[0]:.1f} / {r.swing_peak_nm[1]:.1f}",
        ]
        for r in rows
    ]
    return Table.of(
        ["refit order", "RMSE hip / knee (°)", "swing peaks hip / knee (N·m)"],
        body,
        markup="markdown",
    ).markdown()


def torque_section(figures: Path, data_dir: Path | None) -> str:
    """Swing and stance torque peaks of the paper's wearer along both gaits."""
    rows = torque_rows(PAPER_WEARER)
    _plot_torques(rows, figures / "swing_leg_torques.png")
    w = PAPER_WEARER
    stance_hip, stance_knee = PAPER_STANCE_RANGES_NM["hip"], PAPER_STANCE_RANGES_NM["knee"]
    return "\n\n".join(
        [
            "## 3. Dynamics: the two-link swing leg along the gait (section 3.1, Fig. 12)",
            f"The paper's wearer: {w.mass_kg} kg, {w.height_m} m, segments from the "
            f"`{w.table}` table (GB/T 17245-2004, the paper's source, is not public); the "
            "exoskeleton links are exo_rl's defaults (`exo_rl.body.exo.ExoLinks`).",
            _leg_markdown(w),
            "Peak |torque| over swing and over stance of one cycle. The two-link model is the "
            "free swing leg: its stance values are the torque the leg would need with the "
            "foot off the floor, not the loaded stance torques of the paper's Adams run "
            f"(hip {stance_hip[0]:.0f}..{stance_hip[1]:.0f} N·m, knee "
            f"{stance_knee[0]:.0f}..{stance_knee[1]:.0f} N·m, with ground contact).",
            _torque_markdown(rows),
            "The same for every anthropometric table (refit gait, corrected equations), "
            "hip / knee:",
            _table_sensitivity_markdown(),
            *_order_part(data_dir),
            "![swing-leg torques](figures/swing_leg_torques.png)",
        ]
    )


def trial_id_section(data_dir: Path | None) -> str:
    """The swing torques of the trial by OpenSim's inverse dynamics beside exo_rl's models."""
    title = "## 4. Check: the trial's own inverse dynamics"
    if data_dir is None or not (data_dir / ID_FILE).is_file():
        return f"{title}\n\n> `{ID_FILE}` not found: this check is skipped."
    rows = trial_id_rows(data_dir, PAPER_WEARER)
    body = [
        [
            r.label,
            f"{r.swing_peak_nm[0]:.1f} / {r.swing_peak_nm[1]:.1f}",
            ""
            if r.rms_vs_opensim_nm is None
            else f"{r.rms_vs_opensim_nm[0]:.1f} / {r.rms_vs_opensim_nm[1]:.1f}",
        ]
        for r in rows
    ]
    paper_model, last = rows[1].swing_peak_nm, rows[-1].swing_peak_nm
    return "\n\n".join(
        [
            title,
            "OpenSim's inverse dynamics of the same trial gives the right leg's hip and knee "
            "moments; over the trial's swing samples they are compared with the two-link leg "
            f"of the paper's wearer (human segments only). The paper's model (hip fixed in "
            f"space, pelvis upright) asks {paper_model[0]:.1f} / {paper_model[1]:.1f} N·m; "
            "adding the trial's pelvis tilt and pelvis translation and smoothing the angles "
            f"before differentiating brings it to {last[0]:.1f} / {last[1]:.1f} N·m. The "
            "paper's model is the conservative end of these estimates for this trial: how much "
            "of it a motor must deliver depends on pelvis motion and on how the measured angles "
            "are smoothed (OpenSim's own filter is not recorded in the file).",
            Table.of(
                ["method", "swing peak hip / knee (N·m)", "RMS diff. from OpenSim (N·m)"],
                body,
                markup="markdown",
            ).markdown(),
        ]
    )


def _order_part(data_dir: Path | None) -> list[str]:
    if data_dir is None:
        return []
    rows = order_rows(data_dir, PAPER_WEARER, SENSITIVITY_ORDERS)
    hip = [r.swing_peak_nm[0] for r in rows]
    knee = [r.swing_peak_nm[1] for r in rows]
    return [
        "And for shared-ω refits of other orders (wearer + exoskeleton, corrected equations). "
        "A torque needs the second derivative of the angle, which weighs harmonic n by "
        f"n²ω²: over orders {rows[0].order}-{rows[-1].order} the swing peaks range over "
        f"{min(hip):.1f}-{max(hip):.1f} N·m (hip) and {min(knee):.1f}-{max(knee):.1f} N·m "
        "(knee) while the angles change by tenths of a degree, so a motor-sizing margin "
        "should cover the choice of fit.",
        _order_markdown(rows),
    ]


def _plot_torques(rows: Sequence[TorqueRow], path: Path) -> None:
    gaits = list(dict.fromkeys(r.gait for r in rows))
    fig, axes = plt.subplots(2, len(gaits), figsize=(5 * len(gaits), 6.5), sharex=True)
    styles = {"corrected": "-", "paper": "--"}
    colours = {"human": "tab:blue", "human+exo": "tab:red"}
    for col, gait in enumerate(gaits):
        for r in (r for r in rows if r.gait == gait):
            for j in range(2):
                axes[j, col].plot(
                    PERCENT * r.curves.phase,
                    r.curves.tau_nm[:, j],
                    styles[r.equations],
                    color=colours[r.load],
                    lw=1.2,
                    label=f"{r.load}, {r.equations} eqs.",
                )
        toe_off = PERCENT * load_gait(gait).toe_off_phase
        for j, joint in enumerate(("hip", "knee")):
            ax = axes[j, col]
            limit = PAPER_SWING_LIMITS_NM[joint]
            ax.axvspan(0.0, toe_off, color="0.92", zorder=0)
            for sign in (-1.0, 1.0):
                ax.axhline(sign * limit, color="k", lw=0.8, ls=":")
            ax.set(title=f"{gait} gait: {joint}", ylabel=f"{joint} flexor torque (N·m)")
            ax.grid(alpha=0.3)
        axes[1, col].set_xlabel("gait cycle (%)")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(
        "Two-link swing leg, paper's wearer: stance shaded, the paper's 60 / 40 N·m dotted",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=FIGURE_DPI)
    plt.close(fig)
