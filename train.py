"""Train an assist policy with PPO from a YAML config.

    python train.py --config configs/base.yaml [--set ppo.learning_rate=1e-4 ...]
                    [--out runs/NAME] [--resume] [--seeds 0 1 2]

Writes the run folder described in :mod:`exo_rl.training.run_folder` (default ``runs/<name>``, the
config's ``name``). ``--resume`` continues the run in ``--out`` from its newest checkpoint
with the remaining steps (a run whose checkpoint reached the budget is finished without
training). Every problem with the config, the folder or a file in it prints one line saying
what is wrong and exits with status 2; a folder another session is training in is refused.
``--seeds`` trains the config once per seed (``train.seed``), one after the other, into
``--out``/seed<N> (a seed group, :mod:`exo_rl.training.seed_group`); with ``--resume`` each
member continues from its own checkpoint, is skipped when finished, or starts when it has
not yet.
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path

from exo_rl.config.loader import ConfigError, load_run_config
from exo_rl.config.run import RunConfig
from exo_rl.sim.checks import check_env
from exo_rl.training.agent import TrainResult
from exo_rl.training.run_folder import CONFIG_FILE, TrainingError
from exo_rl.training.seed_group import check_seeds, member_folder
from exo_rl.training.trainer import train


def main(argv: list[str] | None = None) -> int:
    """Parses the command line, trains, prints where the outputs are; returns the exit code."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", required=True, help="YAML run config")
    parser.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override a config key"
    )
    parser.add_argument("--out", default=None, help="run folder (default runs/<name>)")
    parser.add_argument("--resume", action="store_true", help="continue the run in --out")
    parser.add_argument(
        "--seeds", type=int, nargs="+", default=None, help="train once per seed into --out/seed<N>"
    )
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="train.py: %(message)s")
    command = sys.argv if argv is None else argv
    try:
        run = load_run_config(args.config, args.set)
        check_env(run.env, args.config)
        out = Path(args.out) if args.out else Path("runs") / run.name
        if args.seeds is None:
            jobs = [(run, out)]
        else:
            check_seeds(args.seeds)
            # every member's config resolved before any trains: the group trains what was
            # checked, whatever happens to the files (or the code) while it runs
            jobs = [
                (load_run_config(args.config, [*args.set, f"train.seed={seed}"]), folder)
                for seed, folder in ((s, member_folder(out, s)) for s in args.seeds)
            ]
        for member, folder in jobs:
            # a seed group resumes the members it has and starts the ones it has not
            resume = args.resume and (args.seeds is None or (folder / CONFIG_FILE).is_file())
            _report(_train_one(member, folder, resume, command))
    except (ConfigError, TrainingError, OSError) as error:  # OSError: a file it cannot write
        print(f"train.py: {error}", file=sys.stderr)
        return 2
    return 0


def _train_one(
    run: RunConfig, out: Path, resume: bool, command: list[str]
) -> tuple[TrainResult, float]:
    """Trains one run folder; returns its result and the session's wall time, min."""
    start = time.perf_counter()
    result = train(run, out, resume=resume, argv=command)
    return result, (time.perf_counter() - start) / 60.0


def _report(done: tuple[TrainResult, float]) -> None:
    """Prints what one training did."""
    result, minutes = done
    if result.session_steps == 0:
        print(f"{result.run_dir} had trained its {result.steps} steps: nothing left to train")
    else:
        print(f"trained {result.session_steps} steps in {minutes:.1f} min -> {result.run_dir}")
    print(f"  final model: {result.final_model}")
    if result.best_model is not None:
        print(f"  best model:  {result.best_model}")


if __name__ == "__main__":
    sys.exit(main())
