"""Evaluation of assist policies: episode recording, gait-analysis metrics, gait-cycle plots.

- :mod:`exo_rl.evaluation.record`: :func:`record_episode` / :func:`record_episodes` run any
  policy with stable-baselines3's ``predict`` (or None: no torque) into :class:`EpisodeRecord`.
- :mod:`exo_rl.evaluation.metrics`: gait events and cycles, :func:`episode_metrics`,
  :func:`aggregate`, :func:`to_jsonable` (pure numpy; the schema is in its docstring).
- :mod:`exo_rl.evaluation.plots`: :func:`plot_gait_cycles` (matplotlib, Agg).
- :mod:`exo_rl.evaluation.report`: :func:`write_report` (metrics.json, episodes.csv, report.md,
  report.html, the figure) with a :class:`ReportContext`.
"""

from exo_rl.evaluation.metrics import (
    PAPER_COM_EXCURSION_MM,
    LegCycles,
    LegEvents,
    aggregate,
    cycle_profiles,
    episode_metrics,
    gait_events,
    phase_lag_cycles,
    to_jsonable,
)
from exo_rl.evaluation.plots import plot_gait_cycles
from exo_rl.evaluation.record import EpisodeRecord, record_episode, record_episodes
from exo_rl.evaluation.report import ReportContext, write_report

__all__ = [
    "PAPER_COM_EXCURSION_MM",
    "EpisodeRecord",
    "LegCycles",
    "LegEvents",
    "ReportContext",
    "aggregate",
    "cycle_profiles",
    "episode_metrics",
    "gait_events",
    "phase_lag_cycles",
    "plot_gait_cycles",
    "record_episode",
    "record_episodes",
    "to_jsonable",
    "write_report",
]
