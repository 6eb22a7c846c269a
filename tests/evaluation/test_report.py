"""The evaluation report's files from synthetic and real records (exo_rl.evaluation.report)."""

import csv
import html
import json
import math
import re

import pytest
from walking_records import CONFIG_YAML, TITLE, context, synthetic_records

from exo_rl.config.env import EnvConfig
from exo_rl.config.run import RunConfig
from exo_rl.evaluation.aggregation import aggregate, to_jsonable
from exo_rl.evaluation.comparison import REFERENCE_LABEL
from exo_rl.evaluation.metrics import episode_metrics
from exo_rl.evaluation.report import write_report
from exo_rl.evaluation.rollout import record_episodes
from exo_rl.evaluation.runner import evaluation_seeds, healthy_reference


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    records = synthetic_records()
    paths = write_report(records, tmp_path_factory.mktemp("report"), context())
    return records, paths


def no_nan(name):
    raise ValueError(f"non-strict JSON constant {name}")


def markdown_table(text, heading):
    """The rows (lists of raw cells) of the first table after ``heading``."""
    lines = text.split(heading, 1)[1].splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith("|"))
    rows = []
    for line in lines[start:]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in re.split(r"(?<!\\)\|", line)[1:-1]])
    return rows[0], rows[2:]  # header, body (the alignment row left out)


def unescape_md(cell):
    return re.sub(r"\\(.)", r"\1", cell.removeprefix("**").removesuffix("**"))


def test_all_files_are_written(report):
    _, paths = report
    assert set(paths) == {"metrics", "episodes_csv", "markdown", "html", "figure"}
    for path in paths.values():
        assert path.exists() and path.stat().st_size > 0
    assert paths["figure"].relative_to(paths["markdown"].parent).as_posix() == (
        "figures/gait_cycles.png"
    )
    assert paths["figure"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_metrics_json_is_strict_and_holds_every_policy(report):
    records, paths = report
    doc = json.loads(paths["metrics"].read_text(), parse_constant=no_nan)
    assert doc["schema"] == "exo_rl.evaluation/1"
    assert doc["title"] == TITLE and doc["seeds"] == [0, 1] and doc["settle_s"] == 1.0
    assert doc["command"].startswith("python evaluate.py")
    assert list(doc["policies"]) == list(records)
    for name, recs in records.items():
        episodes = [episode_metrics(r) for r in recs]
        expected = json.loads(json.dumps(to_jsonable(aggregate(episodes), strict=True)))
        assert doc["policies"][name]["aggregate"] == expected
        assert doc["policies"][name]["aggregate"]["n_episodes"] == 2
        assert len(doc["policies"][name]["episodes"]) == 2
    # NaN is null: the SD of a leaf only one episode has (the random side's left leg impaired once).
    left_hip = doc["policies"]["random side"]["aggregate"]["legs"]["left"]["hip"]
    assert (
        left_hip["rmse_vs_healthy_deg"]["n"] == 1 and left_hip["rmse_vs_healthy_deg"]["sd"] is None
    )


def test_episodes_csv_has_one_row_per_episode_and_a_stable_header(report, tmp_path):
    records, paths = report
    with paths["episodes_csv"].open(newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert header[:2] == ["policy", "seed"]
    assert len(body) == sum(len(r) for r in records.values()) == 6
    assert [row[0] for row in body] == [name for name, rs in records.items() for _ in rs]
    assert len(set(header)) == len(header) and "episode.seed" not in header
    for key in (
        "legs.left.knee.tracking_rmse_deg",
        "legs.right.hip.peak_torque_nm.swing",
        "legs.left.hip.rmse_vs_healthy_deg",
        "legs.right.hip.rmse_vs_healthy_deg",
        "exo.fraction_over_limit_any",
        "episode.fell",
        "symmetry.phase_lag_cycles",
    ):
        assert key in header
    table = [dict(zip(header, row, strict=True)) for row in body]
    first = table[0]
    assert first["seed"] == "0" and first["episode.fell"] == "true"
    assert float(first["legs.left.hip.tracking_rmse_deg"]) == pytest.approx(5.0)
    assert first["legs.right.hip.rmse_vs_healthy_deg"] == ""  # the healthy leg has none
    assert table[1]["legs.left.hip.peak_torque_nm.swing"] == ""  # NaN: the stiff leg never swings
    assert float(table[0]["legs.left.hip.peak_torque_nm.swing"]) == 0.0
    # The episodes' order does not change the columns' order.
    other = write_report(synthetic_records(reverse_random=True), tmp_path, context())
    with other["episodes_csv"].open(newline="") as f:
        assert next(csv.reader(f)) == header


def test_markdown_comparison_table(report):
    records, paths = report
    text = paths["markdown"].read_text()
    assert text.startswith("# Report of \\<b\\>policies\\</b\\> & friends\n")
    assert "Impaired leg: each episode's own (left in 5, right in 1 of 6 episodes)." in text
    assert "2 episodes per policy, 2 seeds (0, 1)" in text
    header, rows = markdown_table(text, "## Comparison")
    assert len(rows) == len(records)
    assert [unescape_md(r[0]) for r in rows] == list(records)
    col = {name: k for k, name in enumerate(header)}
    assert header[0] == "policy" and header[-1] == "return"
    by_policy = {unescape_md(r[0]): r for r in rows}
    hip, knee = col["impaired hip RMSE (deg)"], col["impaired knee RMSE (deg)"]
    assist = by_policy["assist <A>"]
    assert assist[hip] == "**2.50 ± 0.71**" and assist[knee] == "**5.00 ± 1.41**"
    assert by_policy["zero torque"][hip] == "5.50 ± 0.71"
    # Each episode's own impaired leg, not a fixed side: 4° impaired, 1° healthy in both.
    random_side = by_policy["random side"]
    assert random_side[hip] == "4.00 ± 0.00"
    assert random_side[col["healthy hip RMSE (deg)"]] == "1.00 ± 0.00"
    assert random_side[col["healthy knee RMSE (deg)"]] == "2.00 ± 0.00"
    assert by_policy["zero torque"][col["falls"]] == "1/2"
    assert by_policy["zero torque"][col["instabilities"]] == "1/2"
    assert assist[col["impaired knee peak torque, stance (N·m)"]] == "45.0 ± 0.0"
    assert assist[col["impaired hip peak torque, swing (N·m)"]] == "8.0 ± 0.0"
    over = float(assist[col["over design limits (% of samples)"]].split(" ± ")[0])
    assert 55.0 < over < 65.0  # the knee's stance samples
    assert random_side[col["return"]] == "150.0 ± 0.0"
    com_header, com_rows = markdown_table(text, "## Centre-of-mass excursions")
    assert com_header[1:] == [
        f"{role} {seg} (mm)"
        for role in ("impaired", "healthy")
        for seg in ("thigh", "shank", "foot")
    ]
    assert len(com_rows) == len(records) + 1
    assert com_rows[-1][1:4] == ["41.1", "116.9", "213.6"]
    assert com_rows[1][1] == "40.0 ± 0.0"  # 2 × 0.02 m
    assert com_rows[0][1] == "40.0 (n = 1)"  # the stiff leg makes no cycle
    order = ["## Comparison", "## Centre-of-mass", "figures/gait_cycles.png", "## Reproduce"]
    order += ["python evaluate.py runs/x", "```yaml", "training took 12 min"]
    positions = [text.index(s) for s in order]
    assert positions == sorted(positions)


def test_html_is_self_contained_with_the_same_numbers(report):
    _, paths = report
    page = paths["html"].read_text()
    markdown = paths["markdown"].read_text()
    assert "http" not in page and "<script" not in page.lower()
    assert re.findall(r'(?:src|href)="([^"]{0,10})', page) == ["data:image"]
    assert '<img src="data:image/png;base64,' in page
    assert "<details><summary>" in page and html.escape(CONFIG_YAML.strip()) in page
    for heading in ("## Comparison", "## Centre-of-mass excursions"):
        header, rows = markdown_table(markdown, heading)
        for name in header:
            assert f"<th>{html.escape(name)}</th>" in page
        for row in rows:
            cells = [unescape_md(c) for c in row]
            assert f"<tr><td>{html.escape(cells[0])}</td>" in page
            for raw, cell in zip(row[1:], cells[1:], strict=True):
                inner = f"<strong>{cell}</strong>" if raw.startswith("**") else cell
                assert f'<td class="num">{inner}</td>' in page
    assert page.count("<strong>") == 2  # the best impaired hip and knee RMSE


def test_text_is_escaped(report):
    _, paths = report
    page = paths["html"].read_text()
    assert "<b>policies</b>" not in page
    assert "Report of &lt;b&gt;policies&lt;/b&gt; &amp; friends" in page
    assert "assist &lt;A&gt;" in page and "assist <A>" not in page


def test_real_recording_report(tmp_path):
    records = record_episodes(EnvConfig(sim={"episode_duration_s": 3.0}), None, [0])
    title = r"real run $\notacommand$"  # not mathtext: matplotlib would fail to draw it as such
    paths = write_report({"zero torque": records}, tmp_path / "real", context(title, (0,)))
    text = paths["markdown"].read_text()
    assert "Impaired leg: left, in every episode. 1 episode per policy, 1 seed (0);" in text
    header, rows = markdown_table(text, "## Comparison")
    (row,) = rows
    col = {name: k for k, name in enumerate(header)}
    for name in ("impaired hip RMSE (deg)", "impaired knee RMSE (deg)", "healthy hip RMSE (deg)"):
        assert math.isfinite(float(unescape_md(row[col[name]])))
    assert row[col["falls"]] == "0/1" and row[col["exo positive power (W)"]] == "0.00"
    doc = json.loads(paths["metrics"].read_text(), parse_constant=no_nan)
    assert doc["policies"]["zero torque"]["aggregate"]["n_episodes"] == 1


def test_bad_input_is_rejected(tmp_path):
    with pytest.raises(ValueError, match="at least one"):
        write_report({}, tmp_path, context())
    with pytest.raises(ValueError, match="without episodes: idle"):
        write_report({"idle": []}, tmp_path, context())


def test_effort_and_clinical_tables_beside_the_healthy_reference(tmp_path):
    run = RunConfig.model_validate(
        {"env": {"sim": {"episode_duration_s": 4.0}}, "evaluation": {"episodes": 2}}
    )
    reference = healthy_reference(run)
    assert all(r.wearer_capacity_nm[0, 1] == r.wearer_capacity_nm[1, 1] for r in reference)
    records = {"zero": record_episodes(run.env, None, evaluation_seeds(run))}
    paths = write_report(records, tmp_path, context(TITLE, (1000, 1001)), reference=reference)
    text = paths["markdown"].read_text()
    header, rows = markdown_table(text, "## The wearer's effort and the exoskeleton's share")
    col = {name: k for k, name in enumerate(header)}
    assert [unescape_md(r[0]) for r in rows] == ["zero", REFERENCE_LABEL]
    zero, healthy = rows
    assert zero[col["healthy leg effort vs no assistance (%)"]] == "+0.0"
    assert healthy[col["healthy leg effort vs no assistance (%)"]] == "–"
    assert zero[col["impaired knee exo share (%)"]] == "0 ± 0"
    # the impaired leg works less than the same leg at full strength (it cannot give more)
    effort = col["impaired leg effort, RMS (N·m)"]
    assert float(zero[effort].split(" ± ")[0]) < float(healthy[effort].split(" ± ")[0])
    header, rows = markdown_table(text, "## Clinical gait measures")
    col = {name: k for k, name in enumerate(header)}
    assert unescape_md(rows[-1][0]) == REFERENCE_LABEL
    ratio = float(rows[-1][col["stance time ratio"]].split(" ± ")[0])
    assert ratio == pytest.approx(1.0, abs=0.05)  # the healthy wearer walks symmetrically
    share = float(rows[-1][col["impaired propulsion share (%)"]].split(" ± ")[0])
    assert share == pytest.approx(50.0, abs=5.0)
    doc = json.loads(paths["metrics"].read_text(), parse_constant=no_nan)
    assert doc["reference"]["aggregate"]["n_episodes"] == 2
    assert "reference" not in json.loads(
        write_report(records, tmp_path / "bare", context(TITLE, (1000, 1001)))[
            "metrics"
        ].read_text()
    )
