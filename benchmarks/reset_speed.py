"""Benchmark: what drawing a wearer per episode costs, against one fixed wearer.

Prints, measured side by side in one run:
- the reset cost, ms (median over ``--resets`` resets of each kind): the fixed wearer (its model
  built once), a new wearer of the generalist (its model built: the anthropometry, the MjSpec
  edit and compile, the stability check, the Lagrange table of a residual's base), and a wearer
  drawn again (its model from the env's cache);
- an episode stream, steps per second with the resets included (``--episodes`` whole episodes
  of zero torque, one env; every episode a new wearer for the generalist), the specialist's
  against the generalist's, and their ratio.

Usage: ``python benchmarks/reset_speed.py [--resets 40] [--episodes 20]``. Run it on a quiet
machine: a second CPU-heavy process on 2 cores distorts the figures.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from exo_rl.config.env import EnvConfig
from exo_rl.config.loader import load_run_config
from exo_rl.config.run import RunConfig
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.training.residual import base_torque_for

ROOT = Path(__file__).resolve().parents[1]


def _env(run: RunConfig) -> ExoAssistEnv:
    return ExoAssistEnv(run.env, base_torque=base_torque_for(run))


def reset_ms(env: ExoAssistEnv, seeds: list[int]) -> float:
    """Median wall time of ``env.reset(seed=s)`` over ``seeds``, ms."""
    times = []
    for seed in seeds:
        start = time.perf_counter()
        env.reset(seed=seed)
        times.append(time.perf_counter() - start)
    return 1e3 * float(np.median(times))


def stream_rate(env: ExoAssistEnv, episodes: int, first_seed: int) -> tuple[float, int]:
    """Steps per second of ``episodes`` whole episodes, resets included; (rate, steps)."""
    action = np.zeros(env.action_space.shape, np.float32)
    steps, start = 0, time.perf_counter()
    for k in range(episodes):
        env.reset(seed=first_seed + k)
        done = False
        while not done:
            _, _, terminated, truncated, _ = env.step(action)
            steps += 1
            done = terminated or truncated
    return steps / (time.perf_counter() - start), steps


def main() -> None:
    """Runs the measurements and prints the tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resets", type=int, default=40, help="resets of each kind")
    parser.add_argument("--episodes", type=int, default=20, help="episodes of each stream")
    args = parser.parse_args()
    specialist = load_run_config(ROOT / "configs" / "specialist.yaml")
    generalist = load_run_config(ROOT / "configs" / "base.yaml")
    assert specialist.env == EnvConfig()
    fixed, drawn = _env(specialist), _env(generalist)
    fixed.reset(seed=0), drawn.reset(seed=0)  # compiles the kernels; the fixed wearer's model
    new_seeds = list(range(10_000, 10_000 + args.resets))
    rows = [
        ("fixed wearer (specialist)", reset_ms(fixed, new_seeds)),
        ("new wearer (generalist: its model built)", reset_ms(drawn, new_seeds)),
        ("wearer drawn again (generalist: its model kept)", reset_ms(drawn, new_seeds[-20:])),
    ]
    print("| reset | ms (median) |\n|---|---|")
    for name, ms in rows:
        print(f"| {name} | {ms:.2f} |")
    rate_fixed, n_fixed = stream_rate(fixed, args.episodes, 20_000)
    builds = drawn.wearers.builds
    rate_drawn, n_drawn = stream_rate(drawn, args.episodes, 20_000)
    built = drawn.wearers.builds - builds
    print("\n| episode stream, resets included | steps | steps/s |\n|---|---|---|")
    print(f"| specialist (one wearer) | {n_fixed:,} | {rate_fixed:,.0f} |")
    print(f"| generalist ({built} wearers built of {args.episodes}) | {n_drawn:,} | "
          f"{rate_drawn:,.0f} |")  # fmt: skip
    print(f"\ngeneralist / specialist steps/s: {rate_drawn / rate_fixed:.3f}")
    per_step_ms = 1e3 / rate_fixed
    print(
        f"a new wearer's reset costs {rows[1][1] / per_step_ms:.1f} env steps "
        f"({100 * rows[1][1] / (per_step_ms * fixed.cfg.sim.max_episode_steps):.1f} % of a "
        f"{fixed.cfg.sim.episode_duration_s:g} s episode)"
    )


if __name__ == "__main__":
    main()
