"""Run a sweep (an Optuna study of trained runs or baselines) and write its report.

    python sweep.py --config configs/sweeps/NAME.yaml [--storage URL] [--study NAME]
                    [--workers N] [--trials N] [--timeout S] [--set KEY=VALUE ...]
                    [--out runs/sweeps/NAME] [--report reports/sweeps/NAME] [--report-only]

The sweep config is described in :mod:`exo_rl.sweeps.config`; ``--set`` overrides keys of its
base run config (after its ``base.set``), ``--trials`` and ``--timeout`` its budget. The study is
stored in ``--out``/study.db (SQLite) unless ``--storage`` names a database that several machines
share (:mod:`exo_rl.sweeps.study`); running the command again resumes the study. Trial folders
go under ``--out``/trials. At the end the report is written (:mod:`exo_rl.sweeps.report`);
``--report-only`` writes it without running trials. A bad config or storage prints one line per
problem and exits 2; a worker that fails exits 1 (run the command again to resume).
"""

from __future__ import annotations

import argparse
import logging
import re
import sys
from pathlib import Path

import optuna

from exo_rl.config.loader import ConfigError
from exo_rl.sweeps.config import load_sweep
from exo_rl.sweeps.report import write_study_report
from exo_rl.sweeps.study import (
    StudyError,
    WorkerJob,
    counted_trials,
    open_storage,
    open_study,
    run_workers,
    storage_url,
)
from exo_rl.training.run_folder import TrainingError

STUDY_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")


def main(argv: list[str] | None = None) -> int:
    """Parses the command line, runs the workers, writes the report; returns the exit code."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", required=True, help="YAML sweep config")
    parser.add_argument("--storage", default=None, help="database URL (default: SQLite in --out)")
    parser.add_argument("--study", default=None, help="study name (default: the config's name)")
    parser.add_argument("--workers", type=int, default=1, help="local worker processes")
    parser.add_argument("--trials", type=int, default=None, help="trials to complete or prune")
    parser.add_argument("--timeout", type=float, default=None, help="per worker, s")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--out", default=None, help="sweep folder (default runs/sweeps/<study>)")
    parser.add_argument("--report", default=None, help="report folder (reports/sweeps/<study>)")
    parser.add_argument("--report-only", action="store_true", help="write the report only")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING, format="sweep.py: %(message)s")
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    for flag, value in (("--workers", args.workers), ("--trials", args.trials)):
        if value is not None and value < 1:
            print(f"sweep.py: {flag}: got {value}; expected a number >= 1", file=sys.stderr)
            return 2
    if args.study is not None and not STUDY_NAME.fullmatch(args.study):
        print(
            f"sweep.py: --study: got {args.study!r}; expected letters, digits, '_', '-', '.' "
            "(it names folders)",
            file=sys.stderr,
        )
        return 2
    overrides = []
    if args.trials is not None:
        overrides.append(f"trials={args.trials}")
    if args.timeout is not None:
        overrides.append(f"timeout_s={args.timeout}")
    try:
        sweep = load_sweep(args.config, tuple(overrides), tuple(args.set))
        name = args.study or sweep.config.name
        out = Path(args.out) if args.out else Path("runs") / "sweeps" / name
        out.mkdir(parents=True, exist_ok=True)
        url = storage_url(out, args.storage)
        study = open_study(sweep, open_storage(url, sweep.config.heartbeat), name)
        job = WorkerJob(
            args.config, tuple(overrides), tuple(args.set), str(out), url, name, args.workers
        )
        codes = [] if args.report_only else run_workers(job)
        report = Path(args.report) if args.report else Path("reports") / "sweeps" / name
        command = ["python", "sweep.py", *(sys.argv[1:] if argv is None else argv)]
        files = write_study_report(study, sweep, report, command)
    except (ConfigError, StudyError, TrainingError, OSError) as error:
        print(f"sweep.py: {error}", file=sys.stderr)
        return 2
    failed = [code for code in codes if code != 0]
    done = counted_trials(study)
    print(f"{done} of {sweep.config.trials} trials completed or pruned -> {files['markdown']}")
    if failed:
        print(
            f"sweep.py: {len(failed)} worker(s) failed (exit codes {failed}); run the command "
            "again to resume the study",
            file=sys.stderr,
        )
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
