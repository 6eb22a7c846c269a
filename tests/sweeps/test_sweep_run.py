"""The smoke sweep end to end: 2 worker processes on the embedded storage, the report, a resume."""

from __future__ import annotations

import csv
import json
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import optuna
import pytest
from conftest import ROOT
from optuna.trial import TrialState

from exo_rl.config.loader import load_run_config
from exo_rl.sweeps.config import load_sweep
from exo_rl.sweeps.study import STUDY_DB

SMOKE = ROOT / "configs" / "sweeps" / "smoke.yaml"


def _sweep(*args: str, timeout: float = 600.0) -> subprocess.CompletedProcess[str]:
    command = [sys.executable, str(ROOT / "sweep.py"), "--config", str(SMOKE), *args]
    return subprocess.run(command, capture_output=True, text=True, timeout=timeout, cwd=ROOT)


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    root = tmp_path_factory.mktemp("smoke_sweep")
    out, report = root / "sweep", root / "report"
    done = _sweep("--workers", "2", "--out", str(out), "--report", str(report))
    assert done.returncode == 0, done.stderr
    return out, report, done


def test_the_smoke_sweep_runs_its_trials_on_two_workers(smoke):
    out, _, done = smoke
    study = optuna.load_study(study_name="smoke", storage=f"sqlite:///{out / STUDY_DB}")
    trials = study.get_trials()
    states = [t.state for t in trials]
    complete, pruned = TrialState.COMPLETE, TrialState.PRUNED
    # the budget: 4 completed or pruned, one more where both workers finished together
    assert set(states) <= {complete, pruned} and 4 <= len(trials) <= 5, states
    # the median pruner waits for 2 completed trials: the two workers' first ones
    assert states.count(complete) >= 2, states
    assert len({t.user_attrs["worker"] for t in trials}) == 2  # two processes shared the study
    assert len({t.params["ppo.learning_rate"] for t in trials}) == len(trials)  # not in lockstep
    for t in trials:
        folder = Path(t.user_attrs["folder"])
        # the study's own folder of trials (its name and a token), the trial's number
        assert folder.parent.parent == out / "trials" and folder.parent.name.startswith("smoke-")
        assert folder.name == f"{t.number:04d}"
        # a normal run folder, with its command, and run once
        config = load_run_config(folder / "config.yaml")
        assert config.ppo.learning_rate == t.params["ppo.learning_rate"]
        assert config.evaluation.seed == 500
        assert (folder / "final_model.zip").is_file()
        assert (folder / "command.txt").read_text().startswith("python train.py --config ")
        attempts = (folder / "attempts.txt").read_text().splitlines()
        assert len(attempts) == 1 and attempts[0].startswith(f"trial {t.number} worker ")
        if t.state == pruned:  # stopped at an evaluation during training, not evaluated
            assert t.user_attrs["pruned_at_step"] < config.train.total_timesteps
            assert not (folder / "evaluation").exists()
            continue
        # the objective is the impaired leg's hip + knee RMSE on the validation episodes
        metrics = json.loads((folder / "evaluation" / "metrics.json").read_text())
        episodes = metrics["policies"]["trained"]["episodes"]
        assert [e["episode"]["seed"] for e in episodes] == [500, 501]
        expected = sum(
            sum(e["legs"][e["episode"]["impaired_side"]][j]["tracking_rmse_deg"] for e in episodes)
            / len(episodes)
            for j in ("hip", "knee")
        )
        assert t.value == pytest.approx(expected, rel=1e-12)
    assert f"{len(trials)} of 4 trials completed or pruned" in done.stdout


def test_the_report_has_the_table_the_best_config_and_the_figures(smoke):
    out, report, _ = smoke
    study = optuna.load_study(study_name="smoke", storage=f"sqlite:///{out / STUDY_DB}")
    with open(report / "trials.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == len(study.trials)
    assert set(rows[0]) >= {"trial", "state", "ppo.learning_rate", "objective", "feasible"}
    best = study.best_trial
    assert best.state == optuna.trial.TrialState.COMPLETE
    assert all(v <= 0.0 for v in best.constraints.values())
    limit = "exo.fraction_over_limit_any"
    feasible = [t.value for t in study.trials if t.constraints.get(limit, 1.0) <= 0.0]
    assert min(feasible) == best.value
    # the best config is a run config train.py takes as it is, with the held-out evaluation
    best_config = load_run_config(report / "best_config.yaml")
    assert best_config.ppo.learning_rate == best.params["ppo.learning_rate"]
    assert best_config.evaluation == load_sweep(SMOKE).base.evaluation
    text = (report / "report.md").read_text()
    assert f"Trial {best.number}: objective" in text and "best_config.yaml" in text
    for figure in ("history", "importances", "slice"):
        assert (report / "figures" / f"{figure}.png").stat().st_size > 10_000
        assert f"figures/{figure}.png" in text
    html = (report / "report.html").read_text()
    assert html.count("data:image/png;base64,") == 3


def test_running_the_command_again_resumes_the_finished_study(smoke):
    out, report, _ = smoke
    storage = f"sqlite:///{out / STUDY_DB}"
    before = len(optuna.load_study(study_name="smoke", storage=storage).trials)
    again = _sweep("--out", str(out), "--report", str(report))
    assert again.returncode == 0, again.stderr
    assert len(optuna.load_study(study_name="smoke", storage=storage).trials) == before
    more = _sweep("--out", str(out), "--report", str(report), "--trials", str(before + 1))
    assert more.returncode == 0, more.stderr
    assert len(optuna.load_study(study_name="smoke", storage=storage).trials) == before + 1


def test_another_sweep_on_the_same_study_is_refused(smoke, tmp_path):
    out, _, _ = smoke
    changed = _sweep("--out", str(out), "--report", str(tmp_path), "--set", "ppo.n_epochs=3")
    assert changed.returncode == 2
    assert "was made by another sweep config" in changed.stderr
    assert "Traceback" not in changed.stderr


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_optuna_dashboard_serves_the_study(smoke):
    """The README's dashboard command on the sweep's storage: the study and its trials."""
    out, _, _ = smoke
    dashboard = Path(sys.executable).parent / "optuna-dashboard"
    port = _free_port()
    storage = f"sqlite:///{out / STUDY_DB}"
    server = subprocess.Popen(
        [str(dashboard), storage, "--host", "127.0.0.1", "--port", str(port), "--quiet"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    base = f"http://127.0.0.1:{port}/api/studies"
    try:
        studies = None
        deadline = time.monotonic() + 60
        while studies is None and time.monotonic() < deadline:
            assert server.poll() is None, server.communicate()[1]
            try:
                with urllib.request.urlopen(base, timeout=5) as response:
                    studies = json.loads(response.read())["study_summaries"]
            except (urllib.error.URLError, ConnectionError):
                time.sleep(0.5)
        assert studies is not None, "the dashboard did not answer"
        (summary,) = [s for s in studies if s["study_name"] == "smoke"]
        with urllib.request.urlopen(f"{base}/{summary['study_id']}", timeout=30) as response:
            detail = json.loads(response.read())
        expected = optuna.load_study(study_name="smoke", storage=storage).trials
        assert len(detail["trials"]) == len(expected)
        assert {"ppo.learning_rate", "ppo.net_arch"} <= {
            p["name"] for p in detail["union_search_space"]
        }
    finally:
        server.terminate()
        server.wait(timeout=30)


def test_a_trial_folder_is_evaluated_and_resumed_with_the_usual_tools(smoke, tmp_path):
    out, _, _ = smoke
    storage = f"sqlite:///{out / STUDY_DB}"
    first = optuna.load_study(study_name="smoke", storage=storage).trials[0]
    folder = Path(first.user_attrs["folder"])
    python = [sys.executable]
    evaluate = [str(ROOT / "evaluate.py"), "--run", str(folder), "--no-baselines"]
    evaluated = subprocess.run(
        [*python, *evaluate, "--episodes", "1", "--seed", "3000", "--out", str(tmp_path / "e")],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
    )
    assert evaluated.returncode == 0, evaluated.stderr
    assert (tmp_path / "e" / "metrics.json").is_file()
    resume = [str(ROOT / "train.py"), "--config", str(folder / "config.yaml"), "--out", str(folder)]
    resumed = subprocess.run(
        [*python, *resume, "--resume"], capture_output=True, text=True, timeout=300, cwd=ROOT
    )
    assert resumed.returncode == 0, resumed.stderr
    assert "nothing left to train" in resumed.stdout


def test_report_only_writes_the_report_without_running_trials(smoke, tmp_path):
    out, _, _ = smoke
    storage = f"sqlite:///{out / STUDY_DB}"
    before = len(optuna.load_study(study_name="smoke", storage=storage).trials)
    again = _sweep("--out", str(out), "--report", str(tmp_path), "--report-only", "--trials", "99")
    assert again.returncode == 0, again.stderr
    assert len(optuna.load_study(study_name="smoke", storage=storage).trials) == before
    assert (tmp_path / "report.md").is_file() and (tmp_path / "trials.csv").is_file()
