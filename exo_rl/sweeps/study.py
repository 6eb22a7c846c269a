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

**Budget.** ``trials`` counts the trials that completed or were pruned, over all workers (a
grid's at most its points); a worker starts no trial once those and the trials other workers
are running reach it and no trial waits (workers starting a trial at the same instant may
overshoot it by up to one each), and stops after ``timeout_s`` of its own. While the last
trials run elsewhere it waits for them, so that a killed one is rerun here. A trial whose
parameters the run config refuses, or whose objective is undefined, fails and the worker goes
on (as many failures as the budget stop the study); any other error stops its worker (the
command exits with it), and running the command again resumes the study.

**Workers.** ``--workers N`` starts N processes on one storage, each training on its share of
the cores (``train.vec_env_threads`` and ``train.update_threads`` where the base config leaves
them None: cores // N, at least 1) with a sampler seed of its own (:func:`worker_seed`).
"""

from __future__ import annotations

import json
import logging
import math
import multiprocessing
import os
import socket
import time
import uuid
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import optuna
import sqlalchemy.exc
import torch
from optuna.storages import RDBStorage, RetryHeartbeatStaleTrialCallback, fail_stale_trials
from optuna.trial import FrozenTrial, TrialState

from exo_rl.sweeps.config import Heartbeat, Sweep, SweepConfig, load_sweep
from exo_rl.sweeps.trial import FOLDER_ATTR, TrialFailed, TrialRunner
from exo_rl.training.threaded_vec_env import available_cores

log = logging.getLogger(__name__)

STUDY_DB = "study.db"
CAUGHT = (TrialFailed,)  # a trial's own failure: marked failed, and the worker goes on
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
    except (sqlalchemy.exc.SQLAlchemyError, ValueError, ImportError, RuntimeError) as error:
        # RuntimeError: a database whose schema is another Optuna version's
        first = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        raise StudyError(f"--storage {_hide_password(url)}: cannot open it ({first})") from error


def _hide_password(url: str) -> str:
    """The URL with any password replaced by ***."""
    try:
        return sqlalchemy.engine.make_url(url).render_as_string(hide_password=True)
    except sqlalchemy.exc.ArgumentError:
        return url


def worker_seed(seed: int | None, index: int, existing: int, other_machines: bool) -> int | None:
    """The seed of a worker's sampler, so that no two workers draw the same parameters.

    The config's seed for the only worker of a new study; otherwise mixed with the worker's
    index among this command's workers and the trials the study already has (a resumed study
    draws new parameters, not its first ones again), and, when the storage may be shared with
    other machines, with the host and process id. Workers of one machine on SQLite are
    reproducible; workers on a shared database are not.
    """
    if seed is None:
        return None
    entropy = [seed, index, existing]
    if other_machines:
        host = int.from_bytes(socket.gethostname().encode()[:8].ljust(8, b"\0"), "little")
        entropy += [os.getpid(), host]
    if entropy == [seed, 0, 0]:
        return seed
    return int(np.random.SeedSequence(entropy).generate_state(1)[0])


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
    base = sweep.base.model_dump(mode="json")
    for key in cfg.space:  # the space sets them: a base that changes them is the same study
        *sections, leaf = key.split(".")
        node = base
        for section in sections:
            node = node[section]
        node.pop(leaf)
    return json.dumps(
        {"sweep": cfg.model_dump(mode="json", include=keep), "base_run": base}, sort_keys=True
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
        # names this study's trial folders apart from another's of the same name and --out
        study.set_user_attr(FOLDER_ATTR, f"{name}-{uuid.uuid4().hex[:8]}")
    elif saved != identity:
        raise StudyError(
            f"the study {name!r} on this storage was made by another sweep config (its space, "
            "objective, sampler or base run differ): give another --study, or run the same "
            f"config as before ({study.user_attrs.get('sweep_file', 'unknown file')})"
        )
    return study


def counted_trials(study: optuna.Study) -> int:
    """Trials towards the budget: completed or pruned."""
    return len(_in_state(study, *COUNTED))


def _in_state(study: optuna.Study, *states: TrialState) -> list[FrozenTrial]:
    return study.get_trials(deepcopy=False, states=states)


def _finished(study: optuna.Study, budget: int) -> bool:
    """Whether a worker should start no more trials.

    So when no trial waits (a killed trial's retry runs even past the budget) and the trials
    counted and those other workers are running reach the budget, or when as many trials as
    the budget have failed.
    """
    if len(_in_state(study, TrialState.FAIL)) >= budget:
        return True
    running, waiting = _in_state(study, TrialState.RUNNING), _in_state(study, TrialState.WAITING)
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


def budget_of(cfg: SweepConfig) -> int:
    """The trials to complete or prune: ``trials``, at most the grid's points."""
    if cfg.sampler.type != "grid":
        return cfg.trials
    return min(cfg.trials, math.prod(len(values) for values in cfg.grid().values()))


def _requeue_lost_grid_points(study: optuna.Study, cfg: SweepConfig) -> None:
    """Queues again the grid points whose every trial failed.

    Optuna's grid takes them as visited: an error, an interrupt, or a killed trial past its
    retries would leave them out for good.
    """
    if cfg.sampler.type != "grid":
        return
    keys = list(cfg.space)

    def point(trial: FrozenTrial) -> tuple[Any, ...]:
        return tuple(trial.params.get(k) for k in keys)

    alive = _in_state(study, *COUNTED, TrialState.RUNNING, TrialState.WAITING)
    covered = {point(t) for t in alive}
    lost = {point(t) for t in _in_state(study, TrialState.FAIL)} - covered
    for values in sorted(lost, key=repr):
        study.enqueue_trial(dict(zip(keys, values, strict=True)))


def execution_overrides(sweep: Sweep, workers: int) -> tuple[str, ...]:
    """How each of ``workers`` processes runs its trials.

    No progress bar, and its share of the cores for the threads the base run config leaves
    to the machine (None).
    """
    if sweep.config.trial != "train":
        return ()
    share = max(1, available_cores() // workers)
    train = sweep.base.train
    out = ["train.progress_bar=false"]
    if train.vec_env_threads is None:
        out.append(f"train.vec_env_threads={share}")
    if train.update_threads is None:
        out.append(f"train.update_threads={share}")
    return tuple(out)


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
    index: int = 0  # this worker's among the command's


def work(job: WorkerJob) -> None:
    """One worker: runs trials until the study's budget, the timeout or the grid's end.

    When the rest of the budget is running in other workers, it waits for those trials to
    end (checking their heartbeats every ``heartbeat.interval_s``), so that a killed one is
    failed and rerun here rather than left running.

    Raises:
        StudyError: as many trials failed as the budget (the study stops; the errors are in
            the log and the report).
    """
    sweep = load_sweep(job.sweep_path, job.overrides, job.base_set)
    cfg = sweep.config
    budget = budget_of(cfg)
    torch.set_num_threads(max(1, available_cores() // job.workers))
    storage = open_storage(job.storage, cfg.heartbeat)
    existing = len(open_study(sweep, storage, job.study).trials)
    seed = worker_seed(cfg.sampler.seed, job.index, existing, not job.storage.startswith("sqlite"))
    study = open_study(sweep, storage, job.study, seed)
    runner = TrialRunner(sweep, Path(job.sweep_dir), execution_overrides(sweep, job.workers))
    deadline = None if cfg.timeout_s is None else time.monotonic() + cfg.timeout_s
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        _requeue_lost_grid_points(study, cfg)
        while True:
            fail_stale_trials(study)  # a killed worker's trials: failed, and queued again
            left = None if deadline is None else deadline - time.monotonic()
            if left is not None and left <= 0:
                return
            if len(_in_state(study, TrialState.FAIL)) >= budget:
                raise StudyError(f"{budget} trials of study {job.study!r} failed: see the log")
            if not _finished(study, budget):
                callbacks = [_StopAtBudget(budget)]
                study.optimize(
                    runner, timeout=left, callbacks=callbacks, gc_after_trial=True, catch=CAUGHT
                )
            elif counted_trials(study) >= budget or not _in_state(study, TrialState.RUNNING):
                return
            else:  # the budget's last trials run elsewhere: see them end, or go stale
                time.sleep(cfg.heartbeat.interval_s)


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
        context.Process(
            target=_work_in_child, args=(replace(job, index=k),), name=f"sweep-worker-{k}"
        )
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
