"""Evaluation reports: the files a researcher reads at a glance, written from recorded episodes.

:func:`write_report` writes into one folder::

    metrics.json              every metric of every episode, and their aggregate (schema below)
    episodes.csv              one row per (policy, episode): the episode's metrics, flattened
    figures/gait_cycles.png   :func:`exo_rl.evaluation.plots.plot_gait_cycles` of all policies
    report.md                 summary line, comparison table, centre-of-mass table, the figure,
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

The leaves of both are described in :mod:`exo_rl.evaluation.metrics`' docstring.

``episodes.csv``: columns ``policy``, ``seed``, then every scalar leaf of the episode metrics
under its dotted key (``legs.left.knee.tracking_rmse_deg``) in the order of the metrics' schema
(the union over all episodes at every level, so the order does not depend on the order of the
episodes; ``episode.seed`` is the ``seed`` column). Numbers at full precision, booleans
``true`` / ``false``; NaN, None and a leaf an episode lacks are empty cells.

The two documents come from one model (a list of blocks whose tables are rows of cells
formatted once, :class:`Cell`); the Markdown and HTML renderers only wrap those strings. The
"impaired" and "healthy" columns are each episode's own legs (``episode.impaired_side``), so a
policy evaluated with a random impaired side is summarised correctly. Cells are mean ± SD over
the episodes with a finite value (SD with ddof 1, left out below two episodes; "(n = k)" when
fewer than all episodes have one), the same rules as :func:`~exo_rl.evaluation.metrics.aggregate`.
"""

from __future__ import annotations

import base64
import csv
import html
import json
import math
import re
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, Protocol

from exo_rl.evaluation.metrics import (
    PAPER_COM_EXCURSION_MM,
    SETTLE_S,
    Metrics,
    aggregate,
    episode_metrics,
    to_jsonable,
)
from exo_rl.evaluation.plots import plot_gait_cycles
from exo_rl.evaluation.record import EpisodeRecord
from exo_rl.names import MOTORISED_JOINTS, SEGMENTS, SIDES

SCHEMA = "exo_rl.evaluation/1"
FILES: dict[str, str] = {
    "metrics": "metrics.json",
    "episodes_csv": "episodes.csv",
    "markdown": "report.md",
    "html": "report.html",
    "figure": "figures/gait_cycles.png",
}
MISSING = "–"  # a cell without any finite value
PERCENT = 100.0
PAPER_LABEL = "paper (Ning et al. 2025, loaded walking)"
LegRole = Literal["impaired", "healthy"]


@dataclass(frozen=True)
class ReportContext:
    """What the report says about how its episodes were produced.

    Attributes:
        title: the report's title, e.g. "exo_rl evaluation: default config".
        command: the command line that produced the report.
        config_yaml: the resolved run config of the evaluation env, YAML text.
        seeds: the evaluation seeds.
        notes: extra lines (e.g. the training time of each run).
    """

    title: str
    command: str
    config_yaml: str
    seeds: tuple[int, ...]
    notes: tuple[str, ...] = ()


# --- the document model: blocks rendered to Markdown and to HTML ------------------------------

_MD_SPECIAL = re.compile(r"([\\`*\[\]<>])")


def _md(text: str, cell: bool = False) -> str:
    """Text as literal Markdown on one line (specials backslash-escaped; ``|`` too in a cell)."""
    escaped = _MD_SPECIAL.sub(r"\\\1", " ".join(text.splitlines()))
    return escaped.replace("|", "\\|") if cell else escaped


def _esc(text: str) -> str:
    return html.escape(text, quote=True)


class _Block(Protocol):
    def markdown(self) -> str: ...

    def html(self) -> str: ...


@dataclass(frozen=True)
class _Heading:
    text: str
    level: int

    def markdown(self) -> str:
        return f"{'#' * self.level} {_md(self.text)}"

    def html(self) -> str:
        return f"<h{self.level}>{_esc(self.text)}</h{self.level}>"


@dataclass(frozen=True)
class _Paragraph:
    text: str
    note: bool = False  # a table's explanation (smaller, in HTML)

    def markdown(self) -> str:
        return _md(self.text)

    def html(self) -> str:
        return (
            f'<p class="note">{_esc(self.text)}</p>' if self.note else f"<p>{_esc(self.text)}</p>"
        )


@dataclass(frozen=True)
class Cell:
    """One formatted table cell: its text and whether it is a best value (bold)."""

    text: str
    bold: bool = False


@dataclass(frozen=True)
class Table:
    """A table of formatted cells; the first column labels the row, the others are numbers."""

    header: tuple[str, ...]
    rows: tuple[tuple[Cell, ...], ...]

    def markdown(self) -> str:
        """The table in GitHub-flavoured Markdown (numbers right-aligned, best values bold)."""

        def line(cells: Sequence[str]) -> str:
            return "| " + " | ".join(cells) + " |"

        align = [":---"] + ["---:"] * (len(self.header) - 1)
        body = [
            line([f"**{_md(c.text, True)}**" if c.bold else _md(c.text, True) for c in r])
            for r in self.rows
        ]
        return "\n".join([line([_md(h, True) for h in self.header]), line(align), *body])

    def html(self) -> str:
        """The table as an HTML table (best values in <strong>)."""
        head = "".join(f"<th>{_esc(h)}</th>" for h in self.header)
        rows = []
        for row in self.rows:
            cells = []
            for k, cell in enumerate(row):
                text = f"<strong>{_esc(cell.text)}</strong>" if cell.bold else _esc(cell.text)
                cells.append(f"<td>{text}</td>" if k == 0 else f'<td class="num">{text}</td>')
            rows.append("<tr>" + "".join(cells) + "</tr>")
        body = "\n".join(rows)
        return (
            f'<div class="scroll"><table>\n<thead><tr>{head}</tr></thead>\n'
            f"<tbody>\n{body}\n</tbody>\n</table></div>"
        )


@dataclass(frozen=True)
class _Figure:
    path: Path  # the PNG on disk (embedded in HTML)
    link: str  # its path relative to the report (linked from Markdown)
    caption: str

    def markdown(self) -> str:
        return f"![{_md(self.caption)}]({self.link})\n\n{_md(self.caption)}"

    def html(self) -> str:
        data = base64.b64encode(self.path.read_bytes()).decode("ascii")
        return (
            f'<figure><img src="data:image/png;base64,{data}" alt="{_esc(self.caption)}">'
            f"<figcaption>{_esc(self.caption)}</figcaption></figure>"
        )


@dataclass(frozen=True)
class _Code:
    text: str
    language: str
    summary: str = ""  # non-empty: collapsed under this summary

    def markdown(self) -> str:
        longest = max((len(run) for run in re.findall(r"`+", self.text)), default=0)
        fence = "`" * max(3, longest + 1)
        block = f"{fence}{self.language}\n{self.text.rstrip()}\n{fence}"
        if not self.summary:
            return block
        return f"<details>\n<summary>{_esc(self.summary)}</summary>\n\n{block}\n\n</details>"

    def html(self) -> str:
        block = f"<pre><code>{_esc(self.text.rstrip())}</code></pre>"
        if not self.summary:
            return block
        return f"<details><summary>{_esc(self.summary)}</summary>\n{block}\n</details>"


@dataclass(frozen=True)
class _Items:
    items: tuple[str, ...]

    def markdown(self) -> str:
        return "\n".join(f"- {_md(item)}" for item in self.items)

    def html(self) -> str:
        return "<ul>\n" + "\n".join(f"<li>{_esc(item)}</li>" for item in self.items) + "\n</ul>"


_CSS = """\
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, Helvetica, Arial, sans-serif;
  line-height: 1.45; color: #1f2328; max-width: 1250px; margin: 2em auto; padding: 0 1em; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 1.6em; }
.scroll { overflow-x: auto; }
table { border-collapse: collapse; font-size: 0.9em; margin: 0.4em 0; }
th, td { border: 1px solid #d0d7de; padding: 0.3em 0.55em; }
th { background: #eaeef2; vertical-align: bottom; }
td.num { text-align: right; white-space: nowrap; font-variant-numeric: tabular-nums; }
tbody tr:nth-child(even) { background: #f6f8fa; }
strong { font-weight: 700; }
p.note { font-size: 0.88em; color: #57606a; }
pre { background: #f6f8fa; padding: 0.8em; overflow-x: auto; font-size: 0.88em; }
figure { margin: 0.5em 0; } img { max-width: 100%; height: auto; }
figcaption { font-size: 0.88em; color: #57606a; }
"""


def _markdown_page(blocks: Sequence[_Block]) -> str:
    return "\n\n".join(block.markdown() for block in blocks) + "\n"


def _html_page(title: str, blocks: Sequence[_Block]) -> str:
    body = "\n".join(block.html() for block in blocks)
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{_esc(title)}</title>\n<style>\n{_CSS}</style>\n</head>\n"
        f"<body>\n{body}\n</body>\n</html>\n"
    )


# --- table cells from the per-episode metrics -------------------------------------------------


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
    return Table(("policy", *(c.header for c in columns)), rows)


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
    return Table(table.header, (*table.rows, (Cell(PAPER_LABEL), *paper)))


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
) -> list[_Block]:
    blocks: list[_Block] = [
        _Heading(context.title, 1),
        _Paragraph(_summary_line(records, context, settle_s)),
        _Heading("Comparison", 2),
        comparison_table(episodes_by_policy),
        _Paragraph(COMPARISON_NOTE, note=True),
        _Heading("Centre-of-mass excursions", 2),
        com_excursion_table(episodes_by_policy),
        _Paragraph(COM_NOTE, note=True),
        _Heading("Gait cycles", 2),
        _Figure(
            figure,
            FILES["figure"],
            "Hip and knee angles and exoskeleton torques over each leg's gait cycle: each "
            "policy's mean ± SD over all cycles of all its episodes, the reference dashed.",
        ),
        _Heading("Reproduce", 2),
        _Code(context.command, "sh"),
        _Heading("Configuration", 2),
        _Code(context.config_yaml, "yaml", summary="Resolved run config of the evaluation env"),
    ]
    if context.notes:
        blocks += [_Heading("Notes", 2), _Items(context.notes)]
    return blocks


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
    episodes_by_policy: Mapping[str, Sequence[Metrics]], context: ReportContext, settle_s: float
) -> str:
    document = {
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
    return json.dumps(to_jsonable(document, strict=True), indent=2, allow_nan=False) + "\n"


def write_report(
    records: Mapping[str, Sequence[EpisodeRecord]],
    out_dir: Path,
    context: ReportContext,
    settle_s: float = SETTLE_S,
) -> dict[str, Path]:
    """Writes metrics.json, episodes.csv, the gait-cycle figure, report.md and report.html.

    Args:
        records: each policy's episodes, by the policy's name (same seeds, same order).
        out_dir: the report's folder (created).
        context: title, command, config and seeds of the evaluation.
        settle_s: start-up time after each reset left out of every metric, s.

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
    paths["metrics"].write_text(_metrics_json(episodes, context, settle_s), encoding="utf-8")
    _write_csv(paths["episodes_csv"], episodes)
    # matplotlib reads text between two "$" as mathtext: a title is shown literally.
    figure_title = context.title.replace("$", r"\$")
    plot_gait_cycles(records, paths["figure"], title=figure_title, settle_s=settle_s)
    blocks = _document(records, episodes, context, settle_s, paths["figure"])
    paths["markdown"].write_text(_markdown_page(blocks), encoding="utf-8")
    paths["html"].write_text(_html_page(context.title, blocks), encoding="utf-8")
    return paths
