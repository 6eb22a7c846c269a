"""The models of the wearers an env draws: built once per wearer, kept for its next episodes.

Each episode draws its wearer, support and stride (:func:`exo_rl.config.draw.draw_env`) and its
impairment; :class:`WearerModels` gives that episode's compiled model (:class:`Physics`), its
reference gait (with the rows the kernels read) and, for a residual policy, the base's torque
table. Each is a function of its key alone (the episode's config and impairment, its gait
section, its wearer, gait and exoskeleton), so a key seen again takes what was built for it:
the models from a cache of :data:`MODEL_CACHE_SIZE`, the least recently used dropped first, the
gaits and tables (a few kB each) kept.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from exo_rl.body.impairment import ImpairmentSample
from exo_rl.config.env import EnvConfig
from exo_rl.envs.feedforward import PhaseTorque
from exo_rl.envs.physics import Physics
from exo_rl.envs.reference import gait_coefficients
from exo_rl.gait.reference import GaitReference
from exo_rl.sim.plan import reference_gait

FloatArray = NDArray[np.float64]
MODEL_CACHE_SIZE = 64  # compiled models kept for wearers drawn again (about 0.1 MB each)
# A residual policy's base: one table, or a function of the episode's config giving its table.
BaseTorque = PhaseTorque | Callable[[EnvConfig], PhaseTorque]
_NO_BASE = (np.zeros(1), np.zeros((1, 2)))  # the kernel's empty table


class WearerModels:
    """What an env builds for its episodes' wearers, each once (see the module docstring)."""

    def __init__(self, base_torque: BaseTorque | None) -> None:
        """Args: the env's ``base_torque`` (None: no base)."""
        self._base_torque = base_torque
        self._models: OrderedDict[tuple[EnvConfig, ImpairmentSample], Physics] = OrderedDict()
        self._gaits: dict[object, tuple[GaitReference, FloatArray]] = {}
        self._bases: dict[object, tuple[FloatArray, FloatArray]] = {}
        self.builds = 0  # models compiled so far (a hit builds nothing)

    def __len__(self) -> int:
        """The models held."""
        return len(self._models)

    def gait(self, episode: EnvConfig) -> tuple[GaitReference, FloatArray]:
        """The reference gait of one episode's config and its rows for the kernels."""
        key = episode.gait
        if key not in self._gaits:
            gait = reference_gait(episode)
            self._gaits[key] = (gait, gait_coefficients(gait))
        return self._gaits[key]

    def physics(self, episode: EnvConfig, impairment: ImpairmentSample) -> Physics:
        """The compiled model of one episode's config and impairment."""
        key = (episode, impairment)
        cached = self._models.pop(key, None)
        if cached is None:
            if len(self._models) >= MODEL_CACHE_SIZE:
                self._models.popitem(last=False)
            cached = Physics(episode, self.gait(episode)[0], impairment)
            self.builds += 1
        self._models[key] = cached  # now the most recently used
        return cached

    def base_table(self, episode: EnvConfig) -> tuple[FloatArray, FloatArray]:
        """The base's (phase, torque) table as the kernel reads it (empty without a base)."""
        base = self._base_torque
        if base is None:
            return _NO_BASE
        if isinstance(base, PhaseTorque):
            return base.phase, base.torque_nm
        key = (episode.wearer, episode.gait, episode.exo)
        if key not in self._bases:
            table = base(episode)
            self._bases[key] = (table.phase, table.torque_nm)
        return self._bases[key]
