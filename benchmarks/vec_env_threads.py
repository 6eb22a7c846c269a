"""Env-only steps/s of ``train.vec_env`` dummy against threads, in the same run.

    python benchmarks/vec_env_threads.py [--envs 8] [--blocks 20] [--steps 100] [--set k=v ...]

Both vector envs of :func:`exo_rl.training.vec_env.vec_env_for` (configs/base.yaml with the
``--set`` overrides) are built and stepped with the same random actions in alternating blocks
of ``--steps`` steps, so that both see the same load of a shared machine. Beside them, as the
ceiling the machine allows, MuJoCo's ``mj_step`` alone on the same models: one thread stepping
every model, against two threads stepping half each (the GIL released throughout).
"""

from __future__ import annotations

import argparse
import threading
import time
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from exo_rl.config.loader import load_run_config
from exo_rl.training.vec_env import vec_env_for

BASE = Path(__file__).resolve().parents[1] / "configs" / "base.yaml"
PHYSICS_1, PHYSICS_2 = "mj_step, 1 thread", "mj_step, 2 threads"


Models = list[tuple[Any, Any]]  # (MjModel, MjData) pairs


def _physics(models: Models, n_steps: int, frame_skip: int) -> None:
    for _ in range(n_steps):
        for model, data in models:
            mujoco.mj_step(model, data, nstep=frame_skip)


def _block(name: str, venvs: dict[str, Any], models: Models, actions: np.ndarray) -> float:
    """Seconds of one block of ``name``: a vec env's steps or the physics alone."""
    n_steps, frame_skip = (
        len(actions),
        venvs["dummy"].get_attr("unwrapped", 0)[0].cfg.sim.frame_skip,
    )
    start = time.perf_counter()
    if name in venvs:
        for action in actions:
            venvs[name].step(action)
    elif name == PHYSICS_1:
        _physics(models, n_steps, frame_skip)
    else:
        half = len(models) // 2
        other = threading.Thread(target=_physics, args=(models[half:], n_steps, frame_skip))
        other.start()
        _physics(models[:half], n_steps, frame_skip)
        other.join()
    return time.perf_counter() - start


def main() -> None:
    """Measures and prints the steps/s of each and the two ratios."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, default=8)
    parser.add_argument("--blocks", type=int, default=20, help="blocks of each, alternated")
    parser.add_argument("--steps", type=int, default=100, help="vector steps per block")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args()
    venvs = {}
    for kind in ("dummy", "threads"):
        run = load_run_config(BASE, [f"train.vec_env={kind}", *args.set])
        venvs[kind] = vec_env_for(run, args.envs, 0)
        venvs[kind].reset()
    models = []
    for env in venvs["dummy"].get_attr("unwrapped"):
        data = mujoco.MjData(env.model)
        data.qpos[:], data.qvel[:] = env.data.qpos, env.data.qvel
        models.append((env.model, data))
    rng = np.random.default_rng(0)
    shape = (args.envs, *venvs["dummy"].action_space.shape)
    spent = dict.fromkeys([*venvs, PHYSICS_1, PHYSICS_2], 0.0)
    for block in range(args.blocks):
        actions = rng.uniform(-1.0, 1.0, (args.steps, *shape)).astype(np.float32)
        for name in list(spent) if block % 2 == 0 else list(spent)[::-1]:
            spent[name] += _block(name, venvs, models, actions)
    for venv in venvs.values():
        venv.close()
    n = args.blocks * args.steps * args.envs
    for name, seconds in spent.items():
        print(f"{name:20s} {n / seconds:8.0f} steps/s")
    print(f"threads / dummy: {spent['dummy'] / spent['threads']:.2f}")
    ceiling = spent[PHYSICS_1] / spent[PHYSICS_2]
    print(f"mj_step alone, 2 threads / 1 (what the machine gives two threads): {ceiling:.2f}")


if __name__ == "__main__":
    main()
