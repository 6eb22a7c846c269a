"""What to do when MuJoCo's OpenGL backend does not start (the env's renderer)."""

from __future__ import annotations

import os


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
