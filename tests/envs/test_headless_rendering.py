"""Offscreen frames without a display: exo_rl picks EGL; a backend that cannot start says so.

Each case runs in a fresh interpreter, since the OpenGL backend is chosen once per process.
"""

from __future__ import annotations

import ctypes.util
import os
import platform
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(platform.system() != "Linux", reason="Linux backends")
ROOT = Path(__file__).resolve().parents[2]  # the checkout whose exo_rl the scripts import

FRAME_SCRIPT = """
import gymnasium as gym, numpy as np
import exo_rl
env = gym.make("exo_rl/ExoAssist-v3", render_mode="rgb_array")
env.reset(seed=0)
frame = env.render()
import os
colours = len(np.unique(frame.reshape(-1, 3), axis=0))
print(os.environ["MUJOCO_GL"], frame.shape, frame.dtype, colours)
"""

GLFW_FIRST_SCRIPT = """
import mujoco  # before exo_rl, with MUJOCO_GL=glfw: the user's choice stands
import gymnasium as gym
import exo_rl
env = gym.make("exo_rl/ExoAssist-v3", render_mode="rgb_array")
env.reset(seed=0)
env.render()
"""


def _run_headless(script: str, **extra: str) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    for name in ("MUJOCO_GL", "PYOPENGL_PLATFORM"):
        env.pop(name, None)
    env.update(extra)
    return subprocess.run(
        [sys.executable, "-c", script],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )


@pytest.mark.skipif(ctypes.util.find_library("EGL") is None, reason="needs libEGL (libegl1)")
def test_rgb_array_frames_render_without_a_display_or_mujoco_gl():
    run = _run_headless(FRAME_SCRIPT)
    assert run.returncode == 0, run.stderr[-2000:]
    backend, *shape, dtype, colours = run.stdout.split()
    assert backend == "egl"
    assert " ".join(shape) == "(480, 640, 3)" and dtype == "uint8"
    assert int(colours) > 100  # the scene, not a blank frame


def test_a_backend_that_cannot_start_raises_a_runtime_error_saying_what_to_set():
    run = _run_headless(GLFW_FIRST_SCRIPT, MUJOCO_GL="glfw")
    assert run.returncode == 1
    last = run.stderr.strip().splitlines()[-1]
    assert last.startswith("RuntimeError: MuJoCo could not start its OpenGL backend"), last
    assert "MUJOCO_GL glfw" in last and "MUJOCO_GL=egl" in last and "libegl1" in last
    assert "MUJOCO_GL=osmesa" in last and "DISPLAY" in last
