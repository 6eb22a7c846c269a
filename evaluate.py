"""Evaluate trained runs and the analytic baselines on the same episodes; write the report.

    python evaluate.py [--config configs/X.yaml] [--set env.wearer.mass_kg=90 ...]
                       [--run runs/NAME[:best|final|latest] ...]
                       [--baselines zero lagrange lagrange_pd | --no-baselines]
                       [--episodes N] [--seed S] [--out reports/NAME]
                       [--suite configs/eval/heldout.yaml]

The evaluation env, the baselines' options and the episodes come from ``--config`` (default:
the first run's own config, else ``configs/base.yaml``) and ``--set``; they may describe another
wearer or impairment than the runs were trained on. Writes ``metrics.json``, ``episodes.csv``,
``report.md``, ``report.html`` and ``figures/`` (:mod:`exo_rl.evaluation.report`). A bad
config, a missing or damaged run, an agent that does not fit the env or an unwritable ``--out``
prints one line saying what is wrong and exits 2, before anything is evaluated.

With ``--suite`` every run and baseline is evaluated on every condition of the suite (each
condition's overrides on top of that config, the suite's episodes and seeds; ``--episodes``
and ``--seed`` override the suite's), and the suite's report is written
(:mod:`exo_rl.evaluation.suite_report`: the worst case over the conditions per policy, a heat
map of where each wins, a section and a full report per condition).
"""

from __future__ import annotations

import argparse
import shlex
import sys
import time
from pathlib import Path

from exo_rl.config.loader import ConfigError, dump_run_config, load_run_config
from exo_rl.config.run import RunConfig
from exo_rl.evaluation.report import ReportContext, prepare_folder, write_report
from exo_rl.evaluation.runner import (
    evaluation_seeds,
    expand_groups,
    healthy_reference,
    parse_run,
    resolve_folder,
    resolve_policies,
    run_policies,
)
from exo_rl.evaluation.suite import load_suite, run_suite, suite_path
from exo_rl.evaluation.suite_report import write_suite_report
from exo_rl.sim.checks import check_env
from exo_rl.training.run_folder import CONFIG_FILE, TrainingError

DEFAULT_CONFIG = Path(__file__).resolve().parent / "configs" / "base.yaml"


def _base_config(args: argparse.Namespace) -> Path:
    """The evaluation's base config: ``--config``, else the first run's, else base.yaml.

    The first run of a seed group is its first member.
    """
    if args.config is not None:
        return Path(args.config)
    if args.run:
        expanded, _ = expand_groups(args.run[:1])
        config = parse_run(expanded[0])[0] / CONFIG_FILE
        if not config.is_file():  # the folder itself is checked with the others below
            resolve_folder(args.run[0])
        return config
    return DEFAULT_CONFIG


def _out_folder(args: argparse.Namespace, name: str) -> Path:
    """``--out`` (default reports/NAME), created and checked to be writable."""
    out = Path(args.out) if args.out else Path("reports") / name
    try:
        prepare_folder(out)
    except OSError as error:
        raise ValueError(f"--out {out}: cannot write the report there ({error})") from error
    return out


def _baselines(args: argparse.Namespace, run: RunConfig) -> list[str]:
    """The baselines to evaluate: ``--baselines``, else the config's; none with --no-baselines."""
    if args.no_baselines:
        return []
    return list(run.evaluation.baselines if args.baselines is None else args.baselines)


def _suite_main(args: argparse.Namespace, argv: list[str] | None) -> int:
    """``--suite``: every policy on every condition; the suite's report."""
    suite_set = [f"episodes={args.episodes}"] if args.episodes is not None else []
    suite_set += [f"seed={args.seed}"] if args.seed is not None else []
    try:
        base = _base_config(args)
        suite, conditions = load_suite(suite_path(args.suite), base, args.set, suite_set)
        out = _out_folder(args, suite.name)
        baselines = _baselines(args, conditions[0].run)
        trained = load_run_config(base, args.set)
        start = time.perf_counter()
        results = run_suite(conditions, args.run, baselines)
        command = shlex.join(["python", "evaluate.py", *(sys.argv[1:] if argv is None else argv)])
        files = write_suite_report(suite, conditions, results, baselines, trained, out, command)
    except (ConfigError, TrainingError, ValueError, OSError) as error:
        print(f"evaluate.py: {error}", file=sys.stderr)
        return 2
    seconds = time.perf_counter() - start
    n = len(next(iter(results.values()))[0])
    print(
        f"evaluated {n} policies on {len(conditions)} conditions in {seconds:.0f} s -> "
        f"{files['markdown']}"
    )
    return 0


def main(argv: list[str] | None = None) -> int:
    """Parses the command line, evaluates, writes the report; returns the exit code."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default=None, help="YAML run config of the evaluation")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--run", action="append", default=[], help="trained run folder[:which]")
    parser.add_argument("--baselines", nargs="*", default=None, help="baselines to evaluate")
    parser.add_argument("--no-baselines", action="store_true", help="evaluate the runs only")
    parser.add_argument("--episodes", type=int, default=None, help="episodes per policy")
    parser.add_argument("--seed", type=int, default=None, help="first evaluation seed")
    parser.add_argument("--out", default=None, help="report folder (default reports/<name>)")
    parser.add_argument("--suite", default=None, help="evaluation suite (configs/eval/*.yaml)")
    args = parser.parse_args(argv)
    if args.suite is not None:
        return _suite_main(args, argv)
    overrides = list(args.set)
    if args.episodes is not None:
        overrides.append(f"evaluation.episodes={args.episodes}")
    if args.seed is not None:
        overrides.append(f"evaluation.seed={args.seed}")
    try:
        config = _base_config(args)
        run = load_run_config(config, overrides)
        check_env(run.env, str(config))
        out = _out_folder(args, run.name)
        baselines = _baselines(args, run)
        policies = resolve_policies(run, args.run, baselines)
        start = time.perf_counter()
        records = run_policies(run, policies.policies)
        reference = healthy_reference(run)
        command = shlex.join(["python", "evaluate.py", *(sys.argv[1:] if argv is None else argv)])
        context = ReportContext(
            title=f"exo_rl evaluation: config '{run.name}'",
            command=command,
            config_yaml=dump_run_config(run),
            seeds=evaluation_seeds(run),
            notes=policies.notes,
            groups=policies.groups,
        )
        files = write_report(records, out, context, reference=reference)
    except (ConfigError, TrainingError, ValueError, OSError) as error:
        print(f"evaluate.py: {error}", file=sys.stderr)
        return 2
    seconds = time.perf_counter() - start
    print(f"evaluated {len(records)} policies in {seconds:.0f} s -> {files['markdown']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
