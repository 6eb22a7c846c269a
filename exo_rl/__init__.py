"""exo_rl: training ground for assist policies of lower-limb rehabilitation exoskeletons.

The layout, bottom up: :mod:`exo_rl.names` and :mod:`exo_rl.config`; the numeric core (pure
numpy, no simulator) :mod:`exo_rl.gait`, :mod:`exo_rl.body` and :mod:`exo_rl.robot`; the MuJoCo
model :mod:`exo_rl.sim`; the environment :mod:`exo_rl.envs`; :mod:`exo_rl.control`,
:mod:`exo_rl.training`, :mod:`exo_rl.evaluation`; beside them :mod:`exo_rl.studies`.
"""

__version__ = "0.1.0"

# Registers exo_rl's Gymnasium environments (entry points are strings: nothing heavy loads).
import exo_rl.envs  # noqa: F401
