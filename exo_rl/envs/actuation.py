"""The command's way to the motors: the sensor-to-torque latency, in physics steps.

``exo.latency_s`` delays each control step's exoskeleton command (computed from the
observation sensed at the step's start) by L = round(latency_s / timestep_s) physics steps.
With L = a·F + b (F physics steps per control step, 0 <= b < F), the motors of control step k
hold command k - a - 1 for its first b physics steps and command k - a for the rest; the
commands before an episode's first are zero (the device had sent none). The motor's own lag
(``exo.motor_time_constant_s``) and friction are the model's (:mod:`exo_rl.sim.builder`); the
command's error (``exo.command_noise``) is added to it by the env's step before it is sent
(:meth:`exo_rl.envs.exo_assist.ExoAssistEnv._noisy`).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


class CommandLatency:
    """The commands in flight of one env (see the module docstring)."""

    def __init__(self, latency_steps: int, frame_skip: int, n_motor: int) -> None:
        """A latency of ``latency_steps`` physics steps, ``frame_skip`` per control step."""
        self.steps = int(latency_steps)
        self.frame_skip = int(frame_skip)
        self._whole, self._part = divmod(self.steps, self.frame_skip)
        self._n = n_motor
        self._sent: deque[FloatArray] = deque(maxlen=self._whole + 2)
        self.reset()

    def reset(self) -> None:
        """A new episode: nothing sent yet (zero commands)."""
        self._sent.extend(np.zeros(self._n) for _ in range(self._whole + 2))

    def segments(self, command: NDArray[Any]) -> list[tuple[int, FloatArray]]:
        """The physics steps of this control step, each run with the command acting then."""
        self._sent.append(np.array(command, dtype=np.float64))
        early, late = self._sent[-2 - self._whole], self._sent[-1 - self._whole]
        runs = [(self._part, early), (self.frame_skip - self._part, late)]
        return [(n, c) for n, c in runs if n > 0]


def advance(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    frame_skip: int,
    latency: CommandLatency | None,
    motors: NDArray[np.intp],
    hook: Callable[[], None] | None,
) -> None:
    """Runs one control step's physics: ``frame_skip`` steps, the latency's commands in ctrl.

    ``motors`` are the exo actuators' ids (their ctrl holds this step's command on entry);
    ``hook`` (if any) is called after every physics step.
    """
    runs: list[tuple[int, FloatArray | None]] = [(frame_skip, None)]
    if latency is not None:
        runs = list(latency.segments(data.ctrl[motors]))
    for n, command in runs:
        if command is not None:
            data.ctrl[motors] = command
        if hook is None:
            mujoco.mj_step(model, data, nstep=n)
        else:  # the same physics, one step at a time (mj_step's nstep loops the same way)
            for _ in range(n):
                mujoco.mj_step(model, data)
                hook()
