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
      training.json        steps, the wall time spent learning over all sessions, finished or not
      logs/                progress.csv, TensorBoard events, evaluations.npz
      monitor/             per-env episode logs (SB3 Monitor)

      .lock                held by the session writing the folder (:mod:`exo_rl.training.lock`)

Each ``.zip`` is a PPO agent as SB3 saves it (the file names say "model", SB3's word, and stay
as they are so that every run folder written before still loads). Every file is written to a
temporary name and renamed, so a run killed at any moment leaves the previous checkpoint
complete.

A folder is a run once ``config.yaml`` is in it, and ``config.yaml`` is written only when the
session's envs and agent are built: a start that fails leaves no config. A folder with a config
but neither a checkpoint nor a final agent (a start killed before its first checkpoint) holds
no work, and a fresh start or a resume takes it over from step 0. Everything read back is
checked: a file that is missing or damaged raises :class:`DamagedArtefact`, which says which
file, what is wrong with it and what to do.
"""

from __future__ import annotations

import json
import os
import platform
import re
import shlex
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from exo_rl.config.loader import ConfigError, dump_run_config, load_run_config
from exo_rl.config.run import EXECUTION_KEYS, RunConfig
from exo_rl.config.versions import saved_overrides

CONFIG_FILE = "config.yaml"
COMMAND_FILE = "command.txt"
VERSIONS_FILE = "versions.json"
TRAINING_FILE = "training.json"  # steps and wall time of the learning, over all sessions
CHECKPOINTS = "checkpoints"
LATEST = "latest.json"
LOGS = "logs"
PROGRESS_FILE = "progress.csv"  # in logs/: SB3's CSV log
EVALUATIONS_FILE = "evaluations.npz"  # in logs/: the evaluations during training
MONITOR = "monitor"
VERSIONED_PACKAGES = (
    "numpy", "mujoco", "gymnasium", "stable-baselines3", "torch", "numba", "pydantic",
)  # fmt: skip


class TrainingError(RuntimeError):
    """A run cannot start or resume (a missing or mismatched run folder)."""


class DamagedArtefact(TrainingError):
    """A file of a run folder that is missing or cannot be read back.

    Args:
        path: the file.
        problem: what is wrong with it.
        remedy: what the user can do.
    """

    def __init__(self, path: Path, problem: str, remedy: str) -> None:
        self.path, self.problem, self.remedy = path, problem, remedy
        super().__init__(f"{path}: {problem}; {remedy}")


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
    """The newest complete checkpoint of a run (``latest.json``), or None before the first.

    Raises:
        DamagedArtefact: ``latest.json`` cannot be read, or a file it names is missing.
    """
    folder = Path(run_dir) / CHECKPOINTS
    latest = folder / LATEST
    if not latest.exists():
        return None
    try:
        entry = json.loads(latest.read_text())
        steps, agent, stats = entry["steps"], entry["model"], entry["vecnormalize"]
        if not (isinstance(steps, int) and steps >= 0):
            raise ValueError(f"steps must be a whole number >= 0, got {steps!r}")
        if not (isinstance(agent, str) and isinstance(stats, str) and agent and stats):
            raise ValueError("model and vecnormalize must name files")
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError) as error:
        raise DamagedArtefact(
            latest,
            f"damaged ({reason(error)}; it should read "
            '{"steps": N, "model": "step_N.zip", "vecnormalize": "step_N_vecnormalize.pkl"})',
            checkpoint_remedy(folder.parent),
        ) from error
    checkpoint = Checkpoint(folder / agent, folder / stats, steps)
    for path in (checkpoint.agent, checkpoint.stats):
        if not path.is_file():
            raise DamagedArtefact(
                path, f"missing (named by {latest})", checkpoint_remedy(folder.parent)
            )
    return checkpoint


def complete_checkpoints(run_dir: Path) -> list[int]:
    """Steps of the checkpoints whose agent and statistics are both in the folder, ascending."""
    folder = Path(run_dir) / CHECKPOINTS
    steps = []
    for path in folder.glob("step_*.zip"):
        match = re.fullmatch(r"step_(\d+)\.zip", path.name)
        if match and (folder / f"step_{match[1]}_vecnormalize.pkl").is_file():
            steps.append(int(match[1]))
    return sorted(steps)


def checkpoint_remedy(run_dir: Path) -> str:
    """What to do when the checkpoint to resume from cannot be used."""
    folder = Path(run_dir) / CHECKPOINTS
    steps = complete_checkpoints(run_dir)
    restart = "or train again into another --out (or after deleting the folder)"
    if not steps:
        return f"no checkpoint in {folder} is complete: {restart}"
    listed = ", ".join(f"step_{n}" for n in steps[-3:])
    return (
        f"to resume from an earlier checkpoint, write its steps and file names into "
        f"{folder / LATEST} (pairs found: {listed}), {restart}"
    )


def reason(error: BaseException) -> str:
    """An exception as a short phrase: its type and its first line."""
    text = str(error).strip().splitlines()
    return f"{type(error).__name__}: {text[0]}" if text else type(error).__name__


def _check_readable(path: Path, remedy: str) -> None:
    """Raises DamagedArtefact for a file that is missing or that this user cannot read."""
    try:
        with Path(path).open("rb"):
            pass
    except FileNotFoundError:
        raise DamagedArtefact(path, "missing", remedy) from None
    except OSError as error:
        message = f"{path}: cannot be read ({reason(error)}); check its permissions"
        raise TrainingError(message) from error


def load_agent(path: Path, env: VecEnv | None, remedy: str) -> PPO:
    """The PPO agent saved at ``path`` (bound to ``env`` if given).

    Raises:
        DamagedArtefact: the file is missing or not a complete agent; ``remedy`` says what to do.
    """
    _check_readable(path, remedy)
    try:
        return PPO.load(path, env=env, device="cpu")
    except Exception as error:  # a damaged zip fails in zipfile, torch or pickle, any way
        raise DamagedArtefact(
            path, f"not a complete SB3 agent ({reason(error)})", remedy
        ) from error


def load_stats(path: Path, venv: VecEnv, remedy: str) -> VecNormalize:
    """The normalisation statistics saved at ``path``, wrapping ``venv``.

    Raises:
        DamagedArtefact: the file is missing, damaged, or made for other observations.
    """
    _check_readable(path, remedy)
    try:
        return VecNormalize.load(str(path), venv)
    except Exception as error:  # a damaged pickle fails in pickle or numpy, any way
        raise DamagedArtefact(
            path, f"not complete normalisation statistics ({reason(error)})", remedy
        ) from error


def versions() -> dict[str, str]:
    """Python, the platform and the versions of the key packages (and of exo_rl)."""
    out = {"python": platform.python_version(), "platform": platform.platform()}
    for name in (*VERSIONED_PACKAGES, "exo_rl"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


@dataclass(frozen=True)
class Session:
    """What a training session finds in its run folder.

    Attributes:
        checkpoint: the checkpoint it resumes from (None: it starts at step 0).
        takes_over: the folder held a run with no work saved (a start that died before its
            first checkpoint), which this session replaces.
    """

    checkpoint: Checkpoint | None
    takes_over: bool


def inspect_for_training(run_dir: Path, run: RunConfig, resume: bool) -> Session:
    """Checks that a session may train in ``run_dir``; reads nothing but what it must.

    A folder holds a run once it has ``config.yaml`` and ``versions.json`` (written before it);
    it holds work once it has a checkpoint (``latest.json`` or any complete pair) or a final
    agent. A folder with a ``config.yaml`` that a session did not write is never taken over.

    Args:
        run_dir: the run folder (it may not exist yet).
        run: the validated run config.
        resume: continue the run in ``run_dir``; ``run`` must equal the config saved there.

    Raises:
        TrainingError: a fresh start into a folder that holds a run with work saved or a config
            of someone else's, a resume without a run or with another config.
        DamagedArtefact: a resume whose config or checkpoint index cannot be read, or whose
            checkpoint index is missing while checkpoints are there.
    """
    config_path = run_dir / CONFIG_FILE
    if not config_path.exists():
        if resume:
            raise TrainingError(f"{run_dir}: no run to resume ({CONFIG_FILE} missing)")
        return Session(None, takes_over=False)
    if not (run_dir / VERSIONS_FILE).exists():
        raise TrainingError(
            f"{run_dir} holds a {CONFIG_FILE} that no training wrote (no {VERSIONS_FILE} beside "
            "it); give another --out"
        )
    pairs = complete_checkpoints(run_dir)
    final = saved_pair(run_dir, "final")[0].exists()
    has_work = (run_dir / CHECKPOINTS / LATEST).exists() or final or bool(pairs)
    if not resume:
        if has_work:
            raise TrainingError(f"{run_dir} already holds a run; use --resume or another --out")
        return Session(None, takes_over=True)
    differing = differing_keys(saved_config(run_dir), run)
    if differing:
        raise TrainingError(
            f"{run_dir}: the config differs from the run's {CONFIG_FILE} in "
            f"{', '.join(differing[:5])}{' ...' if len(differing) > 5 else ''}; resume with "
            f"the run's own (train.py --config {config_path} --out {run_dir} --resume)"
        )
    checkpoint = latest_checkpoint(run_dir)
    if checkpoint is None and has_work:
        raise DamagedArtefact(
            run_dir / CHECKPOINTS / LATEST,
            f"missing, while the folder holds {'checkpoints' if pairs else 'a final agent'}",
            checkpoint_remedy(run_dir),
        )
    return Session(checkpoint, takes_over=checkpoint is None)


def saved_run(run_dir: Path) -> RunConfig:
    """The config of the run in ``run_dir``.

    Raises:
        TrainingError: no run there (no ``config.yaml``).
        DamagedArtefact: a config that cannot be read back.
    """
    if not (run_dir / CONFIG_FILE).exists():
        raise TrainingError(f"{run_dir}: not a run folder ({CONFIG_FILE} missing)")
    return saved_config(run_dir)


def saved_config(run_dir: Path) -> RunConfig:
    """The config a run folder was trained with (``config.yaml``).

    A run saved before env versions existed has no ``env.version``: it was trained on v0
    (every key it holds is v0's; the keys v1 added take v0's values). A key its version gained
    after it was saved takes the value it ran with (``ADDED_LATER``), as does a training key
    added after it (``TRAIN_ADDED_LATER``; :func:`exo_rl.config.versions.saved_overrides`).

    Raises:
        DamagedArtefact: the file is missing, unreadable or not a valid run config.
    """
    path = Path(run_dir) / CONFIG_FILE
    try:
        return load_run_config(path, _saved_overrides(path))
    except ConfigError as error:
        raise DamagedArtefact(
            path,
            f"not a valid run config ({' '.join(str(error).split())})",
            "restore it from the run's command.txt and configs, or train again into another --out",
        ) from error


def _saved_overrides(path: Path) -> tuple[str, ...]:
    """:func:`exo_rl.config.versions.saved_overrides` of the file at ``path``.

    Unreadable: none (load_run_config reports it).
    """
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        return ()
    return saved_overrides(data)


def config_values(run: RunConfig) -> dict[str, Any]:
    """A config's values by dotted key (``train.seed``: 0, ...)."""

    def leaves(data: Any, at: str) -> dict[str, Any]:
        if isinstance(data, dict):
            out: dict[str, Any] = {}
            for key, value in data.items():
                out |= leaves(value, f"{at}.{key}" if at else str(key))
            return out
        return {at: data}

    return leaves(run.model_dump(), "")


def differing_keys(a: RunConfig, b: RunConfig) -> list[str]:
    """The dotted keys whose values differ between two configs.

    :data:`~exo_rl.config.run.EXECUTION_KEYS` are left out: they say how a session runs, not
    what it trains.
    """
    left, right = config_values(a), config_values(b)
    return [key for key in left if left[key] != right.get(key) and key not in EXECUTION_KEYS]


def begin_session(run_dir: Path, run: RunConfig, session: Session, command: str) -> None:
    """Writes what a session starts with: the config and versions of a fresh run; its command.

    Called once the session's envs and agent are built, so that a start that fails before
    leaves no config behind. A session taking over a folder removes what the start before it
    logged and its best agent first.

    Args:
        run_dir: the run folder (it exists, and this session holds its lock).
        run: the validated run config.
        session: what :func:`inspect_for_training` found.
        command: the command line to record.
    """
    fresh = session.checkpoint is None
    if session.takes_over:
        # What the start before logged (the episode logs of this session's envs are new), its
        # best agent, and the episode logs of envs this session does not have.
        logs = run_dir / LOGS
        stale = [*saved_pair(run_dir, "best"), *logs.glob("events.out.tfevents.*")]
        stale += [logs / PROGRESS_FILE, logs / EVALUATIONS_FILE, run_dir / TRAINING_FILE]
        stale += [
            path
            for path in (run_dir / MONITOR).glob("env_*.monitor.csv")
            if not path.name.startswith(tuple(f"env_{i}." for i in range(run.train.n_envs)))
        ]
        for path in stale:
            if path.is_file():
                path.unlink()
    if fresh:  # versions first: a config without them was not written by a session
        write_text(run_dir / VERSIONS_FILE, json.dumps(versions(), indent=2))
        write_text(run_dir / CONFIG_FILE, dump_run_config(run))
    with (run_dir / COMMAND_FILE).open("w" if fresh else "a") as f:
        f.write(("" if fresh else "resume: ") + command + "\n")


def make_run_folder(run_dir: Path) -> None:
    """Creates the run folder and its sub-folders.

    Raises:
        TrainingError: the folder cannot be created (a file in the way, no permission).
    """
    try:
        for sub in (CHECKPOINTS, LOGS, MONITOR):
            (run_dir / sub).mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise TrainingError(f"{run_dir}: cannot create the run folder ({reason(error)})") from error


def command_text(argv: Sequence[str] | None) -> str:
    """The command line to record (``argv``, default ``sys.argv``), shell-quoted."""
    return shlex.join(list(sys.argv if argv is None else argv))
