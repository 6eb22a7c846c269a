"""Markdown and figures of the paper analysis (``python -m exo_rl.studies.paper``)."""

from __future__ import annotations

import platform
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib

from exo_rl.body.anthropometry import PAPER_WEARER, TABLES, WearerBody, segment_parameters
from exo_rl.body.exo import DEFAULT_EXO, ExoskeletonFitError, check_fits_exoskeleton

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from exo_rl.evaluation.document import md_table
from exo_rl.gait.fitting import PAPER_TABLE4
from exo_rl.gait.reference import load_gait, load_refit_data
from exo_rl.gait.refit import HIP_COLUMN, IK_FILE, KNEE_COLUMN
from exo_rl.gait.storage import read_storage
from exo_rl.gait.table4 import TableRow, fit_rows
from exo_rl.robot.dynamics import gait_torques
from exo_rl.studies.paper.analysis import (
    EXAMPLE_LENGTHS_M,
    FK_EXAMPLE_PAPER,
    ID_FILE,
    IK_EXAMPLE_PAPER_THETA,
    PAPER_STANCE_RANGES_NM,
    PAPER_SWING_LIMITS_NM,
    SAMPLES_PER_CYCLE,
    GaitFitRow,
    OrderRow,
    TorqueRow,
    TrialCurves,
    gait_fit_rows,
    kinematics_examples,
    order_rows,
    paper_model_leg,
    read_trial,
    torque_rows,
    trial_id_rows,
)
from exo_rl.studies.paper.loaded_report import loaded_section
from exo_rl.studies.paper.simulation import unloaded_section

SENSITIVITY_ORDERS = (4, 5, 6, 7, 8)

FIGURE_DPI = 120
PERCENT = 100.0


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
            md_table(["quantity", "paper", "exo_rl", "eq. 2 as printed"], fk_rows),
            "Inverse kinematics of the foot at (0.6867, 0.6725) m: exo_rl with the foot angle "
            "φ = 60° that the paper's own solution implies (positive knee branch); eq. 6 as "
            "printed, with the printed φ = 90° and with φ = 60°:",
            md_table(
                ["angle", "paper", "exo_rl (φ = 60°)", "eq. 6, φ = 90°", "eq. 6, φ = 60°"],
                ik_rows,
            ),
            "Eq. 2 as printed drops l3 from y (NOTES item 1); the printed IK pose is not a "
            "rotation and φ = π/2 contradicts the solution (item 2); eq. 6 measures θ1 from "
            "another axis and misses θ1 by 30° even with the right φ (item 3). exo_rl's "
            "inverse is exact on both knee branches (tests: round trip to 1e-14 m).",
        ]
    )


def _fit_markdown(rows: Sequence[TableRow], shared: Sequence[TableRow]) -> str:
    body = []
    for r in [*rows, *shared]:
        label = f"{r.kind}{r.order}" + (" (shared ω)" if r in shared else "")
        paper = PAPER_TABLE4.get((r.column, r.kind))
        body.append(
            [
                r.column,
                label,
                f"{r.adjusted_r2:.6f}",
                f"{r.rmse:.4f}",
                "" if r.omega is None else f"{r.omega:.4f}",
                f"{paper[0]:.4f}" if paper else "",
                f"{paper[1]:.4f}" if paper else "",
            ]
        )
    return md_table(
        ["column", "model", "adj. R²", "RMSE (°)", "ω (rad/s)", "paper adj. R²", "paper RMSE"],
        body,
    )


def gait_section(data_dir: Path | None, figures: Path) -> str:
    """Table 4 on the trial, and how well each gait preset reproduces it."""
    parts = ["## 2. Gait: Table 4 and the reference curves"]
    trial = None
    if data_dir is None:
        parts.append(
            "> The OpenSim trial folder was not found (looked beside the project in "
            "`../shared/data/opensim_gait2354/`, or set `EXO_RL_OPENSIM_DIR` / `--data`), so "
            "Table 4 is not recomputed here; the shipped refit's own statistics are below."
        )
    else:
        storage = read_storage(data_dir / IK_FILE)
        columns = [HIP_COLUMN, KNEE_COLUMN]
        rows = fit_rows(storage, columns)
        shared = fit_rows(storage, columns, kinds=("fourier",), shared_omega=True)
        parts += [
            f"Fits of `{IK_FILE}` (t = raw trial time, degrees, OpenSim signs), order 8, "
            "MATLAB's definitions (dfe = n - parameters). The shared-ω fit is exo_rl's "
            "default reference.",
            _fit_markdown(rows, shared),
        ]
        trial = read_trial(data_dir, load_refit_data()["gait_events"]["right_heel_strike_s"])
    parts.append(_preset_markdown(gait_fit_rows(trial)))
    _plot_gait(trial, figures / "gait_curves.png")
    parts.append("![gait curves](figures/gait_curves.png)")
    return "\n\n".join(parts)


def _preset_markdown(rows: Sequence[GaitFitRow]) -> str:
    refit = load_refit_data()
    body = [
        [
            r.preset,
            f"{r.rms_error_deg[0]:.2f}",
            f"{r.rms_error_deg[1]:.2f}",
            f"{r.range_deg[0, 0]:.1f} .. {r.range_deg[0, 1]:.1f}",
            f"{r.range_deg[1, 0]:.1f} .. {r.range_deg[1, 1]:.1f}",
            f"{r.periods_s[0]:.4f} / {r.periods_s[1]:.4f}",
        ]
        for r in rows
    ]
    stats = refit["fit"]
    return "\n\n".join(
        [
            "Gait presets against the trial (clinical signs: flexion positive):",
            md_table(
                [
                    "preset",
                    "hip RMS error (°)",
                    "knee RMS error (°)",
                    "hip range (°)",
                    "knee flexion range (°)",
                    "hip / knee period (s)",
                ],
                body,
            ),
            f"Shipped refit: ω = {refit['omega_rad_s']:.4f} rad/s (stride "
            f"{refit['period_s']:.4f} s; the trial's heel strikes give "
            f"{refit['gait_events']['stride_s']:.4f} s), hip adj. R² "
            f"{stats[HIP_COLUMN]['adjusted_r2']:.6f} / RMSE {stats[HIP_COLUMN]['rmse_deg']:.4f}°, "
            f"knee adj. R² {stats[KNEE_COLUMN]['adjusted_r2']:.6f} / RMSE "
            f"{stats[KNEE_COLUMN]['rmse_deg']:.4f}°; toe-off at "
            f"{PERCENT * refit['gait_events']['toe_off_phase']:.1f} % of the cycle.",
        ]
    )


def _plot_gait(trial: TrialCurves | None, path: Path) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharex=True)
    phase = np.arange(SAMPLES_PER_CYCLE + 1) / SAMPLES_PER_CYCLE
    # Both presets at the same times (the refit's stride), as the RMS table compares them.
    stride_s = load_gait().period_s
    for name, style in (("opensim_refit", "-"), ("paper", "--")):
        q = np.rad2deg(load_gait(name).state(phase * stride_s).q)
        for j, ax in enumerate(axes):
            ax.plot(PERCENT * phase, q[:, j], style, label=f"{name} preset")
    if trial is not None:
        trial_phase = PERCENT * load_gait().phase(trial.time_s)
        for j, values in enumerate((trial.hip_deg, trial.knee_deg)):
            axes[j].plot(trial_phase, values, "k.", ms=3, label="OpenSim trial")
    toe_off = PERCENT * load_gait().toe_off_phase
    for ax, title in zip(axes, ("hip flexion", "knee flexion"), strict=True):
        ax.axvline(toe_off, color="0.5", lw=0.8, ls=":")
        ax.text(toe_off, ax.get_ylim()[1], " toe-off", va="top", fontsize=8, color="0.4")
        ax.set(title=f"right {title}", xlabel="gait cycle (%)", ylabel="angle (°)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=FIGURE_DPI)
    plt.close(fig)


def _leg_markdown(wearer: WearerBody) -> str:
    legs = {"human": paper_model_leg(wearer, None), "human+exo": paper_model_leg(wearer)}
    fields = ("m1", "l1", "lc1", "i1", "m2", "lc2", "i2")
    units = ("kg", "m", "m", "kg·m²", "kg", "m", "kg·m²")
    body = [
        [f"{f} ({u})", *(f"{getattr(leg, f):.4f}" for leg in legs.values())]
        for f, u in zip(fields, units, strict=True)
    ]
    return md_table(["TwoLinkLeg", *legs], body)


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
    return md_table(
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
    )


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
    return md_table(
        [
            "table",
            "thigh / shank (mm)",
            "fits Table 1",
            "swing peaks, human (N·m)",
            "swing peaks, human+exo (N·m)",
        ],
        body,
    )


def _order_markdown(rows: Sequence[OrderRow]) -> str:
    body = [
        [
            str(r.order),
            f"{r.rmse_deg[0]:.3f} / {r.rmse_deg[1]:.3f}",
            f"{r.swing_peak_nm[0]:.1f} / {r.swing_peak_nm[1]:.1f}",
        ]
        for r in rows
    ]
    return md_table(["refit order", "RMSE hip / knee (°)", "swing peaks hip / knee (N·m)"], body)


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
            "exoskeleton links are exo_rl's defaults (`exo_rl.body.anthropometry.ExoLinks`).",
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
            md_table(
                ["method", "swing peak hip / knee (N·m)", "RMS diff. from OpenSim (N·m)"], body
            ),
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


def header() -> str:
    """Title and provenance of the report."""
    import exo_rl

    return "\n\n".join(
        [
            "# exo_rl paper analysis: Ning et al. 2025 beside exo_rl",
            "NING F., LI C., LI H., JIANG J. *Kinematics and dynamics analysis of lower limb "
            "rehabilitation exoskeleton robots.* Journal of Mechanical Transmission, 2025, "
            "49(9): 93-101. Every number below is computed by exo_rl "
            f"{exo_rl.__version__} (Python {platform.python_version()}) except the paper's "
            "own, which are quoted. Regenerate with `bash run.sh` or "
            "`python -m exo_rl.studies.paper --out DIR`.",
        ]
    )


@dataclass(frozen=True)
class Report:
    """The analysis as Markdown, and where it was written."""

    markdown: str
    path: Path


def write_report(out_dir: Path, data_dir: Path | None) -> Report:
    """Computes every section, writes ``report.md`` and ``figures/*.png`` under ``out_dir``."""
    figures = out_dir / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    sections = [header(), kinematics_section(), gait_section(data_dir, figures)]
    sections += [torque_section(figures, data_dir), trial_id_section(data_dir)]
    sections += [unloaded_section(figures), loaded_section(figures, data_dir)]
    markdown = "\n\n".join(sections) + "\n"
    path = out_dir / "report.md"
    path.write_text(markdown, encoding="utf-8")
    return Report(markdown=markdown, path=path)
