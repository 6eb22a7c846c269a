"""Seed groups: one config trained with several seeds, a run folder per seed in one folder.

``python train.py --config C --seeds 0 1 2 --out runs/X`` trains ``runs/X/seed0``,
``runs/X/seed1`` and ``runs/X/seed2`` (each an ordinary run folder,
:mod:`exo_rl.training.run_folder`, resumable on its own) one after the other;
``evaluate.py --run runs/X`` evaluates every member on the same episodes and reports the
group's mean over seeds with its 95 % interval (:mod:`exo_rl.evaluation.seeds`). A member
may also be a symbolic link to a run trained before (``runs/X/seed0 -> ../default``).
"""

from __future__ import annotations

import re
from pathlib import Path

from exo_rl.training.run_folder import CONFIG_FILE, TrainingError

PREFIX = "seed"
_MEMBER = re.compile(rf"{PREFIX}(\d+)")
MAX_SEEDS = 32  # a group of more seeds would train for days on a laptop


def member_folder(group: Path, seed: int) -> Path:
    """The run folder of ``seed`` in ``group``."""
    return Path(group) / f"{PREFIX}{seed}"


def members(group: Path) -> list[tuple[int, Path]]:
    """The (seed, run folder) of each member of ``group``, by seed; [] if it is none.

    A member is a folder ``seed<N>`` holding a run's ``config.yaml``.
    """
    folder = Path(group)
    if not folder.is_dir():
        return []
    found = []
    for child in folder.iterdir():
        match = _MEMBER.fullmatch(child.name)
        if match and (child / CONFIG_FILE).is_file():
            found.append((int(match.group(1)), child))
    return sorted(found)


def is_group(folder: Path) -> bool:
    """True for a folder of seed members that is no run folder itself."""
    return not (Path(folder) / CONFIG_FILE).is_file() and bool(members(folder))


def check_seeds(seeds: list[int]) -> None:
    """Raises TrainingError for repeated, negative or too many seeds."""
    if len(set(seeds)) != len(seeds):
        raise TrainingError(f"--seeds: a seed given twice ({', '.join(map(str, seeds))})")
    if any(s < 0 for s in seeds):
        raise TrainingError(f"--seeds: seeds must be >= 0, got {seeds}")
    if len(seeds) > MAX_SEEDS:
        raise TrainingError(f"--seeds: at most {MAX_SEEDS} seeds, got {len(seeds)}")
