"""Training of assist policies (PPO of stable-baselines3, or DAgger), the run folder, callbacks.

Here the *agent* is SB3's ``PPO`` object (policy and value networks, optimiser, step count);
"model" is left to the MuJoCo model, to SB3's own API names and to the file names on disk
(``final_model.zip``, ``best_model.zip``).

- :mod:`exo_rl.training.run_folder`: the run folder's layout, atomic writes, checkpoints and
  what reads them back (:class:`~exo_rl.training.run_folder.DamagedArtefact`), a session's
  start, ``training.json``, package versions, :class:`~exo_rl.training.run_folder.TrainingError`.
- :mod:`exo_rl.training.lock`: the run folder's lock (one writer at a time).
- :mod:`exo_rl.training.logs`: the logs kept over sessions (progress, evaluations, best agent).
- :mod:`exo_rl.training.residual`: the residual action (policy action + an analytic baseline).
- :mod:`exo_rl.training.vec_env`: the vectorised training and evaluation envs, normalisation.
- :mod:`exo_rl.training.threaded_vec_env`: the vector env of ``train.vec_env: threads``.
- :mod:`exo_rl.training.callbacks`: checkpoints, reward terms.
- :mod:`exo_rl.training.agent`: the PPO agent a run describes, a session's result.
- :mod:`exo_rl.training.trainer`: :func:`~exo_rl.training.trainer.train` (fresh or resumed).
- :mod:`exo_rl.training.distillation`: DAgger from a privileged teacher, which ``train`` runs
  in place of PPO when ``distill.teacher`` is set.
- :mod:`exo_rl.training.policy`: a trained policy loaded from its run folder, as a predictor.
"""
