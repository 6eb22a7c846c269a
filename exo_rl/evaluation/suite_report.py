"""The report of an evaluation suite: where each policy wins, at a glance, and why.

:func:`write_suite_report` writes into one folder::

    conditions/<name>/        each condition's full evaluation report (exo_rl.evaluation.report)
    figures/suite_ratios.png  :func:`plot_suite_ratios`: per condition and policy, the impaired
                              leg's RMSE over the best baseline's, the healthy leg's over no
                              assistance's (each the worse of hip and knee)
    metrics.json              per condition: its overrides, the training ranges beside them,
                              each policy's means over its episodes (tracking RMSE per leg role
                              and joint, time over the limits, failed episodes), each episode's
                              tracking RMSE in the seeds' order, its ratios and verdict
                              (schema "exo_rl.suite/1")
    report.md, report.html    the worst case over conditions per policy, the figure, then a
                              section per condition (its overrides beside the training ranges,
                              its comparison table)

Each policy's means over a condition's episodes and its verdict against the criteria come
from :mod:`exo_rl.evaluation.suite_verdicts`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from exo_rl.config.run import RunConfig
from exo_rl.evaluation.aggregation import to_jsonable
from exo_rl.evaluation.comparison import (
    COMPARISON_NOTE,
    MISSING,
    comparison_table,
)
from exo_rl.evaluation.document import (
    Align,
    Block,
    Code,
    Figure,
    Heading,
    Paragraph,
    Table,
    html_page,
    markdown_page,
)
from exo_rl.evaluation.metrics import Metrics, episode_metrics
from exo_rl.evaluation.plots import plot_suite_ratios
from exo_rl.evaluation.record import EpisodeRecord
from exo_rl.evaluation.report import ReportContext, write_report
from exo_rl.evaluation.suite import (
    SuiteCondition,
    SuiteConfig,
    outside_training,
    resolved_value,
    training_ranges,
)
from exo_rl.evaluation.suite_verdicts import (
    CRITERIA,
    HEALTHY_RATIO,
    IMPAIRED_RATIO,
    PolicyMeans,
    Verdict,
    means_json,
    policy_means,
    verdicts,
)
from exo_rl.names import MOTORISED_JOINTS

SCHEMA = "exo_rl.suite/1"
FIGURE = "figures/suite_ratios.png"


def phase_table(means: Mapping[str, Mapping[str, PolicyMeans]]) -> Table:
    """The device's phase-estimate error per condition (rows) and policy (columns), %."""
    policies = list(dict.fromkeys(p for by_policy in means.values() for p in by_policy))
    values = [[by[p].phase_error_percent if p in by else math.nan for p in policies]
              for by in means.values()]  # fmt: skip
    rows = [[c, *(f"{v:.1f}" if math.isfinite(v) else MISSING for v in vs)]
            for c, vs in zip(means, values, strict=True)]  # fmt: skip
    right: list[Align] = ["right"] * len(policies)
    return Table.of(("condition", *policies), rows, ["left", *right])


def _ratio(x: float) -> str:
    return "–" if not math.isfinite(x) else f"{x:.2f}"


def _worst(pairs: Sequence[tuple[float, str]]) -> str:
    finite = [(x, c) for x, c in pairs if math.isfinite(x)]
    if not finite:
        return "–"
    x, c = max(finite)
    return f"{x:.2f} ({c})"


def summary_table(
    means: Mapping[str, Mapping[str, PolicyMeans]], judged: Mapping[str, Mapping[str, Verdict]]
) -> Table:
    """The worst case over conditions of each policy (rows), with the condition it is in."""
    policies = list(dict.fromkeys(p for by_policy in means.values() for p in by_policy))
    rows = []
    for p in policies:
        conds = [c for c in means if p in means[c]]
        cells: list[object] = [p]
        for joint in MOTORISED_JOINTS:
            cells.append(_worst([(judged[c][p].impaired_ratio[joint], c) for c in conds]))
        for joint in MOTORISED_JOINTS:
            cells.append(_worst([(judged[c][p].healthy_ratio[joint], c) for c in conds]))
        for joint in MOTORISED_JOINTS:
            cells.append(_worst([(means[c][p].rmse_deg["impaired", joint], c) for c in conds]))
        cells.append(_worst([(means[c][p].over_limit_percent, c) for c in conds]))
        failures = sum(means[c][p].failures for c in conds)
        episodes = sum(means[c][p].episodes for c in conds)
        trips = sum(means[c][p].trips for c in conds)
        cells.append(f"{failures}/{episodes}" + (f" ({trips} trips)" if failures else ""))
        verdicts_of = [judged[c][p].passed for c in conds]
        judged_conds = [v for v in verdicts_of if v is not None]
        cells.append(f"{sum(judged_conds)}/{len(judged_conds)}" if judged_conds else "–")
        rows.append(cells)
    header = (
        "policy",
        *(f"impaired {j} / best baseline" for j in MOTORISED_JOINTS),
        *(f"healthy {j} / no assistance" for j in MOTORISED_JOINTS),
        *(f"impaired {j} RMSE (deg)" for j in MOTORISED_JOINTS),
        "over design limits (%)",
        "failed episodes",
        "conditions passed",
    )
    right: list[Align] = ["right"] * (len(header) - 1)
    align: list[Align] = ["left", *right]
    return Table.of(header, rows, align)


def _value_text(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_value_text(v) for v in value) + "]"
    return f"{value:g}" if isinstance(value, float) else str(value)


def _range_rows(
    label: str, overrides: Mapping[str, Any], run: RunConfig, trained: RunConfig
) -> list[tuple[str, ...]]:
    ranges = training_ranges(trained, list(overrides))
    rows: list[tuple[str, ...]] = []
    for key, value in overrides.items():
        acting = resolved_value(key, value, run)
        shown = _value_text(acting)
        if acting is not value:
            shown = f"{_value_text(value)} ({shown})"
        allowed = ranges.get(key)
        where = "–" if allowed is None else _value_text(list(allowed))
        outside = allowed is not None and outside_training(acting, allowed)
        flag = "" if allowed is None else ("OUTSIDE" if outside else "inside")
        rows.append((label, key.removeprefix("env."), shown, where, flag))
    return rows


def conditions_table(
    suite: SuiteConfig, conditions: Sequence[SuiteCondition], trained: RunConfig
) -> Table:
    """The suite's common overrides, then each condition's own, beside ``trained``'s ranges."""
    rows = _range_rows("(every condition)", suite.common, conditions[0].run, trained)
    for condition in conditions:
        rows += _range_rows(condition.name, condition.own, condition.run, trained)
    header = ("condition", "key", "value", f"trained on ('{trained.name}')", "")
    return Table.of(header, rows)


def _condition_blocks(
    condition: SuiteCondition,
    episodes: Mapping[str, Sequence[Metrics]],
    judged: Mapping[str, Verdict],
) -> list[Block]:
    passed = [p for p, v in judged.items() if v.passed]
    unjudged = all(v.passed is None for v in judged.values())
    ratios = "; ".join(
        f"{p}: impaired {'/'.join(_ratio(v.impaired_ratio[j]) for j in MOTORISED_JOINTS)}, "
        f"healthy {'/'.join(_ratio(v.healthy_ratio[j]) for j in MOTORISED_JOINTS)}"
        for p, v in judged.items()
    )
    return [
        Heading(f"{condition.name}: {condition.description}", 3),
        comparison_table(episodes),
        Paragraph(
            f"Ratios (hip/knee): {ratios}. Meets the criteria: "
            f"{'not judged (no baseline evaluated)' if unjudged else ', '.join(passed) or 'none'}."
            f" Full report: "
            f"conditions/{condition.name}/report.md.",
            note=True,
        ),
    ]


def write_suite_report(
    suite: SuiteConfig,
    conditions: Sequence[SuiteCondition],
    results: Mapping[str, tuple[Mapping[str, Sequence[EpisodeRecord]], Sequence[str]]],
    baselines: Sequence[str],
    trained: RunConfig,
    out_dir: Path,
    command: str,
) -> dict[str, Path]:
    """Writes the suite's report (module docstring); returns the paths, keyed by kind.

    Args:
        suite: the suite.
        conditions: its conditions as evaluated.
        results: condition -> (policy -> its episodes, notes), from
            :func:`exo_rl.evaluation.suite.run_suite`.
        baselines: the names of the baselines among the policies.
        trained: the config the policies were trained on (the first run's; without a run,
            the base config), whose ranges are shown beside the conditions.
        out_dir: the folder (created).
        command: the command that reproduces the report.
    """
    out_dir = Path(out_dir)
    (out_dir / "figures").mkdir(parents=True, exist_ok=True)
    episodes: dict[str, dict[str, list[Metrics]]] = {}
    means: dict[str, dict[str, PolicyMeans]] = {}
    judged: dict[str, dict[str, Verdict]] = {}
    for condition in conditions:
        records, notes = results[condition.name]
        context = ReportContext(
            title=f"exo_rl suite '{suite.name}', condition '{condition.name}'",
            command=command,
            config_yaml="",
            seeds=tuple(range(suite.seed, suite.seed + suite.episodes)),
            notes=tuple(notes),
        )
        write_report(records, out_dir / "conditions" / condition.name, context)
        episodes[condition.name] = {
            p: [episode_metrics(r) for r in rs] for p, rs in records.items()
        }
        means[condition.name] = {p: policy_means(e) for p, e in episodes[condition.name].items()}
        judged[condition.name] = verdicts(means[condition.name], baselines)
    figure = out_dir / FIGURE
    plot_suite_ratios(
        {c: {p: v.impaired_ratio for p, v in by.items()} for c, by in judged.items()},
        {c: {p: v.healthy_ratio for p, v in by.items()} for c, by in judged.items()},
        (IMPAIRED_RATIO, HEALTHY_RATIO),
        {c: {p: m.failures for p, m in by.items()} for c, by in means.items()},
        figure,
        title=f"suite '{suite.name}': where each policy wins",
    )
    blocks: list[Block] = [
        Heading(f"exo_rl evaluation suite '{suite.name}'", 1),
        Paragraph(
            f"{suite.description} {len(conditions)} conditions, {suite.episodes} episodes per "
            f"policy and condition (seeds {suite.seed}-{suite.seed + suite.episodes - 1}, the "
            f"same for every policy). Criteria: {CRITERIA}."
        ),
        Heading("Worst case over the conditions", 2),
        summary_table(means, judged),
        Paragraph(
            "Each cell: the largest value over the conditions, and the condition it is in. "
            "Ratios of the mean RMSE over a condition's episodes; the best baseline is the one "
            "with the lowest RMSE of that joint that finished every episode, among those a "
            "device could run (not a privileged one). Failed episodes: ended by a fall, a "
            "joint beyond its stop or an instability.",
            note=True,
        ),
        Figure(
            figure,
            FIGURE,
            f"Per condition (rows) and policy (columns): left, the impaired leg's RMSE over the "
            f"best baseline's; right, the healthy leg's over no assistance's (the worse of hip "
            f"and knee). Green at or below the criteria ({IMPAIRED_RATIO}, {HEALTHY_RATIO}), "
            f"red above; an x: a failed episode in that condition.",
        ),
        Heading("Gait phase estimated on the device", 2),
        phase_table(means),
        Paragraph(
            "RMS of the gait phase a device estimates from the hip angles and the insoles "
            "(exo_rl.device.phase_estimation: the thigh's phase portrait) against the "
            "wearer's own, % of a cycle, mean over the condition's episodes; under zero the "
            "wearer walks unassisted. A policy on the sensor observation (and a baseline with "
            "baselines.phase: estimated) acts on it; a privileged one reads the simulator's "
            "phase.",
            note=True,
        ),
        Heading("Conditions and the training distribution", 2),
        Paragraph(
            "Every condition starts from the first rows and sets its own keys below them; "
            "the last column says whether the value lies inside the range (or the choices) "
            "the runs drew from in training.",
            note=True,
        ),
        conditions_table(suite, conditions, trained),
        Heading("Per condition", 2),
        Paragraph(COMPARISON_NOTE, note=True),
    ]
    for condition in conditions:
        blocks += _condition_blocks(condition, episodes[condition.name], judged[condition.name])
    blocks += [Heading("Reproduce", 2), Code(command, "sh")]
    metrics = {
        "schema": SCHEMA,
        "suite": suite.name,
        "command": command,
        "seeds": list(range(suite.seed, suite.seed + suite.episodes)),
        "criteria": CRITERIA,
        "conditions": {
            c.name: {
                "description": c.description,
                "overrides": c.overrides,
                "training_ranges": {
                    k: list(v) for k, v in training_ranges(trained, list(c.overrides)).items()
                },
                "policies": {
                    p: {
                        **means_json(means[c.name][p]),
                        "ratios": {
                            "impaired_to_best_baseline": judged[c.name][p].impaired_ratio,
                            "healthy_to_no_assistance": judged[c.name][p].healthy_ratio,
                        },
                        "passed": judged[c.name][p].passed,
                    }
                    for p in episodes[c.name]
                },
            }
            for c in conditions
        },
    }
    paths = {
        "metrics": out_dir / "metrics.json",
        "markdown": out_dir / "report.md",
        "html": out_dir / "report.html",
        "figure": figure,
    }
    text = json.dumps(to_jsonable(metrics, strict=True), indent=1, allow_nan=False)
    paths["metrics"].write_text(text, encoding="utf-8")
    paths["markdown"].write_text(markdown_page(blocks), encoding="utf-8")
    paths["html"].write_text(html_page(f"suite {suite.name}", blocks), encoding="utf-8")
    return paths
