"""A vector env whose envs step on a pool of threads (``train.vec_env: threads``).

:class:`ThreadedVecEnv` steps the envs of one process on persistent threads: the calling
thread steps the first contiguous chunk of envs itself while a daemon worker thread steps each
other chunk. An env's step runs mostly outside the GIL (MuJoCo's ``mj_step`` and the env's
compiled kernels, :mod:`exo_rl.envs.compiled`, release it), so the Python parts of one env's step
overlap the physics of another's; the speed-up is bounded by the share of a step that holds
the GIL (the env's Python glue, SB3's ``Monitor``, the bookkeeping here).

It is a :class:`~stable_baselines3.common.vec_env.DummyVecEnv` with ``step_wait``, ``reset`` and
``close`` replaced: the envs are built, and ``get_attr``, ``set_attr``, ``env_method``,
``env_is_wrapped``, ``get_images`` and ``render`` run, in the caller's thread exactly as there,
and the observation buffers, dict and tuple observation spaces and the seeds and options of
the next reset are DummyVecEnv's own. Subclassing keeps that logic in one place (SB3's) instead
of a copy here; what is replaced mirrors DummyVecEnv's loop body line by line, one env at a
time, in the thread that owns the env. The results are therefore DummyVecEnv's for the same
seeds and actions: observations, rewards, dones and infos (``TimeLimit.truncated``,
``terminal_observation``, the autoreset, ``reset_infos``), each info copied as
``copy.deepcopy`` would copy it (:func:`copied_info`, faster).

Each env's step and reset, including its autoreset, always run in the same thread, the one
that owns it. An exception raised there reaches the caller of ``step_wait`` or ``reset`` as
itself, its traceback running through the env, once every thread has finished its chunk (the
first env's by index when several raise); the vec env can then be stepped or closed. ``close``
stops and joins the worker threads (and closes the envs); a closed vec env refuses to step.
Worker threads are daemons and are told to stop when the vec env is garbage collected, so
neither a forgotten ``close`` nor the interpreter's exit waits on them.

Each worker is handed its chunk and reports back through a pair of ``queue.SimpleQueue`` (a
``ThreadPoolExecutor`` submit would cost tens of µs a step). By default there is one thread per
core the process may use, at most one per env: more threads than cores only contend for the
GIL. An env that renders in its own step (``render_mode="human"``) renders in its worker
thread, whereas ``get_images`` renders in the caller's: watch with ``dummy``.
"""

from __future__ import annotations

import os
import queue
import threading
import weakref
from collections.abc import Callable
from copy import deepcopy
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import DummyVecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn

# Work for one thread: a method of the vec env over envs [start, stop); None stops the worker.
_Task = tuple[Callable[[int, int], None], int, int] | None
# Values deepcopy returns as they are (immutable), the ones a step's info usually holds.
_ATOMIC = frozenset({str, int, float, bool, type(None), np.float64, np.float32, np.int64, np.bool_})


def available_cores() -> int:
    """The cores this process may run on (its CPU affinity; all the machine's off Linux)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # no sched_getaffinity (macOS, Windows)
        return os.cpu_count() or 1


def copied_info(info: dict[str, Any]) -> dict[str, Any]:
    """``copy.deepcopy(info)``, faster for the flat infos envs return.

    A plain dict of text keys whose values are immutable scalars or numeric arrays, none of
    them twice, is copied key by key; anything else goes to ``deepcopy``.
    """
    if type(info) is not dict:
        return deepcopy(info)
    copy = info.copy()
    arrays: set[int] | None = None  # the ids of the arrays copied
    for key, value in info.items():
        kind = type(value)
        if kind in _ATOMIC and type(key) is str:
            continue
        if kind is not np.ndarray or type(key) is not str or value.dtype.hasobject:
            return deepcopy(info)
        if arrays is None:
            arrays = {id(value)}
        elif id(value) in arrays:
            return deepcopy(info)  # one array twice: deepcopy copies it once
        else:
            arrays.add(id(value))
        copy[key] = value.copy(order="K")
    return copy


def _chunks(n_envs: int, n_threads: int) -> list[range]:
    """Contiguous ranges of env indices, one per thread, sizes differing by one at most."""
    size, extra = divmod(n_envs, n_threads)
    chunks, start = [], 0
    for k in range(n_threads):
        stop = start + size + (k < extra)
        chunks.append(range(start, stop))
        start = stop
    return chunks


class _Worker:
    """A daemon thread that runs the tasks put in its inbox and reports each in its outbox."""

    def __init__(self, name: str) -> None:
        self.inbox: queue.SimpleQueue[_Task] = queue.SimpleQueue()
        self.outbox: queue.SimpleQueue[BaseException | None] = queue.SimpleQueue()
        # Tasks whose reports were not collected yet (a caller interrupted while waiting).
        self.pending = 0
        self.thread = threading.Thread(
            target=_serve, args=(self.inbox, self.outbox), name=name, daemon=True
        )
        self.thread.start()

    def submit(self, task: _Task) -> None:
        self.pending += 1
        self.inbox.put(task)

    def wait(self) -> BaseException | None:
        """The report of the last task submitted (the reports of earlier ones dropped)."""
        while True:
            report = self.outbox.get()
            self.pending -= 1
            if not self.pending:
                return report


def _serve(
    inbox: queue.SimpleQueue[_Task], outbox: queue.SimpleQueue[BaseException | None]
) -> None:
    """A worker's loop: runs each task, reports None or what it raised; stops at None."""
    while (task := inbox.get()) is not None:
        work, start, stop = task
        del task  # hold no reference to the vec env between tasks (it may be collected)
        try:
            work(start, stop)
        except BaseException as exc:  # re-raised in the caller's thread
            outbox.put(exc)
        else:
            outbox.put(None)
        del work


def _stop(workers: list[_Worker]) -> None:
    """Tells each worker to stop once its current task is done (does not wait)."""
    for worker in workers:
        worker.inbox.put(None)


class ThreadedVecEnv(DummyVecEnv):
    """SB3's ``DummyVecEnv`` with the envs stepped on threads (see the module docstring).

    Attributes:
        n_threads: how many threads step the envs (the caller's and ``n_threads - 1``
            workers).
    """

    def __init__(
        self, env_fns: list[Callable[[], gym.Env[Any, Any]]], n_threads: int | None = None
    ) -> None:
        """Builds the envs (in this thread, in order) and starts the worker threads.

        Args:
            env_fns: functions that each build a new env, as for ``DummyVecEnv``.
            n_threads: threads to step them on, at most one per env; None: as many as the
                cores this process may use (:func:`available_cores`).

        Raises:
            ValueError: ``n_threads`` is below 1, or an env is built twice (DummyVecEnv's check).
        """
        if n_threads is not None and n_threads < 1:
            raise ValueError(f"n_threads must be at least 1 (or None: the cores), not {n_threads}")
        super().__init__(env_fns)
        self.n_threads = min(available_cores() if n_threads is None else n_threads, self.num_envs)
        self._chunks = _chunks(self.num_envs, self.n_threads)
        self._closed = False
        # The observation buffer when the observation is one array (DummyVecEnv's None key).
        self._flat_obs: np.ndarray[Any, Any] | None = (
            self.buf_obs[None] if self.keys == [None] else None  # type: ignore[index]
        )
        self._out_infos: list[dict[str, Any]] = []
        self._workers = [_Worker(f"ThreadedVecEnv-{k}") for k in range(1, self.n_threads)]
        self._stop_workers = weakref.finalize(self, _stop, self._workers)

    def step_wait(self) -> VecEnvStepReturn:
        """Steps every env with its action (``step_async``), autoresetting the finished ones."""
        self._out_infos = [{}] * self.num_envs
        self._run(self._step_envs)
        rewards, dones = np.copy(self.buf_rews), np.copy(self.buf_dones)
        return self._obs_from_buf(), rewards, dones, self._out_infos

    def reset(self) -> VecEnvObs:
        """Resets every env with the seeds and options set for this reset (then forgets them)."""
        self._run(self._reset_envs)
        # Seeds and options are only used once
        self._reset_seeds()
        self._reset_options()
        return self._obs_from_buf()

    def close(self) -> None:
        """Stops and joins the worker threads, then closes the envs; a second call does nothing."""
        if self._closed:
            return
        self._closed = True
        self._stop_workers()
        for worker in self._workers:
            worker.thread.join()
        super().close()

    def _run(self, work: Callable[[int, int], None]) -> None:
        """``work`` over every chunk of envs, each in its thread; re-raises what one raised."""
        if self._closed:
            raise RuntimeError("ThreadedVecEnv is closed: it cannot step or reset its envs")
        first, *others = self._chunks
        for worker, chunk in zip(self._workers, others, strict=True):
            worker.submit((work, chunk.start, chunk.stop))
        error: BaseException | None = None
        try:
            work(first.start, first.stop)
        except BaseException as exc:  # raised once the workers are done
            error = exc
        reports = [worker.wait() for worker in self._workers]
        for report in (error, *reports):
            if report is not None:
                raise report

    def _obs_from_buf(self) -> VecEnvObs:
        """DummyVecEnv's (a copy of the buffers), a plain copy for a single array."""
        if self._flat_obs is not None:
            return self._flat_obs.copy(order="K")
        return super()._obs_from_buf()

    def _step_envs(self, start: int, stop: int) -> None:
        """DummyVecEnv.step_wait's loop body for envs [start, stop), each info copied."""
        envs, actions, rewards, dones = self.envs, self.actions, self.buf_rews, self.buf_dones
        infos, out_infos, flat_obs = self.buf_infos, self._out_infos, self._flat_obs
        for env_idx in range(start, stop):
            try:
                obs, reward, terminated, truncated, info = envs[env_idx].step(actions[env_idx])
                rewards[env_idx] = reward
                # convert to SB3 VecEnv api
                done = terminated or truncated
                dones[env_idx] = done
                info["TimeLimit.truncated"] = truncated and not terminated
                infos[env_idx] = info
                if done:
                    # save final observation where user can get it, then reset
                    info["terminal_observation"] = obs
                    obs, self.reset_infos[env_idx] = envs[env_idx].reset()
                if flat_obs is None:
                    self._save_obs(env_idx, obs)
                else:
                    flat_obs[env_idx] = obs
                out_infos[env_idx] = copied_info(info)
            except BaseException as exc:
                exc.add_note(f"(in env {env_idx} of a ThreadedVecEnv, stepping it)")
                raise

    def _reset_envs(self, start: int, stop: int) -> None:
        """DummyVecEnv.reset's loop body for envs [start, stop)."""
        for env_idx in range(start, stop):
            try:
                maybe_options = (
                    {"options": self._options[env_idx]} if self._options[env_idx] else {}
                )
                obs, self.reset_infos[env_idx] = self.envs[env_idx].reset(
                    seed=self._seeds[env_idx], **maybe_options
                )
                self._save_obs(env_idx, obs)
            except BaseException as exc:
                exc.add_note(f"(in env {env_idx} of a ThreadedVecEnv, resetting it)")
                raise
