"""Benchmark: training throughput and time to target, side by side in one run (issue 12).

Prints:
1. **Vector envs, env only**: steps/s of the training envs of ``configs/base.yaml`` (8 envs,
   residual actions, SB3's Monitor, as :func:`exo_rl.training.vec_env.vec_env_for` builds
   them) with random actions, for each ``train.vec_env`` (dummy, threads, subproc), in
   alternating blocks (:func:`vec_env_rates`); the ratio threads / dummy (goal >= 1.6), beside
   what the machine gives two threads (``mj_step`` alone on two threads against one).
2. **PPO steps/s** over ``--ppo-steps`` steps (collection and gradient phases, no evaluation
   or checkpoint falls inside), at equal SB3 settings (the old settings below):
   bare stable-baselines3 PPO on the latest env (``ENV_ID``) (``DummyVecEnv``, ``VecNormalize``,
   no residual, torch's own threads), the project's pipeline (:func:`exo_rl.training.trainer.
   train`, ``train.py``'s code path, with its residual, callbacks, logs and progress bar) on
   the same vector class, the pipeline with the new defaults, and bare SB3 PPO on
   Gymnasium's ``Walker2d-v5``. Ratios: pipeline / bare SB3 (goal >= 0.95) and new / old.
   The pipeline's clock (``training.json``) also holds the final checkpoint's and agent's
   saves, which bare SB3 does not make (about 1 % here); its torch runs on one thread while
   collecting (``TorchThreads``), bare SB3's on torch's own count.
3. **Gradient phase** (``--gradient``): seconds of PPO's ``train()`` on one rollout for
   minibatches of 256, 512 and 1024 on 1 torch thread and on every core.
4. **Time to target** (``--ttt``): the default config trained from scratch until its
   policy's impaired-leg hip and knee tracking RMSE on the evaluation seeds
   (``evaluation.seed``, ``evaluation.episodes`` episodes, the report's metric) are both at or
   below the best analytic baseline's (the baseline with the lower mean of the two, measured
   here the same way), evaluated every ``--ttt-every`` steps; the wall time excludes the
   evaluations. For each setting of ``--settings`` (``old``: the config's values before issue
   12, ``new``: the defaults of ``configs/base.yaml``; ``NAME=key=value,key=value`` adds one)
   and each ``--seeds``.

"Old settings" are the config keys issue 12 tuned, set back, on today's code: the code before
it (the residual in a Python wrapper, torch's own threads) is not in this tree. Its figure is
the default run's ``training.json`` trained at that commit (README, "Training throughput").

Run it on a quiet machine: a second CPU-heavy process distorts torch's thread pool.

Usage: ``python benchmarks/train_speed.py [--blocks 20] [--block-steps 100] [--ppo-steps 32768]
[--ttt] [--ttt-every 32768] [--ttt-max 1000000] [--settings old new] [--seeds 0]``.
"""

from __future__ import annotations

import argparse
import tempfile
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.logger import configure
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from exo_rl.config.loader import load_run_config
from exo_rl.config.run import RunConfig
from exo_rl.control.registry import build_baseline
from exo_rl.envs import ENV_ID
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.evaluation.aggregation import aggregate
from exo_rl.evaluation.metrics import episode_metrics
from exo_rl.evaluation.rollout import record_episodes
from exo_rl.evaluation.runner import evaluation_seeds
from exo_rl.training.logs import read_training_time
from exo_rl.training.mirror import Mirror
from exo_rl.training.policy import TrainedPolicy
from exo_rl.training.residual import base_torque_for, feedforward_for, with_residual_base
from exo_rl.training.threaded_vec_env import available_cores
from exo_rl.training.trainer import train
from exo_rl.training.vec_env import normalized, vec_env_for

BASE = Path(__file__).resolve().parent.parent / "configs" / "base.yaml"
# Today's settings before issue 12 (the config keys it tuned).
OLD = (
    "train.vec_env=dummy",
    "ppo.batch_size=256",
    "ppo.n_epochs=10",
    "train.update_threads=2",
)
SETTINGS: dict[str, tuple[str, ...]] = {"old": OLD, "new": ()}
THREADS_GOAL, PIPELINE_GOAL = 1.6, 0.95
# Label -> the train overrides of each vector env measured; "threads, 1 thread" steps the envs
# in the caller's thread alone: what ThreadedVecEnv gains without threads (no info copies).
VEC_ENVS = {
    "dummy": ("train.vec_env=dummy",),
    "threads": ("train.vec_env=threads",),
    "threads, 1 thread": ("train.vec_env=threads", "train.vec_env_threads=1"),
    "subproc": ("train.vec_env=subproc",),
}
PHYSICS_1, PHYSICS_2 = "mj_step alone, 1 thread", "mj_step alone, 2 threads"


def config(settings: Sequence[str] = (), *more: str) -> RunConfig:
    """``configs/base.yaml`` with overrides."""
    return load_run_config(BASE, [*settings, *more])


Models = list[tuple[Any, Any]]  # (MjModel, MjData) pairs


def _physics(models: Models, n_steps: int, frame_skip: int) -> None:
    for _ in range(n_steps):
        for model, data in models:
            mujoco.mj_step(model, data, nstep=frame_skip)


def _physics_block(models: Models, n_steps: int, frame_skip: int, threads: int) -> None:
    """``mj_step`` alone on the models, on one thread or split over two."""
    if threads == 1:
        _physics(models, n_steps, frame_skip)
        return
    half = len(models) // 2
    other = threading.Thread(target=_physics, args=(models[half:], n_steps, frame_skip))
    other.start()
    _physics(models[:half], n_steps, frame_skip)
    other.join()


def vec_env_rates(blocks: int, steps: int) -> dict[str, float]:
    """Env-only steps/s of each vector class and of ``mj_step`` alone on 1 and 2 threads.

    All the vector envs live through the run and are stepped in alternating blocks of
    ``steps`` vector steps with the same random actions (the order reversed every other
    block), so that each sees the same load of a shared machine. ``mj_step`` alone runs on
    copies of the dummy vector's models: one thread stepping all of them, and two threads
    stepping half each (the GIL released throughout), the ceiling the machine gives threads.
    """
    venvs = {}
    for kind, overrides in VEC_ENVS.items():
        run = config(overrides)
        venvs[kind] = vec_env_for(run, run.train.n_envs, 0)
        venvs[kind].reset()
    try:
        envs = venvs["dummy"].get_attr("unwrapped")
        frame_skip = envs[0].cfg.sim.frame_skip
        models = []
        for env in envs:
            data = mujoco.MjData(env.model)
            data.qpos[:], data.qvel[:] = env.data.qpos, env.data.qvel
            models.append((env.model, data))
        rng = np.random.default_rng(0)
        shape = (len(envs), *venvs["dummy"].action_space.shape)
        spent = dict.fromkeys([*VEC_ENVS, PHYSICS_1, PHYSICS_2], 0.0)
        for block in range(blocks + 1):  # the first block warms up, uncounted
            actions = rng.uniform(-1.0, 1.0, (steps, *shape)).astype(np.float32)
            for name in list(spent) if block % 2 == 0 else list(spent)[::-1]:
                start = time.perf_counter()
                if name in venvs:
                    for action in actions:
                        venvs[name].step(action)
                else:
                    _physics_block(models, steps, frame_skip, 1 if name == PHYSICS_1 else 2)
                if block:
                    spent[name] += time.perf_counter() - start
    finally:
        for venv in venvs.values():
            venv.close()
    n = blocks * steps * len(models)
    return {name: n / seconds for name, seconds in spent.items()}


def _ppo(run: RunConfig, venv: Any) -> PPO:
    p = run.ppo
    return PPO(
        "MlpPolicy",
        venv,
        learning_rate=p.learning_rate,
        n_steps=p.n_steps,
        batch_size=p.batch_size,
        n_epochs=p.n_epochs,
        gamma=p.gamma,
        policy_kwargs={
            "net_arch": list(p.net_arch),
            "activation_fn": torch.nn.Tanh,
            "log_std_init": p.log_std_init,
        },
        seed=0,
        device="cpu",
    )


def bare_sb3_rate(run: RunConfig, steps: int, walker: bool = False) -> float:
    """PPO steps/s of stable-baselines3 alone (DummyVecEnv, VecNormalize) at ``run.ppo``.

    On the latest env version the env is the training envs' own (``gym.make``, the residual base of
    ``run``) and the policy's initial spread is the config's, so that both sides walk the
    same kind of episodes; torch keeps its own thread count in both phases.
    """
    n = run.train.n_envs
    if walker:
        venv = make_vec_env("Walker2d-v5", n_envs=n, seed=0, vec_env_cls=DummyVecEnv)
    else:
        cfg, base = run.env, base_torque_for(run)
        venv = DummyVecEnv([lambda: gym.make(ENV_ID, config=cfg, base_torque=base)] * n)
        venv.seed(0)
        venv = with_residual_base(run, venv)  # feedforward + PD, as the pipeline's envs
    agent = _ppo(run, VecNormalize(venv, gamma=run.ppo.gamma))
    threads = torch.get_num_threads()
    try:
        start = time.perf_counter()
        agent.learn(total_timesteps=steps)
        return agent.num_timesteps / (time.perf_counter() - start)
    finally:
        torch.set_num_threads(threads)
        venv.close()


def pipeline_rate(run: RunConfig, steps: int) -> float:
    """PPO steps/s of :func:`exo_rl.training.trainer.train`, by its ``training.json`` clock.

    The clock runs from the start of learning to the final agent saved: the setup is left
    out, as it is for bare SB3.
    """
    run = run.model_copy(update={"train": run.train.model_copy(update={"total_timesteps": steps})})
    with tempfile.TemporaryDirectory() as folder:
        result = train(run, Path(folder) / "run", argv=["train_speed.py"])
        clock = read_training_time(result.run_dir)
        assert clock is not None
        return result.steps / clock["wall_time_s"]


def gradient_phase(batches: Sequence[int], repeats: int) -> dict[tuple[int, int], float]:
    """Seconds of PPO's gradient phase per (minibatch size, torch threads).

    ``train()``, ``ppo.n_epochs`` over one rollout of the default config; the median of
    ``repeats`` alternated runs on the same rollout.
    """
    run = config()
    venv = normalized(run, vec_env_for(run, run.train.n_envs, 0), training=True)
    agent = _ppo(run, venv)
    agent.set_logger(configure(None, []))
    agent._setup_learn(run.rollout_steps, None)
    callback = CallbackList([])
    callback.init_callback(agent)
    threads = torch.get_num_threads()
    seconds: dict[tuple[int, int], list[float]] = {}
    try:
        torch.set_num_threads(1)
        agent.collect_rollouts(agent.env, callback, agent.rollout_buffer, run.ppo.n_steps)
        for _ in range(repeats):
            for n_threads in (1, available_cores()):
                for batch in batches:
                    torch.set_num_threads(n_threads)
                    agent.batch_size = batch
                    start = time.perf_counter()
                    agent.train()
                    seconds.setdefault((batch, n_threads), []).append(time.perf_counter() - start)
    finally:
        torch.set_num_threads(threads)
        venv.close()
    return {key: float(np.median(values)) for key, values in seconds.items()}


def impaired_rmse(run: RunConfig, records: Sequence[Any]) -> tuple[float, float]:
    """Mean (hip, knee) tracking RMSE of the impaired leg over the records, deg."""
    legs = aggregate([episode_metrics(r) for r in records])["legs"]
    side = run.env.impairment.side
    return tuple(legs[side][joint]["tracking_rmse_deg"]["mean"] for joint in ("hip", "knee"))  # type: ignore[return-value]


def baseline_target(run: RunConfig) -> tuple[str, tuple[float, float]]:
    """The best analytic baseline (lowest mean of impaired hip and knee RMSE) and its RMSEs."""
    env = ExoAssistEnv(run.env)
    seeds = evaluation_seeds(run)
    found = {}
    for name in run.evaluation.baselines:
        if name == "zero":
            continue
        policy = build_baseline(name, run.env, env.layout, run.baselines)
        records = record_episodes(run.env, policy, seeds, run.evaluation.episode_duration_s)
        found[name] = impaired_rmse(run, records)
    best = min(found, key=lambda name: sum(found[name]))
    return best, found[best]


class TimeToTarget(BaseCallback):
    """Evaluates every ``every`` steps; stops training when both RMSEs reach the target."""

    def __init__(self, run: RunConfig, every: int, target: tuple[float, float]) -> None:
        super().__init__()
        self.run, self.every, self.target = run, every, target
        self.history: list[tuple[int, float, float, float]] = []  # steps, wall s, hip, knee
        self.reached: tuple[int, float] | None = None
        self._next, self._evaluating, self._start = every, 0.0, 0.0

    def _on_training_start(self) -> None:
        self._start = time.perf_counter()

    def _on_step(self) -> bool:
        if self.num_timesteps < self._next:
            return True
        self._next += self.every
        paused = time.perf_counter()
        wall = paused - self._start - self._evaluating
        stats = self.model.get_env()
        env = ExoAssistEnv(self.run.env)
        base, train = feedforward_for(self.run, env), self.run.train
        mirror = Mirror.for_env(self.run.env) if train.mirror else None  # as it trains
        policy = TrainedPolicy(self.model, stats, base, mirror, train.residual_authority)  # type: ignore[arg-type]
        records = record_episodes(
            self.run.env, policy, evaluation_seeds(self.run), self.run.evaluation.episode_duration_s
        )
        hip, knee = impaired_rmse(self.run, records)
        self.history.append((self.num_timesteps, wall, hip, knee))
        self._evaluating += time.perf_counter() - paused
        if hip <= self.target[0] and knee <= self.target[1]:
            self.reached = (self.num_timesteps, wall)
            return False
        return True


def time_to_target(
    run: RunConfig, every: int, max_steps: int, target: tuple[float, float]
) -> TimeToTarget:
    """Trains ``run`` (at most ``max_steps``) with :class:`TimeToTarget`; its record."""
    t = run.train.model_copy(
        update={"total_timesteps": max_steps, "eval_every_steps": 10**9, "progress_bar": False}
    )
    run = run.model_copy(update={"train": t})
    callback = TimeToTarget(run, every, target)
    with tempfile.TemporaryDirectory() as folder:
        train(run, Path(folder) / "run", argv=["train_speed.py"], callbacks=[callback])
    return callback


def _row(cells: Sequence[object]) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def _settings(specs: Sequence[str]) -> dict[str, tuple[str, ...]]:
    chosen = {}
    for spec in specs:
        if spec in SETTINGS:
            chosen[spec] = SETTINGS[spec]
        elif "=" in spec:
            name, overrides = spec.split("=", 1)
            chosen[name] = tuple(overrides.split(","))
        else:
            raise SystemExit(f"--settings: {spec!r} is neither old, new nor NAME=key=value,...")
    return chosen


def _timed(label: str, fn: Callable[[], float]) -> float:
    value = fn()
    print(f"  {label}: {value:,.0f} steps/s", flush=True)
    return value


def main(argv: Sequence[str] | None = None) -> None:
    """Runs the measurements the arguments ask for and prints them."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--blocks", type=int, default=20, help="alternated blocks per vector env")
    parser.add_argument("--block-steps", type=int, default=100, help="vector steps per block")
    parser.add_argument("--ppo-steps", type=int, default=32768, help="PPO steps per measurement")
    parser.add_argument("--ttt", action="store_true", help="measure the time to target")
    parser.add_argument("--ttt-every", type=int, default=32768, help="steps between evaluations")
    parser.add_argument("--ttt-max", type=int, default=1_000_000, help="steps at most")
    parser.add_argument("--settings", nargs="+", default=["old", "new"], help="settings compared")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0], help="training seeds")
    parser.add_argument("--skip-speed", action="store_true", help="only the time to target")
    parser.add_argument(
        "--gradient", action="store_true", help="time the gradient phase per batch and threads"
    )
    args = parser.parse_args(argv)
    settings = _settings(args.settings)
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads by default", flush=True)
    if not args.skip_speed:
        print(f"\n## Vector envs, env only (8 envs, {args.blocks} blocks of {args.block_steps})")
        rates = vec_env_rates(args.blocks, args.block_steps)
        print(_row(["vector env", "steps/s"]))
        print(_row(["---"] * 2))
        for name, rate in rates.items():
            print(_row([name, f"{rate:,.0f}"]))
        ratio = rates["threads"] / rates["dummy"]
        print(f"threads / dummy: {ratio:.2f} (goal >= {THREADS_GOAL})")
        ceiling = rates[PHYSICS_2] / rates[PHYSICS_1]
        print(f"mj_step alone, 2 threads / 1 (what the machine gives two threads): {ceiling:.2f}")

        print(f"\n## PPO steps/s ({args.ppo_steps:,} steps each)", flush=True)
        old, new = config(OLD), config()
        bare = _timed(
            f"bare SB3 PPO, {ENV_ID}, old settings", lambda: bare_sb3_rate(old, args.ppo_steps)
        )
        piped = _timed("pipeline, old settings", lambda: pipeline_rate(old, args.ppo_steps))
        newer = _timed("pipeline, new defaults", lambda: pipeline_rate(new, args.ppo_steps))
        walker = _timed(
            "bare SB3 PPO, Walker2d-v5, old settings",
            lambda: bare_sb3_rate(old, args.ppo_steps, walker=True),
        )
        print(f"pipeline / bare SB3, old settings: {piped / bare:.2f} (goal >= {PIPELINE_GOAL})")
        print(
            f"pipeline new / old: {newer / piped:.2f}; "
            f"ExoAssist / Walker2d (bare): {bare / walker:.2f}"
        )

    if args.gradient:
        print("\n## Gradient phase, one rollout of the default config (median of 3)", flush=True)
        print(_row(["minibatch", "torch threads", "seconds"]))
        print(_row(["---"] * 3))
        for (batch, n_threads), seconds in gradient_phase((256, 512, 1024), 3).items():
            print(_row([batch, n_threads, f"{seconds:.2f}"]), flush=True)

    if args.ttt:
        base = config()
        name, target = baseline_target(base)
        print(
            f"\n## Time to target: impaired hip <= {target[0]:.2f} deg and knee <= "
            f"{target[1]:.2f} deg ({name}, seeds {evaluation_seeds(base)[0]}..)",
            flush=True,
        )
        print(
            _row(
                [
                    "setting",
                    "seed",
                    "steps",
                    "wall s (no evaluations)",
                    "steps/s",
                    "last hip / knee",
                ]
            )
        )
        print(_row(["---"] * 6))
        for label, overrides in settings.items():
            for seed in args.seeds:
                run = config(overrides, f"train.seed={seed}")
                record = time_to_target(run, args.ttt_every, args.ttt_max, target)
                if not record.history:
                    raise SystemExit("--ttt-max must be at least --ttt-every (no evaluation ran)")
                steps, wall, hip, knee = record.history[-1]
                reached = record.reached
                shown = f"{steps:,}" if reached else f"not by {steps:,}"
                print(
                    _row(
                        [
                            label,
                            seed,
                            shown,
                            f"{wall:.1f}",
                            f"{steps / wall:,.0f}",
                            f"{hip:.2f} / {knee:.2f}",
                        ]
                    ),
                    flush=True,
                )


if __name__ == "__main__":
    main()
