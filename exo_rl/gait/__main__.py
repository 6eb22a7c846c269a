"""Command line of the gait fits: ``python -m exo_rl.gait fit FILE --columns NAME ...``.

``python -m exo_rl.gait refit [DATA_DIR] [--out FILE]`` regenerates the shipped refit
(``exo_rl/gait/data/opensim_gait2354_refit.json``) from the OpenSim trial.

Reads a ``.mot`` / ``.sto`` / ``.csv`` table, fits each column with each model kind and prints
adjusted R², RMSE, ω and period beside the paper's Table 4 where that applies. Bad input prints
one line to stderr and exits with status 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from exo_rl.evaluation.document import Align, Table
from exo_rl.gait.fitting import KINDS
from exo_rl.gait.refit import (
    GRF_FILE,
    IK_FILE,
    REFIT_ORDER,
    find_trial_dir,
    refit_opensim_trial,
    write_refit,
)
from exo_rl.gait.storage import read_table
from exo_rl.gait.table4 import DEFAULT_ORDER, TableRow, fit_rows

PROG = "python -m exo_rl.gait"
# Exit status for bad input, as argparse uses for usage errors.
EXIT_BAD_INPUT = 2
# The console table: (header, width, alignment) of each column.
TABLE_COLUMNS: tuple[tuple[str, int, Align], ...] = (
    ("column", 18, "left"),
    ("kind", 8, "left"),
    ("N", 2, "right"),
    ("adj. R²", 9, "right"),
    ("RMSE", 9, "right"),
    ("unit", 4, "left"),
    ("ω rad/s", 9, "right"),
    ("period s", 9, "right"),
    ("paper adj. R²", 15, "right"),  # 2 more than its numbers: sets the paper's values apart
    ("paper RMSE", 10, "right"),
)


def format_table(rows: Sequence[TableRow]) -> str:
    """The rows as a fixed-width text table, one line per row under a header line."""
    body = [
        [
            r.column,
            r.kind,
            r.order,
            f"{r.adjusted_r2:.6f}",
            f"{r.rmse:.4f}",
            r.unit,
            "" if r.omega is None else f"{r.omega:.4f}",
            "" if r.omega is None else f"{2.0 * np.pi / r.omega:.4f}",
            "" if r.paper is None else f"{r.paper[0]:.4f}",
            "" if r.paper is None else f"{r.paper[1]:.4f}",
        ]
        for r in rows
    ]
    header, widths, align = zip(*TABLE_COLUMNS, strict=True)
    return Table.of(header, body, align).text(widths)


def _parser() -> argparse.ArgumentParser:
    """The argument parser of the command."""
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    fit_cmd = commands.add_parser("fit", help="fit gait curves of a .mot/.sto/.csv file")
    fit_cmd.add_argument("file", help="OpenSim .mot/.sto or .csv table with a time column (s)")
    fit_cmd.add_argument("--columns", nargs="+", required=True, help="columns to fit")
    fit_cmd.add_argument("--order", type=int, default=DEFAULT_ORDER, help="model order N")
    fit_cmd.add_argument(
        "--kinds", nargs="+", choices=KINDS, default=list(KINDS), help="model kinds"
    )
    fit_cmd.add_argument("--shared-omega", action="store_true", help="one ω for all fourier fits")
    refit_cmd = commands.add_parser(
        "refit", help="regenerate the shipped refit of the OpenSim Gait2354 trial"
    )
    refit_cmd.add_argument("data_dir", nargs="?", default=None, help="trial folder")
    refit_cmd.add_argument("--out", default=None, help="JSON file to write (default: stdout)")
    refit_cmd.add_argument("--order", type=int, default=REFIT_ORDER, help="model order N")
    return parser


def _refit(data_dir: str | None, out: str | None, order: int) -> None:
    folder = find_trial_dir(data_dir)
    if folder is None or (data_dir is not None and folder != Path(data_dir)):
        where = data_dir or "beside the checkout or in $EXO_RL_OPENSIM_DIR; give DATA_DIR"
        raise ValueError(f"no folder holding {IK_FILE} and {GRF_FILE}: {where}")
    data = refit_opensim_trial(folder, order)
    if out is None:
        print(json.dumps(data, indent=2))
    else:
        write_refit(data, out)
        print(f"wrote {out}")


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line; returns the exit status (0, or 2 for bad input)."""
    args = _parser().parse_args(argv)
    try:
        if args.command == "refit":
            _refit(args.data_dir, args.out, args.order)
            return 0
        storage = read_table(args.file)
        rows = fit_rows(storage, args.columns, args.kinds, args.order, args.shared_omega)
    except (OSError, ValueError) as exc:
        message = " ".join(str(exc).split())
        print(f"{PROG}: error: {message}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(format_table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
