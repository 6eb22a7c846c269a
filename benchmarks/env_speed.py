"""Benchmark: exo_rl's assist env against its raw physics and against Gymnasium's Walker2d-v5.

Prints, measured side by side in one run:
- env steps per second and simulated seconds per wall-clock second, one env with random
  actions (a fixed run of ``--steps`` steps, best of ``--repeats``), and vectors of N envs
  with each vector class that applies (Gymnasium's sync and async vector envs, SB3's
  DummyVecEnv and SubprocVecEnv);
- the raw ``mj_step`` rate of the same compiled model, divided by the frame skip (the cost
  floor of one env step), two ways: on the very states of the one-env run (recorded and
  replayed through ``mj_step`` alone) and free-running from the state that run ended in (see
  :func:`single_env`);
- the ratios the issue sets as goals: env step cost / raw physics cost (goal <= 1.3) and
  simulated seconds per wall second against Walker2d-v5 (goal >= 1).

``--control-dt`` measures the assist env at one or more policy steps (``sim.control_dt_s``,
s; default: the config's), e.g. ``--control-dt 0.01 0.02`` for 100 Hz and 50 Hz side by side.
``--n-envs 0`` skips the vector envs.

Usage: ``python benchmarks/env_speed.py [--seconds 3] [--n-envs 8] [--steps 2000] [--repeats 5]
[--control-dt 0.01 0.02]``.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np

from exo_rl.config.env import EnvConfig
from exo_rl.envs import ENV_ID  # registers the ids

EXO_ID = ENV_ID  # the latest version
WALKER_ID = "Walker2d-v5"
RAW_GOAL = 1.3  # env step cost / raw physics cost, at most (issue 3)


def _rate(step: Callable[[], None], seconds: float) -> float:
    """Calls per second of ``step`` over about ``seconds`` of wall time."""
    step()  # warm-up
    n, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds:
        for _ in range(100):
            step()
        n += 100
    return n / elapsed


def _run(
    env: gym.Env[Any, Any], actions: np.ndarray, record: bool
) -> tuple[float, list[np.ndarray]]:
    """Steps the env through ``actions`` from ``reset(seed=0)``; (seconds in step(), states).

    Only the ``step()`` calls are timed (resets are not a step's cost). With ``record``, each
    step's starting MuJoCo state is saved with the ctrl the step wrote (read after the step:
    the env writes ctrl, then steps the physics), for :func:`_physics_rate` to replay.
    """
    base = env.unwrapped
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    states: list[np.ndarray] = []
    env.reset(seed=0)
    elapsed = 0.0
    for action in actions:
        model, data = base.model, base.data  # type: ignore[attr-defined]
        if record:
            states.append(np.empty(mujoco.mj_stateSize(model, spec)))
            mujoco.mj_getState(model, data, states[-1], spec)
        start = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(action)
        elapsed += time.perf_counter() - start
        if record:
            states[-1][_ctrl_slice(model)] = data.ctrl
        if terminated or truncated:
            env.reset()
    return elapsed, states


def _ctrl_slice(model: mujoco.MjModel) -> slice:
    """Where ctrl lies in an mjSTATE_INTEGRATION state vector (MuJoCo's element order)."""
    s = mujoco.mjtState
    before = s.mjSTATE_TIME | s.mjSTATE_QPOS | s.mjSTATE_QVEL | s.mjSTATE_ACT
    if hasattr(s, "mjSTATE_HISTORY"):
        before |= s.mjSTATE_HISTORY
    start = mujoco.mj_stateSize(model, before)
    return slice(start, start + model.nu)


def _physics_rate(env: gym.Env[Any, Any], states: list[np.ndarray], frame_skip: int) -> float:
    """Env steps per second of mj_step alone (``frame_skip`` steps from each state)."""
    base = env.unwrapped
    model, data = base.model, base.data  # type: ignore[attr-defined]
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    total = 0.0
    for state in states:
        if state.size != mujoco.mj_stateSize(model, spec):
            continue  # recorded on an episode's recompiled model; skip it
        mujoco.mj_setState(model, data, state, spec)
        start = time.perf_counter()
        mujoco.mj_step(model, data, nstep=frame_skip)
        total += time.perf_counter() - start
    return len(states) / total


def single_env(
    env_id: str, seconds: float, n_steps: int, repeats: int, kwargs: dict[str, Any]
) -> tuple[float, float, float, float]:
    """(env steps/s, control dt in s, two mj_step-only rates) of one env.

    The env runs ``n_steps`` random actions from ``reset(seed=0)``, ``repeats`` times (the
    same trajectory each time: the env is deterministic); the best time counts. The
    physics-only rates, in env steps per second (mj_step calls / frame skip):
    - replayed: the very states of that run, recorded and replayed through mj_step alone,
      best of ``repeats``: the physics of the same steps, contacts and all (with the caches
      warm, as no env has them between its Python steps);
    - free-running: mj_step called in a loop for ``seconds`` on the model as the run left it
      (the plain reading of "the raw mj_step rate"; its cost depends on where the state
      drifts under a constant ctrl, so it varies from run to run).
    """
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(n_steps, *env.action_space.shape)).astype(np.float32)
    _, states = _run(env, actions, record=True)  # also the warm-up
    steps = n_steps / min(_run(env, actions, record=False)[0] for _ in range(repeats))
    base = env.unwrapped
    frame_skip = round(base.dt / base.model.opt.timestep)  # type: ignore[attr-defined]
    replayed = max(_physics_rate(env, states, frame_skip) for _ in range(repeats))
    model, data = base.model, base.data  # type: ignore[attr-defined]
    free = _rate(lambda: mujoco.mj_step(model, data), seconds) / frame_skip
    env.close()
    return steps, base.dt, replayed, free


def vector_envs(env_id: str, n: int, seconds: float, kwargs: dict[str, Any]) -> dict[str, float]:
    """Env steps per second (summed over the N envs) for each vector class."""
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    makers: dict[str, Callable[[], object]] = {
        "gymnasium sync": lambda: gym.make_vec(
            env_id, num_envs=n, vectorization_mode="sync", **kwargs
        ),
        "gymnasium async": lambda: gym.make_vec(
            env_id, num_envs=n, vectorization_mode="async", **kwargs
        ),
        "sb3 DummyVecEnv": lambda: make_vec_env(
            env_id, n_envs=n, vec_env_cls=DummyVecEnv, env_kwargs=kwargs
        ),
        "sb3 SubprocVecEnv": lambda: make_vec_env(
            env_id, n_envs=n, vec_env_cls=SubprocVecEnv, env_kwargs=kwargs
        ),
    }
    rates = {}
    for name, make in makers.items():
        venv = make()
        space = venv.action_space
        venv.reset()
        # Gymnasium's vector spaces are batched; SB3's VecEnv keeps the single-env space.
        batch = space.shape if space.shape[0] == n and len(space.shape) == 2 else (n, *space.shape)
        actions = np.random.default_rng(0).uniform(-1, 1, size=(256, *batch))
        actions = actions.astype(np.float32)

        def step(
            venv: object = venv,
            actions: np.ndarray = actions,
            counter: list[int] = [0],  # noqa: B006
        ) -> None:
            counter[0] = (counter[0] + 1) % len(actions)
            venv.step(actions[counter[0]])  # type: ignore[attr-defined]

        rates[name] = n * _rate(step, seconds)
        venv.close()  # type: ignore[attr-defined]
    return rates


def measure(
    label: str,
    env_id: str,
    kwargs: dict[str, Any],
    seconds: float,
    n_envs: int,
    n_steps: int,
    repeats: int,
) -> tuple[float, float, float, float]:
    """Measures one env configuration, prints its figures.

    Returns:
        (env steps/s, simulated s per wall s, replayed and free-running physics rates).
    """
    steps, dt, replayed, free = single_env(env_id, seconds, n_steps, repeats, kwargs)
    vec = vector_envs(env_id, n_envs, seconds, kwargs) if n_envs > 0 else {}
    print(f"\n{label}: control dt {dt * 1000:.1f} ms")
    print(f"  one env: {steps:10.0f} steps/s  {steps * dt:8.1f} sim-s/s")
    print(f"  raw mj_step / frame skip, replayed states: {replayed:10.0f} steps/s")
    print(f"  raw mj_step / frame skip, free-running:    {free:10.0f} steps/s")
    print(f"  env step cost / raw physics cost: {replayed / steps:5.2f} (replayed)")
    print(f"  env step cost / raw physics cost: {free / steps:5.2f} (free-running)")
    for name, rate in vec.items():
        print(f"  {n_envs} envs, {name:18s}: {rate:9.0f} steps/s {rate * dt:8.1f} sim-s/s")
    return steps, steps * dt, replayed, free


def main() -> None:
    """Runs the benchmark and prints the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0, help="wall time per measurement")
    parser.add_argument("--n-envs", type=int, default=8, help="envs per vector (0: none)")
    parser.add_argument("--steps", type=int, default=2000, help="steps of the one-env run")
    parser.add_argument("--repeats", type=int, default=5, help="one-env runs; the best counts")
    parser.add_argument(
        "--control-dt",
        type=float,
        nargs="+",
        default=None,
        help="policy step(s) of the assist env, s (sim.control_dt_s; default: the config's)",
    )
    args = parser.parse_args()
    runs = {}
    for control_dt in args.control_dt or [None]:
        kwargs = (
            {} if control_dt is None else {"config": EnvConfig(sim={"control_dt_s": control_dt})}
        )
        label = EXO_ID if control_dt is None else f"{EXO_ID} (sim.control_dt_s={control_dt})"
        runs[label] = measure(
            label, EXO_ID, kwargs, args.seconds, args.n_envs, args.steps, args.repeats
        )
    runs[WALKER_ID] = measure(
        WALKER_ID, WALKER_ID, {}, args.seconds, args.n_envs, args.steps, args.repeats
    )
    walker_sim_rate = runs[WALKER_ID][1]
    print(f"\nGoals (env step / raw physics <= {RAW_GOAL}; sim-s/s over Walker2d-v5's >= 1):")
    for label, (steps, sim_rate, replayed, free) in runs.items():
        print(
            f"  {label}: step / physics {replayed / steps:.2f} replayed, {free / steps:.2f} "
            f"free-running; sim-s/s over Walker2d-v5's {sim_rate / walker_sim_rate:.2f}"
        )


if __name__ == "__main__":
    main()
