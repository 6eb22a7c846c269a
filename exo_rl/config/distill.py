"""Distillation: a student on the device's view taught by a teacher on the simulator's.

The ``distill`` section of a run (:mod:`exo_rl.training.distillation` runs it). With a
``teacher`` set, ``train.py`` trains the run's policy by DAgger (Ross, Gordon & Bagnell 2011,
"A reduction of imitation learning and structured prediction to no-regret online learning",
AISTATS): the student acts in the run's sensor envs, the teacher (a trained run on the
privileged observation) labels every state the student visits with its own command, and the
student is fitted to the labels gathered so far. ``train.total_timesteps`` counts the envs'
steps as in PPO; the periodic evaluations, checkpoints and the run folder are PPO's.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from exo_rl.config.section import Count, Section


class DistillConfig(Section):
    """The teacher and DAgger's schedule (module docstring)."""

    teacher: str | None = Field(
        None,
        description="run folder of the teacher (observation.mode privileged, history_steps 0; "
        "relative paths from the current directory); null: train by PPO",
    )
    teacher_model: Literal["best", "final"] = Field(
        "best", description="which of the teacher's saved agents teaches"
    )
    mixing_steps: Count = Field(
        200_000,
        ge=0,
        le=10**9,
        description="env steps over which the teacher's share of the acting falls linearly "
        "from 1 to 0 (DAgger's beta; after them the student acts alone), over all envs",
    )
    rollout_steps: Count = Field(
        64, ge=1, le=100_000, description="steps per env between two rounds of fitting"
    )
    updates_per_rollout: Count = Field(
        32, ge=1, le=100_000, description="gradient steps of each round of fitting"
    )
    batch_size: Count = Field(
        1024, ge=1, le=1 << 20, description="labelled states per gradient step"
    )
    learning_rate: float = Field(1e-3, gt=0.0, le=1.0, description="Adam step size")
    buffer_steps: Count = Field(
        500_000,
        ge=1,
        le=1 << 24,
        description="labelled states kept for fitting (the newest; DAgger's aggregate)",
    )
