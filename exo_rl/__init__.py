"""exo_rl: training ground for assist policies of lower-limb rehabilitation exoskeletons.

The numeric core (pure numpy, no simulator) lives in :mod:`exo_rl.gait`,
:mod:`exo_rl.robot.kinematics`, :mod:`exo_rl.robot.dynamics` and :mod:`exo_rl.body.anthropometry`.
"""

__version__ = "0.1.0"

# Registers exo_rl's Gymnasium environments (entry points are strings: nothing heavy loads).
import exo_rl.envs  # noqa: F401
