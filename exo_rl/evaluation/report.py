"""Evaluation reports: the files a researcher reads at a glance, written from recorded episodes.

:func:`write_report` writes into one folder::

    metrics.json              every metric of every episode, and their aggregate (schema below)
    episodes.csv              one row per (policy, episode): the episode's metrics, flattened
    figures/gait_cycles.png   :func:`exo_rl.evaluation.plots.plot_gait_cycles` of all policies
    report.md                 summary line, comparison table, the wearer's effort and the
                              clinical gait measures (beside a healthy reference), the
                              centre-of-mass table, the figure,
                              how to reproduce, the config (collapsed), the notes
    report.html               the same document on one self-contained page (the figure inline
                              as base64 PNG; no JavaScript, no external resource)

``metrics.json`` is strict JSON (NaN and infinities are ``null``)::

    schema                      "exo_rl.evaluation/1"
    title, command              from the :class:`ReportContext`
    seeds                       the evaluation seeds, list of int
    settle_s                    start-up time left out of every metric, s
    policies.<name>.episodes    [episode_metrics(record, settle_s), ...], in the records' order
    policies.<name>.aggregate   aggregate(episodes)
    reference.episodes          the healthy reference's episode_metrics (the same seeds without
    reference.aggregate         the impairment, unassisted), when the report has one
    seed_groups.<group>         with seed groups: members, each headline's values per member
                                (exo_rl.evaluation.seeds) and the differences with intervals

The leaves of the episodes are described in :mod:`exo_rl.evaluation.metrics`' docstring, the
aggregate's in :mod:`exo_rl.evaluation.aggregation`'s.

``episodes.csv``: columns ``policy``, ``seed``, then every scalar leaf of the episode metrics
under its dotted key (``legs.left.knee.tracking_rmse_deg``) in the order of the metrics' schema
(the union over all episodes at every level, so the order does not depend on the order of the
episodes; ``episode.seed`` is the ``seed`` column). Numbers at full precision, booleans
``true`` / ``false``; NaN, None and a leaf an episode lacks are empty cells.

The two documents come from one model (:mod:`exo_rl.evaluation.document`: a list of blocks
whose tables are rows of cells formatted once, by :mod:`exo_rl.evaluation.comparison`); the
Markdown and HTML renderers only wrap those strings.
"""

from __future__ import annotations

import csv
import json
import math
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from exo_rl.evaluation.aggregation import aggregate, to_jsonable
from exo_rl.evaluation.comparison import (
    CLINICAL_NOTE,
    COM_NOTE,
    COMPARISON_NOTE,
    EFFORT_NOTE,
    clinical_table,
    com_excursion_table,
    comparison_table,
    effort_table,
)
from exo_rl.evaluation.cycles import SETTLE_S
from exo_rl.evaluation.document import (
    Block,
    Code,
    Figure,
    Heading,
    Items,
    Paragraph,
    html_page,
    markdown_page,
)
from exo_rl.evaluation.metrics import Metrics, episode_metrics
from exo_rl.evaluation.plots import plot_gait_cycles
from exo_rl.evaluation.record import EpisodeRecord
from exo_rl.evaluation.seeds import (
    SEEDS_NOTE,
    difference_rows,
    difference_table,
    episode_values,
    seed_table,
    values_over_seeds,
)
from exo_rl.names import SIDES

SCHEMA = "exo_rl.evaluation/1"
FILES: dict[str, str] = {
    "metrics": "metrics.json",
    "episodes_csv": "episodes.csv",
    "markdown": "report.md",
    "html": "report.html",
    "figure": "figures/gait_cycles.png",
}


@dataclass(frozen=True)
class ReportContext:
    """What the report says about how its episodes were produced.

    Attributes:
        title: the report's title, e.g. "exo_rl evaluation: default config".
        command: the command line that produced the report.
        config_yaml: the resolved run config of the evaluation env, YAML text.
        seeds: the evaluation seeds.
        notes: extra lines (e.g. the training time of each run).
        groups: seed groups, display name -> the names of their members among the policies
            (:class:`exo_rl.evaluation.runner.PolicySet`); the report then gives their means
            over training seeds (:mod:`exo_rl.evaluation.seeds`).
    """

    title: str
    command: str
    config_yaml: str
    seeds: tuple[int, ...]
    notes: tuple[str, ...] = ()
    groups: Mapping[str, tuple[str, ...]] = field(default_factory=dict)


# --- the document --------------------------------------------------------------------------


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def _seeds_text(seeds: Sequence[int]) -> str:
    if len(seeds) > 2 and list(seeds) == list(range(seeds[0], seeds[0] + len(seeds))):
        return f"{seeds[0]}-{seeds[-1]}"
    return ", ".join(str(s) for s in seeds)


def _summary_line(
    records: Mapping[str, Sequence[EpisodeRecord]], context: ReportContext, settle_s: float
) -> str:
    everything = [r for rs in records.values() for r in rs]
    sides = Counter(r.impaired_side for r in everything)
    if len(sides) == 1:
        impaired = f"Impaired leg: {everything[0].impaired_side}, in every episode."
    else:
        split = ", ".join(f"{side} in {sides[side]}" for side in SIDES)
        impaired = f"Impaired leg: each episode's own ({split} of {len(everything)} episodes)."
    counts = {len(rs) for rs in records.values()}
    if len(counts) == 1:
        episodes = f"{_count(counts.pop(), 'episode')} per policy"
    else:
        episodes = "episodes per policy: " + ", ".join(
            f"{n} {len(rs)}" for n, rs in records.items()
        )
    modes = ", ".join(sorted({r.mode for r in everything}))
    return (
        f"{impaired} {episodes}, {_count(len(context.seeds), 'seed')} "
        f"({_seeds_text(context.seeds)}); "
        f"{modes} support; metrics after the first {settle_s:g} s of each episode."
    )


def _document(
    records: Mapping[str, Sequence[EpisodeRecord]],
    episodes_by_policy: Mapping[str, Sequence[Metrics]],
    context: ReportContext,
    settle_s: float,
    figure: Path,
    reference: Sequence[Metrics],
) -> list[Block]:
    blocks: list[Block] = [
        Heading(context.title, 1),
        Paragraph(_summary_line(records, context, settle_s)),
        Heading("Comparison", 2),
        comparison_table(episodes_by_policy),
        Paragraph(COMPARISON_NOTE, note=True),
        *_seed_blocks(episodes_by_policy, context),
        Heading("The wearer's effort and the exoskeleton's share", 2),
        effort_table(episodes_by_policy, reference),
        Paragraph(EFFORT_NOTE, note=True),
        Heading("Clinical gait measures", 2),
        clinical_table(episodes_by_policy, reference),
        Paragraph(CLINICAL_NOTE, note=True),
        Heading("Centre-of-mass excursions", 2),
        com_excursion_table(episodes_by_policy),
        Paragraph(COM_NOTE, note=True),
        Heading("Gait cycles", 2),
        Figure(
            figure,
            FILES["figure"],
            "Hip and knee angles and exoskeleton torques over each leg's gait cycle: each "
            "policy's mean ± SD over all cycles of all its episodes, the reference dashed.",
        ),
        Heading("Reproduce", 2),
        Code(context.command, "sh"),
        Heading("Configuration", 2),
        Code(context.config_yaml, "yaml", summary="Resolved run config of the evaluation env"),
    ]
    if context.notes:
        blocks += [Heading("Notes", 2), Items(context.notes)]
    return blocks


def _seed_blocks(
    episodes_by_policy: Mapping[str, Sequence[Metrics]], context: ReportContext
) -> list[Block]:
    """The results over training seeds, when the evaluation has seed groups."""
    if not context.groups:
        return []
    by_episode = episode_values(episodes_by_policy, context.groups)
    return [
        Heading("Over training seeds", 2),
        seed_table(values_over_seeds(by_episode)),
        Heading("Differences over training seeds", 3),
        difference_table(difference_rows(by_episode, list(context.groups))),
        Paragraph(SEEDS_NOTE, note=True),
    ]


# --- metrics.json and episodes.csv ---------------------------------------------------------


def _skeleton(trees: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The union of the trees' keys at every level, in first-seen order (leaves: None)."""
    out: dict[str, Any] = {}
    for key in dict.fromkeys(k for tree in trees for k in tree):
        present = [tree[key] for tree in trees if key in tree]
        subtrees = [v for v in present if isinstance(v, Mapping)]
        out[key] = _skeleton(subtrees) if subtrees else None
    return out


def _dotted(skeleton: Mapping[str, Any], prefix: str = "") -> list[str]:
    keys = []
    for key, sub in skeleton.items():
        keys += _dotted(sub, f"{prefix}{key}.") if sub is not None else [f"{prefix}{key}"]
    return keys


def _leaf(tree: Mapping[str, Any], dotted: str) -> Any:
    value: Any = tree
    for part in dotted.split("."):
        if not isinstance(value, Mapping) or part not in value:
            return None
        value = value[part]
    return value


def _csv_text(value: Any) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value) if isinstance(value, float) else str(value)


def _write_csv(path: Path, episodes_by_policy: Mapping[str, Sequence[Metrics]]) -> None:
    trees = [to_jsonable(m) for eps in episodes_by_policy.values() for m in eps]
    columns = [k for k in _dotted(_skeleton(trees)) if k != "episode.seed"]
    with path.open("w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(["policy", "seed", *columns])
        for name, episodes in episodes_by_policy.items():
            for m in episodes:
                tree = to_jsonable(m)
                cells = [_leaf(tree, k) for k in ("episode.seed", *columns)]
                writer.writerow([name, *(_csv_text(v) for v in cells)])


def _metrics_json(
    episodes_by_policy: Mapping[str, Sequence[Metrics]],
    context: ReportContext,
    settle_s: float,
    reference: Sequence[Metrics],
) -> str:
    document: dict[str, Any] = {
        "schema": SCHEMA,
        "title": context.title,
        "command": context.command,
        "seeds": list(context.seeds),
        "settle_s": settle_s,
        "policies": {
            name: {"aggregate": aggregate(episodes), "episodes": list(episodes)}
            for name, episodes in episodes_by_policy.items()
        },
    }
    if reference:
        document["reference"] = {"aggregate": aggregate(reference), "episodes": list(reference)}
    if context.groups:
        by_episode = episode_values(episodes_by_policy, context.groups)
        values = values_over_seeds(by_episode)
        differences = difference_rows(by_episode, list(context.groups))
        document["seed_groups"] = {
            group: {
                "members": list(members),
                "values": values[group],
                "differences": [r for r in differences if r["policy"] == group],
            }
            for group, members in context.groups.items()
        }
    return json.dumps(to_jsonable(document, strict=True), indent=2, allow_nan=False) + "\n"


def prepare_folder(out_dir: Path) -> None:
    """Creates the report's folder and checks that it can be written, before anything is run.

    Raises:
        OSError: the folder cannot be created or written (a file in the way, no permission).
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    probe = out_dir / ".write-test"
    probe.write_text("")
    probe.unlink()


def write_report(
    records: Mapping[str, Sequence[EpisodeRecord]],
    out_dir: Path,
    context: ReportContext,
    settle_s: float = SETTLE_S,
    reference: Sequence[EpisodeRecord] = (),
) -> dict[str, Path]:
    """Writes metrics.json, episodes.csv, the gait-cycle figure, report.md and report.html.

    Args:
        records: each policy's episodes, by the policy's name (same seeds, same order).
        out_dir: the report's folder (created).
        context: title, command, config and seeds of the evaluation.
        settle_s: start-up time after each reset left out of every metric, s.
        reference: the healthy reference's episodes
            (:func:`exo_rl.evaluation.runner.healthy_reference`), shown beside the policies
            in the effort and clinical tables and kept in metrics.json; none: no reference.

    Returns:
        The paths written, keyed "metrics", "episodes_csv", "markdown", "html", "figure".

    Raises:
        ValueError: if there is no policy, a policy without episodes, or a negative
            ``settle_s``.
    """
    if not records:
        raise ValueError("write_report needs at least one policy's records")
    empty = [name for name, rs in records.items() if not rs]
    if empty:
        raise ValueError(f"policies without episodes: {', '.join(empty)}")
    if not settle_s >= 0.0:
        raise ValueError(f"settle_s must be >= 0, got {settle_s}")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {key: out_dir / name for key, name in FILES.items()}
    episodes = {name: [episode_metrics(r, settle_s) for r in rs] for name, rs in records.items()}
    reference_metrics = [episode_metrics(r, settle_s) for r in reference]
    paths["metrics"].write_text(
        _metrics_json(episodes, context, settle_s, reference_metrics), encoding="utf-8"
    )
    _write_csv(paths["episodes_csv"], episodes)
    # matplotlib reads text between two "$" as mathtext: a title is shown literally.
    figure_title = context.title.replace("$", r"\$")
    plot_gait_cycles(records, paths["figure"], title=figure_title, settle_s=settle_s)
    blocks = _document(records, episodes, context, settle_s, paths["figure"], reference_metrics)
    paths["markdown"].write_text(markdown_page(blocks), encoding="utf-8")
    paths["html"].write_text(html_page(context.title, blocks), encoding="utf-8")
    return paths
