"""The evaluation report's per-policy tables: one row per policy, cells over its episodes.

Each column (:class:`Column`) reads one value from every episode's metrics
(:func:`~exo_rl.evaluation.metrics.episode_metrics`). The "impaired" and "healthy" columns are
each episode's own legs (``episode.impaired_side``), so a policy evaluated with a random
impaired side is summarised correctly. Cells are formatted once (:class:`Cell`), as mean ± SD
over the episodes with a finite value (SD with ddof 1, left out below two episodes; "(n = k)"
when fewer than all episodes have one), the same rules as
:func:`~exo_rl.evaluation.aggregation.aggregate`; the document renders them
(:class:`~exo_rl.evaluation.document.Table`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any, Literal

from exo_rl.evaluation.aggregation import aggregate
from exo_rl.evaluation.document import Align, Cell, Table
from exo_rl.evaluation.metrics import PAPER_COM_EXCURSION_MM, Metrics
from exo_rl.names import MOTORISED_JOINTS, SEGMENTS, SIDES

MISSING = "–"  # a cell without any finite value
PERCENT = 100.0
PAPER_LABEL = "paper (Ning et al. 2025, loaded walking)"
REFERENCE_LABEL = "healthy reference (no impairment, unassisted)"
NO_ASSISTANCE = "zero"  # the baseline the healthy leg's error and effort are compared with
LegRole = Literal["impaired", "healthy"]


def _side(m: Metrics, role: LegRole) -> str:
    """The episode's impaired side, or its other side."""
    impaired = str(m["episode"]["impaired_side"])
    return impaired if role == "impaired" else next(s for s in SIDES if s != impaired)


def leg_of(m: Metrics, role: LegRole) -> Metrics:
    """An episode's impaired leg's metrics, or its healthy leg's."""
    leg: Metrics = m["legs"][_side(m, role)]
    return leg


@dataclass(frozen=True)
class Column:
    """A column of a per-policy table: its header and how to read each episode's value.

    Attributes:
        header: the column's header (with the unit).
        value: the value of one episode from its :func:`episode_metrics`.
        decimals: decimals shown.
        scale: factor applied to every value (fractions to %).
        count: a boolean leaf, shown as "count/n" instead of mean ± SD.
        best: bold the lowest mean (at the shown precision; ties all bold).
    """

    header: str
    value: Callable[[Metrics], Any]
    decimals: int = 2
    scale: float = 1.0
    count: bool = False
    best: bool = False


def _rmse(role: LegRole, joint: str) -> Callable[[Metrics], Any]:
    return lambda m: leg_of(m, role)[joint]["tracking_rmse_deg"]


def _peak(joint: str, phase: str) -> Callable[[Metrics], Any]:
    return lambda m: leg_of(m, "impaired")[joint]["peak_torque_nm"][phase]


def _com(role: LegRole, segment: str) -> Callable[[Metrics], Any]:
    return lambda m: leg_of(m, role)["com_excursion_mm"][segment]


def _effort(role: LegRole, *path: str) -> Callable[[Metrics], Any]:
    def value(m: Metrics) -> Any:
        node: Any = leg_of(m, role)["effort"]
        for key in path:
            node = node[key]
        return node

    return value


def impaired_share(joint: str | None) -> Callable[[Metrics], Any]:
    """The impaired ``joint``'s exo share over the episode; the leg's with ``None``."""
    if joint is None:
        return lambda m: leg_of(m, "impaired")["exo_share"]["all"]
    return lambda m: leg_of(m, "impaired")[joint]["exo_share"]["all"]


def _clinical(role: LegRole, key: str) -> Callable[[Metrics], Any]:
    return lambda m: leg_of(m, role)["clinical"][key]


COMPARISON_COLUMNS: tuple[Column, ...] = (
    *(
        Column(f"{role} {joint} RMSE (deg)", _rmse(role, joint), best=role == "impaired")
        for role in ("impaired", "healthy")
        for joint in MOTORISED_JOINTS
    ),
    Column(
        "over design limits (% of samples)",
        lambda m: m["exo"]["fraction_over_limit_any"],
        scale=PERCENT,
    ),
    *(
        Column(f"impaired {joint} peak torque, {phase} (N·m)", _peak(joint, phase), decimals=1)
        for joint in MOTORISED_JOINTS
        for phase in ("swing", "stance")
    ),
    Column("exo positive power (W)", lambda m: m["exo"]["positive_power_w"]),
    Column("phase lag (cycles)", lambda m: m["symmetry"]["phase_lag_cycles"], decimals=3),
    Column(
        "device phase error (% of cycle)",
        lambda m: m["episode"]["phase_error_rms"],
        decimals=1,
        scale=PERCENT,
    ),
    Column("falls", lambda m: m["episode"]["fell"], count=True),
    Column("instabilities", lambda m: m["episode"]["instability"], count=True),
    Column("return", lambda m: m["episode"]["return"], decimals=1),
)
COM_COLUMNS: tuple[Column, ...] = tuple(
    Column(f"{role} {segment} (mm)", _com(role, segment), decimals=1)
    for role in ("impaired", "healthy")
    for segment in SEGMENTS
)
EFFORT_COLUMNS: tuple[Column, ...] = (
    Column("impaired leg effort, RMS (N·m)", _effort("impaired", "rms_torque_nm"), decimals=1),
    *(
        Column(
            f"impaired {joint} capacity used (%)",
            _effort("impaired", joint, "capacity_used"),
            decimals=0,
            scale=PERCENT,
        )
        for joint in MOTORISED_JOINTS
    ),
    *(
        Column(f"impaired {joint} exo share (%)", impaired_share(joint), decimals=0, scale=PERCENT)
        for joint in MOTORISED_JOINTS
    ),
    Column("impaired leg exo share (%)", impaired_share(None), decimals=0, scale=PERCENT),
    Column("impaired leg positive power (W)", _effort("impaired", "positive_power_w"), 1),
    Column("healthy leg effort, RMS (N·m)", _effort("healthy", "rms_torque_nm"), decimals=1),
    Column("healthy leg positive power (W)", _effort("healthy", "positive_power_w"), 1),
)
HEALTHY_EFFORT_CHANGE = "healthy leg effort vs no assistance (%)"
CLINICAL_COLUMNS: tuple[Column, ...] = (
    *(
        Column(f"{role} peak knee flexion, swing (deg)", _clinical(role, key), decimals=1)
        for role in ("impaired", "healthy")
        for key in ("peak_knee_flexion_swing_deg",)
    ),
    Column(
        "impaired knee flexion range, swing (deg)",
        _clinical("impaired", "knee_flexion_range_swing_deg"),
        decimals=1,
    ),
    Column("stance time ratio", lambda m: m["clinical"]["stance_time_ratio"]),
    Column("swing time ratio", lambda m: m["clinical"]["swing_time_ratio"]),
    Column("impaired step length (m)", _clinical("impaired", "step_length_m"), decimals=3),
    Column("step length ratio", lambda m: m["clinical"]["step_length_ratio"]),
    Column(
        "impaired propulsion share (%)",
        lambda m: m["clinical"]["impaired_propulsion_share"],
        decimals=1,
        scale=PERCENT,
    ),
    *(
        Column(
            f"{role} toe clearance (mm)",
            _clinical(role, "toe_clearance_m"),
            decimals=1,
            scale=1000.0,
        )
        for role in ("impaired", "healthy")
    ),
)
EFFORT_NOTE = (
    "The wearer's own joint torques (its servos: the muscles), mean ± SD over episodes. "
    "Effort: √(Σ over hip, knee and ankle of the RMS torque²). Capacity used: RMS torque over "
    "what the joint can give (strength × healthy peak). Exo share: ∫|τ_exo| / ∫(|τ_exo| + "
    "|τ_wearer|) over the episode (0: the wearer does it all; per stance and swing in "
    "metrics.json). Healthy leg effort vs no assistance: the change of its mean effort "
    "against the zero baseline on the same seeds. The healthy reference walks the same "
    "seeds without the impairment and without the exoskeleton's torque."
)
CLINICAL_NOTE = (
    "Means over each leg's complete gait cycles, then mean ± SD over episodes (definitions "
    "and sources: exo_rl.evaluation.clinical). Ratios: impaired leg over healthy leg (1: "
    "symmetric). Propulsion share: the impaired leg's part of both legs' anterior "
    "ground-reaction impulse (50 %: symmetric; on the treadmill the harness holds the pelvis, "
    "so propulsion does not move the body). Toe clearance: the lowest toe height in mid-swing."
)
COMPARISON_NOTE = (
    "Mean ± SD over episodes. Impaired / healthy: each episode's own legs. RMSE: joint angle "
    "against the reference. Over design limits: samples with any motor above its design limit. "
    "Peak torques: max |exoskeleton torque| of the impaired leg's motors in that phase. Phase "
    "lag: how far the left hip runs behind the right (healthy gait: about 0.5). Device phase "
    "error: RMS of the gait phase a device estimates from the hip angles and the insoles "
    "(exo_rl.device.phase_estimation) against the wearer's own. Falls, "
    "instabilities: episodes out of all. Bold: the lowest impaired-leg RMSE."
)
COM_NOTE = (
    "Vertical excursion (max - min over a gait cycle) of each segment's centre of mass, mean "
    "over an episode's cycles, then mean ± SD over episodes. The paper's values are those of "
    "its loaded walking simulation, shown for both legs."
)


def _fixed(x: float, decimals: int) -> str:
    """``x`` with ``decimals`` decimals, without the sign of a value that rounds to zero."""
    text = f"{x:.{decimals}f}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text


def _summary(values: Sequence[Any]) -> Any:
    """:func:`aggregate`'s summary of one leaf over episodes (same rules as metrics.json)."""
    return aggregate([{"value": v} for v in values])["value"]


def _cell_text(summary: Mapping[str, Any], n_episodes: int, column: Column) -> str:
    if column.count:
        return f"{summary['count']}/{summary['n']}"
    if summary["n"] == 0:
        return MISSING
    text = _fixed(summary["mean"], column.decimals)
    if math.isfinite(summary["sd"]):
        text += f" ± {_fixed(summary['sd'], column.decimals)}"
    if summary["n"] < n_episodes:
        text += f" (n = {summary['n']})"
    return text


def _column_cells(
    episodes_by_policy: Mapping[str, Sequence[Metrics]], column: Column
) -> list[Cell]:
    """One cell per policy; the lowest means (at the shown precision) bold if ``column.best``."""
    summaries = []
    for episodes in episodes_by_policy.values():
        values = [column.value(m) for m in episodes]
        if not column.count:
            values = [column.scale * float(v) for v in values]
        summaries.append(_summary(values))
    texts = [
        _cell_text(s, len(eps), column)
        for s, eps in zip(summaries, episodes_by_policy.values(), strict=True)
    ]
    shown = [
        float(_fixed(s["mean"], column.decimals)) if not column.count and s["n"] else math.nan
        for s in summaries
    ]
    finite = [x for x in shown if math.isfinite(x)]
    best = min(finite) if column.best and finite else math.nan
    return [Cell(text, bold=x == best) for text, x in zip(texts, shown, strict=True)]


def _policy_table(
    episodes_by_policy: Mapping[str, Sequence[Metrics]], columns: Sequence[Column]
) -> Table:
    by_column = [_column_cells(episodes_by_policy, column) for column in columns]
    rows = tuple(
        (Cell(name), *(cells[k] for cells in by_column))
        for k, name in enumerate(episodes_by_policy)
    )
    numbers: list[Align] = ["right"] * len(columns)
    return Table(("policy", *(c.header for c in columns)), rows, ("left", *numbers))


def comparison_table(episodes_by_policy: Mapping[str, Sequence[Metrics]]) -> Table:
    """The comparison table: one row per policy, columns :data:`COMPARISON_COLUMNS`.

    Args:
        episodes_by_policy: each policy's :func:`episode_metrics`, one per episode.

    Returns:
        The table, cells formatted (mean ± SD over episodes), the best values bold.
    """
    return _policy_table(episodes_by_policy, COMPARISON_COLUMNS)


def com_excursion_table(episodes_by_policy: Mapping[str, Sequence[Metrics]]) -> Table:
    """Centre-of-mass excursions per leg and segment, one row per policy and one for the paper.

    Args:
        episodes_by_policy: each policy's :func:`episode_metrics`, one per episode.

    Returns:
        The table (mm), the last row :data:`PAPER_COM_EXCURSION_MM`.
    """
    table = _policy_table(episodes_by_policy, COM_COLUMNS)
    paper = [Cell(_fixed(PAPER_COM_EXCURSION_MM[s], 1)) for _ in range(2) for s in SEGMENTS]
    return replace(table, rows=(*table.rows, (Cell(PAPER_LABEL), *paper)))


def _with_reference(
    episodes_by_policy: Mapping[str, Sequence[Metrics]], reference: Sequence[Metrics]
) -> dict[str, Sequence[Metrics]]:
    rows = dict(episodes_by_policy)
    if reference:
        rows[REFERENCE_LABEL] = reference
    return rows


def _healthy_effort_change(
    episodes_by_policy: Mapping[str, Sequence[Metrics]], names: Sequence[str]
) -> list[Cell]:
    """Each row's mean healthy-leg effort against the zero baseline's, in % change."""
    healthy = _effort("healthy", "rms_torque_nm")

    def mean_effort(episodes: Sequence[Metrics]) -> float:
        summary = _summary([float(healthy(m)) for m in episodes])
        return float(summary["mean"]) if summary["n"] else math.nan

    zero = episodes_by_policy.get(NO_ASSISTANCE)
    base = mean_effort(zero) if zero else math.nan
    cells = []
    for name in names:
        if name == REFERENCE_LABEL or not math.isfinite(base) or base <= 0.0:
            cells.append(Cell(MISSING))
            continue
        change = PERCENT * (mean_effort(episodes_by_policy[name]) / base - 1.0)
        cells.append(Cell(MISSING if not math.isfinite(change) else f"{change:+.1f}"))
    return cells


def effort_table(
    episodes_by_policy: Mapping[str, Sequence[Metrics]], reference: Sequence[Metrics] = ()
) -> Table:
    """The wearer's effort and the exoskeleton's share: a row per policy, then the reference.

    Args:
        episodes_by_policy: each policy's :func:`episode_metrics`, one per episode.
        reference: the healthy reference's episodes (none: no reference row).

    Returns:
        The table, columns :data:`EFFORT_COLUMNS` and the healthy leg's effort change against
        the ``zero`` baseline ("–" without one).
    """
    rows = _with_reference(episodes_by_policy, reference)
    table = _policy_table(rows, EFFORT_COLUMNS)
    change = _healthy_effort_change(episodes_by_policy, list(rows))
    return replace(
        table,
        header=(*table.header, HEALTHY_EFFORT_CHANGE),
        rows=tuple((*row, cell) for row, cell in zip(table.rows, change, strict=True)),
        align=(*(table.align or ()), "right"),
    )


def clinical_table(
    episodes_by_policy: Mapping[str, Sequence[Metrics]], reference: Sequence[Metrics] = ()
) -> Table:
    """Clinical gait measures: a row per policy, then the healthy reference (if given)."""
    return _policy_table(_with_reference(episodes_by_policy, reference), CLINICAL_COLUMNS)
