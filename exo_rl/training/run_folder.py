"""The run folder of a training run: its layout, its atomic writes, its checkpoints.

:func:`exo_rl.training.trainer.train` writes one self-contained folder::

    RUN_DIR/
      config.yaml          the resolved config (every key; ``load_run_config`` reads it back)
      command.txt          the command line that started the run (and each resume)
      versions.json        Python and the key packages
      checkpoints/         step_<n>.zip + step_<n>_vecnormalize.pkl every checkpoint interval,
                           latest.json naming the newest complete pair
      best_model.zip       the best agent of the periodic evaluations, and
      best_vecnormalize.pkl  its normalisation statistics
      final_model.zip, final_vecnormalize.pkl   at the end
      training.json        steps and the wall time spent learning, over all sessions
      logs/                progress.csv, TensorBoard events, evaluations.npz
      monitor/             per-env episode logs (SB3 Monitor)

Each ``.zip`` is a PPO agent as SB3 saves it (the file names say "model", SB3's word, and stay
as they are so that every run folder written before still loads). Every file is written to a
temporary name and renamed, so a run killed at any moment leaves the previous checkpoint
complete.
"""

from __future__ import annotations

import json
import os
import platform
import shlex
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

from exo_rl.config.loader import dump_run_config
from exo_rl.config.run import RunConfig

CONFIG_FILE = "config.yaml"
COMMAND_FILE = "command.txt"
VERSIONS_FILE = "versions.json"
TRAINING_FILE = "training.json"  # steps and wall time of the learning, over all sessions
CHECKPOINTS = "checkpoints"
LATEST = "latest.json"
LOGS = "logs"
MONITOR = "monitor"
VERSIONED_PACKAGES = (
    "numpy", "mujoco", "gymnasium", "stable-baselines3", "torch", "numba", "pydantic",
)  # fmt: skip


class TrainingError(RuntimeError):
    """A run cannot start or resume (a missing or mismatched run folder)."""


@dataclass(frozen=True)
class Checkpoint:
    """A saved agent with its normalisation statistics, and the steps it was trained.

    Attributes:
        agent: path of the agent (``.zip``).
        stats: path of its normalisation statistics (``.pkl``).
        steps: environment steps trained when it was saved.
    """

    agent: Path
    stats: Path
    steps: int


def saved_pair(run_dir: Path, which: str) -> tuple[Path, Path]:
    """The agent and statistics paths saved as ``which`` (``"best"`` or ``"final"``).

    ``best_model.zip`` is the name SB3's ``EvalCallback`` gives the best agent it saves.
    """
    return run_dir / f"{which}_model.zip", run_dir / f"{which}_vecnormalize.pkl"


def atomic_write(path: Path, write: Callable[[Path], object]) -> None:
    """Writes ``path`` through a temporary file and a rename (a kill leaves the old file).

    Args:
        path: the file to write.
        write: writes the content to the path it is given (its result is ignored).
    """
    tmp = path.with_name(path.name + ".tmp")
    write(tmp)
    os.replace(tmp, path)


def write_text(path: Path, text: str) -> None:
    """Writes a text file atomically (see :func:`atomic_write`)."""
    atomic_write(path, lambda p: p.write_text(text))


def save_pair(agent: PPO, stats: VecNormalize, agent_path: Path, stats_path: Path) -> None:
    """Saves an agent and its normalisation statistics, each atomically."""
    # SB3 appends .zip to a path without it: give the temporary name its own .zip.
    tmp_agent = agent_path.with_name(agent_path.stem + ".tmp.zip")
    agent.save(tmp_agent)
    os.replace(tmp_agent, agent_path)
    atomic_write(stats_path, lambda p: stats.save(str(p)))


def save_checkpoint(folder: Path, agent: PPO, stats: VecNormalize, steps: int) -> None:
    """Saves the pair ``step_<steps>`` into ``folder``, then points ``latest.json`` at it."""
    agent_path = folder / f"step_{steps}.zip"
    stats_path = folder / f"step_{steps}_vecnormalize.pkl"
    save_pair(agent, stats, agent_path, stats_path)
    # The keys of the run folders written before (they load as they are).
    latest = {"steps": steps, "model": agent_path.name, "vecnormalize": stats_path.name}
    write_text(folder / LATEST, json.dumps(latest))


def latest_checkpoint(run_dir: Path) -> Checkpoint | None:
    """The newest complete checkpoint of a run (``latest.json``), or None before the first."""
    latest = run_dir / CHECKPOINTS / LATEST
    if not latest.exists():
        return None
    entry = json.loads(latest.read_text())
    folder = run_dir / CHECKPOINTS
    return Checkpoint(folder / entry["model"], folder / entry["vecnormalize"], int(entry["steps"]))


def versions() -> dict[str, str]:
    """Python, the platform and the versions of the key packages (and of exo_rl)."""
    out = {"python": platform.python_version(), "platform": platform.platform()}
    for name in (*VERSIONED_PACKAGES, "exo_rl"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def open_for_training(
    run_dir: Path, run: RunConfig, resume: bool, argv: Sequence[str] | None
) -> Checkpoint | None:
    """Checks and prepares ``run_dir`` for a training session; the checkpoint to resume from.

    A fresh run writes its config and versions; every session appends its command line.

    Args:
        run_dir: the run folder (created; must not hold a run unless ``resume``).
        run: the validated run config.
        resume: continue the run in ``run_dir``; ``run`` must equal the config saved there.
        argv: the command line to record (default ``sys.argv``).

    Returns:
        The newest checkpoint when resuming, None for a fresh run.

    Raises:
        TrainingError: a fresh run into a folder that holds one, a resume without a run or a
            checkpoint, or a resume with another config.
    """
    config_path = run_dir / CONFIG_FILE
    checkpoint = None
    if resume:
        if not config_path.exists():
            raise TrainingError(f"{run_dir}: no run to resume ({CONFIG_FILE} missing)")
        if config_path.read_text() != dump_run_config(run):
            raise TrainingError(
                f"{run_dir}: the config differs from the run's {CONFIG_FILE}; resume with it"
            )
        checkpoint = latest_checkpoint(run_dir)
        if checkpoint is None:
            raise TrainingError(f"{run_dir}: no checkpoint to resume from yet")
    elif config_path.exists():
        raise TrainingError(f"{run_dir} already holds a run; use --resume or another --out")
    for sub in (CHECKPOINTS, LOGS, MONITOR):
        (run_dir / sub).mkdir(parents=True, exist_ok=True)
    if not resume:
        write_text(config_path, dump_run_config(run))
        write_text(run_dir / VERSIONS_FILE, json.dumps(versions(), indent=2))
    command = shlex.join(list(sys.argv if argv is None else argv))
    with (run_dir / COMMAND_FILE).open("a") as f:
        f.write(("resume: " if resume else "") + command + "\n")
    return checkpoint


def record_training_time(run_dir: Path, steps: int, seconds: float) -> None:
    """Adds a session's wall time to ``training.json`` (steps, wall time over all sessions)."""
    path = run_dir / TRAINING_FILE
    before = json.loads(path.read_text()) if path.exists() else {"wall_time_s": 0.0}
    entry = {"steps": steps, "wall_time_s": float(before["wall_time_s"]) + seconds}
    write_text(path, json.dumps(entry))


def training_summary(run_dir: Path) -> dict[str, Any] | None:
    """``training.json`` of a finished run (steps, wall time in s over all sessions), or None."""
    path = Path(run_dir) / TRAINING_FILE
    return dict(json.loads(path.read_text())) if path.exists() else None
