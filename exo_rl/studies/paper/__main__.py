"""``python -m exo_rl.studies.paper``: prints the paper analysis, writes it as Markdown and PNG."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from exo_rl.gait.refit import GRF_FILE, IK_FILE, find_trial_dir
from exo_rl.studies.paper.report import write_paper_report

PROG = "python -m exo_rl.studies.paper"
EXIT_BAD_INPUT = 2  # as argparse uses for usage errors


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the analysis; returns the exit status."""
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__)
    parser.add_argument("--out", default="reports/paper", help="output folder")
    parser.add_argument("--data", default=None, help="OpenSim Gait2354 trial folder")
    args = parser.parse_args(argv)
    data_dir = find_trial_dir(args.data)
    if args.data is not None and data_dir != Path(args.data):
        print(
            f"{PROG}: error: --data {args.data}: not a folder holding {IK_FILE} and {GRF_FILE}",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    try:
        report = write_paper_report(Path(args.out), data_dir)
    except (OSError, ValueError) as exc:
        print(f"{PROG}: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(report.markdown)
    print(f"[exo_rl.studies.paper] wrote {report.path} and {report.path.parent / 'figures'}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
