"""Evaluation suites: every policy on every condition of a named list, on the same seeds.

A suite (YAML under ``configs/eval/``, :class:`SuiteConfig`) names its conditions, each a set
of run-config overrides (``env.wearer.height_m: 1.60``) applied after the suite's ``common``
ones, on top of the evaluation's base config (the first run's own, or ``--config``). Every
condition is evaluated with the suite's episodes and seeds, for every run and baseline, in an
env of that condition's config (:func:`run_suite`); :mod:`exo_rl.evaluation.suite_report`
writes the report.

A condition is compared with what the policies were trained on: :func:`training_ranges` gives,
for every key a condition sets that a run draws, the range or choices of its training
distribution, and :func:`outside_training` says whether the condition's value lies outside it.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import Field, field_validator

from exo_rl.config.draw import DRAWN_CHOICES, DRAWN_NUMBERS, centre_env, drawn_range, inside
from exo_rl.config.loader import ConfigError, load_config, load_run_config, yaml_text
from exo_rl.config.run import RunConfig
from exo_rl.config.section import Section
from exo_rl.evaluation.record import EpisodeRecord
from exo_rl.evaluation.runner import resolve_policies, run_policies
from exo_rl.sim.checks import check_env
from exo_rl.sim.plan import reference_gait

# The run-config keys a condition can be compared with a training range on: the drawn
# numbers and choices of the env (exo_rl.config.draw) and the impairment's ranges.
COMPARED_KEYS = (
    *(f"env.{s}.{k}" for s, k in (*DRAWN_NUMBERS, *DRAWN_CHOICES)),
    "env.impairment.side",
    *(
        f"env.impairment.{joint}.{key}"
        for joint in ("hip", "knee", "ankle")
        for key in ("strength", "spasticity_nm_s_per_rad")
    ),
)


class Condition(Section):
    """One condition of a suite: what it is, and the run-config overrides that make it."""

    description: str = Field("", max_length=300, description="one line saying what it is")
    set: dict[str, Any] = Field(
        default_factory=dict, description="dotted run-config keys and their values"
    )


class SuiteConfig(Section):
    """An evaluation suite (see the module docstring)."""

    name: str = Field(pattern=r"^[A-Za-z0-9_.-]{1,64}$", description="the suite's name")
    description: str = Field("", max_length=600)
    episodes: int = Field(8, ge=1, le=1000, description="episodes per policy and condition")
    seed: int = Field(1000, ge=0, le=2**31 - 1, description="first seed (episode k: seed + k)")
    common: dict[str, Any] = Field(
        default_factory=dict, description="overrides every condition starts from"
    )
    conditions: dict[str, Condition] = Field(min_length=1, max_length=64)

    @field_validator("conditions")
    @classmethod
    def _names(cls, conditions: dict[str, Condition]) -> dict[str, Condition]:
        for name in conditions:
            if not name.replace("_", "").replace("-", "").isalnum() or len(name) > 40:
                raise ValueError(
                    f"condition name {name!r}: letters, digits, _ and - only (at most 40)"
                )
        return conditions


def overrides_of(mapping: dict[str, Any]) -> list[str]:
    """``key=value`` overrides of a mapping of dotted keys."""
    return [f"{key}={yaml_text(value)}" for key, value in mapping.items()]


@dataclass(frozen=True)
class SuiteCondition:
    """One condition as evaluated: its name, description, config and overrides.

    Attributes:
        overrides: the suite's common overrides with the condition's own.
        own: the condition's own (its ``set``).
    """

    name: str
    description: str
    run: RunConfig
    overrides: dict[str, Any]
    own: dict[str, Any]


def load_suite(
    path: str | os.PathLike[str],
    base: str | os.PathLike[str],
    base_set: Sequence[str] = (),
    suite_set: Sequence[str] = (),
) -> tuple[SuiteConfig, list[SuiteCondition]]:
    """Loads a suite and the run config of each condition on the base config ``base``.

    Each condition's config is ``base`` with ``base_set``, the suite's ``common``, then the
    condition's ``set``, with the suite's seeds and episodes; it is checked like an
    evaluation's (the wearer fits the exoskeleton, the step holds the model). ``suite_set``
    overrides the suite's own keys (``episodes=4``).

    Raises:
        ConfigError: naming the suite file and ``conditions.NAME.set.KEY`` (or ``common.KEY``)
            for an override the run config refuses.
    """
    source = os.fspath(path)
    suite = load_config(source, SuiteConfig, suite_set)
    conditions, problems = [], []
    seeds = [f"evaluation.seed={suite.seed}", f"evaluation.episodes={suite.episodes}"]
    for name, condition in suite.conditions.items():
        merged = {**suite.common, **condition.set}
        where = {k: f"common.{k}" for k in suite.common} | {
            k: f"conditions.{name}.set.{k}" for k in condition.set
        }
        try:
            run = load_run_config(base, [*base_set, *overrides_of(merged), *seeds])
            check_env(run.env, f"{source} (condition {name})")
        except ConfigError as error:
            for line in error.problems:
                key = line.split(":", 1)[0]
                problems.append(f"{where.get(key, f'conditions.{name}')}: {line}")
            continue
        conditions.append(SuiteCondition(name, condition.description, run, merged, condition.set))
    if problems:
        raise ConfigError(source, problems)
    return suite, conditions


def training_ranges(trained: RunConfig, keys: Sequence[str]) -> dict[str, tuple[Any, ...]]:
    """What ``trained`` draws (or fixes) for each of ``keys`` it can compare."""
    out: dict[str, tuple[Any, ...]] = {}
    for key in keys:
        if key not in COMPARED_KEYS:
            continue
        dotted = key.removeprefix("env.")
        if dotted.startswith("impairment."):
            value: Any = trained.env
            for part in dotted.split("."):
                value = getattr(value, part)
            out[key] = (
                ("left", "right")
                if value == "random"
                else tuple(value if isinstance(value, tuple) else (value,))
            )
        else:
            out[key] = drawn_range(trained.env, dotted)
    return out


def resolved_value(key: str, value: Any, run: RunConfig) -> Any:
    """A condition's value as it acts: a stride time of null is the gait preset's own."""
    if key == "env.gait.stride_time_s" and value is None:
        return round(reference_gait(centre_env(run.env)).period_s, 4)
    return value


def outside_training(value: Any, allowed: tuple[Any, ...]) -> bool:
    """Whether a condition's value (a number, a choice, or a range of them) lies outside."""
    if value == "random":
        value = ("left", "right")
    values = value if isinstance(value, list | tuple) else (value,)
    return not all(inside(v, allowed) for v in values)


def run_suite(
    conditions: Sequence[SuiteCondition], runs: Sequence[str], baselines: Sequence[str]
) -> dict[str, tuple[dict[str, list[EpisodeRecord]], tuple[str, ...]]]:
    """Records every run and baseline on every condition: condition -> (records, notes).

    Raises:
        TrainingError, ValueError: as :func:`exo_rl.evaluation.runner.resolve_policies`.
    """
    out = {}
    for condition in conditions:
        policies = resolve_policies(condition.run, runs, baselines)
        out[condition.name] = (run_policies(condition.run, policies.policies), policies.notes)
    return out


def suite_path(path: str) -> Path:
    """The suite file of ``--suite`` (checked to exist, with a clear error)."""
    suite = Path(path)
    if not suite.is_file():
        raise ConfigError(path, ["file not found"])
    return suite
