"""The document model of every report: blocks rendered to Markdown, HTML and fixed-width text.

A document is a list of blocks (:class:`Heading`, :class:`Paragraph`, :class:`Table`,
:class:`Figure`, :class:`Code`, :class:`Items`); :func:`markdown_page` and :func:`html_page`
render it whole. :class:`Table` is the one table writer of the project: the evaluation report
(Markdown and HTML), the studies' Markdown reports (:mod:`exo_rl.studies.paper`,
:mod:`exo_rl.studies.sizing`) and the console table of ``python -m exo_rl.gait fit``
(fixed-width text) all render their tables through it.

Text is plain text, escaped for Markdown (backslashes before its specials) and for HTML, except
in a table whose cells are Markdown source (``markup="markdown"``: the studies' reports write
their cells with Markdown's own emphasis and code spans), written to Markdown as it is.
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal, Protocol

Align = Literal["left", "right"]
Markup = Literal["text", "markdown"]

_MD_SPECIAL = re.compile(r"([\\`*\[\]<>])")
# Markdown's delimiter row: each column's alignment mark.
_MD_ALIGN: dict[Align, str] = {"left": ":---", "right": "---:"}


def escape_markdown(text: str, cell: bool = False) -> str:
    """Text as literal Markdown on one line (specials backslash-escaped; ``|`` too in a cell)."""
    escaped = _MD_SPECIAL.sub(r"\\\1", " ".join(text.splitlines()))
    return escaped.replace("|", "\\|") if cell else escaped


def escape_html(text: str) -> str:
    """Text as literal HTML (quotes too, for attributes)."""
    return html.escape(text, quote=True)


class Block(Protocol):
    """One block of a document, rendered to Markdown and to HTML."""

    def markdown(self) -> str:
        """The block in GitHub-flavoured Markdown."""
        ...

    def html(self) -> str:
        """The block as an HTML fragment."""
        ...


@dataclass(frozen=True)
class Heading:
    """A heading of the given level (1: the title)."""

    text: str
    level: int

    def markdown(self) -> str:
        """The heading in Markdown (``#`` per level)."""
        return f"{'#' * self.level} {escape_markdown(self.text)}"

    def html(self) -> str:
        """The heading as ``<hN>``."""
        return f"<h{self.level}>{escape_html(self.text)}</h{self.level}>"


@dataclass(frozen=True)
class Paragraph:
    """A paragraph; ``note``: a table's explanation (smaller, in HTML)."""

    text: str
    note: bool = False

    def markdown(self) -> str:
        """The paragraph in Markdown, on one line."""
        return escape_markdown(self.text)

    def html(self) -> str:
        """The paragraph as ``<p>`` (``class="note"`` for a note)."""
        text = escape_html(self.text)
        return f'<p class="note">{text}</p>' if self.note else f"<p>{text}</p>"


@dataclass(frozen=True)
class Cell:
    """One formatted table cell: its text and whether it is a best value (bold)."""

    text: str
    bold: bool = False


@dataclass(frozen=True)
class Table:
    """A table of formatted cells under a header row.

    Attributes:
        header: the columns' headers.
        rows: the rows, each one cell per column.
        align: each column's alignment ("right": a column of numbers), or None for none given
            (Markdown's default; its delimiter row is then written compactly, ``|---|---|``).
        markup: "text": the header and cells are plain text, escaped in Markdown and HTML;
            "markdown": they are Markdown source, written to Markdown as they are (no HTML).
    """

    header: tuple[str, ...]
    rows: tuple[tuple[Cell, ...], ...]
    align: tuple[Align, ...] | None = None
    markup: Markup = "text"

    def __post_init__(self) -> None:
        n = len(self.header)
        if self.align is not None and len(self.align) != n:
            raise ValueError(f"Table: {len(self.align)} alignments for {n} columns")
        for row in self.rows:
            if len(row) != n:
                raise ValueError(f"Table: a row of {len(row)} cells under {n} columns")

    @classmethod
    def of(
        cls,
        header: Sequence[str],
        rows: Sequence[Sequence[object]],
        align: Sequence[Align] | None = None,
        markup: Markup = "text",
    ) -> Table:
        """A table of cells ``str(value)`` (none bold), from rows of any values."""
        return cls(
            tuple(header),
            tuple(tuple(Cell(str(value)) for value in row) for row in rows),
            None if align is None else tuple(align),
            markup,
        )

    def _markdown_text(self, text: str) -> str:
        """``text`` in a Markdown cell: plain text escaped, Markdown source as it is."""
        return text if self.markup == "markdown" else escape_markdown(text, cell=True)

    def markdown(self) -> str:
        """The table in GitHub-flavoured Markdown (best values bold)."""

        def line(texts: Sequence[str]) -> str:
            return "| " + " | ".join(texts) + " |"

        def cell(c: Cell) -> str:
            text = self._markdown_text(c.text)
            return f"**{text}**" if c.bold else text

        if self.align is None:
            delimiter = "|" + "---|" * len(self.header)
        else:
            delimiter = line([_MD_ALIGN[a] for a in self.align])
        header = line([self._markdown_text(h) for h in self.header])
        return "\n".join([header, delimiter, *(line([cell(c) for c in row]) for row in self.rows)])

    def html(self) -> str:
        """The table as an HTML table (best values in <strong>, numbers ``class="num"``).

        Raises:
            ValueError: for a table of Markdown source (it has no HTML rendering).
        """
        if self.markup != "text":
            raise ValueError("a table of Markdown source renders to Markdown only")
        head = "".join(f"<th>{escape_html(h)}</th>" for h in self.header)
        align = self.align or ("left",) * len(self.header)
        rows = []
        for row in self.rows:
            cells = []
            for cell, a in zip(row, align, strict=True):
                text = escape_html(cell.text)
                text = f"<strong>{text}</strong>" if cell.bold else text
                cells.append(f'<td class="num">{text}</td>' if a == "right" else f"<td>{text}</td>")
            rows.append("<tr>" + "".join(cells) + "</tr>")
        body = "\n".join(rows)
        return (
            f'<div class="scroll"><table>\n<thead><tr>{head}</tr></thead>\n'
            f"<tbody>\n{body}\n</tbody>\n</table></div>"
        )

    def text(self, widths: Sequence[int]) -> str:
        """The table as fixed-width text: one line per row under the header line.

        Cells are padded to their column's width (never cut), aligned as ``align`` says (left
        if None), separated by one space; trailing spaces are dropped. Bold is not shown.

        Args:
            widths: each column's width, characters.

        Raises:
            ValueError: if there is not one width per column.
        """
        if len(widths) != len(self.header):
            raise ValueError(f"Table.text: {len(widths)} widths for {len(self.header)} columns")
        align = self.align or ("left",) * len(self.header)

        def line(texts: Sequence[str]) -> str:
            padded = (
                t.rjust(w) if a == "right" else t.ljust(w)
                for t, w, a in zip(texts, widths, align, strict=True)
            )
            return " ".join(padded).rstrip()

        return "\n".join([line(self.header), *(line([c.text for c in row]) for row in self.rows)])


@dataclass(frozen=True)
class Figure:
    """A PNG figure: linked from Markdown, embedded in HTML (base64), with its caption.

    Attributes:
        path: the PNG on disk.
        link: its path relative to the document.
        caption: the caption (also the image's alternative text).
    """

    path: Path
    link: str
    caption: str

    def markdown(self) -> str:
        """The image and its caption in Markdown."""
        caption = escape_markdown(self.caption)
        return f"![{caption}]({self.link})\n\n{caption}"

    def html(self) -> str:
        """The image inline (a data URI) in a ``<figure>`` with its caption."""
        data = base64.b64encode(self.path.read_bytes()).decode("ascii")
        return (
            f'<figure><img src="data:image/png;base64,{data}" alt="{escape_html(self.caption)}">'
            f"<figcaption>{escape_html(self.caption)}</figcaption></figure>"
        )


@dataclass(frozen=True)
class Code:
    """A code block in ``language``; a non-empty ``summary``: collapsed under it."""

    text: str
    language: str
    summary: str = ""

    def markdown(self) -> str:
        """A fenced block (a fence longer than any backtick run inside), maybe in <details>."""
        longest = max((len(run) for run in re.findall(r"`+", self.text)), default=0)
        fence = "`" * max(3, longest + 1)
        block = f"{fence}{self.language}\n{self.text.rstrip()}\n{fence}"
        if not self.summary:
            return block
        summary = escape_html(self.summary)
        return f"<details>\n<summary>{summary}</summary>\n\n{block}\n\n</details>"

    def html(self) -> str:
        """A ``<pre><code>`` block, maybe in <details>."""
        block = f"<pre><code>{escape_html(self.text.rstrip())}</code></pre>"
        if not self.summary:
            return block
        return f"<details><summary>{escape_html(self.summary)}</summary>\n{block}\n</details>"


@dataclass(frozen=True)
class Items:
    """A bulleted list."""

    items: tuple[str, ...]

    def markdown(self) -> str:
        """One ``-`` line per item."""
        return "\n".join(f"- {escape_markdown(item)}" for item in self.items)

    def html(self) -> str:
        """A ``<ul>``."""
        items = "\n".join(f"<li>{escape_html(item)}</li>" for item in self.items)
        return f"<ul>\n{items}\n</ul>"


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


def markdown_page(blocks: Sequence[Block]) -> str:
    """The blocks as one Markdown document (blank lines between them, a final newline)."""
    return "\n\n".join(block.markdown() for block in blocks) + "\n"


def html_page(title: str, blocks: Sequence[Block]) -> str:
    """The blocks as one self-contained HTML page (inline style; no script, no link)."""
    body = "\n".join(block.html() for block in blocks)
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{escape_html(title)}</title>\n<style>\n{_CSS}</style>\n</head>\n"
        f"<body>\n{body}\n</body>\n</html>\n"
    )
