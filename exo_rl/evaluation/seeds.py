"""The report's results over training seeds: each seed group's mean with its 95 % interval.

A seed group (:mod:`exo_rl.training.seed_group`) is one config trained with several seeds;
each member is evaluated on the same episodes as every other policy. Per policy and headline
metric (:data:`HEADLINE`), the value of a run is its mean over the episodes; a group's is the
mean over its members with the 95 % interval of that mean (:mod:`exo_rl.evaluation.intervals`);
a policy outside every group (a baseline, a single run) is one fixed value. The differences
table gives each group against the best baseline a device could run and against every other
group, each difference with its interval: a difference whose interval excludes 0 is one the
seeds support. Beside it, what the means hide: every policy walks the same episode seeds, so
each episode of each member is set against the episode of the same seed of the other (each of
its members, for a group): the share of those pairs the group is lower in, and the median of
their ratios.
A mean RMSE is ruled by a few episodes in which a controller stumbles; the median ratio is the
typical episode.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

from exo_rl.config.baselines import BASELINE_NAMES, PRIVILEGED_BASELINES
from exo_rl.evaluation.comparison import MISSING, PERCENT, LegRole, impaired_share, leg_of
from exo_rl.evaluation.document import Align, Cell, Table
from exo_rl.evaluation.intervals import difference_interval, mean_interval
from exo_rl.evaluation.metrics import Metrics


def _rmse(role: LegRole, joint: str) -> Callable[[Metrics], float]:
    return lambda m: float(leg_of(m, role)[joint]["tracking_rmse_deg"])


def _share(joint: str | None) -> Callable[[Metrics], float]:
    share = impaired_share(joint)
    return lambda m: PERCENT * float(share(m))


class Headline(NamedTuple):
    """A metric of the seeds tables: its header and how it reads off an episode."""

    header: str
    value: Callable[[Metrics], float]  # of one episode
    baseline_may_lead: bool  # lower is better, and a baseline may be "the best"
    paired: bool  # a ratio of two episodes' values means something (not a 0 / 1 flag)


HEADLINE: tuple[Headline, ...] = (
    Headline("impaired hip RMSE (deg)", _rmse("impaired", "hip"), True, True),
    Headline("impaired knee RMSE (deg)", _rmse("impaired", "knee"), True, True),
    Headline("healthy hip RMSE (deg)", _rmse("healthy", "hip"), False, True),
    Headline("healthy knee RMSE (deg)", _rmse("healthy", "knee"), False, True),
    Headline("impaired hip exo share (%)", _share("hip"), False, True),
    Headline("impaired knee exo share (%)", _share("knee"), False, True),
    Headline("impaired leg exo share (%)", _share(None), False, True),
    Headline(
        "failed episodes (%)",
        lambda m: PERCENT * float(bool(m["episode"]["failure"])),
        False,
        False,
    ),
)

# per row and headline: each member's value in each episode, by the episode's seed (NaN where
# an episode has none)
EpisodeValues = Mapping[str, Mapping[str, Sequence[Mapping[Any, float]]]]


def _episode_key(m: Metrics, position: int) -> Any:
    """What pairs an episode with another policy's: its seed (else its position)."""
    seed = m["episode"].get("seed")
    return seed if seed is not None else ("position", position)


def episode_values(
    episodes_by_policy: Mapping[str, Sequence[Metrics]], groups: Mapping[str, Sequence[str]]
) -> dict[str, dict[str, list[dict[Any, float]]]]:
    """Per row and headline: each member's value in each of its episodes, by episode seed.

    Rows: each group, then each policy outside them.
    """
    grouped = {name for names in groups.values() for name in names}
    rows: dict[str, Sequence[str]] = dict(groups)
    rows |= {name: (name,) for name in episodes_by_policy if name not in grouped}
    return {
        row: {
            h.header: [
                {
                    _episode_key(m, k): float(h.value(m))
                    for k, m in enumerate(episodes_by_policy[name])
                }
                for name in members
            ]
            for h in HEADLINE
        }
        for row, members in rows.items()
    }


def _run_value(episodes: Mapping[Any, float]) -> float:
    """A run's value of a metric: the mean over its episodes with a finite one."""
    values = [v for v in episodes.values() if math.isfinite(v)]
    return sum(values) / len(values) if values else math.nan


def values_over_seeds(by_episode: EpisodeValues) -> dict[str, dict[str, list[float]]]:
    """Per row and headline: its runs' values (each member's mean over its episodes)."""
    return {
        row: {header: [_run_value(run) for run in runs] for header, runs in metrics.items()}
        for row, metrics in by_episode.items()
    }


def paired_episodes(
    a: Sequence[Mapping[Any, float]], b: Sequence[Mapping[Any, float]]
) -> tuple[float, float]:
    """(share of episode pairs in which ``a`` is lower, median ratio a / b).

    Over every member of ``a`` against every member of ``b`` on the episodes (seeds) both
    walked; pairs with a value missing (or, for the ratio, ``b`` at 0) left out, ties not
    lower. (NaN, NaN) without a pair.
    """
    lower: list[bool] = []
    ratios: list[float] = []
    for run_a in a:
        for run_b in b:
            for key in run_a.keys() & run_b.keys():
                x, y = run_a[key], run_b[key]
                if math.isfinite(x) and math.isfinite(y):
                    lower.append(x < y)
                    if y > 0.0:
                        ratios.append(x / y)
    share = sum(lower) / len(lower) if lower else math.nan
    return share, float(np.median(ratios)) if ratios else math.nan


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
        for h in HEADLINE:
            runs = by_metric[h.header]
            mean, half = mean_interval(runs)
            cells.append(Cell(_text(mean, half, len([v for v in runs if math.isfinite(v)]))))
        rows.append(tuple(cells))
    numbers: list[Align] = ["right"] * len(HEADLINE)
    return Table(("policy", *(h.header for h in HEADLINE)), tuple(rows), ("left", *numbers))


def _best_baseline(values: Mapping[str, Mapping[str, list[float]]], header: str) -> str | None:
    devices = [
        name for name in values if name in BASELINE_NAMES and name not in PRIVILEGED_BASELINES
    ]
    finite = [(values[n][header][0], n) for n in devices if math.isfinite(values[n][header][0])]
    return min(finite)[1] if finite else None


def difference_rows(by_episode: EpisodeValues, groups: Sequence[str]) -> list[dict[str, Any]]:
    """Each group minus the best device baseline (per RMSE) and minus each later group.

    Each row: the difference of the means with its interval, relative to the other's mean, and
    (for a :attr:`Headline.paired` metric) the episodes' :func:`paired_episodes`.
    """
    values = values_over_seeds(by_episode)
    out: list[dict[str, Any]] = []
    for k, group in enumerate(groups):
        for h in HEADLINE:
            pairs = list(groups[k + 1 :])
            best = _best_baseline(values, h.header) if h.baseline_may_lead else None
            if best is not None:
                pairs.append(best)
            for other in pairs:
                diff, half = difference_interval(values[group][h.header], values[other][h.header])
                base = mean_interval(values[other][h.header])[0]
                relative = diff / base if math.isfinite(diff) and base > 0.0 else math.nan
                lower, ratio = (
                    paired_episodes(by_episode[group][h.header], by_episode[other][h.header])
                    if h.paired
                    else (math.nan, math.nan)
                )
                out.append(
                    {
                        "policy": group,
                        "minus": other,
                        "metric": h.header,
                        "diff": diff,
                        "half": half,
                        "relative": relative,
                        "episodes_lower": lower,
                        "median_ratio": ratio,
                    }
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
        relative, lower, ratio = r["relative"], r["episodes_lower"], r["median_ratio"]
        body.append(
            (
                Cell(r["policy"]),
                Cell(r["minus"]),
                Cell(r["metric"]),
                Cell(text),
                Cell(f"{PERCENT * relative:+.0f} %" if math.isfinite(relative) else MISSING),
                Cell(supported),
                Cell(f"{PERCENT * lower:.0f} %" if math.isfinite(lower) else MISSING),
                Cell(f"{ratio:.2f}" if math.isfinite(ratio) else MISSING),
            )
        )
    header = (
        "policy",
        "minus",
        "metric",
        "difference (95 % interval)",
        "relative",
        "interval excludes 0",
        "episodes lower",
        "median episode ratio",
    )
    aligns: tuple[Align, ...] = ("left", "left", "left", "right", "right", "left", "right", "right")
    return Table(header, tuple(body), aligns)


SEEDS_NOTE = (
    "A run's value is its mean over the evaluation episodes; a seed group's, the mean over its "
    "training seeds ± the half-width of the 95 % confidence interval of that mean (Student's "
    "t); baselines and single runs are one value (an analytic baseline is the same on every "
    "run). Differences: Welch's interval between two groups, the group's own against a "
    "baseline; the best baseline of a metric is the lowest of those a device could run (not a "
    "privileged one). Relative: the difference over the other's mean. Episodes lower: of every "
    "episode of every member set against the same episode of the other (each of its members), "
    "the share in which the group's value is lower; median episode ratio: the median of those "
    "pairs' ratios (a mean is ruled by the few episodes a controller stumbles in, the median "
    "is the typical one)."
)
