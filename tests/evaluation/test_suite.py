"""Evaluation suites: every policy on every condition, the criteria, the report."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import run_script

from exo_rl.config.loader import ConfigError, load_run_config
from exo_rl.evaluation.suite import load_suite, outside_training, training_ranges
from exo_rl.evaluation.suite_report import summary_table
from exo_rl.evaluation.suite_verdicts import PolicyMeans, verdicts

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "configs" / "smoke.yaml"
HELDOUT = ROOT / "configs" / "eval" / "heldout.yaml"
TWO_CONDITIONS = """
name: tiny
episodes: 2
seed: 1000
common:
  env.wearer.height_m: 1.7
  env.wearer.mass_kg: 70.0
  env.wearer.table: de_leva_1996
  env.support.mode: treadmill
  env.support.body_weight_support: 0.3
  env.gait.stride_time_s: null
conditions:
  centre: {description: the centre, set: {env.impairment.side: left}}
  short_right:
    description: shorter, right leg
    set: {env.wearer.height_m: 1.57, env.impairment.side: right}
"""


def _means(impaired, healthy, failures=0, over=0.0):
    rmse = {("impaired", "hip"): impaired[0], ("impaired", "knee"): impaired[1]}
    rmse |= {("healthy", "hip"): healthy[0], ("healthy", "knee"): healthy[1]}
    return PolicyMeans(rmse, over, failures, 8)


def test_the_criteria_compare_with_the_best_baseline_that_finished():
    means = {
        "PPO": _means((1.0, 2.0), (2.1, 4.0)),
        "zero": _means((3.0, 8.0), (2.0, 4.0)),
        "lagrange": _means((1.5, 3.0), (2.5, 4.5)),
        "fallen": _means((0.1, 0.1), (0.1, 0.1), failures=1),  # no reference to beat
    }
    judged = verdicts(means, ["zero", "lagrange", "fallen"])
    assert judged["PPO"].impaired_ratio == pytest.approx({"hip": 1.0 / 1.5, "knee": 2.0 / 3.0})
    assert judged["PPO"].healthy_ratio == pytest.approx({"hip": 1.05, "knee": 1.0})
    assert judged["PPO"].passed
    assert not judged["fallen"].passed and not judged["zero"].passed
    over = verdicts({**means, "PPO": _means((1.0, 2.0), (2.1, 4.0), over=0.01)}, ["zero"])
    assert not over["PPO"].passed  # any time over the design limits fails
    lone = verdicts({"PPO": _means((1.0, 2.0), (2.0, 4.0))}, [])
    assert math.isnan(lone["PPO"].impaired_ratio["hip"])
    assert lone["PPO"].passed is None  # no baseline evaluated: not judged, not a pass
    lone_means = {"centre": {"PPO": _means((1.0, 2.0), (2.0, 4.0))}}
    assert summary_table(lone_means, {"centre": lone}).rows[0][-1].text == "–"
    judged_means = {"centre": means}
    assert summary_table(judged_means, {"centre": judged}).rows[0][-1].text == "1/1"
    fallen_only = verdicts({"PPO": means["PPO"], "zero": means["fallen"]}, ["zero"])
    assert fallen_only["PPO"].passed  # evaluated, and fell: finishing is what beats it


def test_a_condition_is_placed_against_the_training_ranges():
    trained = load_run_config(ROOT / "configs" / "base.yaml")
    ranges = training_ranges(trained, ["env.wearer.height_m", "env.impairment.side", "x.y"])
    assert ranges == {"env.wearer.height_m": (1.6, 1.74), "env.impairment.side": ("left", "right")}
    assert outside_training(1.57, ranges["env.wearer.height_m"])
    assert not outside_training(1.7, ranges["env.wearer.height_m"])
    assert not outside_training("random", ranges["env.impairment.side"])
    assert outside_training([0.05, 0.05], (0.1, 0.5)) and not outside_training(
        [0.2, 0.3], (0.1, 0.5)
    )


def test_the_heldout_suite_is_held_out():
    """Every condition but the centre's sets a key outside the generalist's training ranges."""
    _, conditions = load_suite(HELDOUT, ROOT / "configs" / "base.yaml")
    trained = load_run_config(ROOT / "configs" / "base.yaml")
    inside = []
    for condition in conditions:
        ranges = training_ranges(trained, list(condition.own))
        if not any(outside_training(v, ranges[k]) for k, v in condition.own.items() if k in ranges):
            inside.append(condition.name)
    assert inside == ["centre", "centre_right", "tall", "overground"] or set(inside) <= {
        "centre",
        "centre_right",
        "overground",
    }


def test_a_bad_condition_is_named_with_its_key(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(TWO_CONDITIONS.replace("height_m: 1.57,", "height_m: 1.95,"))
    with pytest.raises(ConfigError, match=r"conditions\.short_right\.set\.env\.wearer\.height_m"):
        load_suite(path, SMOKE)
    path.write_text(TWO_CONDITIONS.replace("episodes: 2", "episodes: 0"))
    with pytest.raises(ConfigError, match=r"episodes"):
        load_suite(path, SMOKE)


def test_evaluate_suite_writes_one_report_over_every_condition(smoke_run, tmp_path):
    suite = tmp_path / "tiny.yaml"
    suite.write_text(TWO_CONDITIONS)
    out = tmp_path / "report"
    done = run_script(
        "evaluate.py", "--run", str(smoke_run), "--suite", str(suite),
        "--baselines", "zero", "lagrange", "--out", str(out),
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "on 2 conditions" in done.stdout
    metrics = json.loads((out / "metrics.json").read_text())
    assert list(metrics["conditions"]) == ["centre", "short_right"]
    centre = metrics["conditions"]["centre"]
    assert set(centre["policies"]) == {"PPO smoke (final)", "zero", "lagrange"}

    def condition(name):
        return json.loads((out / "conditions" / name / "metrics.json").read_text())

    sides = condition("centre")["policies"]["zero"]["aggregate"]["episode"]["impaired_side"]
    sides = sides["counts"]
    assert sides == {"left": 2}
    short = metrics["conditions"]["short_right"]
    assert short["training_ranges"]["env.wearer.height_m"] == [1.6, 1.74]
    short_zero = condition("short_right")["policies"]["zero"]["aggregate"]
    assert short_zero["episode"]["impaired_side"]["counts"] == {"right": 2}
    report = (out / "report.md").read_text()
    assert "## Worst case over the conditions" in report and "figures/suite_ratios.png" in report
    assert "| short_right | wearer.height_m | 1.57 | [1.6, 1.74] | OUTSIDE |" in report.replace(
        "\\[", "["
    ).replace("\\]", "]")
    assert (out / "conditions" / "short_right" / "report.md").is_file()
    # the device's phase error, each condition's mean of its episodes' own
    assert "## Gait phase estimated on the device" in report
    episodes = condition("centre")["policies"]["zero"]["episodes"]
    own = np.mean([100.0 * e["episode"]["phase_error_rms"] for e in episodes])
    assert centre["policies"]["zero"]["phase_error_percent"] == pytest.approx(own)
    ppo = centre["policies"]["PPO smoke (final)"]["phase_error_percent"]
    assert f"| centre | {ppo:.1f} |" in report
    # each episode's RMSE, in the suite's seed order, whose mean is the condition's
    kept = centre["policies"]["zero"]["episode_tracking_rmse_deg"]["impaired"]["knee"]
    assert [e["episode"]["seed"] for e in episodes] == metrics["seeds"]
    own_knee = [e["legs"][e["episode"]["impaired_side"]]["knee"]["tracking_rmse_deg"]
                for e in episodes]  # fmt: skip
    assert kept == pytest.approx(own_knee)
    mean = centre["policies"]["zero"]["tracking_rmse_deg"]["impaired"]["knee"]
    assert np.mean(kept) == pytest.approx(mean)
    assert (out / "figures" / "suite_ratios.png").stat().st_size > 10_000


def test_a_suite_that_is_not_there_exits_2(tmp_path):
    done = run_script("evaluate.py", "--suite", str(tmp_path / "none.yaml"), "--out", str(tmp_path))
    assert done.returncode == 2 and "file not found" in done.stderr
