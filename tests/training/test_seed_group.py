"""Seed groups end to end: train.py --seeds trains a member per seed, evaluate.py reports the
group's mean over seeds with its interval; the intervals against hand-computed values."""

import importlib.util
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
from conftest import ROOT, run_script
from scipy import stats

from exo_rl.evaluation.intervals import difference_interval, mean_interval
from exo_rl.evaluation.seeds import HEADLINE, difference_rows, paired_episodes
from exo_rl.training.run_folder import TrainingError
from exo_rl.training.seed_group import check_seeds, is_group, member_folder, members

SMOKE = ROOT / "configs" / "smoke.yaml"
TINY = ["--set", "train.total_timesteps=512", "--set", "train.eval_every_steps=100000"]


def test_a_mean_interval_is_students():
    values = [1.0, 2.0, 4.0]
    mean, half = mean_interval(values)
    assert mean == pytest.approx(7 / 3)
    sd = np.std(values, ddof=1)
    assert half == pytest.approx(stats.t.ppf(0.975, 2) * sd / math.sqrt(3))
    assert half == pytest.approx(4.303 * 1.5275 / 1.7321, rel=1e-3)  # t(0.975, 2) = 4.303
    assert math.isnan(mean_interval([5.0])[1]) and mean_interval([5.0])[0] == 5.0
    assert all(math.isnan(x) for x in mean_interval([]))
    assert mean_interval([1.0, math.nan, 3.0])[0] == 2.0  # NaN left out


def test_a_difference_interval_is_welchs_and_a_baseline_is_fixed():
    a, b = [1.0, 2.0, 3.0], [2.0, 4.0, 6.0, 8.0]
    diff, half = difference_interval(a, b)
    va, vb = np.var(a, ddof=1) / 3, np.var(b, ddof=1) / 4
    dof = (va + vb) ** 2 / (va**2 / 2 + vb**2 / 3)
    assert diff == pytest.approx(-3.0)
    assert half == pytest.approx(stats.t.ppf(0.975, dof) * math.sqrt(va + vb))
    # against one fixed value, the group's own interval
    assert difference_interval(a, [0.5]) == pytest.approx((1.5, mean_interval(a)[1]))


def _by_seed(*values: float) -> dict[int, float]:
    return {1000 + k: v for k, v in enumerate(values)}


def test_episodes_are_paired_by_seed_across_every_member():
    group = [_by_seed(1.0, 2.0, 9.0), _by_seed(0.5, math.nan, 3.0)]  # two members, 3 episodes
    baseline = [{1002: 3.0, 1000: 2.0, 1001: 4.0, 1005: 1.0}]  # another order, a seed more
    lower, ratio = paired_episodes(group, baseline)
    # pairs: 1/2, 2/4, 9/3 and 0.5/2, 3/3 (the missing episode and seed 1005 left out)
    assert lower == pytest.approx(3 / 5)
    assert ratio == pytest.approx(np.median([0.5, 0.5, 3.0, 0.25, 1.0]))
    assert all(math.isnan(x) for x in paired_episodes([_by_seed(math.nan)], [_by_seed(1.0)]))
    # a 0 in the other leaves the ratio out, not the comparison
    assert paired_episodes([_by_seed(1.0, 1.0)], [_by_seed(0.0, 2.0)]) == (0.5, 0.5)


def test_a_difference_row_is_relative_to_the_others_mean_and_pairs_its_episodes():
    def rows(*runs: list[float]) -> dict[str, list[dict[int, float]]]:
        return {h.header: [_by_seed(*run) for run in runs] for h in HEADLINE}

    by_episode = {
        "PPO g": rows([1.0, 1.0], [2.0, 0.5]),  # run means 1.0 and 1.25
        "lagrange_pd": rows([2.0, 1.0]),  # mean 1.5
        "zero": rows([9.0, 9.0]),
    }
    out = difference_rows(by_episode, ["PPO g"])
    assert {r["metric"] for r in out} == {"impaired hip RMSE (deg)", "impaired knee RMSE (deg)"}
    hip = next(r for r in out if r["metric"] == "impaired hip RMSE (deg)")
    assert hip["minus"] == "lagrange_pd"  # the lowest device baseline, not zero
    assert hip["diff"] == pytest.approx(1.125 - 1.5)
    assert hip["relative"] == pytest.approx((1.125 - 1.5) / 1.5)
    # episode pairs: 1 < 2, 1 = 1, 2 = 2, 0.5 < 1
    assert hip["episodes_lower"] == pytest.approx(0.5)
    assert hip["median_ratio"] == pytest.approx(np.median([0.5, 1.0, 1.0, 0.5]))


def test_bad_seeds_are_refused():
    for seeds, message in (([0, 0], "twice"), ([-1], ">= 0"), (list(range(40)), "at most")):
        with pytest.raises(TrainingError, match=message):
            check_seeds(seeds)


def test_train_seeds_then_evaluate_the_group(tmp_path):
    group = tmp_path / "smokes"
    done = run_script(
        "train.py", "--config", str(SMOKE), *TINY, "--seeds", "3", "5", "--out", str(group)
    )
    assert done.returncode == 0, done.stderr[-3000:]
    assert [s for s, _ in members(group)] == [3, 5] and is_group(group)
    for seed in (3, 5):
        config = (member_folder(group, seed) / "config.yaml").read_text()
        assert f"seed: {seed}" in config
    # a second call with --resume finds both members finished and starts the new one
    again = run_script(
        "train.py", "--config", str(SMOKE), *TINY, "--seeds", "3", "5", "7",
        "--out", str(group), "--resume",
    )  # fmt: skip
    assert again.returncode == 0, again.stderr[-3000:]
    assert again.stdout.count("nothing left to train") == 2
    assert [s for s, _ in members(group)] == [3, 5, 7]
    # without --resume an existing member is refused, with the file named
    refused = run_script(
        "train.py", "--config", str(SMOKE), *TINY, "--seeds", "3", "--out", str(group)
    )
    assert refused.returncode == 2 and "seed3" in refused.stderr
    out = tmp_path / "report"
    done = run_script(
        "evaluate.py", "--run", f"{group}:final", "--config", str(SMOKE),
        "--baselines", "zero", "lagrange_pd", "--episodes", "2", "--out", str(out),
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    doc = json.loads((out / "metrics.json").read_text())
    members_named = {f"PPO smokes seed{n} (final)" for n in (3, 5, 7)}
    assert set(doc["policies"]) == members_named | {"zero", "lagrange_pd"}
    summary = doc["seed_groups"]["PPO smokes (final)"]
    assert summary["members"] == [f"PPO smokes seed{n} (final)" for n in (3, 5, 7)]
    hip = summary["values"]["impaired hip RMSE (deg)"]
    for name, value in zip(summary["members"], hip, strict=True):
        episodes = doc["policies"][name]["episodes"]
        own = np.mean(
            [e["legs"][e["episode"]["impaired_side"]]["hip"]["tracking_rmse_deg"] for e in episodes]
        )
        assert value == pytest.approx(own)
    report = (out / "report.md").read_text()
    assert "## Over training seeds" in report and "(3 seeds)" in report
    assert "| PPO smokes (final) | lagrange_pd | impaired hip RMSE (deg) |" in report


def test_a_group_trains_the_configs_checked_at_its_start(tmp_path, monkeypatch):
    """A config file edited (or broken) while the first member trains does not reach the next."""
    spec = importlib.util.spec_from_file_location("train_script", ROOT / "train.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    config = tmp_path / "smoke.yaml"
    config.write_text(f"extends: {SMOKE}\n")
    trained = []

    def fake_train(run, out, resume=False, argv=None):
        trained.append(run.train.seed)
        config.write_text("extends: no_such_file.yaml\n")  # broken under the group's feet
        return SimpleNamespace(
            session_steps=1, steps=1, run_dir=out, final_model=out, best_model=None
        )

    monkeypatch.setattr(script, "train", fake_train)
    out = str(tmp_path / "group")
    status = script.main(["--config", str(config), "--seeds", "3", "5", "--out", out])
    assert status == 0 and trained == [3, 5]
