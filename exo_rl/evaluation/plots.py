"""The evaluation's figures (matplotlib's Agg canvas: no display, no pyplot).

:func:`plot_gait_cycles` draws recorded episodes over the gait cycle; :func:`plot_suite_ratios`
an evaluation suite's heat maps of where each policy wins.

The cycles come from :func:`exo_rl.evaluation.cycles.cycle_profiles` with
``cycles="reference"``: each leg's cycle runs between the heel strikes of its reference, so that
every policy is drawn over the same stretches of time as the reference it tracks (the tracking
error compares them in time). Cycles between each policy's own detected heel strikes would
shift a policy that changes its contact timing against the one dashed reference. The toe-off
line is the detected one (foot contact), on that clock.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from numpy.typing import NDArray

from exo_rl.evaluation.cycles import SETTLE_S, LegCycles, cycle_profiles
from exo_rl.evaluation.record import EpisodeRecord
from exo_rl.names import MOTORISED_JOINTS, SIDES, Side

FloatArray = NDArray[np.float64]
DPI = 150
FIGSIZE_IN = (10.0, 11.0)
BAND_ALPHA = 0.25
# Rows: (quantity, joint, y label).
ROWS = (
    ("angle", "hip", "hip flexion (deg)"),
    ("angle", "knee", "knee flexion (deg)"),
    ("torque", "hip", "hip exo torque (N·m)\nflexion +"),
    ("torque", "knee", "knee exo torque (N·m)\nflexion +"),
)
DEFAULT_TITLE = "Gait cycles: mean ± SD over all cycles of all episodes"


def _pooled(records: Sequence[EpisodeRecord], settle_s: float) -> dict[Side, list[LegCycles]]:
    """Every record's cycles, by leg."""
    out: dict[Side, list[LegCycles]] = {side: [] for side in SIDES}
    for record in records:
        for side, cycles in cycle_profiles(record, settle_s, cycles="reference").items():
            out[side].append(cycles)
    return out


def _stack(cycles: Sequence[LegCycles], field: str, joint: str) -> FloatArray:
    """The (n_cycles, n_points) arrays of one field and joint of several episodes, stacked."""
    arrays = [getattr(c, field)[joint] for c in cycles if c.n_cycles]
    return np.concatenate(arrays, axis=0) if arrays else np.zeros((0, 0))


def _mean_sd(x: FloatArray) -> tuple[FloatArray, FloatArray]:
    sd = np.std(x, axis=0, ddof=1) if x.shape[0] > 1 else np.zeros(x.shape[1])
    return np.mean(x, axis=0), sd


def _column_title(side: Side, records: Sequence[EpisodeRecord]) -> str:
    n_impaired = sum(r.impaired_side == side for r in records)
    if n_impaired == 0:
        return f"{side} leg"
    if n_impaired == len(records):
        return f"{side} leg (impaired)"
    return f"{side} leg (impaired in {n_impaired} of {len(records)} episodes)"


def _legend_label(
    name: str, records: Sequence[EpisodeRecord], pooled: Mapping[Side, Sequence[LegCycles]]
) -> str:
    """The policy's name with its cycle counts per leg and its failed episodes."""
    counts = ", ".join(f"{side} {sum(c.n_cycles for c in pooled[side])}" for side in SIDES)
    failed = sum(r.terminated for r in records)
    ended = f"; {failed} of {len(records)} episodes failed" if failed else ""
    episodes = f"{len(records)} episode" + ("" if len(records) == 1 else "s")
    return f"{name} ({episodes}; cycles {counts}{ended})"


def plot_gait_cycles(
    records_by_policy: Mapping[str, Sequence[EpisodeRecord]],
    path: str | Path,
    title: str | None = None,
    settle_s: float = SETTLE_S,
) -> Path:
    """Hip and knee angles and exoskeleton torques over the gait cycle, one colour per policy.

    Rows: hip angle, knee angle, hip exo torque, knee exo torque; columns: left, right leg
    (the impaired one named in its title). The x axis is 0-100 % of that leg's own cycle
    (0 = its heel strike). Each policy's mean over all cycles of all its episodes is a line in
    its colour with a ± SD band; the reference is dashed black (its mean over the same cycles);
    the design limits ± limit are dotted red on the torque rows; the mean toe-off over all
    cycles of all policies is a vertical grey line.

    Args:
        records_by_policy: the episodes of each policy, by the policy's name (the legend).
        path: output PNG.
        title: figure title (default: what the bands show).
        settle_s: start-up time without cycles, s.

    Returns:
        The path written (parent folders are created).

    Raises:
        ValueError: if no policy has any record.
    """
    all_records = [r for records in records_by_policy.values() for r in records]
    if not all_records:
        raise ValueError("plot_gait_cycles needs at least one record")
    fig = Figure(figsize=FIGSIZE_IN, layout="constrained")
    FigureCanvasAgg(fig)
    grid = fig.subplots(len(ROWS), len(SIDES), sharex=True, squeeze=False)
    colours = [f"C{k}" for k in range(len(records_by_policy))]
    toe_offs: dict[Side, list[float]] = {side: [] for side in SIDES}
    references: dict[tuple[Side, str], list[FloatArray]] = {}
    handles: list[Line2D] = []
    labels: list[str] = []
    for colour, (name, records) in zip(colours, records_by_policy.items(), strict=True):
        pooled = _pooled(records, settle_s)
        for col, side in enumerate(SIDES):
            cycles = pooled[side]
            toe_offs[side] += [float(x) for c in cycles for x in c.toe_off_percent]
            for row, (quantity, joint, _) in enumerate(ROWS):
                values = _stack(cycles, "angle_deg" if quantity == "angle" else "torque_nm", joint)
                if not values.size:
                    continue
                if quantity == "angle":
                    ref = _stack(cycles, "reference_deg", joint)
                    references.setdefault((side, joint), []).append(ref)
                percent = next(c.percent for c in cycles if c.n_cycles)
                mean, sd = _mean_sd(values)
                axes = grid[row, col]
                axes.fill_between(percent, mean - sd, mean + sd, color=colour, alpha=BAND_ALPHA)
                axes.plot(percent, mean, color=colour, lw=1.6)
        handles.append(Line2D([], [], color=colour, lw=1.6))
        labels.append(_legend_label(name, records, pooled))
    _decorate(grid, all_records, toe_offs, references)
    handles += [
        Line2D([], [], color="k", ls="--", lw=1.2),
        Line2D([], [], color="red", ls=":", lw=1.2),
        Line2D([], [], color="grey", lw=1.2),
    ]
    labels += ["reference", "design limit (±)", "toe-off (mean of all cycles)"]
    fig.legend(handles, labels, loc="outside lower center", ncol=2, fontsize="small")
    fig.suptitle(title or DEFAULT_TITLE)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=DPI)
    return out


def _decorate(
    grid: NDArray[np.object_],
    records: Sequence[EpisodeRecord],
    toe_offs: Mapping[Side, list[float]],
    references: Mapping[tuple[Side, str], list[FloatArray]],
) -> None:
    """Reference, design limits, toe-off, titles, labels and legends."""
    limits = dict(zip(MOTORISED_JOINTS, records[0].design_limit_nm.tolist(), strict=True))
    for col, side in enumerate(SIDES):
        for row, (quantity, joint, ylabel) in enumerate(ROWS):
            axes: Axes = grid[row, col]
            ref = references.get((side, joint)) if quantity == "angle" else None
            if ref:
                pooled = np.concatenate(ref, axis=0)
                percent = np.linspace(0.0, 100.0, pooled.shape[1])
                axes.plot(percent, np.mean(pooled, axis=0), "k--", lw=1.2)
            if quantity == "torque":
                for sign in (1.0, -1.0):
                    axes.axhline(sign * limits[joint], color="red", ls=":", lw=1.2)
                axes.axhline(0.0, color="0.6", lw=0.6)
            if toe_offs[side]:
                axes.axvline(float(np.mean(toe_offs[side])), color="grey", lw=1.2)
            axes.set_xlim(0.0, 100.0)
            axes.grid(True, alpha=0.3)
            if col == 0:
                axes.set_ylabel(ylabel)
            if row == 0:
                axes.set_title(_column_title(side, records))
            if row == len(ROWS) - 1:
                axes.set_xlabel(f"{side} gait cycle (%, 0 = {side} reference heel strike)")


def plot_suite_ratios(
    impaired: Mapping[str, Mapping[str, Mapping[str, float]]],
    healthy: Mapping[str, Mapping[str, Mapping[str, float]]],
    limits: tuple[float, float],
    failed: Mapping[str, Mapping[str, int]],
    path: Path,
    title: str,
) -> None:
    """Two heat maps of an evaluation suite: conditions (rows) by policies (columns).

    Args:
        impaired: condition -> policy -> joint -> the impaired leg's RMSE over the best
            baseline's; each cell shows the worse (larger) of hip and knee.
        healthy: the same for the healthy leg's RMSE over no assistance's.
        limits: the criteria of the two (a cell at or below is green, above red; the colour
            scale is logarithmic about the criterion).
        failed: condition -> policy -> episodes that ended by a failure (marked "x").
        path: the PNG to write.
        title: the figure's title.
    """
    from matplotlib.colors import TwoSlopeNorm

    conditions = list(impaired)
    policies = list(dict.fromkeys(p for by in impaired.values() for p in by))
    figure = Figure(figsize=(4.0 + 1.6 * len(policies), 1.5 + 0.42 * len(conditions)))
    FigureCanvasAgg(figure)
    grid = figure.subplots(1, 2, sharey=True)
    for axes, ratios, limit, label in (
        (grid[0], impaired, limits[0], "impaired leg: RMSE / best baseline's"),
        (grid[1], healthy, limits[1], "healthy leg: RMSE / no assistance's"),
    ):
        worse = np.full((len(conditions), len(policies)), np.nan)
        for i, c in enumerate(conditions):
            for j, p in enumerate(policies):
                values = [v for v in ratios.get(c, {}).get(p, {}).values() if np.isfinite(v)]
                worse[i, j] = max(values) if values else np.nan
        logs = np.log(np.where(np.isfinite(worse), worse, 1.0) / limit)
        # saturated at 3 times (or a third of) the criterion: a near miss reads as a miss
        span = float(np.log(3.0))
        norm = TwoSlopeNorm(vcenter=0.0, vmin=-span, vmax=span)
        axes.imshow(
            np.ma.masked_invalid(np.where(np.isfinite(worse), logs, np.nan)),
            cmap="RdYlGn_r",
            norm=norm,
            aspect="auto",
        )
        for i, c in enumerate(conditions):
            for j, p in enumerate(policies):
                text = "–" if not np.isfinite(worse[i, j]) else f"{worse[i, j]:.2f}"
                if failed.get(c, {}).get(p, 0):
                    text += " x"
                axes.text(j, i, text, ha="center", va="center", fontsize=8)
        axes.set_xticks(range(len(policies)), policies, rotation=30, ha="right", fontsize=8)
        axes.set_yticks(range(len(conditions)), conditions, fontsize=8)
        axes.set_title(f"{label}\n(criterion {limit:g})", fontsize=9)
    figure.suptitle(title, fontsize=10)
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=DPI)
