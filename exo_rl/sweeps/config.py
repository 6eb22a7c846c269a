"""The typed sweep configuration: a base run, a search space, the objective, sampler and pruner.

A sweep config is YAML read by the run config's loader (:func:`exo_rl.config.loader.load_config`:
``extends``, ``--set``, "did you mean", one line per problem naming file, key and value)::

    name: ppo                         # the study's name (and its folders')
    base:
      config: ../base.yaml            # the run config every trial starts from (relative to
      set: [train.total_timesteps=3e5]  # this file), and overrides applied to it first
    trial: train                      # train: PPO trains, then is evaluated; evaluate: the
                                      # analytic baseline objective.policy is evaluated only
    space:                            # dotted keys of the run config
      ppo.learning_rate: {type: float, low: 1.0e-5, high: 1.0e-3, log: true}
      ppo.n_epochs: {type: int, low: 3, high: 20}
      ppo.activation: {type: categorical, choices: [tanh, relu]}
    objective:
      policy: trained                 # 'trained' or a baseline's name
      metrics:                        # weighted sum of episode-mean metrics (exo_rl.sweeps
        legs.impaired.hip.tracking_rmse_deg: 1.0   # .objective: keys of metrics.json)
        legs.impaired.knee.tracking_rmse_deg: 1.0
      direction: minimize
    constraints:                      # metric: largest feasible episode mean
      exo.fraction_over_limit_any: 0.0
      episode.fell: 0.0
    validation: {seed: 500, episodes: 4}  # the trials' evaluation episodes
    sampler: {type: tpe, seed: 0}     # tpe | random | grid (grid: every parameter categorical)
    pruner: {type: median}            # none | median | successive_halving
    trials: 20                        # trials to complete or prune, over all workers
    timeout_s: null                   # each worker stops starting trials after this
    heartbeat: {interval_s: 10, grace_s: 60, max_retry: 2}

The rules that need the base run config (every key of the space is one of its keys and every
value a valid value, the validation episodes apart from its held-out evaluation seeds) are
checked by :func:`load_sweep`, which reports them in the sweep file's name too.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from pydantic import Field, model_validator

from exo_rl.config.baselines import BASELINE_NAMES
from exo_rl.config.loader import ConfigError, load_config, load_run_config, yaml_text
from exo_rl.config.run import RunConfig
from exo_rl.config.section import Count, Section
from exo_rl.sweeps.objective import unknown_keys

TRAINED = "trained"  # objective.policy of a sweep whose trials train
Scalar = str | int | float | bool | None
# A categorical value: a scalar, or a list (``ppo.net_arch``), which Optuna sees as its YAML text.
Choice = Scalar | tuple[Scalar, ...]


class BaseRun(Section):
    """The run config every trial starts from."""

    config: str = Field(min_length=1, description="run config YAML, relative to the sweep file")
    set: tuple[str, ...] = Field((), description="dotted.key=value overrides applied first")


class Param(Section):
    """One dimension of the search space (Optuna's suggest_float / _int / _categorical)."""

    type: Literal["float", "int", "categorical"]
    low: float | None = Field(None, description="least value (float, int)")
    high: float | None = Field(None, description="greatest value (float, int), inclusive")
    log: bool = Field(False, description="sample on a log scale (float, int; low > 0)")
    step: float | None = Field(None, gt=0.0, description="discretisation step (not with log)")
    choices: tuple[Choice, ...] | None = Field(None, description="values (categorical)")

    @model_validator(mode="after")
    def _consistent(self) -> Param:
        if self.type == "categorical":
            self._check_choices()
            return self
        if self.choices is not None:
            raise ValueError(f"choices are for type 'categorical', not {self.type!r}")
        if self.low is None or self.high is None:
            raise ValueError(f"type {self.type!r} needs low and high")
        if not self.high > self.low:
            raise ValueError(
                f"high must be > low (got low {self.low:g}, high {self.high:g}): the range is empty"
            )
        if self.log and self.low <= 0.0:
            raise ValueError(
                f"low must be > 0 with log: true, got {self.low:g} (a log range cannot reach 0)"
            )
        if self.log and self.step is not None:
            raise ValueError("step cannot be combined with log: true (Optuna samples either)")
        if self.type == "int":
            for name, value in (("low", self.low), ("high", self.high), ("step", self.step)):
                if value is not None and not float(value).is_integer():
                    raise ValueError(f"{name} must be a whole number for type 'int', got {value}")
        return self

    def _check_choices(self) -> None:
        if self.choices is None or not self.choices:
            raise ValueError("choices must list at least one value for type 'categorical'")
        if len(set(map(repr, self.choices))) != len(self.choices):
            raise ValueError(f"choices lists a value more than once: {list(self.choices)}")
        if self.low is not None or self.high is not None or self.log or self.step:
            raise ValueError("low, high, log and step are for types 'float' and 'int'")

    def values(self) -> tuple[Choice, ...]:
        """Values that probe the run config's check: the bounds, or every choice."""
        if self.type == "categorical":
            assert self.choices is not None
            return self.choices
        return self.bounds()

    def labels(self) -> list[Scalar]:
        """The choices as Optuna stores them: scalars as they are, lists as their YAML text."""
        assert self.choices is not None
        return [yaml_text(c) if isinstance(c, tuple) else c for c in self.choices]

    def bounds(self) -> tuple[float, float]:
        """(low, high), ints for type 'int'."""
        assert self.low is not None and self.high is not None
        cast = int if self.type == "int" else float
        return (cast(self.low), cast(self.high))


class Objective(Section):
    """What a trial is scored by: a weighted sum of metric means of one policy."""

    policy: str = Field(TRAINED, description="'trained' (trial: train) or a baseline's name")
    metrics: dict[str, float] = Field(
        {"legs.impaired.hip.tracking_rmse_deg": 1.0, "legs.impaired.knee.tracking_rmse_deg": 1.0},
        min_length=1,
        description="metric key: weight (exo_rl.sweeps.objective)",
    )
    direction: Literal["minimize", "maximize"] = "minimize"

    @model_validator(mode="after")
    def _known(self) -> Objective:
        problems = unknown_keys(list(self.metrics))
        if problems:
            raise ValueError("metrics " + "; ".join(problems))
        if self.policy != TRAINED and self.policy not in BASELINE_NAMES:
            raise ValueError(
                f"policy must be {TRAINED!r} or one of {', '.join(BASELINE_NAMES)}, "
                f"got {self.policy!r}"
            )
        return self


class Validation(Section):
    """The episodes every trial is evaluated on (not the base config's held-out ones)."""

    seed: Count = Field(500, ge=0, description="first episode's seed")
    episodes: Count = Field(4, ge=1, le=1000, description="episodes per trial")
    episode_duration_s: float | None = Field(
        None, gt=0.0, le=3600.0, description="episode length, s; None: the run config's"
    )


class Sampler(Section):
    """Optuna's sampler."""

    type: Literal["tpe", "random", "grid"] = "tpe"
    seed: Count | None = Field(0, ge=0, description="the sampler's seed; None: random")
    n_startup_trials: Count = Field(5, ge=0, description="TPE: random trials before it models")


class Pruner(Section):
    """Optuna's pruner, on the evaluations during training (train.eval_every_steps)."""

    type: Literal["none", "median", "successive_halving"] = "none"
    n_startup_trials: Count = Field(3, ge=0, description="median: trials before it prunes")
    n_warmup_steps: Count = Field(0, ge=0, description="median: env steps before it prunes")
    min_resource: Count = Field(1, ge=1, description="successive halving: env steps")
    reduction_factor: Count = Field(3, ge=2, description="successive halving")


class Heartbeat(Section):
    """How a killed worker's trial is found (Optuna's heartbeat) and what happens to it."""

    interval_s: Count = Field(10, ge=1, le=3600, description="a running trial's beat, s")
    grace_s: Count = Field(60, ge=2, le=86400, description="silence after which it failed, s")
    max_retry: Count = Field(2, ge=0, le=100, description="times a failed trial is rerun")

    @model_validator(mode="after")
    def _grace(self) -> Heartbeat:
        if self.grace_s <= self.interval_s:
            raise ValueError(
                f"grace_s must be > interval_s (got {self.grace_s} and {self.interval_s})"
            )
        return self


class SweepConfig(Section):
    """A study: the base run, the space, the objective and how Optuna searches it."""

    name: str = Field(
        pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$", max_length=64, description="the study's name"
    )
    base: BaseRun
    trial: Literal["train", "evaluate"] = "train"
    space: dict[str, Param] = Field(min_length=1, description="dotted run-config key: range")
    objective: Objective = Objective()
    constraints: dict[str, float] = Field(
        {}, description="metric key: largest feasible episode mean"
    )
    validation: Validation = Validation()
    sampler: Sampler = Sampler()
    pruner: Pruner = Pruner()
    trials: Count = Field(20, ge=1, le=100_000, description="trials to complete or prune")
    timeout_s: float | None = Field(None, gt=0.0, description="per worker, s; None: no limit")
    heartbeat: Heartbeat = Heartbeat()

    @model_validator(mode="after")
    def _consistent(self) -> SweepConfig:
        problems = [f"constraints: {p}" for p in unknown_keys(list(self.constraints))]
        if self.trial == "train" and self.objective.policy != TRAINED:
            problems.append(
                f"objective.policy: trial 'train' scores the trained policy ({TRAINED!r}), "
                f"got {self.objective.policy!r}"
            )
        if self.trial == "evaluate" and self.objective.policy == TRAINED:
            problems.append(
                "objective.policy: trial 'evaluate' trains nothing; name the baseline to score"
            )
        if self.trial == "evaluate" and self.pruner.type != "none":
            problems.append(
                "pruner.type: trial 'evaluate' has no evaluations during training; use 'none'"
            )
        if self.sampler.type == "grid":
            odd = [key for key, p in self.space.items() if p.type != "categorical"]
            if odd:
                problems.append(
                    f"sampler.type: 'grid' needs every parameter categorical (the grid is "
                    f"their product); not so: {', '.join(odd)}"
                )
        if problems:
            raise ValueError("\n".join(problems))
        return self

    def grid(self) -> dict[str, list[Scalar]]:
        """The search space as a grid of Optuna's values (sampler 'grid')."""
        return {key: p.labels() for key, p in self.space.items()}


@dataclass(frozen=True)
class Sweep:
    """A loaded sweep: its config, file and the base run config its trials start from."""

    config: SweepConfig
    path: Path
    base_path: Path
    base: RunConfig

    def trial_run(self, params: dict[str, Scalar], execution: tuple[str, ...] = ()) -> RunConfig:
        """The run config of a trial with ``params``, evaluated on the validation episodes."""
        overrides = (*self.overrides(params), *self.validation_overrides(), *execution)
        return load_run_config(self.base_path, overrides)

    def validation_overrides(self) -> tuple[str, ...]:
        """The overrides that evaluate a trial on the sweep's validation episodes."""
        v = self.config.validation
        out: tuple[str, ...] = (f"evaluation.seed={v.seed}", f"evaluation.episodes={v.episodes}")
        if v.episode_duration_s is not None:
            out += (f"evaluation.episode_duration_s={v.episode_duration_s}",)
        return out

    def best_run(self, params: dict[str, Scalar]) -> RunConfig:
        """The run config of ``params`` with the base's own (held-out) evaluation."""
        return load_run_config(self.base_path, self.overrides(params))

    def overrides(self, params: dict[str, Scalar]) -> tuple[str, ...]:
        """The base's overrides, then one per parameter (Optuna's values, in YAML's spelling)."""
        return (*self.config.base.set, *(f"{k}={yaml_text(v)}" for k, v in params.items()))


def load_sweep(
    path: str | os.PathLike[str], overrides: tuple[str, ...] = (), base_set: tuple[str, ...] = ()
) -> Sweep:
    """Loads a sweep config and checks it against its base run config.

    Args:
        path: the sweep's YAML file.
        overrides: ``dotted.key=value`` overrides of the sweep config (``trials=50``).
        base_set: overrides of the base run config, after ``base.set`` (``sweep.py --set``).

    Raises:
        ConfigError: the sweep file, its base run config, or a key or value of the space
            that the run config refuses (each problem named ``space.KEY`` in the sweep file),
            or validation episodes that overlap the base's held-out evaluation seeds.
    """
    source = os.fspath(path)
    config = load_config(source, SweepConfig, overrides)
    if base_set:
        base_run = BaseRun(config=config.base.config, set=(*config.base.set, *base_set))
        config = config.model_copy(update={"base": base_run})
    base_path = Path(source).parent / config.base.config
    if not base_path.is_file():
        raise ConfigError(source, [f"base.config: {config.base.config!r}: file not found"])
    base = load_run_config(base_path, config.base.set)
    problems = []
    for key, param in config.space.items():
        for value in param.values():
            try:
                load_run_config(base_path, (*config.base.set, f"{key}={yaml_text(value)}"))
            except ConfigError as error:
                problems += [f"space.{key}: {line}" for line in error.problems]
                break
    v, held_out = config.validation, base.evaluation
    if v.seed <= held_out.seed + held_out.episodes - 1 and held_out.seed <= v.seed + v.episodes - 1:
        problems.append(
            f"validation.seed: episodes {v.seed}..{v.seed + v.episodes - 1} overlap the base "
            f"config's held-out evaluation seeds {held_out.seed}.."
            f"{held_out.seed + held_out.episodes - 1}: a sweep must not tune on them"
        )
    if problems:
        raise ConfigError(source, problems)
    sweep = Sweep(config, Path(source), base_path, base)
    try:
        sweep.trial_run({})  # the validation episodes against the training seeds
    except ConfigError as error:
        lines = [f"validation: the trials' run config refuses it: {p}" for p in error.problems]
        raise ConfigError(source, lines) from error
    return sweep
