"""PPO training of an assist policy from a :class:`exo_rl.config.run.RunConfig`.

:func:`train` trains SB3's PPO *agent* (the policy and value networks, their optimiser and the
step count) in the envs of :mod:`exo_rl.training.vec_env` and writes the run folder of
:mod:`exo_rl.training.run_folder`. With ``resume=True`` it loads the newest checkpoint (agent,
optimiser, normalisation statistics, step count) and runs the remaining steps on the same
learning-rate schedule. The observation and reward normalisation statistics (``VecNormalize``)
are saved with every agent and restored on load (:func:`exo_rl.training.policy.load_policy`).
With ``train.residual`` the policy's action adds to an analytic baseline
(``train.residual_base``: feedforward + PD, the feedforward, or the phase profile;
:mod:`exo_rl.training.residual`), in training and in evaluation alike. With ``distill.teacher``
the same folder, lock and session run DAgger instead (:mod:`exo_rl.training.distillation`).
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from pathlib import Path

import torch
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.utils import set_random_seed

from exo_rl.config.run import RunConfig
from exo_rl.training.agent import TrainResult, save_final, session_agent
from exo_rl.training.callbacks import (
    CheckpointEvery,
    CriticWarmup,
    RewardTermLogger,
    TorchThreads,
)
from exo_rl.training.distillation import distill_session
from exo_rl.training.lock import RunLock
from exo_rl.training.logs import (
    KeptEvaluations,
    SaveBest,
    TrainingClock,
    drop_partial_line,
    session_logger,
)
from exo_rl.training.run_folder import (
    CHECKPOINTS,
    LOGS,
    MONITOR,
    PROGRESS_FILE,
    Session,
    begin_session,
    command_text,
    inspect_for_training,
    make_run_folder,
    saved_pair,
)
from exo_rl.training.threaded_vec_env import available_cores
from exo_rl.training.vec_env import normalized, vec_env_for

log = logging.getLogger(__name__)


def train(
    run: RunConfig,
    run_dir: Path,
    resume: bool = False,
    argv: Sequence[str] | None = None,
    callbacks: Sequence[BaseCallback] = (),
    after_evaluation: BaseCallback | None = None,
) -> TrainResult:
    """Trains (or resumes) the run of ``run`` in ``run_dir`` (see the module docstring).

    The session holds the folder's lock throughout (:class:`~exo_rl.training.lock.RunLock`)
    and writes the config only once its envs and agent are built
    (:func:`~exo_rl.training.run_folder.begin_session`). A resume whose checkpoint already
    reaches ``train.total_timesteps`` trains nothing and saves the final agent.

    Args:
        run: the validated run config.
        run_dir: the run folder (created; must not hold a run with work saved unless
            ``resume``).
        resume: continue the run in ``run_dir`` from its newest checkpoint; ``run`` must
            equal the config saved there.
        argv: the command line to record (default ``sys.argv``).
        callbacks: SB3 callbacks to run after the run's own (one that returns False stops
            the session early, as it does in SB3; the agent is saved as at the budget).
        after_evaluation: an SB3 callback run after each evaluation during training (SB3's
            ``callback_after_eval``: its ``parent`` is the evaluation, with
            ``last_mean_reward``; returning False stops the session early, as above).

    Raises:
        exo_rl.training.run_folder.TrainingError: the folder is in use, holds another run,
            cannot be created, or a file of it is damaged
            (:class:`~exo_rl.training.run_folder.DamagedArtefact`).
    """
    run_dir = Path(run_dir)
    make_run_folder(run_dir)
    command = command_text(argv)
    with RunLock(run_dir, command):
        session = inspect_for_training(run_dir, run, resume)
        if session.takes_over:
            log.info("%s holds a start with no checkpoint: training it from step 0", run_dir)
        if run.distill.teacher is not None:
            return distill_session(run, run_dir, session, command)
        return _train_session(run, run_dir, session, command, callbacks, after_evaluation)


def _train_session(
    run: RunConfig,
    run_dir: Path,
    session: Session,
    command: str,
    callbacks: Sequence[BaseCallback],
    after_evaluation: BaseCallback | None,
) -> TrainResult:
    """One session of :func:`train`, in a folder it holds the lock of."""
    t, checkpoint = run.train, session.checkpoint
    resumed_at = 0 if checkpoint is None else checkpoint.steps
    if checkpoint is not None:
        for path in (run_dir / LOGS / PROGRESS_FILE, *(run_dir / MONITOR).glob("*.csv")):
            drop_partial_line(path)
    set_random_seed(t.seed)
    seed = t.session_seed(None if checkpoint is None else checkpoint.steps)
    train_venv = vec_env_for(
        run, t.n_envs, seed, run_dir / MONITOR, append_monitor=checkpoint is not None
    )
    eval_venv = normalized(run, vec_env_for(run, 1, t.periodic_eval_seed), training=False)
    torch_threads = torch.get_num_threads()  # TorchThreads changes them per phase
    try:
        agent, venv = session_agent(run, run_dir, checkpoint, train_venv)
        venv.training, venv.norm_reward = True, t.normalize_reward
        begin_session(run_dir, run, session, command)
        agent.set_logger(session_logger(run_dir / LOGS, resume=checkpoint is not None))
        best, best_stats = saved_pair(run_dir, "best")
        evaluation = KeptEvaluations(
            eval_venv,
            run_dir / LOGS,
            resumed_at,
            t.n_envs,
            callback_on_new_best=SaveBest(best, best_stats),
            callback_after_eval=after_evaluation,
            n_eval_episodes=t.eval_episodes,
            eval_freq=max(t.eval_every_steps // t.n_envs, 1),
            deterministic=True,
            verbose=0,
        )
        clock = TrainingClock(run_dir, resumed=checkpoint is not None)
        checkpoints = CheckpointEvery(run_dir / CHECKPOINTS, t.checkpoint_every_steps, clock)
        threads = TorchThreads(t.update_threads or available_cores())
        own = [evaluation, checkpoints, RewardTermLogger(), threads]
        if t.critic_warmup_steps:
            own.append(CriticWarmup(t.critic_warmup_steps))
        remaining = t.total_timesteps - agent.num_timesteps
        if remaining > 0:
            agent.learn(
                total_timesteps=remaining,
                # The evaluation first: a kill between the two repeats it on resume, rather
                # than losing the evaluation at the checkpoint's step.
                callback=CallbackList([*own, *callbacks]),
                reset_num_timesteps=checkpoint is None,
                progress_bar=t.progress_bar,
            )
        final = save_final(run_dir, agent, venv, trained=remaining > 0)
        clock(agent.num_timesteps, finished=True)
    finally:
        torch.set_num_threads(torch_threads)
        train_venv.close()
        eval_venv.close()
    steps = agent.num_timesteps
    return TrainResult(run_dir, steps, steps - resumed_at, final, best if best.exists() else None)
