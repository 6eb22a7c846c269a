"""``python -m exo_rl.studies.sizing``: the motor-sizing grid, written as CSV, Markdown and figures.

    python -m exo_rl.studies.sizing [--config configs/base.yaml] [--set sizing.statures=5 ...]
                            [--run runs/default[:best|final|latest]] [--out reports/sizing]

The grid is the config's ``sizing`` section over its ``env`` (wearer table and sex, gait,
exoskeleton links, neural peaks); ``--run`` adds a trained policy's own torque demand, recorded
on the config's evaluation episodes, to the torque-speed figure. A bad config or run prints the
reason and exits 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from tqdm import tqdm

from exo_rl.body.exo import ExoskeletonFitError
from exo_rl.config.draw import centre_env
from exo_rl.config.loader import ConfigError, load_run_config
from exo_rl.config.run import RunConfig
from exo_rl.evaluation.report import prepare_folder
from exo_rl.sim.checks import check_env
from exo_rl.studies.sizing.compute import grid_cases, run_grid
from exo_rl.studies.sizing.report import PolicyDemand, write_sizing_report

PROG = "python -m exo_rl.studies.sizing"
DEFAULT_CONFIG = Path(__file__).resolve().parents[3] / "configs" / "base.yaml"
EXIT_BAD_INPUT = 2


def policy_demand(spec: str, run: RunConfig) -> PolicyDemand:
    """Records a trained run on the config's evaluation episodes: its exo torque and speeds."""
    from exo_rl.evaluation.rollout import record_episodes
    from exo_rl.evaluation.runner import evaluation_seeds, resolve_folder
    from exo_rl.training.policy import load_policy

    folder, which = resolve_folder(spec)
    loaded = load_policy(folder, which, env_cfg=run.env)
    if loaded.note:
        print(f"[exo_rl.studies.sizing] {folder}: {loaded.note}")
    policy = loaded.policy
    records = record_episodes(
        run.env, policy, evaluation_seeds(run), run.evaluation.episode_duration_s
    )
    torque = np.concatenate([r.exo_torque_nm.reshape(-1, 2) for r in records])
    speed = np.concatenate([r.qd[:, :, :2].reshape(-1, 2) for r in records])
    return PolicyDemand(label=str(folder), torque_nm=torque, speed_rad_s=speed)


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the grid and writes the report; returns the exit status."""
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    parser.add_argument("--config", default=str(DEFAULT_CONFIG), help="YAML run config")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--run", action="append", default=[], help="trained run folder[:which]")
    parser.add_argument("--out", default="reports/sizing", help="output folder")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    try:
        run = load_run_config(args.config, args.set)
    except ConfigError as error:
        print(f"{PROG}: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        prepare_folder(Path(args.out))
    except OSError as error:
        print(
            f"{PROG}: error: --out {args.out}: cannot write the report there ({error})",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    policies = []
    if args.run:
        from exo_rl.training.run_folder import TrainingError  # torch: only when a run is asked for

        try:
            check_env(run.env, args.config)  # the policies walk in run.env
            policies = [policy_demand(spec, run) for spec in args.run]
        except (OSError, ValueError, TrainingError) as error:  # ConfigError is a ValueError
            print(f"{PROG}: error: {' '.join(str(error).split())}", file=sys.stderr)
            return EXIT_BAD_INPUT
    grid_env = centre_env(run.env)  # the grid sets stature, mass, cadence and support itself
    try:
        n = len(grid_cases(grid_env, run.sizing))
        with tqdm(total=n, desc="sizing walks", unit="walk", disable=args.no_progress) as bar:

            def advance(k: int) -> None:
                bar.update(k)

            results = run_grid(grid_env, run.sizing, on_done=advance)
        report = write_sizing_report(results, grid_env, run.sizing, Path(args.out), policies)
    except (OSError, ValueError) as error:  # ExoskeletonFitError, ModelBuildError are ValueErrors
        where = f"{args.config}: env.wearer: " if isinstance(error, ExoskeletonFitError) else ""
        print(f"{PROG}: error: {where}{' '.join(str(error).split())}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(report.markdown.split("## By strength")[0].rstrip())
    print(f"[exo_rl.studies.sizing] wrote {report.csv_path}, {report.markdown_path} and figures/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
