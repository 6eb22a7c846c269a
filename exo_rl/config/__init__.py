"""The configuration at the ground of exo_rl: typed, frozen, validated; imports only names.

- :mod:`exo_rl.config.env`: the environment's sections (:class:`~exo_rl.config.env.EnvConfig`).
- :mod:`exo_rl.config.run`: a run's sections (:class:`~exo_rl.config.run.RunConfig`: env,
  PPO, training, baselines, evaluation, sizing).
- :mod:`exo_rl.config.loader`: YAML files with ``extends`` and ``--set`` overrides, errors that
  name the file, key and expected value; ``python -m exo_rl.config FILE`` prints one resolved.
"""
