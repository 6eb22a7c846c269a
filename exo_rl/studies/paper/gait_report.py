"""Section 2 of the paper report: Table 4 on the OpenSim trial and the gait presets against it."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from exo_rl.evaluation.document import Table
from exo_rl.gait.fitting import PAPER_TABLE4
from exo_rl.gait.reference import load_gait, load_refit_data
from exo_rl.gait.refit import HIP_COLUMN, IK_FILE, KNEE_COLUMN
from exo_rl.gait.storage import read_storage
from exo_rl.gait.table4 import TableRow, fit_rows
from exo_rl.studies.paper.analysis import (
    SAMPLES_PER_CYCLE,
    GaitFitRow,
    TrialCurves,
    gait_fit_rows,
    read_trial,
)

FIGURE_DPI = 120
PERCENT = 100.0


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
    return Table.of(
        ["column", "model", "adj. R²", "RMSE (°)", "ω (rad/s)", "paper adj. R²", "paper RMSE"],
        body,
        markup="markdown",
    ).markdown()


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
            Table.of(
                [
                    "preset",
                    "hip RMS error (°)",
                    "knee RMS error (°)",
                    "hip range (°)",
                    "knee flexion range (°)",
                    "hip / knee period (s)",
                ],
                body,
                markup="markdown",
            ).markdown(),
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
