"""Ship a trained policy: the files of a run folder that evaluate it, a few hundred kB.

    python -m exo_rl.training.ship RUN_DIR --out policies/NAME [--which best|final]

Copies the saved agent (as ``best_model.zip`` / ``final_model.zip``, the name it has in the
run), its observation-normalisation statistics, the resolved ``config.yaml``, ``command.txt``,
``versions.json`` and ``training.json``: a folder that :func:`exo_rl.training.policy.load_policy`
and ``evaluate.py --run`` read as the run itself, without the checkpoints, logs and monitor
files of the training. The evaluation of the shipped policy is then written beside it by
``evaluate.py --run policies/NAME --suite ... --out policies/NAME/heldout``.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from exo_rl.training.run_folder import (
    COMMAND_FILE,
    CONFIG_FILE,
    TRAINING_FILE,
    VERSIONS_FILE,
    TrainingError,
)

SHIPPED = (CONFIG_FILE, COMMAND_FILE, VERSIONS_FILE, TRAINING_FILE)
AGENT_FILES = {
    "best": ("best_model.zip", "best_vecnormalize.pkl"),
    "final": ("final_model.zip", "final_vecnormalize.pkl"),
}


def ship(run_dir: Path, out: Path, which: str = "best") -> list[Path]:
    """Copies what evaluates the run's ``which`` agent into ``out``; returns the files.

    Raises:
        TrainingError: a folder that is not a finished run, or lacks that agent.
    """
    run_dir, out = Path(run_dir), Path(out)
    if which not in AGENT_FILES:
        raise TrainingError(f"--which must be one of {', '.join(AGENT_FILES)}, got {which!r}")
    wanted = (*SHIPPED, *AGENT_FILES[which])
    missing = [name for name in wanted if not (run_dir / name).is_file()]
    if missing:
        raise TrainingError(
            f"{run_dir}: not a finished run with a {which} agent ({', '.join(missing)} "
            "missing): ship a folder train.py finished"
        )
    if out.resolve() == run_dir.resolve():
        raise TrainingError(f"--out {out} is the run folder itself")
    out.mkdir(parents=True, exist_ok=True)
    copied = []
    for name in wanted:
        shutil.copy2(run_dir / name, out / name)
        copied.append(out / name)
    return copied


def main(argv: list[str] | None = None) -> int:
    """The command line (module docstring); exit 2 with one line on bad input."""
    parser = argparse.ArgumentParser(prog="python -m exo_rl.training.ship", description=__doc__)
    parser.add_argument("run", help="the trained run folder")
    parser.add_argument("--out", required=True, help="the policy's folder (policies/NAME)")
    parser.add_argument("--which", default="best", choices=sorted(AGENT_FILES))
    args = parser.parse_args(argv)
    try:
        files = ship(Path(args.run), Path(args.out), args.which)
    except (TrainingError, OSError) as error:
        print(f"exo_rl.training.ship: {error}", file=sys.stderr)
        return 2
    size = sum(f.stat().st_size for f in files)
    print(f"shipped {len(files)} files ({size / 1e6:.2f} MB) -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
