"""Evaluation of assist policies: episode records, gait-analysis metrics, plots, the report.

- :mod:`exo_rl.evaluation.record`: episode records (plain data) and the rollouts that fill them.
- :mod:`exo_rl.evaluation.metrics`: gait events and cycles, per-episode metrics and their
  aggregate (pure numpy; the schema is in its docstring).
- :mod:`exo_rl.evaluation.plots`: gait-cycle figures (matplotlib, Agg).
- :mod:`exo_rl.evaluation.document`: tables written as Markdown.
- :mod:`exo_rl.evaluation.report`: metrics.json, episodes.csv, report.md, report.html.
- :mod:`exo_rl.evaluation.runner`: what ``evaluate.py`` runs.
"""
