"""Motor sizing over the wearers the exoskeleton fits (``python -m exo_rl.sizing``).

:mod:`exo_rl.sizing.compute` walks the grid (:mod:`exo_rl.loaded`) and splits each joint's
torque between the wearer and the exoskeleton; :mod:`exo_rl.sizing.report` writes the CSV,
the Markdown and the figures.
"""

from exo_rl.sizing.compute import Case, CaseResult, JointDemand, exo_share, grid_cases, run_grid

__all__ = ["Case", "CaseResult", "JointDemand", "exo_share", "grid_cases", "run_grid"]
