"""evaluate.py end to end: baselines and a trained run on the same seeds; bad input exits 2."""

import json
from pathlib import Path

import pytest
from conftest import run_script

from exo_rl.config.baselines import BASELINE_NAMES

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "configs" / "smoke.yaml"


def _evaluate(*args):
    return run_script("evaluate.py", *args)


def test_a_run_and_every_baseline_go_through_one_evaluation_path(smoke_run, tmp_path):
    out = tmp_path / "report"
    done = _evaluate("--run", f"{smoke_run}:final", "--episodes", "2", "--out", str(out))
    assert done.returncode == 0, done.stderr[-3000:]
    metrics = json.loads((out / "metrics.json").read_text())
    names = set(metrics["policies"])
    assert names == {"PPO smoke (final)", *BASELINE_NAMES}  # smoke.yaml's: every baseline
    for name in names:
        episodes = metrics["policies"][name]["episodes"]
        assert [e["episode"]["seed"] for e in episodes] == metrics["seeds"] == [1000, 1001]
    report = (out / "report.md").read_text()
    assert "PPO smoke (final): trained by PPO on config 'smoke', 512 steps" in report
    assert (out / "report.html").exists() and (out / "episodes.csv").exists()


def test_other_wearer_than_trained_on(smoke_run, tmp_path):
    out = tmp_path / "heavy"
    done = _evaluate(
        "--run", str(smoke_run), "--config", str(SMOKE), "--set", "env.wearer.mass_kg=95",
        "--baselines", "lagrange", "--episodes", "1", "--out", str(out),
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    assert "mass_kg: 95.0" in (out / "report.md").read_text()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--run", "/nonexistent/run"], "no such run folder"),
        (["--config", str(SMOKE), "--set", "evaluation.episodez=2"], "did you mean 'episodes'"),
        (["--config", str(SMOKE), "--baselines", "pid"], "'pid'"),
        (["--config", "/nonexistent.yaml"], "file not found"),
    ],
)
def test_invalid_input_exits_2_with_the_reason(args, message, tmp_path):
    done = _evaluate(*args, "--out", str(tmp_path / "out"))
    assert done.returncode == 2 and message in done.stderr, done.stderr[-2000:]
    assert "Traceback" not in done.stderr


def test_a_model_that_does_not_fit_the_env_is_refused(smoke_run, tmp_path):
    done = _evaluate(
        "--run", str(smoke_run), "--set", "env.observation.lookahead_s=[0.05]",
        "--out", str(tmp_path / "out"),
    )  # fmt: skip
    assert done.returncode == 2 and "observes shape" in done.stderr, done.stderr[-2000:]
