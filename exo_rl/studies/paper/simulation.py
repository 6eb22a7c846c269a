"""The paper's Adams runs redone in MuJoCo (:mod:`exo_rl.studies.driven`): report section 5.

The unloaded run (section 3.2.1, Fig. 12): the exoskeleton's links alone, the left leg fixed, the
right leg's hip and knee driven along the gait for 2.5 s, the drive torque compared with the
Lagrange torques of the same links. MuJoCo gives it twice: the stiff drive (the Adams method)
and, since this run prescribes every coordinate, ``mj_inverse`` along the reference.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from numpy.typing import NDArray

from exo_rl.body.anthropometry import PAPER_WEARER
from exo_rl.body.exo import exo_links
from exo_rl.config.env import EnvConfig, GaitConfig, SupportConfig, WearerConfig
from exo_rl.evaluation.document import Table
from exo_rl.gait.reference import PRESETS
from exo_rl.names import SIDES
from exo_rl.robot.dynamics import inverse_dynamics, paper_inverse_dynamics
from exo_rl.robot.kinematics import clinical_from_dh, dh_from_clinical
from exo_rl.robot.legs import exo_only_leg
from exo_rl.studies.driven.model import DriveSettings
from exo_rl.studies.driven.run import DrivenCase, drive, inverse_along_reference

FloatArray = NDArray[np.float64]

PAPER_WEARER_CONFIG = WearerConfig(
    height_m=PAPER_WEARER.height_m,
    mass_kg=PAPER_WEARER.mass_kg,
    sex=PAPER_WEARER.sex,
    table=PAPER_WEARER.table,
)
UNLOADED_DRIVE = DriveSettings(load="exo", ankle="locked", fixed_side="left")
UNLOADED_DURATION_S = 2.5  # the paper's simulated time (section 3.2)
# The drive starts on the reference with no error, so it needs a few milliseconds to build the
# torque (the start-up spike, reported apart); the comparison starts at this time.
DRIVE_SETTLE_S = 0.3
FIGURE_DPI = 120
PERCENT = 100.0
RIGHT = SIDES.index("right")


@dataclass(frozen=True)
class UnloadedRow:
    """The unloaded run along one gait, torques of the right (driven) leg, (hip, knee).

    Attributes:
        gait: gait preset.
        lagrange_peak_nm: peak |τ| of exo_rl.robot.dynamics (corrected equations), N·m.
        printed_peak_nm: peak |τ| of eqs. 19-20 as printed (COMs on the link axes), N·m.
        inverse_max_diff_nm: largest |mj_inverse - Lagrange| along the reference, N·m.
        drive_rms_nm: RMS of drive torque - Lagrange after the settling time, N·m.
        drive_max_nm: largest |drive torque - Lagrange| there, N·m.
        startup_max_nm: largest |drive torque - Lagrange| before the settling time, N·m.
        tracking_deg: largest |q - q_ref| of the drive, deg.
        phase: gait phase of the last full cycle's samples (for the figure).
        drive_nm: drive torque there, (N, 2).
        lagrange_nm: Lagrange torque there, (N, 2).
        printed_nm: eqs. 19-20 as printed there, (N, 2).
    """

    gait: str
    lagrange_peak_nm: tuple[float, float]
    printed_peak_nm: tuple[float, float]
    inverse_max_diff_nm: tuple[float, float]
    drive_rms_nm: tuple[float, float]
    drive_max_nm: tuple[float, float]
    startup_max_nm: tuple[float, float]
    tracking_deg: tuple[float, float]
    phase: FloatArray
    drive_nm: FloatArray
    lagrange_nm: FloatArray
    printed_nm: FloatArray


def _pair(x: FloatArray) -> tuple[float, float]:
    return float(x[0]), float(x[1])


def unloaded_rows() -> list[UnloadedRow]:
    """The unloaded run of the paper's wearer's exoskeleton along each gait preset."""
    rows = []
    for preset in PRESETS:
        cfg = EnvConfig(
            wearer=PAPER_WEARER_CONFIG,
            support=SupportConfig(mode="suspended"),
            gait=GaitConfig(preset=preset),
        )
        case = DrivenCase(cfg, UNLOADED_DRIVE, start_s=0.0, duration_s=UNLOADED_DURATION_S)
        run = drive(case)
        gait = case.reference()
        ref = gait.state(run.time_s, "right")
        q, qd, qdd = (dh_from_clinical(x[:, 0], x[:, 1])[:, :2] for x in (ref.q, ref.qd, ref.qdd))
        links = exo_links(cfg.exo)
        exact_leg = exo_only_leg(PAPER_WEARER, links)
        axis_leg = exo_only_leg(PAPER_WEARER, links, com_offsets=False)
        lagrange = clinical_from_dh(inverse_dynamics(exact_leg, q, qd, qdd))
        printed = clinical_from_dh(paper_inverse_dynamics(axis_leg, q, qd, qdd))
        inverse = inverse_along_reference(case, run.time_s)[:, RIGHT]
        steady = run.time_s >= DRIVE_SETTLE_S
        err = run.torque_nm[steady, RIGHT] - lagrange[steady]
        last = run.time_s >= run.time_s[-1] - gait.period_s
        rows.append(
            UnloadedRow(
                gait=preset,
                lagrange_peak_nm=_pair(np.abs(lagrange).max(axis=0)),
                printed_peak_nm=_pair(np.abs(printed).max(axis=0)),
                inverse_max_diff_nm=_pair(np.abs(inverse - lagrange).max(axis=0)),
                drive_rms_nm=_pair(np.sqrt(np.mean(err**2, axis=0))),
                drive_max_nm=_pair(np.abs(err).max(axis=0)),
                startup_max_nm=_pair(
                    np.abs(run.torque_nm[~steady, RIGHT] - lagrange[~steady]).max(axis=0)
                ),
                tracking_deg=_pair(run.tracking_error_deg[RIGHT]),
                phase=gait.phase(run.time_s[last]),
                drive_nm=run.torque_nm[last, RIGHT],
                lagrange_nm=lagrange[last],
                printed_nm=printed[last],
            )
        )
    return rows


def _plot_unloaded(rows: list[UnloadedRow], path: Path) -> None:
    fig, axes = plt.subplots(2, len(rows), figsize=(5 * len(rows), 6.5), sharex=True)
    for col, r in enumerate(rows):
        order = np.argsort(r.phase)
        x = PERCENT * r.phase[order]
        for j, joint in enumerate(("hip", "knee")):
            ax = axes[j, col]
            ax.plot(x, r.drive_nm[order, j], color="tab:red", lw=2.0, label="MuJoCo, driven")
            ax.plot(x, r.lagrange_nm[order, j], "k--", lw=1.0, label="Lagrange (corrected)")
            ax.plot(x, r.printed_nm[order, j], ":", color="tab:blue", lw=1.2,
                    label="eqs. 19-20 as printed")  # fmt: skip
            ax.set(title=f"{r.gait} gait: right {joint}", ylabel=f"{joint} flexor torque (N·m)")
            ax.grid(alpha=0.3)
        axes[1, col].set_xlabel("gait cycle of the driven right leg (%)")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(
        "Unloaded run (paper Fig. 12): exoskeleton links only, left leg fixed, last cycle",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=FIGURE_DPI)
    plt.close(fig)


def _peak_change(r: UnloadedRow) -> str:
    (hip, knee), (hip_ref, knee_ref) = r.printed_peak_nm, r.lagrange_peak_nm
    return (
        f"{PERCENT * (hip / hip_ref - 1.0):+.0f} % / {PERCENT * (knee / knee_ref - 1.0):+.0f} % "
        f"({r.gait})"
    )


def _nm(pair: tuple[float, float], digits: int = 1) -> str:
    return f"{pair[0]:.{digits}f} / {pair[1]:.{digits}f}"


def unloaded_section(figures: Path) -> str:
    """Section 5: the unloaded run in MuJoCo beside exo_rl.robot.dynamics (the paper's Fig. 12)."""
    rows = unloaded_rows()
    _plot_unloaded(rows, figures / "unloaded_run.png")
    d = UNLOADED_DRIVE
    table = Table.of(
        [
            "gait",
            "Lagrange peak",
            "eqs. 19-20 printed peak",
            "mj_inverse - Lagrange, max",
            "drive - Lagrange, RMS",
            "drive - Lagrange, max",
            f"start-up spike (< {DRIVE_SETTLE_S} s)",
            "drive lag (°)",
        ],
        [
            [
                r.gait,
                _nm(r.lagrange_peak_nm),
                _nm(r.printed_peak_nm),
                f"{max(r.inverse_max_diff_nm):.1e}",
                _nm(r.drive_rms_nm, 2),
                _nm(r.drive_max_nm, 2),
                _nm(r.startup_max_nm),
                _nm(r.tracking_deg, 4),
            ]
            for r in rows
        ],
        markup="markdown",
    ).markdown()
    return "\n\n".join(
        [
            "## 5. MuJoCo: the unloaded run (section 3.2.1, Fig. 12)",
            "As in the paper's Adams run: the exoskeleton's links alone (exo_rl's default "
            "`ExoLinks`, lengths of the paper's wearer), the waist fixed, the left leg held at "
            "its neutral pose, the right hip and knee driven along the gait for "
            f"{UNLOADED_DURATION_S} s, the ankle locked (the two-link model's rigid shank + "
            f"foot). The drive is a stiff PD law, {d.stiffness_nm_per_rad:.0e} N·m/rad and "
            f"{d.damping_nm_s_per_rad:g} N·m·s/rad at a {d.timestep_s * 1e3:g} ms step "
            "(`exo_rl.studies.driven`); its torque is compared from "
            f"{DRIVE_SETTLE_S} s on. `mj_inverse` along the reference is MuJoCo's exact "
            "torque of the same motion. Torques of the right leg in N·m, hip / knee:",
            table,
            "MuJoCo's rigid-body dynamics and exo_rl's Lagrange equations agree to rounding "
            "error, and the driven run (the Adams method) agrees with both within "
            f"{max(max(r.drive_rms_nm) for r in rows):.2f} N·m RMS "
            f"({max(max(r.drive_max_nm) for r in rows):.2f} N·m at worst). A driven "
            "simulation of these links therefore reproduces the corrected theory; the "
            "deviations of the paper's Fig. 12, which it puts down to joint friction, cannot "
            "come from the method itself. The printed equations (misprints 4-5) move the "
            "peaks by " + ", ".join(_peak_change(r) for r in rows) + " (hip / knee).",
            "![unloaded run](figures/unloaded_run.png)",
        ]
    )
