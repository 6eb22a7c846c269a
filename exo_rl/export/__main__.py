"""``python -m exo_rl.export RUN[:best|final|latest] --out policy.onnx``: a policy for a device.

Writes the ONNX file and its interface (``policy.json`` beside it, :mod:`exo_rl.export`),
checks ONNX Runtime's actions against the PyTorch policy on recorded observations and prints
the largest difference. A folder without a run, a missing or damaged agent, a bad ``--wearer``
config, or a file that does not reproduce the policy prints what is wrong (and where) and exits
2, writing nothing.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from exo_rl.config.loader import ConfigError, load_run_config
from exo_rl.export.exporter import export_run
from exo_rl.export.graph import ExportError
from exo_rl.training.run_folder import TrainingError

WHICH = ("best", "final", "latest")


def main(argv: Sequence[str] | None = None) -> int:
    """Exports a run's policy (``python -m exo_rl.export``); returns the exit status."""
    parser = argparse.ArgumentParser(
        prog="python -m exo_rl.export",
        description="Export a trained policy to ONNX with a JSON of its interface.",
    )
    parser.add_argument("run", help="trained run folder[:best|final|latest] (default best)")
    parser.add_argument("--out", required=True, help="the ONNX file to write, e.g. policy.onnx")
    parser.add_argument(
        "--wearer",
        help="a config of one wearer (e.g. configs/specialist.yaml): the residual base's tables "
        "are written for it, and the parity check walks it (default: the run's own env)",
    )
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a key of --wearer's config (repeatable)",
    )
    args = parser.parse_args(argv)
    folder, _, which = args.run.partition(":")
    which = which or "best"
    if which not in WHICH:
        message = f"{args.run}: the agent must be one of {WHICH}, not {which!r}"
        print(f"error: {message}", file=sys.stderr)
        return 2
    out = Path(args.out)
    if out.suffix != ".onnx":
        print(f"error: --out {out}: expected a file ending in .onnx", file=sys.stderr)
        return 2
    try:
        wearer = None
        if args.wearer is not None:
            wearer = load_run_config(Path(args.wearer), args.overrides).env
        elif args.overrides:
            raise ConfigError("--set", ["it overrides --wearer's config: give --wearer"])
        done = export_run(Path(folder), out, which, wearer)
    except (ConfigError, TrainingError, ExportError, OSError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    tables = f" and {done.tables}" if done.tables is not None else ""
    residual = json.loads(done.interface.read_text())["residual"]
    if residual is not None and done.tables is None:
        print(f"note: no tables of the residual base: {residual['tables_note']}")
    print(
        f"wrote {done.onnx}, {done.interface}{tables}; ONNX Runtime against PyTorch on "
        f"{done.observations} recorded observations: max |difference| {done.max_abs_difference:.2e}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
