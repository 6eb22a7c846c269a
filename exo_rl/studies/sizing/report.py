"""The motor-sizing outputs: ``sizing.csv``, ``sizing.md`` and ``figures/*.png``.

The CSV has one row per case x strength x joint x phase (SI units in the column names); the
Markdown gives the headline answer, the cases that the design limits do not cover, and the
demand of every wearer; the figures are the torque-speed envelopes per joint with the design
limits, and the peak torque over the wearer grid.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import Normalize
from matplotlib.patches import Rectangle
from numpy.typing import NDArray

from exo_rl.config.env import EnvConfig
from exo_rl.config.sizing import SizingConfig
from exo_rl.evaluation.document import Table
from exo_rl.names import MOTORISED_JOINTS
from exo_rl.studies.sizing.compute import PHASES, SIZED_SIDE, CaseResult

FloatArray = NDArray[np.float64]
RAD_S_TO_RPM = 60.0 / (2.0 * np.pi)
FIGURE_DPI = 120
CSV_COLUMNS = (
    "height_m",
    "mass_kg",
    "bmi_kg_m2",
    "cadence_steps_per_min",
    "body_weight_support",
    "strength",
    "joint",
    "phase",
    "peak_torque_nm",
    "rms_torque_nm",
    "peak_speed_rad_s",
    "peak_power_w",
    "design_limit_nm",
    "within_limit",
)


@dataclass(frozen=True)
class PolicyDemand:
    """A trained policy's own torque demand, from recorded evaluation episodes.

    Attributes:
        label: what the policy is (its run folder).
        torque_nm: exoskeleton torque of every step, (N, 2) [hip, knee], N·m.
        speed_rad_s: the joints' speeds at those steps, (N, 2), rad/s.
    """

    label: str
    torque_nm: FloatArray
    speed_rad_s: FloatArray


@dataclass(frozen=True)
class SizingReport:
    """Where the outputs went and the headline figures."""

    csv_path: Path
    markdown_path: Path
    markdown: str


def _limits(env: EnvConfig) -> dict[str, float]:
    return {"hip": env.exo.hip_design_limit_nm, "knee": env.exo.knee_design_limit_nm}


def write_csv(results: Sequence[CaseResult], env: EnvConfig, path: Path) -> None:
    """One row per case x strength x joint x phase."""
    limits = _limits(env)
    with path.open("w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(CSV_COLUMNS)
        for r in results:
            c = r.case
            for strength, joints in r.demands.items():
                for joint, phases in joints.items():
                    for phase, d in phases.items():
                        writer.writerow(
                            [
                                f"{c.height_m:.4f}",
                                f"{c.mass_kg:.2f}",
                                f"{c.bmi_kg_m2:g}",
                                f"{c.cadence_steps_per_min:g}",
                                f"{c.body_weight_support:g}",
                                f"{strength:g}",
                                joint,
                                phase,
                                f"{d.peak_torque_nm:.3f}",
                                f"{d.rms_torque_nm:.3f}",
                                f"{d.peak_speed_rad_s:.4f}",
                                f"{d.peak_power_w:.2f}",
                                f"{limits[joint]:g}",
                                str(d.peak_torque_nm <= limits[joint]).lower(),
                            ]
                        )


def _worst(results: Sequence[CaseResult], strength: float, joint: str, phase: str) -> CaseResult:
    return max(results, key=lambda r: r.demands[strength][joint][phase].peak_torque_nm)  # type: ignore[index]


def _describe(r: CaseResult) -> str:
    c = r.case
    return (
        f"{c.height_m:.2f} m / {c.mass_kg:.0f} kg (BMI {c.bmi_kg_m2:g}), "
        f"{c.cadence_steps_per_min:g} steps/min, support {c.body_weight_support:.0%}"
    )


def _headline(results: Sequence[CaseResult], env: EnvConfig, strength: float) -> list[str]:
    limits = _limits(env)
    lines = []
    for phase in PHASES:
        parts = []
        for joint in MOTORISED_JOINTS:
            worst = _worst(results, strength, joint, phase)
            peak = worst.demands[strength][joint][phase].peak_torque_nm
            over = sum(
                r.demands[strength][joint][phase].peak_torque_nm > limits[joint] for r in results
            )
            parts.append(
                f"{joint} up to **{peak:.1f} N·m** against {limits[joint]:g} "
                f"({over} of {len(results)} cases over; worst: {_describe(worst)})"
            )
        lines.append(f"- {phase}: " + "; ".join(parts))
    return lines


def _over_limit_rows(
    results: Sequence[CaseResult], env: EnvConfig, strength: float
) -> list[list[object]]:
    """Each wearer x cadence x joint over its limit in swing, its supports listed together.

    Swing has no ground reaction, so the support rarely changes the swing peak.
    """
    limits = _limits(env)
    grouped: dict[tuple[float, float, float, str, str], list[float]] = {}
    for r in results:
        for joint in MOTORISED_JOINTS:
            d = r.demands[strength][joint]["swing"]
            if d.peak_torque_nm > limits[joint]:
                c = r.case
                peak = f"{d.peak_torque_nm:.1f}"
                key = (c.height_m, c.mass_kg, c.cadence_steps_per_min, joint, peak)
                grouped.setdefault(key, []).append(c.body_weight_support)
    return [
        [
            f"{h:.2f}",
            f"{m:.0f}",
            f"{cad:g}",
            ", ".join(f"{b:.0%}" for b in supports),
            joint,
            peak,
            f"{limits[joint]:g}",
        ]
        for (h, m, cad, joint, peak), supports in grouped.items()
    ]


def _case_rows(results: Sequence[CaseResult], strength: float) -> list[list[object]]:
    rows: list[list[object]] = []
    for r in results:
        c = r.case
        cells: list[object] = [
            f"{c.height_m:.2f}",
            f"{c.mass_kg:.0f}",
            f"{c.cadence_steps_per_min:g}",
            f"{c.body_weight_support:.0%}",
        ]
        for joint in MOTORISED_JOINTS:
            for phase in PHASES:
                d = r.demands[strength][joint][phase]
                cells.append(f"{d.peak_torque_nm:.1f} / {d.rms_torque_nm:.1f}")
            sw = r.demands[strength][joint]["swing"]
            cells.append(f"{sw.peak_speed_rad_s * RAD_S_TO_RPM:.0f} / {sw.peak_power_w:.0f}")
        rows.append(cells)
    return rows


def _strength_rows(
    results: Sequence[CaseResult], env: EnvConfig, strengths: Sequence[float]
) -> list[list[object]]:
    limits = _limits(env)
    rows: list[list[object]] = []
    for s in strengths:
        cells: list[object] = [f"{s:g}"]
        for joint in MOTORISED_JOINTS:
            for phase in PHASES:
                peak = max(r.demands[s][joint][phase].peak_torque_nm for r in results)
                over = sum(
                    r.demands[s][joint][phase].peak_torque_nm > limits[joint] for r in results
                )
                cells.append(f"{peak:.1f} ({over})")
        rows.append(cells)
    return rows


def _who(strength: float) -> str:
    return "the exoskeleton alone" if strength == 0.0 else "the weakest wearer of the grid"


def markdown(
    results: Sequence[CaseResult], env: EnvConfig, sizing: SizingConfig, figures: Sequence[str]
) -> str:
    """The sizing report."""
    s0 = min(sizing.strength)
    w = env.wearer
    n_wearers = len({(r.case.height_m, r.case.mass_kg) for r in results})
    parts = [
        "# exo_rl motor sizing",
        f"{len(results)} walks: {n_wearers} wearers (statures spanning the exoskeleton's "
        f"Table 1 fit with the `{w.table}` table, {w.sex}; BMI {list(sizing.bmi_kg_m2)}) x "
        f"cadences {list(sizing.cadence_steps_per_min)} steps/min x body-weight support "
        f"{list(sizing.body_weight_support)}, gait `{env.gait.preset}`, the exoskeleton's "
        "links as configured. Torques from `exo_rl.studies.loaded` (MuJoCo inverse dynamics along "
        "the reference, quasi-static ground reaction, waist held upright); the "
        f"{SIZED_SIDE} leg, swing and stance from the ground reaction's stance.",
        f"## Headline: {_who(s0)} (strength {s0:g})",
        "\n".join(_headline(results, env, s0)),
        "The ground reaction points at the hip (`exo_rl.studies.loaded`), so the stance hip "
        "torque is "
        "the leg's own weight and inertia and does not fall with support; the knee carries "
        "the weight's moment. Swing has no ground reaction, and the waist is held.",
        "## By strength of the impaired leg",
        "The wearer gives up to strength x its healthy peak (hip "
        f"{env.neural.hip_peak_nm_per_kg:g}, knee {env.neural.knee_peak_nm_per_kg:g} N·m/kg); "
        "the exoskeleton the rest. Largest peak over the grid, N·m (cases over the limit):",
        Table.of(
            ["strength", "hip swing", "hip stance", "knee swing", "knee stance"],
            _strength_rows(results, env, sizing.strength),
            markup="markdown",
        ).markdown(),
        f"## Where the design limits are not enough in swing (strength {s0:g})",
    ]
    over = _over_limit_rows(results, env, s0)
    parts.append(
        Table.of(
            ["stature (m)", "mass (kg)", "cadence", "supports", "joint", "swing peak", "limit"],
            over,
            markup="markdown",
        ).markdown()
        if over
        else "None: the limits cover every case of the grid in swing."
    )
    parts += [
        f"## Every case (strength {s0:g})",
        "Torque peak / RMS in N·m; swing: peak speed (rpm) / peak power (W).",
        Table.of(
            [
                "stature (m)",
                "mass (kg)",
                "cadence",
                "support",
                "hip swing",
                "hip stance",
                "hip swing rpm / W",
                "knee swing",
                "knee stance",
                "knee swing rpm / W",
            ],
            _case_rows(results, s0),
            markup="markdown",
        ).markdown(),
        *[f"![{name}](figures/{name})" for name in figures],
    ]
    return "\n\n".join(parts) + "\n"


def plot_envelopes(
    results: Sequence[CaseResult],
    env: EnvConfig,
    strength: float,
    path: Path,
    policies: Sequence[PolicyDemand] = (),
) -> None:
    """Torque-speed curves of every case per joint, coloured by body mass, limits dashed."""
    limits = _limits(env)
    masses = np.array([r.case.mass_kg for r in results])
    norm = Normalize(masses.min(), masses.max() + 1e-9)
    cmap = plt.get_cmap("viridis")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), layout="constrained")
    for j, joint in enumerate(MOTORISED_JOINTS):
        ax = axes[j]
        for r in results:
            tau = r.exo_torque_nm(strength)[:, j]
            speed = r.speed_rad_s[:, j] * RAD_S_TO_RPM
            closed = np.append(np.arange(tau.size), 0)
            ax.plot(speed[closed], tau[closed], color=cmap(norm(r.case.mass_kg)), lw=0.6, alpha=0.6)
        for p in policies:
            ax.scatter(
                p.speed_rad_s[:, j] * RAD_S_TO_RPM,
                p.torque_nm[:, j],
                s=2,
                color="tab:red",
                alpha=0.3,
                label=f"trained policy ({p.label})",
            )
        for sign in (-1.0, 1.0):
            ax.axhline(sign * limits[joint], color="k", ls="--", lw=1.0)
        ax.set(
            title=joint,
            xlabel="joint speed (rpm, flexion +)",
            ylabel=f"{joint} flexor torque (N·m)",
        )
        ax.grid(alpha=0.3)
        if policies:
            ax.legend(fontsize=7, loc="lower right", markerscale=4)
    bar = fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=axes, shrink=0.9)
    bar.set_label("body mass (kg)")
    fig.suptitle(
        f"Exoskeleton torque against joint speed over one gait cycle, {len(results)} walks, "
        f"impaired-leg strength {strength:g}; dashed: design limits "
        f"{limits['hip']:g} / {limits['knee']:g} N·m",
        fontsize=10,
    )
    fig.savefig(path, dpi=FIGURE_DPI)
    plt.close(fig)


def plot_wearer_grid(
    results: Sequence[CaseResult], env: EnvConfig, sizing: SizingConfig, path: Path
) -> None:
    """Peak torque over stature x body mass, at the middle cadence and the lowest support."""
    s0 = min(sizing.strength)
    cadences = sorted(sizing.cadence_steps_per_min)
    cadence = cadences[len(cadences) // 2]
    bws = min(sizing.body_weight_support)
    chosen = [
        r
        for r in results
        if r.case.cadence_steps_per_min == cadence and r.case.body_weight_support == bws
    ]
    heights = sorted({r.case.height_m for r in chosen})
    bmis = sorted({r.case.bmi_kg_m2 for r in chosen})
    limits = _limits(env)
    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5))
    for j, joint in enumerate(MOTORISED_JOINTS):
        for k, phase in enumerate(PHASES):
            grid = np.full((len(bmis), len(heights)), np.nan)
            for r in chosen:
                value = r.demands[s0][joint][phase].peak_torque_nm
                grid[bmis.index(r.case.bmi_kg_m2), heights.index(r.case.height_m)] = value
            ax = axes[j, k]
            image = ax.imshow(grid, origin="lower", cmap="Blues", aspect="auto")
            lo, hi = np.nanmin(grid), np.nanmax(grid)
            for (b, h), value in np.ndenumerate(grid):
                dark = (value - lo) > 0.6 * (hi - lo)
                over = value > limits[joint]
                weight = "bold" if over else "normal"
                ax.text(h, b, f"{value:.0f}", ha="center", va="center", fontsize=10,
                        color="w" if dark else "k", weight=weight)  # fmt: skip
                if over:
                    ax.add_patch(
                        Rectangle((h - 0.48, b - 0.48), 0.96, 0.96, fill=False, ec="tab:red", lw=2)
                    )
            ax.set_xticks(range(len(heights)), [f"{h:.2f}" for h in heights])
            ax.set_yticks(range(len(bmis)), [f"{b:g}" for b in bmis])
            ax.set(
                title=f"{joint} {phase} peak, N·m (framed: over {limits[joint]:g})",
                xlabel="stature (m)",
                ylabel="BMI (kg/m²)",
            )
            fig.colorbar(image, ax=ax)
    fig.suptitle(
        f"Peak torque over the wearer grid: {cadence:g} steps/min, support {bws:.0%}, "
        f"strength {s0:g}",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=FIGURE_DPI)
    plt.close(fig)


ENVELOPE_FIGURE = "torque_speed_envelopes.png"
GRID_FIGURE = "peak_torque_over_wearers.png"


def write_sizing_report(
    results: Sequence[CaseResult],
    env: EnvConfig,
    sizing: SizingConfig,
    out_dir: Path,
    policies: Sequence[PolicyDemand] = (),
) -> SizingReport:
    """Writes ``sizing.csv``, ``sizing.md`` and the figures under ``out_dir``."""
    figures = out_dir / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    csv_path = out_dir / "sizing.csv"
    write_csv(results, env, csv_path)
    plot_envelopes(results, env, min(sizing.strength), figures / ENVELOPE_FIGURE, policies)
    plot_wearer_grid(results, env, sizing, figures / GRID_FIGURE)
    text = markdown(results, env, sizing, [ENVELOPE_FIGURE, GRID_FIGURE])
    md_path = out_dir / "sizing.md"
    md_path.write_text(text, encoding="utf-8")
    return SizingReport(csv_path, md_path, text)
