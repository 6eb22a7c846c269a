"""The configuration at the ground of exo_rl: typed, frozen, validated; imports only names.

- :mod:`exo_rl.config.section`: the base of every section (strict keys, frozen, finite numbers).
- :mod:`exo_rl.config.env`: the environment's sections (:class:`~exo_rl.config.env.EnvConfig`).
- :mod:`exo_rl.config.reward`: the reward's weights per term and its parameters.
- :mod:`exo_rl.config.run`: a run's sections (:class:`~exo_rl.config.run.RunConfig`: env,
  PPO, training, baselines, evaluation, sizing).
- :mod:`exo_rl.config.loader`: YAML files with ``extends`` and ``--set`` overrides, read into a
  :class:`~exo_rl.config.run.RunConfig` or a :class:`~exo_rl.config.loader.ConfigError`, and
  dumped back.
- :mod:`exo_rl.config.problems`: the error lines, naming the key, the value given and what was
  expected (and the file or override that set it).
- :mod:`exo_rl.config.__main__`: ``python -m exo_rl.config FILE [--set KEY=VALUE ...]`` prints a
  file resolved.
"""
