"""Which policies an evaluation runs, and running them on the same episodes.

A policy is a trained run (a folder written by :func:`exo_rl.training.trainer.train`, optionally
``DIR:best``, ``DIR:final`` or ``DIR:latest``) or an analytic baseline by name
(:func:`exo_rl.control.registry.build_baseline`). All of them act in one evaluation env, built
from the evaluation's run config ``run``, which may describe another wearer, impairment or support
than the runs were trained on; every policy is recorded on the same seeds
(``run.evaluation.seed``, ``run.evaluation.seed + 1``, ...).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from exo_rl.config.env import EnvConfig
from exo_rl.config.impairment import without_impairment
from exo_rl.config.run import RunConfig, seed_overlaps
from exo_rl.control.predictor import Predictor
from exo_rl.control.registry import build_baseline
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.evaluation.record import EpisodeRecord
from exo_rl.evaluation.rollout import record_episodes
from exo_rl.training.logs import training_summary
from exo_rl.training.policy import load_policy
from exo_rl.training.run_folder import CONFIG_FILE, TrainingError
from exo_rl.training.seed_group import is_group, members

SAVED_AGENTS = ("best", "final", "latest")


@dataclass(frozen=True)
class PolicySet:
    """The policies of an evaluation, by display name, and a note on each trained one.

    ``groups``: each seed group's display name -> its members' policy names, by seed
    (:mod:`exo_rl.training.seed_group`); the members are policies of their own too.
    """

    policies: dict[str, Predictor]
    notes: tuple[str, ...]
    groups: dict[str, tuple[str, ...]] = field(default_factory=dict)


def parse_run(spec: str) -> tuple[Path, str]:
    """``DIR`` or ``DIR:best|final|latest`` -> (folder, which saved agent; default "best")."""
    folder, sep, which = spec.rpartition(":")
    if sep and which in SAVED_AGENTS:
        return Path(folder), which
    return Path(spec), "best"


def resolve_folder(spec: str) -> tuple[Path, str]:
    """The run folder and saved agent of a ``--run`` argument, checked to be a run folder.

    Raises:
        TrainingError: no such folder, or one without a run's ``config.yaml``.
    """
    folder, which = parse_run(spec)
    if not folder.is_dir():
        raise TrainingError(f"{folder}: no such run folder")
    if not (folder / CONFIG_FILE).is_file():
        raise TrainingError(
            f"{folder}: not a run folder ({CONFIG_FILE} missing); give a folder train.py wrote"
        )
    return folder, which


def expand_groups(runs: Sequence[str]) -> tuple[list[str], dict[str, list[str]]]:
    """The ``--run`` arguments with each seed group replaced by its members.

    Returns the run arguments and, per group argument, its members' arguments (by seed; a
    ``:which`` suffix applies to every member).
    """
    expanded: list[str] = []
    groups: dict[str, list[str]] = {}
    for spec in runs:
        folder, which = parse_run(spec)
        if is_group(folder):
            suffix = "" if spec == str(folder) else f":{which}"
            groups[spec] = [f"{path}{suffix}" for _, path in members(folder)]
            expanded += groups[spec]
        else:
            expanded.append(spec)
    return expanded, groups


def resolve_policies(run: RunConfig, runs: Sequence[str], baselines: Sequence[str]) -> PolicySet:
    """Loads the runs and builds the baselines for the evaluation env of the run config ``run``.

    A run argument may be a seed group (:mod:`exo_rl.training.seed_group`): each member is
    a policy, named "PPO <group> seed<N>", and the group is kept in ``PolicySet.groups``.

    Raises:
        TrainingError: a run folder that is missing, incomplete, or whose model does not fit
            the evaluation env (observation or action space).
        ValueError: an unknown baseline, or one that cannot act in that env.
    """
    env = ExoAssistEnv(run.env)
    policies: dict[str, Predictor] = {}
    notes = []
    seen: set[tuple[Path, str]] = set()
    expanded, group_specs = expand_groups(runs)
    member_of = {m: g for g, ms in group_specs.items() for m in ms}
    names_of_spec: dict[str, str] = {}
    for spec in expanded:
        folder, which = resolve_folder(spec)
        if (folder.resolve(), which) in seen:
            raise TrainingError(f"{spec}: given twice (the same run and saved agent)")
        seen.add((folder.resolve(), which))
        loaded = load_policy(folder, which, env_cfg=run.env)
        trained_on = loaded.run
        overlaps = seed_overlaps(trained_on, run.evaluation)
        if overlaps:
            raise TrainingError(f"{folder}: {overlaps[0]}; evaluate on other seeds (--seed)")
        suffix = "" if loaded.which == "best" else f" ({loaded.which})"
        group = member_of.get(spec)
        label = folder.name if group is None else f"{parse_run(group)[0].name} {folder.name}"
        name = f"PPO {label}{suffix}"
        if name in policies:  # another folder of that name: the path tells them apart
            name = f"PPO {folder}{suffix}"
        if name in policies:
            raise TrainingError(f"{spec}: evaluates the same saved agent as another --run")
        policies[name] = loaded.policy
        names_of_spec[spec] = name
        summary = training_summary(folder)
        trained = (
            "not finished"
            if summary is None
            else f"{summary['steps']:,} steps in {summary['wall_time_s'] / 60.0:.1f} min"
        )
        t = trained_on.train
        residual = f", a residual on {t.residual_base}" if t.residual else ""
        teacher = trained_on.distill.teacher
        method = "PPO" if teacher is None else f"DAgger from {teacher}"
        if t.init_from is not None:
            method += f", started from {t.init_from}'s {t.init_model} agent"
        fallback = f"; {loaded.note}" if loaded.note else ""
        notes.append(
            f"{name}: trained by {method} on config '{trained_on.name}', {trained}{residual}"
            f"{fallback}"
        )
    for name in baselines:
        policies[name] = build_baseline(name, run.env, env.layout, run.baselines)
    if not policies:
        raise ValueError("nothing to evaluate: give --run and/or baselines")
    groups = {}
    for spec, member_specs in group_specs.items():
        folder, which = parse_run(spec)
        suffix = "" if which == "best" else f" ({which})"
        groups[f"PPO {folder.name}{suffix}"] = tuple(names_of_spec[m] for m in member_specs)
    return PolicySet(policies, tuple(notes), groups)


def evaluation_seeds(run: RunConfig) -> tuple[int, ...]:
    """The evaluation's seeds: ``run.evaluation.seed`` onwards, one per episode."""
    first = run.evaluation.seed
    return tuple(range(first, first + run.evaluation.episodes))


def run_policies(
    run: RunConfig, policies: Mapping[str, Predictor]
) -> dict[str, list[EpisodeRecord]]:
    """Records every policy on the evaluation's seeds (each in a fresh env of ``run.env``)."""
    seeds = evaluation_seeds(run)
    duration = run.evaluation.episode_duration_s
    return {
        name: record_episodes(run.env, policy, seeds, duration) for name, policy in policies.items()
    }


def healthy_reference(run: RunConfig) -> list[EpisodeRecord]:
    """The evaluation's seeds walked by its wearers without the impairment, unassisted.

    The reference the reports set the clinical measures and the wearer's effort beside: the
    same body, support and stride draws, every joint at full strength
    (:func:`exo_rl.config.impairment.without_impairment`), no exoskeleton torque.
    """
    healthy = without_impairment(run.env.impairment)
    env = EnvConfig.model_validate({**run.env.model_dump(), "impairment": healthy.model_dump()})
    return record_episodes(env, None, evaluation_seeds(run), run.evaluation.episode_duration_s)
