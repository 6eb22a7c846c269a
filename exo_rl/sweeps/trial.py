"""One trial of a sweep: its run folder, its training (pruned on the way) and its evaluation.

A trial's folder is ``SWEEP_DIR/trials/STUDY-TOKEN/NNNN`` (TOKEN: drawn when the study was
made, so that two studies never share a folder; NNNN: the trial's number, or the number of the
trial it retries, so that a retry resumes the killed trial's folder from its newest
checkpoint). It is a normal run folder (:mod:`exo_rl.training.run_folder`): ``config.yaml``,
``command.txt`` (the ``train.py`` command that trains the same run), the agents, and
``evaluation/`` with the evaluation report (``metrics.json``, ``report.md``, ...) of the
trial's validation episodes. ``attempts.txt`` has one line per attempt: the Optuna trial
number, the worker (host:pid) and when it started, so that a trial run twice would show.

A trial of kind ``evaluate`` trains nothing: its folder holds the config, the command that
evaluates the same baseline, and the evaluation.
"""

from __future__ import annotations

import json
import math
import os
import shlex
import socket
import time
from pathlib import Path
from typing import Any

import optuna
from optuna.storages import RetryHeartbeatStaleTrialCallback
from stable_baselines3.common.callbacks import BaseCallback

from exo_rl.config.loader import ConfigError, dump_run_config
from exo_rl.config.run import RunConfig
from exo_rl.control.predictor import Predictor
from exo_rl.control.registry import build_baseline
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.evaluation.report import ReportContext, write_report
from exo_rl.evaluation.runner import evaluation_seeds, run_policies
from exo_rl.sweeps.config import Param, Scalar, Sweep
from exo_rl.sweeps.objective import mean_value, policy_episodes
from exo_rl.training.policy import load_policy
from exo_rl.training.run_folder import COMMAND_FILE, CONFIG_FILE
from exo_rl.training.trainer import train

TRIALS = "trials"
EVALUATION = "evaluation"
ATTEMPTS_FILE = "attempts.txt"
FOLDER_ATTR = "trials_folder"  # the study's user attr naming its folder under TRIALS
METRIC_ATTR = "metric:"  # a trial's user attr of each objective or constraint metric's mean


class TrialFailed(Exception):
    """A trial that cannot give an objective: Optuna marks it failed and the worker goes on.

    Its parameters refused by the run config (a combination of bounds each valid), or an
    objective that is undefined for its episodes.
    """


def suggest(trial: optuna.Trial, space: dict[str, Param]) -> dict[str, Scalar]:
    """The trial's value of every parameter (a retried trial's are fixed: its own)."""
    params: dict[str, Scalar] = {}
    for key, p in space.items():
        if p.type == "categorical":
            params[key] = trial.suggest_categorical(key, p.labels())
            continue
        low, high = p.bounds()
        if p.type == "int":
            step = 1 if p.step is None else int(p.step)
            params[key] = trial.suggest_int(key, int(low), int(high), step=step, log=p.log)
        else:
            params[key] = trial.suggest_float(key, low, high, step=p.step, log=p.log)
    return params


def trial_folder(sweep_dir: Path, study: optuna.Study, trial: optuna.trial.FrozenTrial) -> Path:
    """The folder of a trial: its own number's, or that of the trial it retries."""
    first = RetryHeartbeatStaleTrialCallback.retried_trial_number(trial)
    own = str(study.user_attrs.get(FOLDER_ATTR, study.study_name))
    return sweep_dir / TRIALS / own / f"{trial.number if first is None else first:04d}"


class _Pruning(BaseCallback):
    """Reports each evaluation during training to the trial and stops it once pruned.

    The intermediate value is the evaluation's mean return, negated for a study that
    minimises (the reward pays for tracking: a higher return is a better trial), at the
    training step it was reached.
    """

    def __init__(self, trial: optuna.Trial, minimise: bool) -> None:
        super().__init__()
        self.trial, self.sign = trial, -1.0 if minimise else 1.0
        self.pruned_at: int | None = None

    def _on_step(self) -> bool:
        assert self.parent is not None
        value = self.sign * float(self.parent.last_mean_reward)  # type: ignore[attr-defined]
        step = int(self.num_timesteps)
        self.trial.report(value, step)
        if self.trial.should_prune():
            self.pruned_at = step
            return False
        return True


class TrialRunner:
    """The objective function of a sweep's workers (``study.optimize(TrialRunner(...))``).

    Args:
        sweep: the loaded sweep.
        sweep_dir: the folder the trial folders go under.
        execution: overrides of how trials execute (threads), applied to every trial.
    """

    def __init__(self, sweep: Sweep, sweep_dir: Path, execution: tuple[str, ...] = ()) -> None:
        self.sweep, self.sweep_dir, self.execution = sweep, Path(sweep_dir), execution

    def __call__(self, trial: optuna.Trial) -> float:
        """Runs the trial; returns its objective (raises optuna.TrialPruned if pruned)."""
        cfg = self.sweep.config
        params = suggest(trial, cfg.space)
        frozen = next(t for t in trial.study.get_trials(deepcopy=False) if t.number == trial.number)
        folder = trial_folder(self.sweep_dir, trial.study, frozen)
        retry = RetryHeartbeatStaleTrialCallback.retried_trial_number(frozen) is not None
        folder.mkdir(parents=True, exist_ok=True)
        worker = f"{socket.gethostname()}:{os.getpid()}"
        with open(folder / ATTEMPTS_FILE, "a", encoding="utf-8") as attempts:
            attempts.write(f"trial {trial.number} worker {worker} started {time.time():.3f}\n")
        trial.set_user_attr("folder", str(folder))
        trial.set_user_attr("worker", worker)
        try:
            run = self.sweep.trial_run(params, self.execution)
        except ConfigError as error:  # each bound was checked, not every combination
            raise TrialFailed(f"the run config refuses these parameters: {error}") from error
        command = self._command(params, folder)
        if cfg.trial == "train":
            # only a retry resumes: a new trial's folder is its own
            policy = self._train(trial, run, folder, command, resume=retry)
        else:
            (folder / CONFIG_FILE).write_text(dump_run_config(run), encoding="utf-8")
            (folder / COMMAND_FILE).write_text(command + "\n", encoding="utf-8")
            policy = build_baseline(
                cfg.objective.policy, run.env, ExoAssistEnv(run.env).layout, run.baselines
            )
        return self._evaluate(trial, run, folder, policy, command)

    def _train(
        self, trial: optuna.Trial, run: RunConfig, folder: Path, command: str, resume: bool
    ) -> Predictor:
        pruning = _Pruning(trial, self.sweep.config.objective.direction == "minimize")
        resume = resume and (folder / CONFIG_FILE).is_file()
        train(run, folder, resume=resume, argv=shlex.split(command), after_evaluation=pruning)
        if pruning.pruned_at is not None:
            trial.set_user_attr("pruned_at_step", pruning.pruned_at)
            raise optuna.TrialPruned(f"pruned at step {pruning.pruned_at}")
        return load_policy(folder, "best", env_cfg=run.env).policy

    def _evaluate(
        self, trial: optuna.Trial, run: RunConfig, folder: Path, policy: Predictor, command: str
    ) -> float:
        cfg = self.sweep.config
        name = cfg.objective.policy
        records = run_policies(run, {name: policy})
        context = ReportContext(
            title=f"exo_rl sweep '{cfg.name}': trial {trial.number}",
            command=command,
            config_yaml=dump_run_config(run),
            seeds=evaluation_seeds(run),
        )
        files = write_report(records, folder / EVALUATION, context)
        metrics: dict[str, Any] = json.loads(Path(files["metrics"]).read_text(encoding="utf-8"))
        episodes = policy_episodes(metrics, name)
        keys = dict.fromkeys([*cfg.objective.metrics, *cfg.constraints])
        values = {key: mean_value(episodes, key) for key in keys}
        for key, value in values.items():
            trial.set_user_attr(METRIC_ATTR + key, value)
        for key, bound in cfg.constraints.items():
            # feasible at <= 0; an undefined metric counts as violated
            value = values[key]
            trial.set_constraint(key, 1.0 if math.isnan(value) else value - bound)
        objective = sum(weight * values[key] for key, weight in cfg.objective.metrics.items())
        if math.isnan(objective):
            raise TrialFailed(
                f"trial {trial.number}: the objective is undefined (NaN) for its episodes: "
                + ", ".join(f"{k} = {values[k]:g}" for k in cfg.objective.metrics)
            )
        return float(objective)

    def _command(self, params: dict[str, Scalar], folder: Path) -> str:
        """The exo_rl command that makes the same run (training, or the baseline evaluation)."""
        sets = [
            item
            for override in (*self.sweep.overrides(params), *self.sweep.validation_overrides())
            for item in ("--set", override)
        ]
        base = os.path.normpath(self.sweep.base_path)
        if self.sweep.config.trial == "train":
            return shlex.join(["python", "train.py", "--config", base, *sets, "--out", str(folder)])
        name = self.sweep.config.objective.policy
        out = str(folder / EVALUATION)
        evaluate = ["python", "evaluate.py", "--config", base, *sets, "--baselines", name]
        return shlex.join([*evaluate, "--out", out])
