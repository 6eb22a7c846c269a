"""The env's renderer: the side camera's frames, and what to do when OpenGL does not start."""

from __future__ import annotations

import os
from typing import Any

import mujoco
import numpy as np
from gymnasium.envs.mujoco.mujoco_rendering import MujocoRenderer
from numpy.typing import NDArray

from exo_rl.names import SIDE_CAMERA

RENDER_WIDTH, RENDER_HEIGHT = 640, 480  # pixels of rendered frames


class SideRenderer:
    """Frames of one model from the side camera (Gymnasium's MuJoCo renderer)."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, mode: str) -> None:
        """Starts the OpenGL backend with a first frame of ``mode`` ("human", "rgb_array").

        Raises:
            RuntimeError: the backend cannot start (:func:`backend_help` says what to set).
        """
        self.mode = mode
        self._renderer = MujocoRenderer(
            model, data, camera_name=SIDE_CAMERA, width=RENDER_WIDTH, height=RENDER_HEIGHT
        )
        try:  # the first frame starts the OpenGL backend
            self.first: Any = self._renderer.render(mode)
        except Exception as exc:  # MuJoCo's FatalError, ImportError, OpenGL's errors, ...
            raise RuntimeError(backend_help(exc)) from exc

    @property
    def backend(self) -> MujocoRenderer:
        """Gymnasium's renderer underneath (its viewers)."""
        return self._renderer

    def frame(self) -> NDArray[np.uint8] | None:
        """The next frame ("rgb_array") or None after a window update ("human")."""
        frame = self._renderer.render(self.mode)
        return None if frame is None else np.asarray(frame)

    def close(self) -> None:
        """Releases the backend."""
        self._renderer.close()  # type: ignore[no-untyped-call]


def backend_help(exc: Exception) -> str:
    """What to set when MuJoCo's OpenGL backend does not start (``exc``: what it raised)."""
    backend = os.environ.get("MUJOCO_GL") or "unset (glfw)"
    return (
        f"MuJoCo could not start its OpenGL backend (MUJOCO_GL {backend}): "
        f"{type(exc).__name__}: {exc}. Without a display, set MUJOCO_GL=egl (needs libEGL: "
        "Debian/Ubuntu package libegl1) or MUJOCO_GL=osmesa (libosmesa6) before mujoco is first "
        "imported (importing exo_rl first sets egl when no display is set); with a display, "
        "set DISPLAY (MUJOCO_GL=glfw)"
    )
