"""A torque scheduled on the observed gait phase: the base a residual policy's action adds to.

A :class:`PhaseTorque` tabulates the hip and knee torque of the right leg over its gait cycle;
the left leg reads the same table half a cycle later. Its *action* at an observation is the
torque at the phase the observation shows (``gait_phase_sin_cos``), clipped to each motor's
design limit, over the motor's hardware peak, clipped to [-1, 1], as float32.

Each step of that computation is defined once here, compiled (:mod:`exo_rl.envs.compiled`):
the env's step adds the base inside its kernel (``ExoAssistEnv(..., base_torque=...)``,
:func:`exo_rl.envs.kernels.control`), and the Lagrange baselines and a residual policy in
evaluation call the batched forms (:func:`observed_phases`, :func:`phase_torques`,
:func:`torque_actions`, :func:`residual_actions`) from Python.

Torques are clinical (flexion positive), N·m; phases are fractions of the right leg's cycle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from exo_rl.envs.compiled import compiled
from exo_rl.names import HALF_CYCLE, N_MOTOR

FloatArray = NDArray[np.float64]
Float32Array = NDArray[np.float32]
IntArray = NDArray[np.int64]
TWO_PI = 2.0 * math.pi


@dataclass(frozen=True, eq=False)  # arrays: no generated == or hash
class PhaseTorque:
    """The right leg's (hip, knee) torque over its gait phase, a periodic table.

    Attributes:
        phase: sample phases, shape (n,), increasing from 0 to 1 (both included).
        torque_nm: torque at each, shape (n, 2): hip, knee; the last row equals the first.
    """

    phase: FloatArray
    torque_nm: FloatArray

    def __post_init__(self) -> None:
        phase = np.ascontiguousarray(self.phase, dtype=np.float64)
        torque = np.ascontiguousarray(self.torque_nm, dtype=np.float64)
        if phase.ndim != 1 or phase.size < 2 or torque.shape != (phase.size, 2):
            raise ValueError(
                f"PhaseTorque needs phase (n,) and torque_nm (n, 2) with n >= 2, got "
                f"{phase.shape} and {torque.shape}"
            )
        if phase[0] != 0.0 or phase[-1] != 1.0 or np.any(np.diff(phase) <= 0.0):
            raise ValueError("PhaseTorque.phase must increase strictly from 0 to 1")
        if not np.all(np.isfinite(torque)) or np.any(torque[0] != torque[-1]):
            raise ValueError("PhaseTorque.torque_nm must be finite and periodic (last row = first)")
        object.__setattr__(self, "phase", phase)
        object.__setattr__(self, "torque_nm", torque)


@compiled
def observed_phase(sin: float, cos: float) -> float:
    """The right leg's gait phase in [0, 1) from the observation's (sin, cos) of it."""
    # np.float64, not float(): numba keeps a float32 argument float32 under float().
    return (math.atan2(np.float64(sin), np.float64(cos)) / TWO_PI) % 1.0  # numpy's mod


@compiled
def motor_torques(phase: FloatArray, torque_nm: FloatArray, at: float, out: FloatArray) -> None:
    """Writes the torque of the four motors [left hip, knee, right hip, knee] at phase ``at``.

    Linear interpolation in the table (``phase``, ``torque_nm``: :class:`PhaseTorque`'s);
    the left leg at ``at - 0.5`` (mod 1).
    """
    left = at - HALF_CYCLE
    if left < 0.0:
        left += 1.0
    for joint in range(2):
        column = torque_nm[:, joint]
        out[joint] = np.interp(left, phase, column)
        out[2 + joint] = np.interp(at, phase, column)


@compiled
def torque_action(torque_nm: float, limit_nm: float, peak_nm: float) -> np.float32:
    """One action entry for a motor torque: clipped to ± the design limit, over the peak."""
    clipped = min(max(torque_nm, -limit_nm), limit_nm)
    return np.float32(min(max(clipped / peak_nm, -1.0), 1.0))


@compiled
def residual_action(action: float, base: np.float32) -> np.float32:
    """A residual action entry plus its base, in float32, clipped to [-1, 1]."""
    total = np.float32(action) + base
    return np.float32(min(max(total, np.float32(-1.0)), np.float32(1.0)))


@compiled
def observed_phases(sin_cos: FloatArray) -> FloatArray:
    """:func:`observed_phase` of each row of a batch (n, 2) of (sin, cos)."""
    out = np.empty(sin_cos.shape[0])
    for i in range(sin_cos.shape[0]):
        out[i] = observed_phase(sin_cos[i, 0], sin_cos[i, 1])
    return out


@compiled
def phase_torques(phase: FloatArray, torque_nm: FloatArray, at: FloatArray) -> FloatArray:
    """:func:`motor_torques` at each of the phases ``at`` (n,): (n, 4)."""
    out = np.empty((at.shape[0], N_MOTOR))
    for i in range(at.shape[0]):
        motor_torques(phase, torque_nm, at[i], out[i])
    return out


@compiled
def torque_actions(
    torque_nm: FloatArray, motors: IntArray, limit_nm: FloatArray, peak_nm: FloatArray
) -> Float32Array:
    """Actions (n, k) for motor torques (n, 4): :func:`torque_action` of each driven motor.

    Args:
        torque_nm: torque of every motor, N·m.
        motors: the motor each action entry drives (k,).
        limit_nm: design limit of every motor (4,), N·m.
        peak_nm: hardware peak of every motor (4,), N·m.
    """
    out = np.empty((torque_nm.shape[0], motors.shape[0]), np.float32)
    for i in range(torque_nm.shape[0]):
        for k in range(motors.shape[0]):
            m = motors[k]
            out[i, k] = torque_action(torque_nm[i, m], limit_nm[m], peak_nm[m])
    return out


@compiled
def residual_actions(action: Float32Array, base: Float32Array) -> Float32Array:
    """:func:`residual_action` of each entry of a batch (n, k)."""
    out = np.empty(action.shape, np.float32)
    for i in range(action.shape[0]):
        for k in range(action.shape[1]):
            out[i, k] = residual_action(action[i, k], base[i, k])
    return out
