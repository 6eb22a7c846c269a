"""The paper analysis report (``python -m exo_rl.studies.paper``): its sections in order.

Title and provenance here; the sections, each Markdown with its figures, from
:mod:`~exo_rl.studies.paper.kinematics_report` (1), :mod:`~exo_rl.studies.paper.gait_report`
(2), :mod:`~exo_rl.studies.paper.dynamics_report` (3, 4),
:mod:`~exo_rl.studies.paper.simulation` (5), :mod:`~exo_rl.studies.paper.loaded_report` (6) and
:mod:`~exo_rl.studies.paper.overground_report` (7).
"""

from __future__ import annotations

import platform
from dataclasses import dataclass
from pathlib import Path

from exo_rl.studies.paper.dynamics_report import torque_section, trial_id_section
from exo_rl.studies.paper.gait_report import gait_section
from exo_rl.studies.paper.kinematics_report import kinematics_section
from exo_rl.studies.paper.loaded_report import loaded_section
from exo_rl.studies.paper.overground_report import overground_section
from exo_rl.studies.paper.simulation import unloaded_section


def header() -> str:
    """Title and provenance of the report."""
    import exo_rl

    return "\n\n".join(
        [
            "# exo_rl paper analysis: Ning et al. 2025 beside exo_rl",
            "NING F., LI C., LI H., JIANG J. *Kinematics and dynamics analysis of lower limb "
            "rehabilitation exoskeleton robots.* Journal of Mechanical Transmission, 2025, "
            "49(9): 93-101. Every number below is computed by exo_rl "
            f"{exo_rl.__version__} (Python {platform.python_version()}) except the paper's "
            "own, which are quoted. Regenerate with `bash run.sh` or "
            "`python -m exo_rl.studies.paper --out DIR`.",
        ]
    )


@dataclass(frozen=True)
class Report:
    """The analysis as Markdown, and where it was written."""

    markdown: str
    path: Path


def write_paper_report(out_dir: Path, data_dir: Path | None) -> Report:
    """Computes every section, writes ``report.md`` and ``figures/*.png`` under ``out_dir``."""
    figures = out_dir / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    sections = [header(), kinematics_section(), gait_section(data_dir, figures)]
    sections += [torque_section(figures, data_dir), trial_id_section(data_dir)]
    sections += [unloaded_section(figures), loaded_section(figures, data_dir)]
    sections += [overground_section(figures, data_dir)]
    markdown = "\n\n".join(sections) + "\n"
    path = out_dir / "report.md"
    path.write_text(markdown, encoding="utf-8")
    return Report(markdown=markdown, path=path)
