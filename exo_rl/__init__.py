"""exo_rl: training ground for assist policies of lower-limb rehabilitation exoskeletons.

The layout, bottom up: :mod:`exo_rl.names` and :mod:`exo_rl.config`; the numeric core (pure
numpy, no simulator) :mod:`exo_rl.gait`, :mod:`exo_rl.body` and :mod:`exo_rl.robot`; the MuJoCo
model :mod:`exo_rl.sim`; the environment :mod:`exo_rl.envs`; :mod:`exo_rl.control`,
:mod:`exo_rl.training`, :mod:`exo_rl.evaluation`; beside them :mod:`exo_rl.studies`.

Importing the package on Linux without a display (neither ``DISPLAY`` nor ``WAYLAND_DISPLAY``)
and without ``MUJOCO_GL`` sets ``MUJOCO_GL=egl`` (and ``PYOPENGL_PLATFORM=egl`` unless set), so
that offscreen frames render headless; MuJoCo's default, GLFW, needs a display. The one
environment write of the package, here because the variables must be set before an OpenGL
backend loads (Gymnasium's renderer reads ``MUJOCO_GL`` when it first renders).
"""

import os
import platform

__version__ = "0.1.0"

if (
    platform.system() == "Linux"
    and not os.environ.get("MUJOCO_GL")
    and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
):
    os.environ["MUJOCO_GL"] = "egl"
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

# Registers exo_rl's Gymnasium environments (entry points are strings: nothing heavy loads).
import exo_rl.envs  # noqa: F401
