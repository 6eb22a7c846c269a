"""Gymnasium environments of exo_rl; importing this module registers them.

- ``exo_rl/ExoAssist-v0``: :class:`exo_rl.envs.exo_assist.ExoAssistEnv`, constructed with
  ``gymnasium.make("exo_rl/ExoAssist-v0", config=EnvConfig(...))``.
"""

import gymnasium

ENV_ID = "exo_rl/ExoAssist-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="exo_rl.envs.exo_assist:ExoAssistEnv")
