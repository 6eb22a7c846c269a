"""The mirrored view: every episode shown to the policy as if its right leg were the impaired one.

The model's legs are mirror images in the sagittal plane, walking the same reference half a
cycle apart, so an episode with the left leg impaired is, leg for leg, one with the right leg
impaired half a cycle later. With ``train.mirror`` the policy sees a left-impaired episode that
way: its observation's legs swapped (angles, velocities, reference angles at every look-ahead,
foot contacts, actions, every history block; in the sensor observation the encoders, the
thigh IMUs and the insoles), its gait phase moved by half a cycle (the phase
observed is the right leg's) and its side flag set to the right; its action's legs are swapped
back before they reach the motors (and before a residual's feedforward, computed from the
env's own observation, is added). Right-impaired episodes pass unchanged. One mapping then
serves both sides, and every episode trains it; without the mirror a policy must learn each
side's mapping from half the episodes (the second generalist tracked the impaired hip 1.44 deg
with the left leg impaired, 0.97 deg with the right, while every baseline is symmetric).

The side is read from the observation's ``fitting`` part (``impaired_side_left``: +1 for the
left), so the view is a function of the observation alone, the same in training
(:class:`MirroredVecEnv`) and evaluation (:class:`exo_rl.training.policy.TrainedPolicy`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn

from exo_rl.config.env import EnvConfig
from exo_rl.envs.observations import FITTING_NAMES, ObservationLayout, layout_for
from exo_rl.names import MOTORISED_JOINTS, N_MOTOR

IntArray = NDArray[np.intp]
Float32Array = NDArray[np.float32]
# Parts whose entries are the left leg's, then the right leg's, in equal halves (per block).
_LEG_HALVES = (
    "joint_angle_rad",
    "joint_velocity_rad_s",
    "foot_contact",
    "encoder_angle_rad",
    "encoder_velocity_rad_s",
    "thigh_gyro_rad_s",
    "thigh_accel_m_s2",
    "insole_contact",
)


def _swap_halves(index: IntArray, start: int, size: int) -> None:
    """Swaps the two halves of ``index[start:start + size]`` in place."""
    half = size // 2
    block = index[start : start + size].copy()
    index[start : start + half] = block[half:]
    index[start + half : start + size] = block[:half]


@dataclass(frozen=True, eq=False)  # arrays: no generated == or hash
class Mirror:
    """The mirrored view of one observation layout.

    Attributes:
        permutation: the mirrored observation's entry i is ``obs[permutation[i]] * sign[i]``.
        sign: -1 on the gait phase's (sin, cos) (half a cycle later) and on the side flag.
        side: the index of ``impaired_side_left`` in the observation.
        action_permutation: the motors' action entries with the legs swapped (the identity
            when the actions drive the impaired leg's motors only).
    """

    permutation: IntArray
    sign: Float32Array
    side: int
    action_permutation: IntArray

    @classmethod
    def for_layout(cls, layout: ObservationLayout) -> Mirror:
        """The mirror of ``layout`` (its actions: both legs' four motors, or one leg's two).

        Raises:
            ValueError: a layout without the ``fitting`` part (the side is read from it).
        """
        if "fitting" not in layout.slices:
            raise ValueError(
                "the mirrored view reads the impaired side from the observation's fitting part "
                "(env.observation.fitting: true)"
            )
        n_actions = layout.size_of("previous_action")
        if n_actions not in (N_MOTOR, len(MOTORISED_JOINTS)):
            raise ValueError(f"actions must drive {N_MOTOR} or 2 motors, got {n_actions}")
        # The parts whose halves are the two legs (one leg's actions are the impaired leg's).
        per_leg = {
            *(name for name in _LEG_HALVES if name in layout.slices),
            *(("previous_action",) if n_actions == N_MOTOR else ()),
        }
        index = np.arange(layout.size)
        sign = np.ones(layout.size, np.float32)
        for name in per_leg:
            part = layout.slices[name]
            _swap_halves(index, part.start, layout.size_of(name))
        reference = layout.slices["reference_angle_rad"]
        for start in range(reference.start, reference.stop, N_MOTOR):
            _swap_halves(index, start, N_MOTOR)
        sign[layout.slices["gait_phase_sin_cos"]] = -1.0
        if "history" in layout.slices:
            history = layout.slices["history"]
            block = sum(layout.size_of(name) for name in layout.history_parts)
            for start in range(history.start, history.stop, block):
                offset = start
                for name in layout.history_parts:
                    if name in per_leg:
                        _swap_halves(index, offset, layout.size_of(name))
                    offset += layout.size_of(name)
        side = layout.slices["fitting"].start + FITTING_NAMES.index("impaired_side_left")
        sign[side] = -1.0
        actions = np.arange(n_actions)
        if "previous_action" in per_leg:
            _swap_halves(actions, 0, n_actions)
        return cls(index, sign, side, actions)

    @classmethod
    def for_env(cls, cfg: EnvConfig) -> Mirror:
        """The mirror of the observation and actions of an env of ``cfg``."""
        return cls.for_layout(layout_for(cfg))

    def _left(self, obs: NDArray[Any]) -> NDArray[np.bool_]:
        return np.asarray(obs[..., self.side] > 0.0)

    def observations(self, obs: NDArray[Any]) -> Float32Array:
        """The policy's view of raw observations (one, or a batch on the leading axis)."""
        out = np.array(obs, dtype=np.float32)
        left = self._left(out)
        out[left] = out[left][..., self.permutation] * self.sign
        return out

    def actions(self, action: NDArray[Any], obs: NDArray[Any]) -> Float32Array:
        """The motors' actions for the policy's ``action`` at raw observations ``obs``."""
        out = np.array(action, dtype=np.float32)
        left = self._left(np.asarray(obs))
        out[left] = out[left][..., self.action_permutation]
        return out


class MirroredVecEnv(VecEnvWrapper):
    """Vectorised envs seen through a :class:`Mirror` (observations in, actions out)."""

    def __init__(self, venv: VecEnv, mirror: Mirror) -> None:
        super().__init__(venv)
        self.mirror = mirror
        self._raw: NDArray[Any] | None = None

    def _seen(self, obs: VecEnvObs) -> Float32Array:
        self._raw = np.asarray(obs)
        return self.mirror.observations(self._raw)

    def reset(self) -> Float32Array:
        """The envs' first observations, as the policy sees them."""
        return self._seen(self.venv.reset())

    def step_async(self, actions: NDArray[Any]) -> None:
        """Sends the policy's actions to the envs with their legs swapped back where mirrored."""
        if self._raw is None:
            raise RuntimeError("MirroredVecEnv.step_async before reset")
        self.venv.step_async(self.mirror.actions(actions, self._raw))

    def step_wait(self) -> VecEnvStepReturn:
        """The step's results, observations (and episodes' last ones) as the policy sees them."""
        obs, rewards, dones, infos = self.venv.step_wait()
        for info in infos:
            terminal = info.get("terminal_observation")
            if terminal is not None:
                info["terminal_observation"] = self.mirror.observations(terminal)
        return self._seen(obs), rewards, dones, infos
