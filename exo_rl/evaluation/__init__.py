"""Evaluation of assist policies: episode records, gait-analysis metrics, plots, the report.

- :mod:`exo_rl.evaluation.record`: the episode record (plain numpy data; no simulator).
- :mod:`exo_rl.evaluation.rollout`: running policies in the environment to fill records.
- :mod:`exo_rl.evaluation.reductions`: NaN-safe means, RMS and peaks of sample arrays.
- :mod:`exo_rl.evaluation.cycles`: gait events and cycles of a record (pure numpy).
- :mod:`exo_rl.evaluation.metrics`: per-episode metrics: tracking, torque, power, symmetry
  (pure numpy; the schema is in its docstring).
- :mod:`exo_rl.evaluation.aggregation`: their summary over episodes, and plain trees for JSON.
- :mod:`exo_rl.evaluation.plots`: gait-cycle figures (matplotlib, Agg).
- :mod:`exo_rl.evaluation.document`: the document model (headings, paragraphs, tables, figures)
  rendered to Markdown, HTML and fixed-width text; every report's tables.
- :mod:`exo_rl.evaluation.comparison`: the report's per-policy tables (mean ± SD cells).
- :mod:`exo_rl.evaluation.report`: metrics.json, episodes.csv, report.md, report.html.
- :mod:`exo_rl.evaluation.runner`: what ``evaluate.py`` runs.
- :mod:`exo_rl.evaluation.suite`: suites of conditions run on every policy;
  :mod:`~exo_rl.evaluation.suite_verdicts`: a policy's means over a condition's episodes and
  its verdict; :mod:`~exo_rl.evaluation.suite_report`: the suite's report.
- :mod:`exo_rl.evaluation.intervals`: confidence intervals of means over seeds and of ratios
  over paired episodes; :mod:`~exo_rl.evaluation.seeds`: results over training seeds.
"""
