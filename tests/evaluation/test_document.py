"""The document model: one table rendered to Markdown, HTML and fixed-width text."""

import pytest

from exo_rl.evaluation.document import Cell, Code, Table, markdown_page


def test_a_table_without_alignment_has_the_compact_delimiter_row():
    table = Table.of(["a", "b"], [[1, "x"], [2.5, ""]])
    assert table.markdown() == "| a | b |\n|---|---|\n| 1 | x |\n| 2.5 |  |"


def test_an_aligned_text_table_escapes_and_bolds():
    table = Table(
        ("policy", "RMSE (deg)"),
        ((Cell("a|<b>"), Cell("1.0", bold=True)),),
        align=("left", "right"),
    )
    assert table.markdown().splitlines() == [
        "| policy | RMSE (deg) |",
        "| :--- | ---: |",
        "| a\\|\\<b\\> | **1.0** |",
    ]
    assert '<tr><td>a|&lt;b&gt;</td><td class="num"><strong>1.0</strong></td></tr>' in (
        table.html()
    )


def test_markdown_source_is_written_as_it_is_and_has_no_html():
    table = Table.of(["file", "fits"], [["`a.sto`", "**no**"]], markup="markdown")
    assert table.markdown().splitlines()[-1] == "| `a.sto` | **no** |"
    with pytest.raises(ValueError, match="Markdown only"):
        table.html()


def test_fixed_width_text_pads_aligns_and_drops_trailing_spaces():
    table = Table.of(["name", "n", "note"], [["ab", 3, ""], ["abcdef", 12, "x"]])
    aligned = Table(table.header, table.rows, align=("left", "right", "left"))
    assert aligned.text([4, 3, 4]).splitlines() == ["name   n note", "ab     3", "abcdef  12 x"]
    with pytest.raises(ValueError, match="widths"):
        aligned.text([4, 3])


def test_rows_and_alignments_must_fit_the_header():
    with pytest.raises(ValueError, match="row of 1 cells"):
        Table.of(["a", "b"], [[1]])
    with pytest.raises(ValueError, match="alignments"):
        Table.of(["a", "b"], [], align=["left"])


def test_a_code_fence_outgrows_the_backticks_inside():
    page = markdown_page([Code("a ```b``` c", "sh")])
    assert page == "````sh\na ```b``` c\n````\n"
