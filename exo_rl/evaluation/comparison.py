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
LegRole = Literal["impaired", "healthy"]


def _side(m: Metrics, role: LegRole) -> str:
    """The episode's impaired side, or its other side."""
    impaired = str(m["episode"]["impaired_side"])
    return impaired if role == "impaired" else next(s for s in SIDES if s != impaired)


def _leg(m: Metrics, role: LegRole) -> Metrics:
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
    return lambda m: _leg(m, role)[joint]["tracking_rmse_deg"]


def _peak(joint: str, phase: str) -> Callable[[Metrics], Any]:
    return lambda m: _leg(m, "impaired")[joint]["peak_torque_nm"][phase]


def _com(role: LegRole, segment: str) -> Callable[[Metrics], Any]:
    return lambda m: _leg(m, role)["com_excursion_mm"][segment]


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
    Column("falls", lambda m: m["episode"]["fell"], count=True),
    Column("instabilities", lambda m: m["episode"]["instability"], count=True),
    Column("return", lambda m: m["episode"]["return"], decimals=1),
)
COM_COLUMNS: tuple[Column, ...] = tuple(
    Column(f"{role} {segment} (mm)", _com(role, segment), decimals=1)
    for role in ("impaired", "healthy")
    for segment in SEGMENTS
)
COMPARISON_NOTE = (
    "Mean ± SD over episodes. Impaired / healthy: each episode's own legs. RMSE: joint angle "
    "against the reference. Over design limits: samples with any motor above its design limit. "
    "Peak torques: max |exoskeleton torque| of the impaired leg's motors in that phase. Phase "
    "lag: how far the left hip runs behind the right (healthy gait: about 0.5). Falls, "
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
