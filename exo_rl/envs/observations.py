"""The observation of the assist environment: named parts, one fixed layout, declared bounds.

The layout is data (:class:`ObservationLayout`): baselines and reports decode observations by
part name, never by literal index. Values are float32 and clipped into the declared bounds
(velocities by ``ObservationConfig.velocity_clip_deg_s``; everything else lies inside its
bounds by construction).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
Float32Array = NDArray[np.float32]

# Bounds of the parts that need no config: angles are wrapped hinges (rad), the pelvis stays
# within a few metres of the origin (m), its speed within a sprint (m/s).
ANGLE_BOUND_RAD = math.pi
PELVIS_HEIGHT_BOUNDS_M = (-1.0, 3.0)
PELVIS_SPEED_BOUND_M_S = 10.0

N_JOINTS = 6  # hip, knee, ankle of each leg
N_REFERENCE = 4  # hip and knee of each leg


@dataclass(frozen=True)
class ObservationLayout:
    """Names, slices and bounds of the observation vector.

    Attributes:
        slices: part name -> slice of the flat vector, in order.
        low: lower bounds, shape (size,).
        high: upper bounds, shape (size,).
    """

    slices: dict[str, slice]
    low: Float32Array
    high: Float32Array

    @property
    def size(self) -> int:
        """Length of the observation vector."""
        return int(self.low.size)

    def part(self, obs: NDArray[np.floating], name: str) -> NDArray[np.floating]:
        """The part ``name`` of one observation (or of a batch, last axis)."""
        return obs[..., self.slices[name]]

    def build(self, parts: Mapping[str, FloatArray]) -> Float32Array:
        """Concatenates the parts in layout order and clips them into the bounds (float32)."""
        self._check_names(parts)
        flat = np.concatenate([np.ravel(parts[name]) for name in self.slices]).astype(np.float32)
        if flat.size != self.size:
            raise ValueError(f"observation has {flat.size} values, layout expects {self.size}")
        return np.clip(flat, self.low, self.high)

    def _check_names(self, parts: Mapping[str, object]) -> None:
        if parts.keys() != self.slices.keys():
            missing = set(self.slices) - set(parts)
            extra = set(parts) - set(self.slices)
            raise ValueError(f"observation parts differ: missing {missing}, unexpected {extra}")


def make_layout(n_lookahead: int, n_actions: int, velocity_clip_rad_s: float) -> ObservationLayout:
    """The layout for a given look-ahead count and action size.

    Parts, in order: ``joint_angle_rad`` (6: left hip, knee, ankle, right hip, knee, ankle,
    clinical), ``joint_velocity_rad_s`` (6), ``pelvis_height_m`` (1), ``pelvis_velocity_m_s``
    (2: anterior, superior), ``gait_phase_sin_cos`` (2), ``reference_angle_rad`` (4 per time:
    now, then each look-ahead; left hip, left knee, right hip, right knee), ``foot_contact``
    (2: left, right, 0 or 1), ``previous_action`` (n_actions: the clipped action of the step
    that led to this state, 0 after a reset).
    """
    parts: list[tuple[str, int, float, float]] = [
        ("joint_angle_rad", N_JOINTS, -ANGLE_BOUND_RAD, ANGLE_BOUND_RAD),
        ("joint_velocity_rad_s", N_JOINTS, -velocity_clip_rad_s, velocity_clip_rad_s),
        ("pelvis_height_m", 1, *PELVIS_HEIGHT_BOUNDS_M),
        ("pelvis_velocity_m_s", 2, -PELVIS_SPEED_BOUND_M_S, PELVIS_SPEED_BOUND_M_S),
        ("gait_phase_sin_cos", 2, -1.0, 1.0),
        ("reference_angle_rad", N_REFERENCE * (1 + n_lookahead), -ANGLE_BOUND_RAD, ANGLE_BOUND_RAD),
        ("foot_contact", 2, 0.0, 1.0),
        ("previous_action", n_actions, -1.0, 1.0),
    ]
    slices: dict[str, slice] = {}
    low: list[float] = []
    high: list[float] = []
    for name, size, lo, hi in parts:
        slices[name] = slice(len(low), len(low) + size)
        low += [lo] * size
        high += [hi] * size
    return ObservationLayout(
        slices=slices, low=np.asarray(low, np.float32), high=np.asarray(high, np.float32)
    )
