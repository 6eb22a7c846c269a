"""The Optuna study of a sweep: its storage, sampler and pruner, and the workers that run it.

**Storage.** By default the study lives in ``SWEEP_DIR/study.db``, an SQLite file (embedded: no
server). ``--storage URL`` takes any database URL Optuna's ``RDBStorage`` accepts
(``postgresql://user@host/db``, ``mysql+pymysql://...``): every worker of every machine that
runs the same command on it shares the study. Both are RDB storages, so both have Optuna's
heartbeat: a running trial records a beat every ``heartbeat.interval_s``; once a trial has been
silent for ``heartbeat.grace_s`` (its worker was killed, or its machine lost), the next worker to
start a trial marks it failed and queues it again with the same parameters, up to
``heartbeat.max_retry`` times (Optuna's ``RetryHeartbeatStaleTrialCallback``). The retry runs in
the failed trial's folder and resumes its training from the newest checkpoint
(:mod:`exo_rl.sweeps.trial`) when that folder is on a disk the worker sees.

**Budget.** ``trials`` counts the trials that completed or were pruned, over all workers; a worker
stops starting trials once those and the trials other workers are running reach it and no trial
waits (two workers starting a trial at the same instant may overshoot it by one), after
``timeout_s`` of its own, or when a grid is exhausted. A failed trial does not count, and the error
that failed it stops its worker (the command exits with it); running the command again resumes the
study.

**Workers.** ``--workers N`` starts N processes on one storage, each training on its share of
the cores (``train.vec_env_threads`` and ``train.update_threads``: cores // N, at least 1).
"""

from __future__ import annotations

import json
import logging
import multiprocessing
import os
import socket
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import optuna
import sqlalchemy.exc
import torch
from optuna.storages import RDBStorage, RetryHeartbeatStaleTrialCallback, fail_stale_trials
from optuna.trial import FrozenTrial, TrialState

from exo_rl.config.loader import dump_run_config
from exo_rl.sweeps.config import Heartbeat, Sweep, SweepConfig, load_sweep
from exo_rl.sweeps.trial import TrialRunner
from exo_rl.training.threaded_vec_env import available_cores

log = logging.getLogger(__name__)

STUDY_DB = "study.db"
COUNTED = (TrialState.COMPLETE, TrialState.PRUNED)
SQLITE_TIMEOUT_S = 60.0  # how long a worker waits for another's write to the SQLite file


class StudyError(Exception):
    """A storage that cannot be opened, or a study that belongs to another sweep."""


def storage_url(sweep_dir: Path, url: str | None) -> str:
    """``url``, or the embedded default: SQLite in the sweep's folder."""
    return url if url else f"sqlite:///{(Path(sweep_dir) / STUDY_DB).resolve()}"


def open_storage(url: str, heartbeat: Heartbeat) -> RDBStorage:
    """The study's storage with the heartbeat on.

    Raises:
        StudyError: a URL SQLAlchemy cannot parse or a database it cannot reach.
    """
    engine: dict[str, Any] = {}
    if url.startswith("sqlite"):
        engine = {"connect_args": {"timeout": SQLITE_TIMEOUT_S}}
    else:
        engine = {"pool_pre_ping": True}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            return RDBStorage(
                url,
                engine_kwargs=engine,
                heartbeat_interval=heartbeat.interval_s,
                grace_period=heartbeat.grace_s,
                heartbeat_stale_trial_callback=RetryHeartbeatStaleTrialCallback(
                    max_retry=heartbeat.max_retry
                ),
            )
    except (sqlalchemy.exc.SQLAlchemyError, ValueError, ImportError) as error:
        first = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        raise StudyError(f"--storage {_hide_password(url)}: cannot open it ({first})") from error


def _hide_password(url: str) -> str:
    """The URL with any password replaced by ***."""
    try:
        return sqlalchemy.engine.make_url(url).render_as_string(hide_password=True)
    except sqlalchemy.exc.ArgumentError:
        return url


def worker_seed(seed: int | None, workers_share_storage: bool) -> int | None:
    """The seed of a worker's sampler.

    The config's when the worker runs alone (reproducible); mixed with its host and process id
    when other workers share the study, which would otherwise draw the same parameters in
    lockstep.
    """
    if seed is None or not workers_share_storage:
        return seed
    host = int.from_bytes(socket.gethostname().encode()[:8].ljust(8, b"\0"), "little")
    return int(np.random.SeedSequence([seed, os.getpid(), host]).generate_state(1)[0])


def make_sampler(cfg: SweepConfig, seed: int | None) -> optuna.samplers.BaseSampler:
    """The config's sampler, seeded with ``seed`` (:func:`worker_seed`; a grid: the config's)."""
    s = cfg.sampler
    if s.type == "grid":
        # Every worker must order the grid alike (the first trials take grid points by their
        # numbers): the config's seed, never a worker's own.
        return optuna.samplers.GridSampler(cfg.grid(), seed=0 if s.seed is None else s.seed)
    if s.type == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    # TPE reads the trials' constraints (Trial.set_constraint) itself, Optuna >= 5
    return optuna.samplers.TPESampler(seed=seed, n_startup_trials=s.n_startup_trials)


def make_pruner(cfg: SweepConfig) -> optuna.pruners.BasePruner:
    """The config's pruner (none: Optuna's NopPruner)."""
    p = cfg.pruner
    if p.type == "median":
        return optuna.pruners.MedianPruner(
            n_startup_trials=p.n_startup_trials, n_warmup_steps=p.n_warmup_steps
        )
    if p.type == "successive_halving":
        return optuna.pruners.SuccessiveHalvingPruner(
            min_resource=p.min_resource, reduction_factor=p.reduction_factor
        )
    return optuna.pruners.NopPruner()


def _identity(sweep: Sweep) -> str:
    """What makes two commands the same study: the search, the objective, the base run."""
    cfg = sweep.config
    keep = {"trial", "space", "objective", "constraints", "validation", "sampler", "pruner"}
    return json.dumps(
        {
            "sweep": cfg.model_dump(mode="json", include=keep),
            "base_run": dump_run_config(sweep.base),
        },
        sort_keys=True,
    )


def open_study(
    sweep: Sweep, storage: RDBStorage, name: str, seed: int | None = None
) -> optuna.Study:
    """Creates the study, or loads it when it exists and was made by the same sweep.

    ``seed`` seeds this process's sampler (:func:`worker_seed`).

    Raises:
        StudyError: a study of that name on that storage made by another sweep config.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        study = optuna.create_study(
            storage=storage,
            study_name=name,
            sampler=make_sampler(sweep.config, seed),
            pruner=make_pruner(sweep.config),
            direction=sweep.config.objective.direction,
            load_if_exists=True,
        )
    identity = _identity(sweep)
    saved = study.user_attrs.get("sweep")
    if saved is None:
        study.set_user_attr("sweep", identity)
        study.set_user_attr("sweep_file", str(sweep.path))
    elif saved != identity:
        raise StudyError(
            f"the study {name!r} on this storage was made by another sweep config (its space, "
            "objective, sampler or base run differ): give another --study, or run the same "
            f"config as before ({study.user_attrs.get('sweep_file', 'unknown file')})"
        )
    return study


def counted_trials(study: optuna.Study) -> int:
    """Trials towards the budget: completed or pruned."""
    return len(study.get_trials(deepcopy=False, states=COUNTED))


def _finished(study: optuna.Study, budget: int) -> bool:
    """Whether a worker should start no more trials.

    So when no trial waits (a killed trial's retry runs even past the budget) and the trials
    counted and those other workers are running reach the budget.
    """
    running = study.get_trials(deepcopy=False, states=(TrialState.RUNNING,))
    waiting = study.get_trials(deepcopy=False, states=(TrialState.WAITING,))
    return counted_trials(study) + len(running) >= budget and not waiting


class _StopAtBudget:
    """Stops a worker's ``optimize`` once :func:`_finished`.

    Optuna's ``MaxTrialsCallback`` would stop with a retried trial still waiting.
    """

    def __init__(self, budget: int) -> None:
        self.budget = budget

    def __call__(self, study: optuna.Study, trial: FrozenTrial) -> None:
        if _finished(study, self.budget):
            study.stop()


def execution_overrides(workers: int, trial: str) -> tuple[str, ...]:
    """How each of ``workers`` processes runs its trials: its share of the cores, no bar."""
    if trial != "train":
        return ()
    share = max(1, available_cores() // workers)
    return (
        f"train.vec_env_threads={share}",
        f"train.update_threads={share}",
        "train.progress_bar=false",
    )


@dataclass(frozen=True)
class WorkerJob:
    """What one worker process needs (plain data: it crosses to a spawned process)."""

    sweep_path: str
    overrides: tuple[str, ...]
    base_set: tuple[str, ...]
    sweep_dir: str
    storage: str
    study: str
    workers: int


def work(job: WorkerJob) -> None:
    """One worker: runs trials until the study's budget, the timeout or the grid's end."""
    sweep = load_sweep(job.sweep_path, job.overrides, job.base_set)
    cfg = sweep.config
    torch.set_num_threads(max(1, available_cores() // job.workers))
    # other workers may share the study: this command's others, or another machine's
    shared = job.workers > 1 or not job.storage.startswith("sqlite")
    seed = worker_seed(cfg.sampler.seed, shared)
    study = open_study(sweep, open_storage(job.storage, cfg.heartbeat), job.study, seed)
    runner = TrialRunner(sweep, Path(job.sweep_dir), execution_overrides(job.workers, cfg.trial))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        fail_stale_trials(study)  # a killed worker's trials: failed, and queued again
        if _finished(study, cfg.trials):
            return
        study.optimize(
            runner,
            timeout=cfg.timeout_s,
            callbacks=[_StopAtBudget(cfg.trials)],
            gc_after_trial=True,
        )


def _work_in_child(job: WorkerJob) -> None:
    logging.basicConfig(level=logging.WARNING, format="sweep.py worker: %(message)s")
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    work(job)


def run_workers(job: WorkerJob) -> list[int]:
    """Runs ``job.workers`` workers (in this process when 1); returns their exit codes."""
    if job.workers == 1:
        try:
            work(job)
        except Exception:  # a failed trial: its error, and the study left to resume
            log.exception("the worker stopped on an error")
            return [1]
        return [0]
    context = multiprocessing.get_context("spawn")  # no forked MuJoCo or torch state
    processes = [
        context.Process(target=_work_in_child, args=(job,), name=f"sweep-worker-{k}")
        for k in range(job.workers)
    ]
    for process in processes:
        process.start()
    try:
        for process in processes:
            process.join()
    finally:
        for process in processes:
            if process.is_alive():
                process.terminate()
                process.join()
    return [int(p.exitcode if p.exitcode is not None else -1) for p in processes]


def trials_of(study: optuna.Study) -> Sequence[FrozenTrial]:
    """Every trial of the study, in number order."""
    return sorted(study.get_trials(deepcopy=False), key=lambda t: t.number)
