"""Gymnasium environments of exo_rl; importing this module registers them.

- ``exo_rl/ExoAssist-v0``: :class:`exo_rl.envs.exo_assist.ExoAssistEnv`, constructed with
  ``gymnasium.make("exo_rl/ExoAssist-v0", config=EnvConfig(...))``.

The env (:mod:`~exo_rl.envs.exo_assist`) prepares per-episode constants and steps MuJoCo
through :mod:`~exo_rl.envs.physics`; its arithmetic runs compiled (:mod:`~exo_rl.envs.compiled`)
in :mod:`~exo_rl.envs.kernels`, which calls the one definition of each computation:
:mod:`~exo_rl.envs.reference`, :mod:`~exo_rl.envs.support`, :mod:`~exo_rl.envs.wearer_control`,
:mod:`~exo_rl.envs.observations`, :mod:`~exo_rl.envs.rewards`. :mod:`~exo_rl.envs.video`
records an episode.
"""

import gymnasium

ENV_ID = "exo_rl/ExoAssist-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="exo_rl.envs.exo_assist:ExoAssistEnv")
