"""The PPO agent of a run, and what a training session leaves behind.

:func:`new_agent` builds the agent ``run.ppo`` describes (PPO training and distillation alike:
a distilled student is the same network, so evaluation and export read it as they read any
run); :func:`check_fits` refuses a checkpoint trained with another config;
:func:`session_agent` gives a session its agent (new, the checkpoint's, or another run's
to fine-tune: :func:`started_agent`) and
:func:`save_final` its last checkpoint and final agent.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from pathlib import Path

import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from exo_rl.config.run import RunConfig
from exo_rl.training.run_folder import (
    CHECKPOINTS,
    Checkpoint,
    TrainingError,
    checkpoint_remedy,
    config_values,
    differing_keys,
    latest_checkpoint,
    load_agent,
    load_stats,
    save_checkpoint,
    save_pair,
    saved_pair,
    saved_run,
)
from exo_rl.training.vec_env import normalized

# What an agent started from another run's (train.init_from) must share with that run: how it
# sees (the observation, the phase and the baselines its residual base is built from) and how
# its action becomes torque (the motors, their scale, the residual, how long it is held); the
# spaces and networks are checked on the agent (check_fits). Stricter than needed at places
# (a sensor's noise, a baseline the residual does not use), never looser.
INIT_KEYS = (
    "env.observation",
    "env.exo.actuated",
    "env.exo.hip_peak_torque_nm",
    "env.exo.knee_peak_torque_nm",
    "baselines",
    "train.residual",
    "train.residual_base",
    "train.residual_authority",
    "train.residual_pd_scale",
    "train.mirror",
    "train.normalize_observation",
    "env.sim.control_dt_s",
)

# The torch module of each ppo.activation.
_ACTIVATIONS: dict[str, type[torch.nn.Module]] = {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU}


@dataclass(frozen=True)
class TrainResult:
    """Where a run's outputs are and how far it got.

    Attributes:
        run_dir: the run folder.
        steps: environment steps trained in total.
        session_steps: steps this session trained (0 when the run had reached its budget).
        final_model: path of the final agent, ``final_model.zip`` (its statistics beside it).
        best_model: path of the best evaluated agent, ``best_model.zip``, or None without
            evaluations.
    """

    run_dir: Path
    steps: int
    session_steps: int
    final_model: Path
    best_model: Path | None


def new_agent(run: RunConfig, venv: VecNormalize) -> PPO:
    """A fresh PPO agent: ``run.ppo``'s keys are PPO's own arguments of the same names."""
    p = run.ppo
    activation = _ACTIVATIONS[p.activation]
    return PPO(
        "MlpPolicy",
        venv,
        **p.model_dump(exclude={"net_arch", "activation", "log_std_init"}),
        policy_kwargs={
            "net_arch": list(p.net_arch),
            "activation_fn": activation,
            "log_std_init": p.log_std_init,
        },
        seed=run.train.seed,
        device="cpu",
        verbose=0,
    )


def check_fits(
    agent: PPO,
    run: RunConfig,
    venv: VecEnv,
    whose: str = "the checkpoint's agent",
    remedy: str = "the run was trained with another config; resume with the run's own config.yaml",
) -> None:
    """Raises TrainingError unless a saved agent (``whose``) is the one ``run`` describes.

    The settings a saved agent fixes (its spaces, from the env; its networks) must be the
    config's: a config edited since would otherwise be ignored or fail deep inside SB3.
    """
    kwargs = agent.policy_kwargs
    activation = _ACTIVATIONS[run.ppo.activation]
    found = {
        "the observation's shape": (agent.observation_space.shape, venv.observation_space.shape),
        "the action's shape": (agent.action_space.shape, venv.action_space.shape),
        "ppo.net_arch": (list(kwargs.get("net_arch", [])), list(run.ppo.net_arch)),
        "ppo.activation": (kwargs.get("activation_fn"), activation),
    }
    for what, (saved, configured) in found.items():
        if saved != configured:
            raise TrainingError(f"{whose} has {what} {saved}, the config {configured}: {remedy}")


def started_agent(run: RunConfig, venv: VecEnv) -> tuple[PPO, VecNormalize]:
    """A fresh agent of ``run`` around ``venv`` holding ``train.init_from``'s saved agent.

    The networks (the exploration noise with them) and the observation statistics are that
    agent's; PPO's settings, its optimiser and the reward's statistics are this run's, new.

    Raises:
        TrainingError: no run there, or one that observes or acts otherwise (the keys of
            :data:`INIT_KEYS`, the spaces, the networks), each naming ``train.init_from``.
    """
    t = run.train
    assert t.init_from is not None
    folder, where = Path(t.init_from), f"train.init_from {t.init_from!r}"
    try:
        source = saved_run(folder.resolve())
    except TrainingError as error:
        raise TrainingError(f"{where}: {error}") from None
    differing = [
        key
        for key in differing_keys(source, run)
        if any(key == k or key.startswith(f"{k}.") for k in INIT_KEYS)
    ]
    if differing:
        theirs, mine = config_values(source), config_values(run)
        shown = "; ".join(
            f"{k} {theirs.get(k)!r} there, {mine.get(k)!r} here" for k in differing[:5]
        )
        raise TrainingError(
            f"{where} ({folder.resolve()}): that run differs from this one in {shown}"
            f"{' ...' if len(differing) > 5 else ''}; an agent started from another must "
            f"observe and act as it did (the same {', '.join(INIT_KEYS)})"
        )
    agent_path, stats_path = saved_pair(folder, t.init_model)
    if not agent_path.exists():
        saved = [w for w in ("best", "final") if saved_pair(folder, w)[0].exists()]
        raise TrainingError(
            f"{where}: no {t.init_model} agent there ({agent_path.name} missing); "
            + (f"set train.init_model: {saved[0]}" if saved else "that run saved no agent yet")
        )
    remedy = f"give {where} a run with its {t.init_model} agent, or another train.init_model"
    source_agent = load_agent(agent_path, None, remedy)
    check_fits(
        source_agent,
        run,
        venv,
        whose=f"{where}'s {t.init_model} agent",
        remedy="an agent started from another keeps its spaces and networks",
    )
    stats = normalized(run, venv, training=True)
    stats.obs_rms = copy.deepcopy(load_stats(stats_path, venv, remedy).obs_rms)
    agent = new_agent(run, stats)
    agent.policy.load_state_dict(source_agent.policy.state_dict())
    return agent, stats


def session_agent(
    run: RunConfig, run_dir: Path, checkpoint: Checkpoint | None, venv: VecEnv
) -> tuple[PPO, VecNormalize]:
    """A session's agent and its statistics around ``venv``: new, or the checkpoint's.

    A first session with ``train.init_from`` starts from that run's (:func:`started_agent`).
    The statistics' ``training`` and ``norm_reward`` are the caller's to set.
    """
    if checkpoint is None:
        if run.train.init_from is not None:
            return started_agent(run, venv)
        stats = normalized(run, venv, training=True)
        return new_agent(run, stats), stats
    remedy = checkpoint_remedy(run_dir)
    check_fits(load_agent(checkpoint.agent, None, remedy), run, venv)
    stats = load_stats(checkpoint.stats, venv, remedy)
    return load_agent(checkpoint.agent, stats, remedy), stats


def save_final(run_dir: Path, agent: PPO, stats: VecNormalize, trained: bool) -> Path:
    """A session's end: a checkpoint at its last step, the final agent; its path.

    The final agent is written when the session ``trained`` or the folder lacks one.
    """
    latest = latest_checkpoint(run_dir)
    if latest is None or latest.steps != agent.num_timesteps:
        save_checkpoint(run_dir / CHECKPOINTS, agent, stats, agent.num_timesteps)
    final, final_stats = saved_pair(run_dir, "final")
    if trained or not (final.exists() and final_stats.exists()):
        save_pair(agent, stats, final, final_stats)
    return final
