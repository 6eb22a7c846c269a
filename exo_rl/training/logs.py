"""The logs of a training run, kept over its sessions, and ``training.json``.

A resumed session appends to what the sessions before it wrote, so that a run's learning curve
survives a crash: ``logs/progress.csv`` (SB3's CSV logger, which would truncate it),
``logs/evaluations.npz`` (SB3's ``EvalCallback``, which would start it anew and would take the
first evaluation after a resume for the best agent) and ``monitor/*.csv`` (appended by
:func:`exo_rl.training.vec_env.vec_env_for`). A session that died mid-line leaves a partial
last line, which the next session drops before appending. Rows logged between the checkpoint
a run resumed from and the moment it died stay in the logs: their steps come again after them.

The evaluations are written to a temporary file and renamed, like every other file of the run
folder, and the best agent with its statistics by :class:`SaveBest` (SB3 would write it in
place, so a kill could leave it damaged).
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback
from stable_baselines3.common.logger import CSVOutputFormat, Logger, make_output_format
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from exo_rl.training.run_folder import (
    EVALUATIONS_FILE,
    PROGRESS_FILE,
    TRAINING_FILE,
    DamagedArtefact,
    reason,
    save_pair,
    write_text,
)


def drop_partial_line(path: Path) -> None:
    """Truncates a text log after its last complete line (a session killed mid-write)."""
    if not path.exists():
        return
    with path.open("rb+") as f:
        data = f.read()
        if data and not data.endswith(b"\n"):
            f.truncate(data.rfind(b"\n") + 1)


class AppendingCSV(CSVOutputFormat):
    """SB3's CSV log format, continuing an existing file (its header read back) if there is one."""

    def __init__(self, filename: str) -> None:
        path = Path(filename)
        if not path.exists() or path.stat().st_size == 0:
            super().__init__(filename)
            return
        drop_partial_line(path)
        self.file = path.open("r+")
        header = self.file.readline().rstrip("\n")
        self.keys = header.split(",") if header else []
        self.file.seek(0, os.SEEK_END)
        self.separator, self.quotechar = ",", '"'


def session_logger(log_dir: Path, resume: bool) -> Logger:
    """The logger of a session: ``progress.csv`` (appended on resume) and TensorBoard events."""
    csv_path = str(log_dir / PROGRESS_FILE)
    csv = AppendingCSV(csv_path) if resume else CSVOutputFormat(csv_path)
    return Logger(str(log_dir), [csv, make_output_format("tensorboard", str(log_dir))])


class SaveBest(BaseCallback):
    """With :class:`KeptEvaluations`'s new best agent, saves it and the training env's statistics.

    Both are written atomically (:func:`exo_rl.training.run_folder.save_pair`).
    """

    def __init__(self, agent_path: Path, stats_path: Path) -> None:
        super().__init__()
        self.agent_path, self.stats_path = agent_path, stats_path

    def _on_step(self) -> bool:
        stats = self.model.get_env()
        assert isinstance(stats, VecNormalize)
        save_pair(self.model, stats, self.agent_path, self.stats_path)  # type: ignore[arg-type]
        return True


def read_evaluations(path: Path) -> tuple[list[int], list[list[float]], list[list[int]]]:
    """``evaluations.npz``: the steps of each evaluation, its episodes' returns and lengths.

    Raises:
        DamagedArtefact: the file cannot be read.
    """
    try:
        with np.load(path) as saved:
            timesteps = [int(t) for t in saved["timesteps"]]
            results = [list(map(float, r)) for r in saved["results"]]
            lengths = [list(map(int, n)) for n in saved["ep_lengths"]]
    except Exception as error:  # a damaged npz fails in zipfile or numpy, any way
        raise DamagedArtefact(
            path,
            f"damaged ({reason(error)})",
            "delete it to resume (it logs the evaluations during training; no agent depends on it)",
        ) from error
    return timesteps, results, lengths


class KeptEvaluations(EvalCallback):
    """SB3's ``EvalCallback`` whose log is kept over sessions and written atomically.

    On resume the evaluations saved before are read back: the log goes on from them and the
    best mean reward is theirs, so the first evaluation of the session is a new best only if it
    beats every one before. Evaluations fall every ``eval_freq`` calls counted from step 0 over
    all sessions, as they would without the interruption.

    Args:
        eval_env: the evaluation env.
        log_dir: the folder of ``evaluations.npz``.
        resumed_at: the agent's steps when the session starts (0 for a fresh run).
        n_envs: the training envs (steps per call).
        kwargs: the rest of ``EvalCallback``'s arguments (not ``log_path`` nor
            ``best_model_save_path``: :class:`SaveBest` saves the best agent).

    Raises:
        DamagedArtefact: on resume, an ``evaluations.npz`` that cannot be read.
    """

    def __init__(
        self, eval_env: VecEnv, log_dir: Path, resumed_at: int, n_envs: int, **kwargs: Any
    ) -> None:
        super().__init__(eval_env, log_path=str(log_dir), best_model_save_path=None, **kwargs)
        self._path = log_dir / EVALUATIONS_FILE
        self._tmp = log_dir / "evaluations.tmp"  # np.savez adds .npz
        self.log_path = str(self._tmp)
        self.n_calls = resumed_at // n_envs
        if resumed_at > 0 and self._path.exists():
            self._restore()

    def _restore(self) -> None:
        timesteps, results, lengths = read_evaluations(self._path)
        self.evaluations_timesteps, self.evaluations_results = timesteps, results
        self.evaluations_length = lengths
        if results:
            self.best_mean_reward = max(float(np.mean(r)) for r in results)

    def _on_step(self) -> bool:
        keep_going = super()._on_step()
        written = self._tmp.with_name(self._tmp.name + ".npz")
        if written.exists():
            os.replace(written, self._path)
        return bool(keep_going)


def read_training_time(run_dir: Path) -> dict[str, Any] | None:
    """``training.json``: steps, wall time in s over all sessions, and whether it finished.

    The wall time counts every session up to its last checkpoint (the work a killed session did
    after it is lost, and its time with it). Files written before ``finished`` was recorded
    were written only at the end: they read as finished.

    Returns:
        ``{"steps": int, "wall_time_s": float, "finished": bool}``, or None before the first
        checkpoint.

    Raises:
        DamagedArtefact: the file cannot be read.
    """
    path = Path(run_dir) / TRAINING_FILE
    if not path.exists():
        return None
    try:
        entry = json.loads(path.read_text())
        return {
            "steps": int(entry["steps"]),
            "wall_time_s": float(entry["wall_time_s"]),
            "finished": bool(entry.get("finished", True)),
        }
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError) as error:
        raise DamagedArtefact(
            path,
            f"damaged ({reason(error)})",
            "delete it: it records only the steps and the time trained",
        ) from error


def record_training_time(run_dir: Path, steps: int, wall_time_s: float, finished: bool) -> None:
    """Writes ``training.json`` (see :func:`read_training_time`) atomically."""
    entry = {"steps": steps, "wall_time_s": wall_time_s, "finished": finished}
    write_text(run_dir / TRAINING_FILE, json.dumps(entry))


class TrainingClock:
    """Records ``training.json`` for a session: the sessions' time before it plus its own."""

    def __init__(self, run_dir: Path, resumed: bool) -> None:
        before = read_training_time(run_dir) if resumed else None
        self.run_dir = run_dir
        self._spent_before = 0.0 if before is None else before["wall_time_s"]
        self._started = time.perf_counter()

    def __call__(self, steps: int, finished: bool = False) -> None:
        """Writes the steps reached and the wall time so far, s (``finished``: the last)."""
        spent = self._spent_before + time.perf_counter() - self._started
        record_training_time(self.run_dir, steps, spent, finished)


def training_summary(run_dir: Path) -> dict[str, Any] | None:
    """:func:`read_training_time` of a finished run, or None.

    Raises:
        DamagedArtefact: ``training.json`` cannot be read.
    """
    entry = read_training_time(run_dir)
    return entry if entry is not None and entry["finished"] else None
