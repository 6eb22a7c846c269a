"""The typed run configuration: the environment plus PPO, training, baselines and evaluation.

:class:`RunConfig` is what ``train.py`` and ``evaluate.py`` receive, built from YAML by
:func:`exo_rl.config.loader.load_run_config`. Like :mod:`exo_rl.config.env`, every section is a
frozen pydantic model with strict keys; ranges are checked per field and the rules that tie
sections together (rollout size against minibatch size, evaluation seeds against training
seeds) in :class:`RunConfig`'s validator, so a run never starts from a configuration that
stable-baselines3 or the environment would reject later.

Step counts (``total_timesteps``, ``checkpoint_every_steps``, ...) are environment steps summed
over the vectorised environments, as stable-baselines3 counts ``num_timesteps``.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from exo_rl.config.baselines import BASELINE_NAMES, BaselineName, BaselinesConfig
from exo_rl.config.distill import DistillConfig
from exo_rl.config.env import EnvConfig
from exo_rl.config.section import Count, Section, whole_multiple
from exo_rl.config.sizing import SizingConfig

# Largest seed numpy accepts (np.random.seed takes 32-bit unsigned integers).
_MAX_SEED = 2**32 - 1

# The seeds of training besides its envs' (train.seed + i): the periodic evaluations' env, and
# the envs of a resumed session, placed apart so that no two roles share a seed.
EVAL_SEED_OFFSET = 10_000
RESUME_SEED_OFFSET = 20_000
# Keys of how a run executes, not of what it trains (the same trajectories, or the same
# algorithm on other threads): a resumed session may set them differently from its run.
EXECUTION_KEYS = (
    "train.vec_env",
    "train.vec_env_threads",
    "train.update_threads",
    "train.progress_bar",
)

# Sizes a laptop can allocate: the rollout buffer holds this many steps at most, a network
# this many units per layer and layers.
_MAX_ROLLOUT_STEPS = 2**20
_MAX_WIDTH = 4096
_MAX_LAYERS = 16
_MAX_PROCESSES = 64  # subproc envs: each a Python process with MuJoCo and the compiled step
_MAX_THREADS = 64  # threads envs: more threads than cores only add switching


class PPOConfig(Section):
    """Hyperparameters of stable-baselines3's PPO (names as its keyword arguments)."""

    learning_rate: float = Field(3e-4, gt=0.0, le=1.0, description="Adam step size")
    n_steps: Count = Field(
        1024,
        ge=1,
        le=_MAX_ROLLOUT_STEPS,
        description="steps collected per environment and rollout (per env)",
    )
    batch_size: Count = Field(
        512,
        ge=2,
        le=_MAX_ROLLOUT_STEPS,
        description="minibatch size, steps (SB3 requires > 1 to normalise advantages)",
    )
    n_epochs: Count = Field(10, ge=1, le=1000, description="passes over each rollout")
    gamma: float = Field(0.99, ge=0.0, le=1.0, description="discount")
    gae_lambda: float = Field(0.95, ge=0.0, le=1.0, description="GAE bias/variance trade-off")
    clip_range: float = Field(0.2, gt=0.0, le=1.0, description="PPO ratio clip, dimensionless")
    ent_coef: float = Field(0.0, ge=0.0, le=1.0, description="entropy bonus weight")
    vf_coef: float = Field(0.5, ge=0.0, le=100.0, description="value loss weight")
    max_grad_norm: float = Field(
        0.5, gt=0.0, le=1e3, description="gradient clipping, global L2 norm"
    )
    target_kl: float | None = Field(
        None,
        gt=0.0,
        le=10.0,
        description="stop an update's epochs early above this KL divergence; None: never",
    )
    net_arch: tuple[Annotated[Count, Field(ge=1, le=_MAX_WIDTH)], ...] = Field(
        (128, 128),
        min_length=1,
        max_length=_MAX_LAYERS,
        description="hidden layer widths of the policy and of the value network",
    )
    activation: Literal["tanh", "relu"] = Field("tanh", description="hidden layer activation")
    log_std_init: float = Field(
        -2.5,
        ge=-10.0,
        le=2.0,
        description="initial log standard deviation of the Gaussian policy, in normalised "
        "action units (actions lie in [-1, 1]; -2.5 gives a std of 0.082)",
    )
    use_sde: bool = Field(False, description="state-dependent exploration (gSDE)")


class TrainConfig(Section):
    """How training runs (budget, vectorisation, normalisation, checkpoints)."""

    total_timesteps: Count = Field(
        6_000_000, ge=1, le=10**10, description="training budget, environment steps over all envs"
    )
    n_envs: Count = Field(8, ge=1, le=256, description="parallel environments")
    vec_env: Literal["dummy", "subproc", "threads"] = Field(
        "threads",
        description="dummy: environments in this process, one after another; subproc: one "
        "process each; threads: in this process, stepped on a pool of threads "
        "(exo_rl.training.threaded_vec_env)",
    )
    vec_env_threads: Count | None = Field(
        None,
        ge=1,
        le=_MAX_THREADS,
        description="threads stepping the envs with vec_env 'threads' (at most one per env); "
        "None: as many as the cores this process may use",
    )
    seed: Count = Field(
        0,
        ge=0,
        le=_MAX_SEED,
        description="seed of PPO and of the training environments (env i gets seed + i; "
        "the seeds training uses: RunConfig.seed_ranges)",
    )
    normalize_observation: bool = Field(True, description="running mean/std of observations")
    normalize_reward: bool = Field(True, description="scale rewards by the return's running std")
    checkpoint_every_steps: Count = Field(
        100_000, ge=1, description="save the model every this many steps (over all envs)"
    )
    eval_every_steps: Count = Field(
        100_000, ge=1, description="evaluate during training every this many steps (all envs)"
    )
    eval_episodes: Count = Field(
        4, ge=1, le=1000, description="episodes per evaluation during training"
    )
    residual: bool = Field(
        True,
        description="True: the policy's action adds to an analytic baseline (residual_base); "
        "False: the policy gives the whole exoskeleton torque",
    )
    residual_base: Literal["lagrange", "lagrange_pd", "phase_profile"] = Field(
        "lagrange_pd",
        description="with residual: the baseline the action adds to: lagrange (the "
        "feedforward of baselines.lagrange) | lagrange_pd (that feedforward plus the PD "
        "feedback of baselines.pd: the tuned baseline, which the policy corrects) | "
        "phase_profile (baselines.profile: the best baseline on the device's view)",
    )
    residual_authority: float = Field(
        1.0,
        gt=0.0,
        le=1.0,
        description="with residual on lagrange_pd or phase_profile: the fraction of the "
        "motors' full command the residual may add to its base (the action is scaled by it), "
        "0-1; 1: all of it",
    )
    residual_pd_scale: float = Field(
        1.0,
        gt=0.0,
        le=1.0,
        description="with residual on lagrange_pd: the fraction of the tuned PD gains "
        "(baselines.pd) in the residual's base, 0-1; 1: the baseline itself (a softer base "
        "leaves the policy to decide where to help: assist as needed)",
    )
    mirror: bool = Field(
        False,
        description="True: the policy sees every episode as if the right leg were the impaired "
        "one (a left-impaired episode with its legs swapped and its phase half a cycle on; "
        "exo_rl.training.mirror), so that one mapping serves both sides; needs "
        "env.observation.fitting (the side is read from it)",
    )
    init_from: str | None = Field(
        None,
        description="run folder whose saved agent this run starts from (fine-tuning: its "
        "networks, exploration noise and observation statistics; this run's own env, reward, "
        "PPO settings and budget after them). It must observe and act as this run does: "
        "the same env.observation, motors and their peak torques, control step, baselines, "
        "residual and mirror keys, observation normalisation, ppo.net_arch and ppo.activation "
        "(exo_rl.training.agent.INIT_KEYS; relative paths from the current directory); null: a "
        "fresh agent",
    )
    init_model: Literal["best", "final"] = Field(
        "best", description="with init_from: which of that run's saved agents to start from"
    )
    critic_warmup_steps: Count = Field(
        0,
        ge=0,
        le=10**10,
        description="with init_from: env steps (over all envs) at the start during which PPO "
        "trains the value network alone, the policy's networks and exploration noise held as "
        "started (a distilled student's value network was never trained: PPO's first "
        "advantages would be noise); 0: none",
    )
    update_threads: Count | None = Field(
        None,
        ge=1,
        le=256,
        description="torch threads of PPO's gradient phase (collection runs torch on one "
        "thread: its batches of n_envs observations are too small to split); None: as many as "
        "the cores this process may use",
    )
    progress_bar: bool = Field(True, description="show a progress bar while training")

    def session_seed(self, resumed_from_steps: int | None = None) -> int:
        """The first seed of a session's training envs (env i gets it + i).

        A fresh run uses ``seed``; a session resumed from the k-th checkpoint (k = its steps
        // ``checkpoint_every_steps``: checkpoints fall at or past each multiple, never two
        past one) uses fresh seeds of its own, ``seed + RESUME_SEED_OFFSET + n_envs * k``, so
        that it does not replay another session's episodes.
        """
        if resumed_from_steps is None:
            return self.seed
        k = max(1, resumed_from_steps // self.checkpoint_every_steps)
        return self.seed + RESUME_SEED_OFFSET + self.n_envs * k

    @model_validator(mode="after")
    def _authority_with_its_base(self) -> TrainConfig:
        if self.residual_authority != 1.0 and self.residual_base == "lagrange":
            raise ValueError(
                f"residual_authority {self.residual_authority} scales a residual on lagrange_pd "
                "or phase_profile (added around the envs): set residual_base: lagrange_pd or "
                "phase_profile (not 'lagrange', which the envs' step adds), or leave it at 1"
            )
        if self.residual_pd_scale != 1.0 and self.residual_base != "lagrange_pd":
            raise ValueError(
                f"residual_pd_scale {self.residual_pd_scale} scales the PD of a residual on "
                f"lagrange_pd: set residual_base: lagrange_pd (not {self.residual_base!r})"
            )
        return self

    @property
    def periodic_eval_seed(self) -> int:
        """The seed of the env of the evaluations during training."""
        return self.seed + EVAL_SEED_OFFSET


class EvaluationConfig(Section):
    """Evaluation after training, on held-out seeds."""

    episodes: Count = Field(8, ge=1, le=10_000, description="episodes per controller")
    seed: Count = Field(
        1000,
        ge=0,
        le=_MAX_SEED,
        description="first evaluation seed (episode k uses seed + k); must not overlap any "
        "seed training uses (RunConfig.seed_ranges)",
    )
    baselines: tuple[BaselineName, ...] = Field(
        BASELINE_NAMES, description="analytic controllers evaluated beside the policy"
    )
    episode_duration_s: float | None = Field(
        None, gt=0.0, le=3600.0, description="episode length, s; None: env.sim's"
    )

    @model_validator(mode="after")
    def _unique_baselines(self) -> EvaluationConfig:
        repeated = sorted({name for name in self.baselines if self.baselines.count(name) > 1})
        if repeated:
            raise ValueError(f"evaluation.baselines lists {', '.join(repeated)} more than once")
        return self


def seed_overlaps(trained: RunConfig, evaluation: EvaluationConfig) -> list[str]:
    """The evaluation's seeds that the training of ``trained`` also uses, one per overlap.

    A run config checks its own sections; an evaluation of a trained run checks its seeds
    against that run's training (:func:`exo_rl.evaluation.runner.resolve_policies`).
    """
    problems = []
    eval_lo, eval_hi = evaluation.seed, evaluation.seed + evaluation.episodes - 1
    for lo, hi, what in trained.seed_ranges():
        if eval_lo <= hi and lo <= eval_hi:
            problems.append(
                f"evaluation seeds {eval_lo}..{eval_hi} (evaluation.seed, evaluation.episodes) "
                f"overlap the seeds of {what}, {lo}..{hi} (from train.seed, train.n_envs, "
                "train.total_timesteps, train.checkpoint_every_steps): evaluation must use "
                "held-out seeds"
            )
    return problems


class RunConfig(Section):
    """Everything one training and evaluation run needs (and the motor-sizing grid)."""

    name: str = Field(
        "default",
        pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$",
        max_length=64,
        description="run name (part of the run folder name): letters, digits, '_', '-', '.'",
    )
    env: EnvConfig = EnvConfig()
    ppo: PPOConfig = PPOConfig()
    train: TrainConfig = TrainConfig()
    baselines: BaselinesConfig = BaselinesConfig()
    evaluation: EvaluationConfig = EvaluationConfig()
    sizing: SizingConfig = SizingConfig()
    distill: DistillConfig = DistillConfig()

    @model_validator(mode="after")
    def _consistent(self) -> RunConfig:
        problems = [
            *self._rollout_problems(),
            *self._distill_problems(),
            *self._warmup_problems(),
            *self._evaluation_problems(),
        ]
        if problems:
            # One line per rule broken; the loader reports each line as its own problem.
            raise ValueError("\n".join(problems))
        return self

    def _rollout_problems(self) -> list[str]:
        n_steps, n_envs, batch = self.ppo.n_steps, self.train.n_envs, self.ppo.batch_size
        rollout = n_steps * n_envs
        if rollout <= 1:
            return [
                f"ppo.n_steps * train.n_envs ({n_steps} * {n_envs} = {rollout}) must be > 1 "
                "(PPO normalises advantages over the rollout)"
            ]
        if rollout > _MAX_ROLLOUT_STEPS:
            return [
                f"ppo.n_steps * train.n_envs ({n_steps} * {n_envs} = {rollout}) must be <= "
                f"{_MAX_ROLLOUT_STEPS} (the rollout buffer must fit in memory)"
            ]
        if self.train.vec_env == "subproc" and n_envs > _MAX_PROCESSES:
            return [
                f"train.n_envs ({n_envs}) must be <= {_MAX_PROCESSES} with train.vec_env "
                "'subproc' (one process each, a few hundred MB apiece)"
            ]
        if self.train.mirror and not self.env.observation.fitting:
            return [
                "train.mirror needs env.observation.fitting: true (the mirrored view reads the "
                "impaired side from the observation)"
            ]
        if rollout % batch:
            return [
                f"ppo.batch_size ({batch}) must divide ppo.n_steps * train.n_envs "
                f"({n_steps} * {n_envs} = {rollout}) so that every minibatch is full"
            ]
        return []

    def _distill_problems(self) -> list[str]:
        if self.distill.teacher is None:
            return []
        if self.env.observation.mode != "sensors":
            return [
                "distill.teacher teaches a student on the device's view: set "
                f"env.observation.mode: sensors (not {self.env.observation.mode!r})"
            ]
        if self.train.residual and self.train.residual_base == "lagrange":
            return [
                "distill.teacher labels the student's whole command, its residual taken about a "
                "base added around the envs: set train.residual_base: lagrange_pd or "
                "phase_profile (not 'lagrange', which the envs' step adds)"
            ]
        return []

    def _warmup_problems(self) -> list[str]:
        t = self.train
        warmup = t.critic_warmup_steps
        if not warmup:
            return []
        if self.distill.teacher is not None:
            return [
                f"train.critic_warmup_steps ({warmup}) warms PPO's value network; DAgger "
                "(distill.teacher) fits the policy alone: leave it at 0, or set "
                "distill.teacher: null to fine-tune by PPO"
            ]
        if t.init_from is None:
            return [
                f"train.critic_warmup_steps ({warmup}) warms the value network of an agent "
                "started from another run's: set train.init_from, or leave it at 0"
            ]
        if warmup >= t.total_timesteps:
            return [
                f"train.critic_warmup_steps ({warmup}) must be below train.total_timesteps "
                f"({t.total_timesteps}): the policy would never train"
            ]
        return []

    def _evaluation_problems(self) -> list[str]:
        problems = []
        if self.env.observation.mode == "sensors" and self.baselines.phase != "estimated":
            problems.append(
                "env.observation.mode 'sensors' shows the device's estimated phase only: set "
                f"baselines.phase: estimated (not {self.baselines.phase!r})"
            )
        duration = self.evaluation.episode_duration_s
        control_dt = self.env.sim.control_dt_s
        if duration is not None and not whole_multiple(duration, control_dt):
            problems.append(
                f"evaluation.episode_duration_s ({duration}) must be a whole multiple of "
                f"env.sim.control_dt_s ({control_dt})"
            )
        problems += seed_overlaps(self, self.evaluation)
        ranges = self.seed_ranges()
        eval_hi = self.evaluation.seed + self.evaluation.episodes - 1
        highest = max(hi for _, hi, _ in ranges)
        if highest > _MAX_SEED:
            problems.append(
                f"train.seed ({self.train.seed}) leaves training seeds up to {highest}, above "
                f"{_MAX_SEED} (the largest seed numpy takes): lower train.seed, or fewer "
                "checkpoints (train.checkpoint_every_steps)"
            )
        if eval_hi > _MAX_SEED:
            problems.append(
                f"evaluation seeds reach {eval_hi} (evaluation.seed + evaluation.episodes - 1), "
                f"above {_MAX_SEED} (the largest seed numpy takes)"
            )
        return problems

    def seed_ranges(self) -> tuple[tuple[int, int, str], ...]:
        """Every seed training may use: (first, last, what), inclusive ranges.

        The last checkpoint may lie up to a rollout past the budget (PPO finishes its rollouts).
        """
        t = self.train
        checkpoints = (t.total_timesteps + self.rollout_steps) // t.checkpoint_every_steps
        first_resume = t.session_seed(t.checkpoint_every_steps)
        return (
            (t.seed, t.seed + t.n_envs - 1, "the training envs"),
            (t.periodic_eval_seed, t.periodic_eval_seed, "the evaluations during training"),
            (
                first_resume,
                first_resume + t.n_envs * checkpoints - 1,
                "the envs of resumed sessions",
            ),
        )

    @property
    def rollout_steps(self) -> int:
        """Steps per PPO rollout over all environments (``ppo.n_steps * train.n_envs``)."""
        return self.ppo.n_steps * self.train.n_envs
