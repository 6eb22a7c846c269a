"""Stability sweep of the exo_rl MuJoCo model (a script, not a test): prints a table.

Over wearers spanning Table 1 (for each table: the smallest, middle and largest fitting stature,
each at BMI 18.5 / 25 / 32), the three support modes, body-weight support 0 / 0.3 / 0.6 (not in
suspended mode, where it has no effect) and strengths 1 / 0.3 / 0 of the impaired (left) leg:
build the environment, reset it to the reference pose at heel strike, run it with the wearer's
own controller (:mod:`exo_rl.envs.wearer_control`: servos tracking the reference plus the support
feedforward) and zero exoskeleton torque until the time limit or a failure, and record MuJoCo's
warnings, the deepest foot penetration (after each control step), the pelvis height relative to
standing, and the wall time.

    .venv/bin/python scripts/stability_sweep.py [--duration 5] [--timestep 0.002] [--jobs 2]
        [--version 1]
"""

from __future__ import annotations

import argparse
import itertools
import time
from collections import defaultdict
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import mujoco
import numpy as np

from exo_rl.body.exo import fitting_height_range
from exo_rl.config.env import EnvConfig, SimConfig, SupportConfig, WearerConfig
from exo_rl.config.impairment import ImpairmentConfig, JointImpairmentConfig
from exo_rl.config.versions import LATEST_VERSION, VERSION_DEFAULTS
from exo_rl.envs.exo_assist import ExoAssistEnv

TABLES = (("de_leva_1996", "male"), ("winter_2009", "male"), ("opensim_gait2354", "male"))
BMIS_KG_M2 = (18.5, 25.0, 32.0)  # lean, normal, obese
MODES = ("suspended", "treadmill", "overground")
SUPPORTS = (0.0, 0.3, 0.6)
STRENGTHS = (1.0, 0.3, 0.0)
# Pelvis height / standing hip height outside this band: the wearer collapsed or was launched.
SANE_PELVIS_BAND = (0.6, 1.15)


@dataclass(frozen=True)
class Run:
    """One sweep case."""

    wearer: WearerConfig
    mode: str
    support: float
    strength: float
    timestep_s: float
    duration_s: float
    version: int = LATEST_VERSION


@dataclass(frozen=True)
class Result:
    """What one case produced."""

    run: Run
    warnings: dict[str, int]
    penetration_m: float
    pelvis_ratio: tuple[float, float]
    wall_s: float
    solver_iterations: float


def wearers() -> list[WearerConfig]:
    out = []
    for table, sex in TABLES:
        low, high = fitting_height_range(table, sex)
        for height in (low, (low + high) / 2.0, high):
            for bmi in BMIS_KG_M2:
                mass = bmi * height**2
                out.append(WearerConfig(height_m=height, mass_kg=mass, sex=sex, table=table))
    return out


def simulate(run: Run) -> Result:
    weak = JointImpairmentConfig(strength=(run.strength, run.strength))
    cfg = EnvConfig(
        version=run.version,
        wearer=run.wearer,
        support=SupportConfig(mode=run.mode, body_weight_support=run.support),
        sim=SimConfig(timestep_s=run.timestep_s),
        impairment=ImpairmentConfig(side="left", hip=weak, knee=weak, ankle=weak),
    )
    start = time.perf_counter()
    env = ExoAssistEnv(cfg)
    env.reset(seed=0, options={"phase": 0.0})
    data = env.data
    standing_m = env.physics.quantities.standing_hip_height_m
    idle = np.zeros(np.shape(env.action_space.sample()), np.float32)
    depth, low, high, iterations, steps = 0.0, np.inf, -np.inf, 0, 0
    for _ in range(round(run.duration_s / cfg.sim.control_dt_s)):
        _, _, terminated, _, _ = env.step(idle)
        if data.ncon:
            depth = max(depth, -float(data.contact.dist.min()))
        iterations, steps = iterations + int(data.solver_niter[0]), steps + 1
        z = data.xpos[env.physics.index.pelvis_body, 2] / standing_m
        low, high = min(low, z), max(high, z)
        if terminated:  # a collapse or a joint beyond its stop: the wearer failed
            break
    warnings = {
        mujoco.mjtWarning(i).name.removeprefix("mjWARN_"): int(data.warning[i].number)
        for i in range(len(data.warning))
        if data.warning[i].number
    }
    wall = time.perf_counter() - start
    return Result(run, warnings, depth, (low, high), wall, iterations / steps)


def cases(timestep_s: float, duration_s: float, version: int = LATEST_VERSION) -> list[Run]:
    out = []
    for wearer, mode, strength in itertools.product(wearers(), MODES, STRENGTHS):
        for support in SUPPORTS if mode != "suspended" else (0.0,):
            out.append(Run(wearer, mode, support, strength, timestep_s, duration_s, version))
    return out


def _in_band(result: Result) -> bool:
    low, high = result.pelvis_ratio
    return SANE_PELVIS_BAND[0] <= low and high <= SANE_PELVIS_BAND[1]


def print_table(results: list[Result]) -> None:
    groups: dict[tuple[str, float, float], list[Result]] = defaultdict(list)
    for r in results:
        groups[r.run.mode, r.run.support, r.run.strength].append(r)
    header = (
        f"{'mode':<11} {'bws':>4} {'str':>4} {'runs':>4} {'warnings':>9} {'pen mm':>7} "
        f"{'pelvis ok':>9} {'pelvis min-max':>15} {'niter':>5} {'wall s':>6} {'x RT':>5}"
    )
    print(header)
    print("-" * len(header))
    for (mode, support, strength), rs in groups.items():
        warn = sum(sum(r.warnings.values()) for r in rs)
        depth = 1e3 * max(r.penetration_m for r in rs)
        ok = sum(_in_band(r) for r in rs)
        low, high = min(r.pelvis_ratio[0] for r in rs), max(r.pelvis_ratio[1] for r in rs)
        wall = float(np.mean([r.wall_s for r in rs]))
        niter = float(np.mean([r.solver_iterations for r in rs]))
        print(
            f"{mode:<11} {support:>4.1f} {strength:>4.1f} {len(rs):>4} {warn:>9} {depth:>7.1f} "
            f"{ok:>4}/{len(rs):<4} {low:>7.2f}-{high:<7.2f} {niter:>5.1f} {wall:>6.2f} "
            f"{rs[0].run.duration_s / wall:>5.1f}"
        )
    kinds = sorted({k for r in results for k in r.warnings})
    total = sum(sum(r.warnings.values()) for r in results)
    print(
        f"\n{len(results)} runs, {total} MuJoCo warnings"
        + (f" ({', '.join(kinds)})" if kinds else "")
    )
    print(f"pelvis ok: height / standing hip height within {SANE_PELVIS_BAND} throughout")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=5.0, help="simulated s per run")
    parser.add_argument("--timestep", type=float, default=0.002, help="physics step, s")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes")
    parser.add_argument(
        "--version",
        type=int,
        default=LATEST_VERSION,
        choices=sorted(VERSION_DEFAULTS),
        help="env version whose dynamics are swept",
    )
    args = parser.parse_args()
    runs = cases(args.timestep, args.duration, args.version)
    start = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(simulate, runs, chunksize=8))
    print(f"timestep {args.timestep} s, {args.duration} s per run, MuJoCo {mujoco.__version__}\n")
    print_table(results)
    print(f"sweep wall time {time.perf_counter() - start:.0f} s on {args.jobs} processes")


if __name__ == "__main__":
    main()
