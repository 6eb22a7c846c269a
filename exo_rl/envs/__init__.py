"""Gymnasium environments of exo_rl; importing this module registers them.

- ``exo_rl/ExoAssist-v3`` (:data:`ENV_ID`, the latest), ``-v2``, ``-v1`` and ``-v0``:
  :class:`exo_rl.envs.exo_assist.ExoAssistEnv`, constructed with
  ``gymnasium.make("exo_rl/ExoAssist-v3", config=EnvConfig(...))``. The version is the
  config's ``env.version`` (:mod:`exo_rl.config.versions`: the dynamics that
  differ); an id given a config of another version refuses it. v0-v2 are kept, as
  Gymnasium's convention keeps a version whose dynamics a newer one changed (its results stay
  reproducible).

The env (:mod:`~exo_rl.envs.exo_assist`) prepares per-episode constants and steps MuJoCo
through :mod:`~exo_rl.envs.physics`; its arithmetic runs compiled (:mod:`~exo_rl.envs.compiled`)
in :mod:`~exo_rl.envs.kernels`, which calls the one definition of each computation:
:mod:`~exo_rl.envs.reference`, :mod:`~exo_rl.envs.support`, :mod:`~exo_rl.envs.wearer_control`,
:mod:`~exo_rl.envs.observations`, :mod:`~exo_rl.envs.rewards`. :mod:`~exo_rl.envs.video`
records an episode.
"""

import gymnasium

from exo_rl.config.versions import LATEST_VERSION, VERSION_DEFAULTS


def env_id(version: int) -> str:
    """The Gymnasium id of env version ``version``."""
    return f"exo_rl/ExoAssist-v{version}"


ENV_ID = env_id(LATEST_VERSION)

for _version in VERSION_DEFAULTS:
    if env_id(_version) not in gymnasium.registry:
        gymnasium.register(
            id=env_id(_version),
            entry_point="exo_rl.envs.exo_assist:ExoAssistEnv",
            kwargs={"version": _version},
        )
