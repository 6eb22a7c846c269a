"""Sweeps: Optuna studies of trained runs and of the analytic baselines (``sweep.py``).

A sweep config (:mod:`exo_rl.sweeps.config`) names a base run config, a search space over its
dotted keys, an objective read from the evaluation's metrics (:mod:`exo_rl.sweeps.objective`)
with constraints, and Optuna's sampler and pruner. Each trial (:mod:`exo_rl.sweeps.trial`) is a
run folder: trained with the trial's parameters (pruned on its evaluations during training) or,
for a study of the baselines, only evaluated; then evaluated on the sweep's validation episodes,
which are never the base config's held-out seeds. The study (:mod:`exo_rl.sweeps.study`) lives
in an SQLite file in the sweep's folder or in a database several machines share, with Optuna's
heartbeat finding the trials of killed workers; the report (:mod:`exo_rl.sweeps.report`) lists
every trial and writes the best trial's run config for ``train.py``.

Dependencies point down: this package uses config, training and evaluation; nothing below it
uses it.
"""
