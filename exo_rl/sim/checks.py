"""The rules of a configuration that need the body's or the model's numbers.

:func:`exo_rl.config.loader.load_run_config` checks every rule the configuration decides alone
(types, finite numbers, physical ranges, rules between keys). Two more need what the
configuration turns into, and are checked here, before a run writes anything:

* the wearer fits the exoskeleton: every segment the body tables give the wearer lies in the
  exoskeleton's adjustable ranges (paper Table 1; :func:`exo_rl.body.exo.check_fits_exoskeleton`);
* the simulation step holds the model: the integrator at ``env.sim.timestep_s`` is stable for
  the stiffest modes of the compiled model (:mod:`exo_rl.sim.stability`).

Each problem is one line naming the dotted key, the value and what would do instead, like the
loader's; :func:`check_env` raises them as one :class:`~exo_rl.config.loader.ConfigError`.
"""

from __future__ import annotations

from exo_rl.body.anthropometry import wearer_body
from exo_rl.body.exo import ExoskeletonFitError, check_fits_exoskeleton, fitting_height_range
from exo_rl.body.impairment import healthy
from exo_rl.config.env import EnvConfig
from exo_rl.config.loader import ConfigError
from exo_rl.sim.builder import ModelBuildError, build_model
from exo_rl.sim.index import ModelIndex
from exo_rl.sim.plan import reference_gait
from exo_rl.sim.stability import gait_stability


def fit_problems(env: EnvConfig, at: str = "env") -> list[str]:
    """Whether the wearer of ``env`` fits the exoskeleton, as problem lines (none if it does).

    Args:
        env: the environment's configuration.
        at: the dotted key of ``env`` in the file (``"env"`` in a run configuration).

    Returns:
        One line naming ``{at}.wearer.height_m`` (with the statures that fit) or, when no
        stature fits the wearer's table and sex, ``{at}.wearer.sex``; empty if it fits.
    """
    w = env.wearer
    try:
        low_m, high_m = fitting_height_range(w.table, w.sex)
    except ExoskeletonFitError as error:
        return [
            f"{at}.wearer.sex: got {w.sex!r}; with {at}.wearer.table {w.table!r} no stature "
            f"fits the exoskeleton (paper Table 1: {error}); choose another table or sex"
        ]
    try:
        check_fits_exoskeleton(wearer_body(w))
    except ExoskeletonFitError as error:
        reason = str(error).split(": ", 1)[-1].split(" (pass check_fit", 1)[0]
        return [
            f"{at}.wearer.height_m: got {w.height_m}; with {at}.wearer.table {w.table!r} "
            f"({w.sex}) the exoskeleton fits statures {low_m:.3f}-{high_m:.3f} m "
            f"(paper Table 1: {reason})"
        ]
    return []


def stability_problems(env: EnvConfig) -> list[str]:
    """Whether ``env.sim.timestep_s`` holds the model with ``env.sim.integrator``, as lines.

    The model is built for a healthy wearer, whose servos are the stiffest any impairment
    gives (strength scales their gains down): a step that holds it holds every episode.

    Returns:
        One line naming ``env.sim.timestep_s`` and ``env.sim.integrator``, the figures and the
        largest step that would do (:class:`exo_rl.sim.stability.StabilityAssessment`), or a
        line saying MuJoCo could not build the model; empty if the step holds.
    """
    side = "left" if env.impairment.side == "random" else env.impairment.side
    try:
        model = build_model(env, healthy(side))
    except ModelBuildError as error:
        return [f"env: MuJoCo cannot build the model: {error}"]
    assessment = gait_stability(model, ModelIndex.from_model(model), reference_gait(env))
    return [] if assessment.stable else [assessment.message]


def env_problems(env: EnvConfig, at: str = "env") -> list[str]:
    """Every rule of this module that ``env`` breaks, one line each (see the module docstring).

    The stability is assessed only for a wearer who fits (the model is not built otherwise).
    """
    return fit_problems(env, at) or stability_problems(env)


def check_env(env: EnvConfig, source: str, at: str = "env") -> None:
    """Raises the problems of :func:`env_problems` as one error about ``source``.

    Args:
        env: the environment's configuration.
        source: the file (or command line) it came from, named in the message.
        at: the dotted key of ``env`` in that file.

    Raises:
        ConfigError: naming every rule broken.
    """
    problems = env_problems(env, at)
    if problems:
        raise ConfigError(source, problems)
