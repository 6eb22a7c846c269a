"""The policy as one torch module, raw observation in, the agent's action out (for ONNX).

:class:`PolicyGraph` computes what :meth:`exo_rl.training.policy.TrainedPolicy.policy_action`
computes, in float32 tensors: the mirrored view (:class:`exo_rl.training.mirror.Mirror`'s
gather and signs where the side flag says the left leg is impaired), the normalisation
``clip((x - mean) / sqrt(var + eps), -clip, clip)`` with the run's frozen statistics, the
actor's mean action (the deterministic action of SB3's Gaussian policy, with or without
gSDE), its clip to [-1, 1] and the legs swapped back.
"""

from __future__ import annotations

from typing import cast

import numpy as np
import torch
from numpy.typing import NDArray
from stable_baselines3 import PPO
from stable_baselines3.common.running_mean_std import RunningMeanStd
from stable_baselines3.common.vec_env import VecNormalize

from exo_rl.training.mirror import Mirror
from exo_rl.training.policy import TrainedPolicy


class ExportError(RuntimeError):
    """A policy that cannot be exported, or an exported file that does not reproduce it."""


class PolicyGraph(torch.nn.Module):
    """Raw observations (batch, n) to the agent's actions (batch, k), float32.

    The mirror and the normalisation run in float64, as SB3's numpy normalisation does, and
    the normalised observation is cast to float32 for the network, as SB3 casts it.
    """

    mean: torch.Tensor
    scale: torch.Tensor
    permutation: torch.Tensor
    sign: torch.Tensor
    swap: torch.Tensor

    def __init__(self, agent: PPO, stats: VecNormalize | None, mirror: Mirror | None) -> None:
        """Takes the actor of ``agent``, the frozen ``stats`` and the ``mirror`` (or none).

        Raises:
            ExportError: a policy that squashes its actions (its deterministic action is not
                the action net's mean).
        """
        super().__init__()
        policy = agent.policy
        if getattr(policy, "squash_output", False):
            raise ExportError("exporting needs a policy whose mean action is not squashed")
        self.features = policy.features_extractor
        self.actor = policy.mlp_extractor.policy_net
        self.action_net = policy.action_net
        n = int(np.prod(agent.observation_space.shape or (0,)))
        mean: NDArray[np.float64] = np.zeros(n)
        var: NDArray[np.float64] = np.ones(n)
        eps, clip = 0.0, np.inf
        self.normalise = stats is not None and stats.norm_obs
        if stats is not None and self.normalise:
            rms = cast(RunningMeanStd, stats.obs_rms)
            mean, var, eps, clip = rms.mean, rms.var, stats.epsilon, stats.clip_obs
        self.register_buffer("mean", torch.as_tensor(np.asarray(mean, np.float64)))
        self.register_buffer("scale", torch.as_tensor(np.sqrt(np.asarray(var, np.float64) + eps)))
        self.clip = float(clip)
        self.mirrored = mirror is not None
        if mirror is not None:
            self.side = int(mirror.side)
            self.register_buffer("permutation", torch.as_tensor(mirror.permutation.copy()))
            self.register_buffer("sign", torch.as_tensor(mirror.sign.astype(np.float64)))
            self.register_buffer("swap", torch.as_tensor(mirror.action_permutation.copy()))

    @classmethod
    def of(cls, policy: TrainedPolicy) -> PolicyGraph:
        """The graph of a loaded policy (:func:`exo_rl.training.policy.load_policy`)."""
        graph = cls(policy.agent, policy.stats, policy.mirror)
        return graph.eval()

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        """The agent's action for each raw observation of the batch."""
        obs = observation.to(torch.float64)
        seen = obs
        if self.mirrored:
            left = obs[:, self.side : self.side + 1] > 0.0
            seen = torch.where(left, obs[:, self.permutation] * self.sign, obs)
        if self.normalise:
            seen = torch.clamp((seen - self.mean) / self.scale, -self.clip, self.clip)
        action = self.action_net(self.actor(self.features(seen.to(torch.float32))))
        action = torch.clamp(action, -1.0, 1.0)
        if self.mirrored:
            action = torch.where(left, action[:, self.swap], action)
        return action
