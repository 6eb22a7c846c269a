"""``python -m exo_rl.paper``: prints the paper analysis and writes it as Markdown + PNG figures."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from exo_rl.gait.refit import find_trial_dir
from exo_rl.paper.report import write_report


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the analysis; returns the exit status."""
    parser = argparse.ArgumentParser(prog="python -m exo_rl.paper", description=__doc__)
    parser.add_argument("--out", default="reports/paper", help="output folder")
    parser.add_argument("--data", default=None, help="OpenSim Gait2354 trial folder")
    args = parser.parse_args(argv)
    if args.data is not None and not Path(args.data).is_dir():
        print(f"error: --data {args.data}: no such folder", file=sys.stderr)
        return 2
    report = write_report(Path(args.out), find_trial_dir(args.data))
    print(report.markdown)
    print(f"[exo_rl.paper] wrote {report.path} and {report.path.parent / 'figures'}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
