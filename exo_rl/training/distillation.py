"""DAgger: a student on the device's view fitted to a privileged teacher's commands.

With ``distill.teacher`` (:mod:`exo_rl.config.distill`) :func:`exo_rl.training.trainer.train`
runs :func:`distill_session` instead of PPO. Each round, the run's envs (sensor observation,
the actuator drawn per episode) are stepped ``distill.rollout_steps`` times; at every state the
teacher (a :class:`~exo_rl.training.policy.TrainedPolicy` on the privileged observation, which
the env's compiled step writes in sensor mode too:
:attr:`exo_rl.envs.sensor_observation.SensorObservation.simulator_view`) gives its command, and
the envs are driven by the teacher with probability beta (falling linearly from 1 to 0 over
``distill.mixing_steps``), else by the student. Each labelled state is kept (the newest
``distill.buffer_steps``), and the student's mean action is fitted to the labels by
``distill.updates_per_rollout`` Adam steps on the mean squared error.

The student is the run's own PPO agent seen through the run's own view (mirror, observation
statistics, residual base and authority: :class:`~exo_rl.training.policy.TrainedPolicy`), so
its label is the teacher's whole command taken back into the student's action: the residual
about the student's base at its own observation, divided by the authority, its legs swapped
where mirrored, clipped to the action's bounds. The observation statistics are updated with
every state seen; the saved pair (agent, statistics) is evaluated and exported as any run's.
A resumed session continues from the newest checkpoint (agent, Adam's state, statistics) with
an empty aggregate: the labels are the states of the student then, not of one long gone.
"""

from __future__ import annotations

import io
import logging
from pathlib import Path
from typing import Any, cast

import numpy as np
import torch
from numpy.typing import NDArray
from stable_baselines3 import PPO
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from exo_rl.config.run import RunConfig
from exo_rl.training.agent import TrainResult, save_final, session_agent
from exo_rl.training.logs import TrainingClock, read_evaluations, session_logger
from exo_rl.training.mirror import Mirror
from exo_rl.training.policy import TrainedPolicy, load_policy
from exo_rl.training.residual import residual_base_for
from exo_rl.training.run_folder import (
    CHECKPOINTS,
    EVALUATIONS_FILE,
    LOGS,
    MONITOR,
    Session,
    TrainingError,
    atomic_write,
    begin_session,
    save_checkpoint,
    save_pair,
    saved_pair,
    saved_run,
)
from exo_rl.training.vec_env import vec_env_for

log = logging.getLogger(__name__)
Float32Array = NDArray[np.float32]


def teacher_for(run: RunConfig) -> TrainedPolicy:
    """The teacher ``run.distill`` names, acting on the privileged view of ``run.env``'s envs.

    Raises:
        TrainingError: no run there, or one that cannot teach this run (another observation,
            a history, other spaces), each naming ``distill.teacher``.
    """
    d = run.distill
    assert d.teacher is not None
    folder = Path(d.teacher)
    observation = run.env.observation.model_copy(update={"mode": "privileged", "history_steps": 0})
    view = run.env.model_copy(update={"observation": observation})
    try:
        seen = saved_run(folder).env.observation
        if seen.mode != "privileged" or seen.history_steps:
            raise TrainingError(
                f"it observes mode {seen.mode!r} with history_steps {seen.history_steps}: a "
                "teacher needs the privileged observation without history (what a sensor "
                "env's compiled step writes)"
            )
        loaded = load_policy(folder, d.teacher_model, view)
    except TrainingError as error:
        raise TrainingError(f"distill.teacher {d.teacher!r}: {error}") from None
    if loaded.note:
        log.info("distill.teacher %s: %s", d.teacher, loaded.note)
    return loaded.policy


class Labels:
    """The aggregate: the newest ``capacity`` states (as the student sees them) and labels."""

    def __init__(self, capacity: int, obs_size: int, action_size: int) -> None:
        self.obs = np.zeros((capacity, obs_size), np.float32)
        self.actions = np.zeros((capacity, action_size), np.float32)
        self.size, self._next = 0, 0

    def add(self, obs: Float32Array, actions: Float32Array) -> None:
        """Keeps a batch of states and their labels (overwriting the oldest when full)."""
        capacity = len(self.obs)
        at = (self._next + np.arange(len(obs))) % capacity
        self.obs[at], self.actions[at] = obs, actions
        self._next = int(at[-1] + 1) % capacity
        self.size = min(self.size + len(obs), capacity)

    def sample(self, n: int, rng: np.random.Generator) -> tuple[Float32Array, Float32Array]:
        """``n`` states and labels drawn uniformly with replacement."""
        at = rng.integers(0, self.size, n)
        return self.obs[at], self.actions[at]


def student_label(
    teacher_command: Float32Array, student: TrainedPolicy, obs: Float32Array
) -> Float32Array:
    """The teacher's whole command as the student's action at raw observations ``obs``.

    The inverse of :meth:`TrainedPolicy.predict`'s way from the student's action to the
    command, where it has one (inside the bounds): the residual about the student's base
    over its authority, legs swapped where the mirror swaps them, clipped to [-1, 1].
    """
    residual = np.asarray(teacher_command, np.float32)
    if student.feedforward is not None:
        base, _ = student.feedforward.predict(obs)
        residual = (residual - base) / np.float32(student.authority)
    if student.mirror is not None:  # the swap of the legs is its own inverse
        residual = student.mirror.actions(residual, obs)
    return np.clip(residual, -1.0, 1.0).astype(np.float32)


def _student_view(student: TrainedPolicy, obs: Float32Array) -> Float32Array:
    """Raw observations as the student's network takes them before normalisation."""
    return obs if student.mirror is None else student.mirror.observations(obs)


def _fit(agent: PPO, stats: VecNormalize, labels: Labels, run: RunConfig) -> float:
    """One round of fitting: the mean action's squared error, its mean over the round."""
    d, policy = run.distill, agent.policy
    optimiser = policy.optimizer
    for group in optimiser.param_groups:
        group["lr"] = d.learning_rate
    rng = np.random.default_rng(run.train.seed + agent.num_timesteps)
    losses = []
    policy.set_training_mode(True)
    for _ in range(d.updates_per_rollout):
        obs, target = labels.sample(d.batch_size, rng)
        if stats.norm_obs:
            obs = np.asarray(stats.normalize_obs(obs), np.float32)
        distribution = cast(Any, policy.get_distribution(torch.as_tensor(obs))).distribution
        mean = distribution.mean
        loss = torch.nn.functional.mse_loss(mean, torch.as_tensor(target))
        optimiser.zero_grad()
        loss.backward()  # type: ignore[no-untyped-call]
        torch.nn.utils.clip_grad_norm_(policy.parameters(), run.ppo.max_grad_norm)
        optimiser.step()
        losses.append(loss.item())
    policy.set_training_mode(False)
    return float(np.mean(losses))


class _Evaluations:
    """The periodic evaluations, kept over sessions as PPO's (``logs/evaluations.npz``)."""

    def __init__(self, log_dir: Path, resumed: bool) -> None:
        self.path = log_dir / EVALUATIONS_FILE
        self.timesteps: list[int] = []
        self.results: list[list[float]] = []
        self.lengths: list[list[int]] = []
        if resumed and self.path.exists():
            self.timesteps, self.results, self.lengths = read_evaluations(self.path)

    @property
    def best(self) -> float:
        return max((float(np.mean(r)) for r in self.results), default=-np.inf)

    def add(self, steps: int, returns: list[float], lengths: list[int]) -> None:
        self.timesteps.append(steps)
        self.results.append(returns)
        self.lengths.append(lengths)
        arrays = {
            "timesteps": np.asarray(self.timesteps),
            "results": np.asarray(self.results),
            "ep_lengths": np.asarray(self.lengths),
        }
        atomic_write(self.path, lambda p: p.write_bytes(_npz_bytes(arrays)))


def _npz_bytes(arrays: dict[str, NDArray[Any]]) -> bytes:
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)  # type: ignore[arg-type]
    return buffer.getvalue()


def distill_session(run: RunConfig, run_dir: Path, session: Session, command: str) -> TrainResult:
    """One session of DAgger in a run folder whose lock the caller holds (module docstring)."""
    t, checkpoint = run.train, session.checkpoint
    resumed_at = 0 if checkpoint is None else checkpoint.steps
    teacher = teacher_for(run)
    set_random_seed(t.seed)
    seed = t.session_seed(None if checkpoint is None else checkpoint.steps)
    # the envs' own observations and commands: the student's view is added by TrainedPolicy
    raw = run.model_copy(
        update={"train": t.model_copy(update={"mirror": False, "residual": False})}
    )
    venv = vec_env_for(
        raw, t.n_envs, seed, run_dir / MONITOR, append_monitor=checkpoint is not None
    )
    eval_venv = vec_env_for(raw, 1, t.periodic_eval_seed)
    torch_threads = torch.get_num_threads()
    try:
        agent, stats = session_agent(run, run_dir, checkpoint, venv)
        stats.training, stats.norm_reward = False, False  # its statistics are updated here
        begin_session(run_dir, run, session, command)
        agent.set_logger(session_logger(run_dir / LOGS, resume=checkpoint is not None))
        mirror = Mirror.for_env(run.env) if t.mirror else None
        student = TrainedPolicy(agent, stats, residual_base_for(run), mirror, t.residual_authority)
        evaluations = _Evaluations(run_dir / LOGS, resumed=checkpoint is not None)
        clock = TrainingClock(run_dir, resumed=checkpoint is not None)
        _rounds(run, run_dir, venv, eval_venv, teacher, student, evaluations, clock)
        steps = agent.num_timesteps
        final = save_final(run_dir, agent, stats, trained=steps > resumed_at)
        clock(steps, finished=True)
    finally:
        torch.set_num_threads(torch_threads)
        venv.close()
        eval_venv.close()
    best = saved_pair(run_dir, "best")[0]
    return TrainResult(run_dir, steps, steps - resumed_at, final, best if best.exists() else None)


def _rounds(
    run: RunConfig,
    run_dir: Path,
    venv: VecEnv,
    eval_venv: VecEnv,
    teacher: TrainedPolicy,
    student: TrainedPolicy,
    evaluations: _Evaluations,
    clock: TrainingClock,
) -> None:
    """DAgger's rounds up to ``train.total_timesteps`` (checkpoints and evaluations between)."""
    t, d = run.train, run.distill
    agent, stats = student.agent, student.stats
    assert stats is not None
    n = venv.num_envs
    obs_shape, action_shape = venv.observation_space.shape, venv.action_space.shape
    assert obs_shape is not None and action_shape is not None
    labels = Labels(d.buffer_steps, obs_shape[0], action_shape[0])
    rng = np.random.default_rng(t.seed + agent.num_timesteps)
    obs = np.asarray(venv.reset(), np.float32)
    best_pair = saved_pair(run_dir, "best")
    steps = agent.num_timesteps
    next_checkpoint = (steps // t.checkpoint_every_steps + 1) * t.checkpoint_every_steps
    next_evaluation = (steps // t.eval_every_steps + 1) * t.eval_every_steps
    torch.set_num_threads(1)  # batches of n_envs observations: too small to split
    while steps < t.total_timesteps:
        beta = max(0.0, 1.0 - steps / d.mixing_steps) if d.mixing_steps else 0.0
        for _ in range(d.rollout_steps):
            privileged = np.stack([v.simulator_view for v in venv.get_attr("device")])
            command, _ = teacher.predict(privileged, deterministic=True)
            seen = _student_view(student, obs)
            if stats.norm_obs:
                stats.obs_rms.update(seen)
            labels.add(seen, student_label(command, student, obs))
            action, _ = student.predict(obs, deterministic=True)
            by_teacher = rng.random(n) < beta
            action = np.where(by_teacher[:, None], command, action)
            obs = np.asarray(venv.step(action)[0], np.float32)
            steps += n
        agent.num_timesteps = steps
        loss = _fit(agent, stats, labels, run)
        agent.logger.record("distill/loss", loss)
        agent.logger.record("distill/beta", beta)
        agent.logger.record("distill/labels", labels.size)
        if steps >= next_evaluation:
            episodes = t.eval_episodes
            returns, lengths = evaluate_policy(
                cast(Any, student),
                eval_venv,
                episodes,
                deterministic=True,
                return_episode_rewards=True,
            )
            returns = [float(r) for r in returns]  # type: ignore[union-attr]
            if float(np.mean(returns)) > evaluations.best:
                save_pair(agent, stats, *best_pair)
            evaluations.add(steps, returns, [int(k) for k in lengths])  # type: ignore[union-attr]
            agent.logger.record("eval/mean_reward", float(np.mean(returns)))
            next_evaluation += t.eval_every_steps
        agent.logger.record("time/total_timesteps", steps)
        agent.logger.dump(steps)
        if steps >= next_checkpoint:
            save_checkpoint(run_dir / CHECKPOINTS, agent, stats, steps)
            clock(steps)
            next_checkpoint += t.checkpoint_every_steps
        log.info("distill: %d steps, beta %.2f, loss %.4f", steps, beta, loss)
