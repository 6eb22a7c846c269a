"""The command's way to the motors: the sensor-to-torque latency, in physics steps.

``exo.latency_s`` delays each control step's exoskeleton command (computed from the
observation sensed at the step's start) by L = round(latency_s / timestep_s) physics steps.
With L = a·F + b (F physics steps per control step, 0 <= b < F), the motors of control step k
hold command k - a - 1 for its first b physics steps and command k - a for the rest; the
commands before an episode's first are zero (the device had sent none). The motor's own lag
(``exo.motor_time_constant_s``) and friction are the model's (:mod:`exo_rl.sim.builder`). The
command's error (``exo.command_noise``, :class:`CommandNoise`) is added to the action by the
env's step before anything else (the device knows the command it sent).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from exo_rl.config.section import fixed_number

if TYPE_CHECKING:
    from exo_rl.config.env import EnvConfig

FloatArray = NDArray[np.float64]
ACTION_BOUND = 1.0  # actions are normalised to [-1, 1]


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

    @classmethod
    def of(cls, cfg: EnvConfig, frame_skip: int, n_motor: int) -> CommandLatency | None:
        """The episode ``cfg``'s latency (``exo.latency_s`` in physics steps), None if none."""
        latency_s = fixed_number(cfg.exo.latency_s, "exo.latency_s")
        steps = round(latency_s / cfg.sim.timestep_s)
        return cls(steps, frame_skip, n_motor) if steps else None

    def reset(self) -> None:
        """A new episode: nothing sent yet (zero commands)."""
        self._sent.extend(np.zeros(self._n) for _ in range(self._whole + 2))

    def segments(self, command: NDArray[Any]) -> list[tuple[int, FloatArray]]:
        """The physics steps of this control step, each run with the command acting then."""
        self._sent.append(np.array(command, dtype=np.float64))
        early, late = self._sent[-2 - self._whole], self._sent[-1 - self._whole]
        runs = [(self._part, early), (self.frame_skip - self._part, late)]
        return [(n, c) for n, c in runs if n > 0]


class CommandNoise:
    """An episode's command error (``exo.command_noise``): a first-order Gaussian process.

    Each control step the error is e_k = a·e_(k-1) + sqrt(1 - a²)·N(0, σ²), with
    a = exp(-dt / ``exo.command_noise_time_s``) (0: white) and e_0 drawn at σ, so that every
    step's error has the standard deviation σ (a fraction of each motor's peak torque).
    """

    def __init__(self, std: float, keep: float, rng: np.random.Generator, size: int) -> None:
        self._std, self._keep, self._rng = std, keep, rng
        self._error = rng.normal(0.0, std, size)

    @classmethod
    def of(cls, cfg: EnvConfig, rng: np.random.Generator, size: int) -> CommandNoise | None:
        """The episode ``cfg``'s error, None where it has none.

        Its generator is seeded from ``rng`` (the env's: one draw, only when σ > 0), so that
        the episode repeats from its seed.
        """
        std = fixed_number(cfg.exo.command_noise, "exo.command_noise")
        if std <= 0.0:
            return None
        tau = cfg.exo.command_noise_time_s
        keep = math.exp(-cfg.sim.control_dt_s / tau) if tau > 0.0 else 0.0
        return cls(std, keep, np.random.default_rng(int(rng.integers(2**63))), size)

    def added_to(self, action: NDArray[Any]) -> NDArray[Any]:
        """``action`` plus the next step's error, within [-1, 1] (a non-finite one as it is)."""
        if not np.all(np.isfinite(action)):
            return action  # for the step to refuse
        fresh = self._rng.normal(0.0, self._std, self._error.shape)
        self._error = self._keep * self._error + math.sqrt(1.0 - self._keep**2) * fresh
        noisy: NDArray[Any] = np.clip(action + self._error, -ACTION_BOUND, ACTION_BOUND)
        return noisy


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
