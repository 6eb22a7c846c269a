"""A vector env whose envs step on a pool of threads (``train.vec_env: threads``).

:class:`ThreadedVecEnv` steps the envs of one process on persistent threads: the calling
thread and ``n_threads - 1`` daemon workers take the envs of a step one at a time from a
shared iterator and step them. An env's step runs mostly outside the GIL (MuJoCo's
``mj_step`` and the env's compiled kernels, :mod:`exo_rl.envs.compiled`, release it), so the
Python parts of one env's step overlap the physics of another's; the speed-up is bounded by
the share of a step that holds the GIL (the env's Python glue, SB3's ``Monitor``, the
bookkeeping here) and by what the machine gives two threads of physics
(``benchmarks/train_speed.py`` measures both). Sharing the envs out, rather than giving each
thread a fixed chunk, keeps a worker that wakes late (tens of µs on a virtual machine) from
making the others wait for its chunk.

It is a :class:`~stable_baselines3.common.vec_env.DummyVecEnv` with ``step_wait``, ``reset`` and
``close`` replaced: the envs are built, and ``get_attr``, ``set_attr``, ``env_method``,
``env_is_wrapped``, ``get_images`` and ``render`` run, in the caller's thread exactly as there,
and the observation buffers, dict and tuple observation spaces and the seeds and options of
the next reset are DummyVecEnv's own. Subclassing keeps that logic in one place (SB3's) instead
of a copy here; what is replaced mirrors DummyVecEnv's loop body line by line, one env at a
time. The envs are independent, so the results are DummyVecEnv's for the same seeds and
actions whichever thread steps which env: observations, rewards, dones and infos
(``TimeLimit.truncated``, ``terminal_observation``, the autoreset, ``reset_infos``), each info
copied as ``copy.deepcopy`` would copy it (:func:`copied_info`, faster; ``copy_infos=False``
returns the env's own).

An env's step and its autoreset run in one thread, which may differ from step to step.
An exception an env raises reaches the caller of ``step_wait`` or ``reset`` as itself, its
traceback running through the env, once every thread has finished (the lowest env's when
several raise; the thread that met it steps no more envs, the others step the rest); the
vec env can then be stepped or closed. ``close`` stops and joins the worker threads (and
closes the envs); a closed vec env refuses to step. Worker threads are daemons and are told
to stop when the vec env is garbage collected, so neither a forgotten ``close`` nor the
interpreter's exit waits on them.

Each worker is handed its work and reports back through a pair of ``queue.SimpleQueue`` (a
``ThreadPoolExecutor`` submit would cost tens of µs a step). By default there is one thread per
core the process may use, at most one per env: more threads than cores only contend for the
GIL. An env that renders in its own step (``render_mode="human"``) renders in whichever thread
steps it, whereas ``get_images`` renders in the caller's: watch with ``dummy``.
"""

from __future__ import annotations

import os
import queue
import threading
import weakref
from collections.abc import Callable, Iterator
from copy import deepcopy
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import DummyVecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn

# Work for one thread: a method of the vec env and the shared iterator of the envs to step;
# None stops the worker.
_Task = tuple[Callable[[Iterator[int]], None], Iterator[int]] | None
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


def _same(info: dict[str, Any]) -> dict[str, Any]:
    """The info itself (``copy_infos=False``: the env returns new infos every step)."""
    return info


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
        work, envs = task
        del task  # hold no reference to the vec env between tasks (it may be collected)
        try:
            work(envs)
        except BaseException as exc:  # re-raised in the caller's thread
            outbox.put(exc)
        else:
            outbox.put(None)
        del work, envs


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
        self,
        env_fns: list[Callable[[], gym.Env[Any, Any]]],
        n_threads: int | None = None,
        copy_infos: bool = True,
    ) -> None:
        """Builds the envs (in this thread, in order) and starts the worker threads.

        Args:
            env_fns: functions that each build a new env, as for ``DummyVecEnv``.
            n_threads: threads to step them on, at most one per env; None: as many as the
                cores this process may use (:func:`available_cores`).
            copy_infos: return a copy of each info, as DummyVecEnv does (its ``deepcopy``,
                :func:`copied_info`); False returns the env's own, for envs that return a
                new info (and new arrays in it) every step, like
                :class:`exo_rl.envs.exo_assist.ExoAssistEnv` (2 µs an env step saved).

        Raises:
            ValueError: ``n_threads`` is below 1, or an env is built twice (DummyVecEnv's check).
        """
        if n_threads is not None and n_threads < 1:
            raise ValueError(f"n_threads must be at least 1 (or None: the cores), not {n_threads}")
        super().__init__(env_fns)
        self.n_threads = min(available_cores() if n_threads is None else n_threads, self.num_envs)
        self.copy_infos = copy_infos
        self._errors: list[tuple[int, Exception]] = []  # (env, what it raised) of a step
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

    def _run(self, work: Callable[[Iterator[int]], None]) -> None:
        """``work`` on every thread, sharing out the envs; re-raises what an env raised.

        The envs are handed out one at a time from one iterator (its ``next`` is atomic
        under the GIL): a thread that starts late or runs slow takes fewer, so no thread
        idles while another has a queue of envs. Each thread stops at the first env that
        raises; the others step what is left. Of the exceptions, the lowest env's is raised.
        """
        if self._closed:
            raise RuntimeError("ThreadedVecEnv is closed: it cannot step or reset its envs")
        for worker in self._workers:
            if worker.pending:  # a wait interrupted (Ctrl-C): that round must end first
                worker.wait()
        envs = iter(range(self.num_envs))
        self._errors = []
        for worker in self._workers:
            worker.submit((work, envs))
        error: BaseException | None = None
        try:
            work(envs)
        except BaseException as exc:  # outside any env (e.g. KeyboardInterrupt): after the rest
            error = exc
        reports = [worker.wait() for worker in self._workers]
        for report in (error, *reports):
            if report is not None:
                raise report
        if self._errors:
            raise min(self._errors, key=lambda item: item[0])[1]

    def _obs_from_buf(self) -> VecEnvObs:
        """DummyVecEnv's (a copy of the buffers), a plain copy for a single array."""
        if self._flat_obs is not None:
            return self._flat_obs.copy(order="K")
        return super()._obs_from_buf()

    def _step_envs(self, indices: Iterator[int]) -> None:
        """DummyVecEnv.step_wait's loop body for the envs this thread takes from ``indices``."""
        envs, actions, rewards, dones = self.envs, self.actions, self.buf_rews, self.buf_dones
        infos, out_infos, flat_obs = self.buf_infos, self._out_infos, self._flat_obs
        copy = copied_info if self.copy_infos else _same
        for env_idx in indices:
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
                out_infos[env_idx] = copy(info)
            except Exception as exc:
                exc.add_note(f"(in env {env_idx} of a ThreadedVecEnv, stepping it)")
                self._errors.append((env_idx, exc))
                return

    def _reset_envs(self, indices: Iterator[int]) -> None:
        """DummyVecEnv.reset's loop body for the envs this thread takes from ``indices``."""
        for env_idx in indices:
            try:
                maybe_options = (
                    {"options": self._options[env_idx]} if self._options[env_idx] else {}
                )
                obs, self.reset_infos[env_idx] = self.envs[env_idx].reset(
                    seed=self._seeds[env_idx], **maybe_options
                )
                self._save_obs(env_idx, obs)
            except Exception as exc:
                exc.add_note(f"(in env {env_idx} of a ThreadedVecEnv, resetting it)")
                self._errors.append((env_idx, exc))
                return
