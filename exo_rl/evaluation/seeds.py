"""The report's results over training seeds: each seed group's mean with its 95 % interval.

A seed group (:mod:`exo_rl.training.seed_group`) is one config trained with several seeds;
each member is evaluated on the same episodes as every other policy. Per policy and headline
metric (:data:`HEADLINE`), the value of a run is its mean over the episodes; a group's is the
mean over its members with the 95 % interval of that mean (:mod:`exo_rl.evaluation.intervals`);
a policy outside every group (a baseline, a single run) is one fixed value. The differences
table gives each group against the best baseline a device could run and against every other
group, each difference with its interval: a difference whose interval excludes 0 is one the
seeds support.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from exo_rl.config.baselines import BASELINE_NAMES, PRIVILEGED_BASELINES
from exo_rl.evaluation.comparison import MISSING, PERCENT, LegRole, leg_of
from exo_rl.evaluation.document import Align, Cell, Table
from exo_rl.evaluation.intervals import difference_interval, mean_interval
from exo_rl.evaluation.metrics import Metrics


def _rmse(role: LegRole, joint: str) -> Callable[[Metrics], float]:
    return lambda m: float(leg_of(m, role)[joint]["tracking_rmse_deg"])


def _share(joint: str) -> Callable[[Metrics], float]:
    return lambda m: PERCENT * float(leg_of(m, "impaired")[joint]["exo_share"]["all"])


# (header, value of one episode, lower is better and a baseline may be "the best")
HEADLINE: tuple[tuple[str, Callable[[Metrics], float], bool], ...] = (
    ("impaired hip RMSE (deg)", _rmse("impaired", "hip"), True),
    ("impaired knee RMSE (deg)", _rmse("impaired", "knee"), True),
    ("healthy hip RMSE (deg)", _rmse("healthy", "hip"), False),
    ("healthy knee RMSE (deg)", _rmse("healthy", "knee"), False),
    ("impaired hip exo share (%)", _share("hip"), False),
    ("impaired knee exo share (%)", _share("knee"), False),
    ("failed episodes (%)", lambda m: PERCENT * float(bool(m["episode"]["failure"])), False),
)


def _run_value(episodes: Sequence[Metrics], value: Callable[[Metrics], float]) -> float:
    """A run's value of a metric: the mean over its episodes with a finite one."""
    values = [v for v in (value(m) for m in episodes) if math.isfinite(v)]
    return sum(values) / len(values) if values else math.nan


def values_over_seeds(
    episodes_by_policy: Mapping[str, Sequence[Metrics]], groups: Mapping[str, Sequence[str]]
) -> dict[str, dict[str, list[float]]]:
    """Per row (each group, then each policy outside them) and headline: its runs' values."""
    grouped = {name for names in groups.values() for name in names}
    rows: dict[str, Sequence[str]] = dict(groups)
    rows |= {name: (name,) for name in episodes_by_policy if name not in grouped}
    return {
        row: {
            header: [_run_value(episodes_by_policy[m], value) for m in members]
            for header, value, _ in HEADLINE
        }
        for row, members in rows.items()
    }


def _text(mean: float, half: float, n: int) -> str:
    if not math.isfinite(mean):
        return MISSING
    if n < 2:
        return f"{mean:.2f}"
    half_text = f"{half:.2f}" if math.isfinite(half) else "?"
    return f"{mean:.2f} ± {half_text} ({n} seeds)"


def seed_table(values: Mapping[str, Mapping[str, list[float]]]) -> Table:
    """Each row's headline metrics: a group's mean ± 95 % half-width, a fixed policy's value."""
    rows = []
    for row, by_metric in values.items():
        cells = [Cell(row)]
        for name, _, _ in HEADLINE:
            runs = by_metric[name]
            mean, half = mean_interval(runs)
            cells.append(Cell(_text(mean, half, len([v for v in runs if math.isfinite(v)]))))
        rows.append(tuple(cells))
    numbers: list[Align] = ["right"] * len(HEADLINE)
    return Table(("policy", *(h for h, _, _ in HEADLINE)), tuple(rows), ("left", *numbers))


def _best_baseline(values: Mapping[str, Mapping[str, list[float]]], header: str) -> str | None:
    devices = [
        name for name in values if name in BASELINE_NAMES and name not in PRIVILEGED_BASELINES
    ]
    finite = [(values[n][header][0], n) for n in devices if math.isfinite(values[n][header][0])]
    return min(finite)[1] if finite else None


def difference_rows(
    values: Mapping[str, Mapping[str, list[float]]], groups: Sequence[str]
) -> list[dict[str, Any]]:
    """Each group minus the best device baseline (per RMSE) and minus each later group."""
    out: list[dict[str, Any]] = []
    for k, group in enumerate(groups):
        for header, _, baseline_may_lead in HEADLINE:
            pairs = list(groups[k + 1 :])
            best = _best_baseline(values, header) if baseline_may_lead else None
            if best is not None:
                pairs.append(best)
            for other in pairs:
                diff, half = difference_interval(values[group][header], values[other][header])
                out.append(
                    {"policy": group, "minus": other, "metric": header, "diff": diff, "half": half}
                )
    return out


def difference_table(rows: Sequence[Mapping[str, Any]]) -> Table:
    """The differences of :func:`difference_rows`: each with its interval and what it shows."""
    body = []
    for r in rows:
        diff, half = r["diff"], r["half"]
        text = MISSING if not math.isfinite(diff) else f"{diff:+.2f}"
        if math.isfinite(diff) and math.isfinite(half):
            text += f" ± {half:.2f}"
            supported = "yes" if abs(diff) > half else "no"
        else:
            supported = MISSING
        body.append(
            (Cell(r["policy"]), Cell(r["minus"]), Cell(r["metric"]), Cell(text), Cell(supported))
        )
    header = ("policy", "minus", "metric", "difference (95 % interval)", "interval excludes 0")
    return Table(header, tuple(body), ("left", "left", "left", "right", "left"))


SEEDS_NOTE = (
    "A run's value is its mean over the evaluation episodes; a seed group's, the mean over its "
    "training seeds ± the half-width of the 95 % confidence interval of that mean (Student's "
    "t); baselines and single runs are one value (an analytic baseline is the same on every "
    "run). Differences: Welch's interval between two groups, the group's own against a "
    "baseline; the best baseline of a metric is the lowest of those a device could run (not a "
    "privileged one)."
)
