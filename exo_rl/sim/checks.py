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

import itertools

from exo_rl.body.anthropometry import wearer_body
from exo_rl.body.exo import (
    ExoskeletonFitError,
    check_fits_exoskeleton,
    fits_exoskeleton,
    fitting_fraction,
    fitting_height_range,
)
from exo_rl.body.impairment import healthy
from exo_rl.config.draw import centre_env, drawn_range
from exo_rl.config.env import EnvConfig, WearerConfig
from exo_rl.config.loader import ConfigError
from exo_rl.sim.builder import ModelBuildError, build_model
from exo_rl.sim.index import ModelIndex
from exo_rl.sim.plan import reference_gait
from exo_rl.sim.stability import gait_stability

# The least fraction of a config's drawn wearers the exoskeleton must fit when it draws the
# segments' proportions (the others are drawn again: exo_rl.body.exo.draw_fitted_env).
MIN_FITTING_FRACTION = 0.5


def _ends(env: EnvConfig, key: str) -> tuple[float, float]:
    drawn = drawn_range(env, key)
    return drawn[0], drawn[-1]


def fit_problems(env: EnvConfig, at: str = "env") -> list[str]:
    """Whether the wearers ``env`` can draw fit the exoskeleton, as problem lines.

    Every dimension Table 1 bounds is proportional to stature for a given table, sex and
    segment proportions, so with fixed proportions the statures ``env.wearer.height_m`` can
    draw fit if both ends of their range fit, for each table and sex it can draw: every draw
    must fit. A config that draws the thigh's or the shank's length scale draws some wearers
    the device does not fit, and draws them again: at least :data:`MIN_FITTING_FRACTION` of
    its draws must fit (:func:`exo_rl.body.exo.fitting_fraction`).

    Args:
        env: the environment's configuration.
        at: the dotted key of ``env`` in the file (``"env"`` in a run configuration).

    Returns:
        One line per table and sex that does not fit, naming ``{at}.wearer.height_m`` (with
        the statures that fit), ``{at}.wearer.thigh_length_scale`` (with the fraction that
        fits) or, when no stature fits that table and sex, ``{at}.wearer.sex``; empty if
        the draws fit.
    """
    lo, hi = _ends(env, "wearer.height_m")
    thigh, shank = _ends(env, "wearer.thigh_length_scale"), _ends(env, "wearer.shank_length_scale")
    drawn = f"{lo}" if lo == hi else f"[{lo}, {hi}]"
    problems = []
    for table in drawn_range(env, "wearer.table"):
        for sex in drawn_range(env, "wearer.sex"):
            if thigh[0] != thigh[1] or shank[0] != shank[1]:
                fraction = fitting_fraction(table, sex, (lo, hi), thigh, shank)
                if fraction < MIN_FITTING_FRACTION:
                    problems.append(
                        f"{at}.wearer.thigh_length_scale: got {list(thigh)}, shank_length_scale "
                        f"{list(shank)}, height_m {drawn}; with {at}.wearer.table {table!r} "
                        f"({sex}) the exoskeleton fits {fraction:.0%} of the wearers drawn "
                        f"(paper Table 1), at least {MIN_FITTING_FRACTION:.0%} must fit: "
                        "narrow the ranges"
                    )
                continue
            try:
                low_m, high_m = fitting_height_range(table, sex, thigh[0], shank[0])
            except ExoskeletonFitError as error:
                problems.append(
                    f"{at}.wearer.sex: got {sex!r}; with {at}.wearer.table {table!r} no "
                    f"stature fits the exoskeleton (paper Table 1: {error}); choose another "
                    "table or sex"
                )
                continue
            for height in sorted({lo, hi}):
                body = WearerConfig(
                    height_m=height,
                    mass_kg=70.0,
                    sex=sex,
                    table=table,
                    thigh_length_scale=thigh[0],
                    shank_length_scale=shank[0],
                )
                try:
                    check_fits_exoskeleton(wearer_body(body))
                except ExoskeletonFitError as error:
                    reason = str(error).split(": ", 1)[-1].split(" (pass check_fit", 1)[0]
                    problems.append(
                        f"{at}.wearer.height_m: got {drawn}; with {at}.wearer.table "
                        f"{table!r} ({sex}) the exoskeleton fits statures "
                        f"{low_m:.3f}-{high_m:.3f} m (paper Table 1: {reason})"
                    )
                    break
    return problems


def corner_envs(env: EnvConfig) -> list[EnvConfig]:
    """One episode's config at each corner of ``env``'s draws.

    Each end of the stature, mass, body-weight-support, stride-time and segment-proportion
    ranges, with each table, sex and support mode ``env`` can draw (a fixed key gives one
    value), the wearers the exoskeleton does not fit left out (they are drawn again); the
    actuator's draws at their centres (they do not change the servos' stiffness).
    """
    exo = centre_env(env).exo
    numbers = [
        sorted(set(drawn_range(env, key)), key=lambda v: -1.0 if v is None else v)
        for key in (
            "wearer.height_m",
            "wearer.mass_kg",
            "support.body_weight_support",
            "gait.stride_time_s",
            "wearer.thigh_length_scale",
            "wearer.shank_length_scale",
        )
    ]
    choices = [drawn_range(env, key) for key in ("wearer.table", "wearer.sex", "support.mode")]
    out = []
    for values in itertools.product(*numbers, *choices):
        height, mass, bws, stride, thigh, shank, table, sex, mode = values
        wearer = WearerConfig(
            height_m=height,
            mass_kg=mass,
            sex=sex,
            table=table,
            thigh_length_scale=thigh,
            shank_length_scale=shank,
        )
        if not fits_exoskeleton(wearer):
            continue
        support = env.support.model_copy(update={"mode": mode, "body_weight_support": bws})
        gait = env.gait.model_copy(update={"stride_time_s": stride})
        update = {"wearer": wearer, "support": support, "gait": gait, "exo": exo}
        out.append(env.model_copy(update=update))
    return out


def stability_problems(env: EnvConfig) -> list[str]:
    """Whether ``env.sim.timestep_s`` holds the model with ``env.sim.integrator``, as lines.

    The model is built for a healthy wearer, whose servos are the stiffest any impairment
    gives (strength scales their gains down), at every corner of the config's draws
    (:func:`corner_envs`): the servos' stiffness grows with the body's mass and inertia.

    Returns:
        One line naming ``env.sim.timestep_s`` and ``env.sim.integrator``, the figures and the
        largest step that would do (:class:`exo_rl.sim.stability.StabilityAssessment`), or a
        line saying MuJoCo could not build the model; empty if the step holds.
    """
    side = "left" if env.impairment.side == "random" else env.impairment.side
    for corner in corner_envs(env):
        try:
            model = build_model(corner, healthy(side))
        except ModelBuildError as error:
            return [f"env: MuJoCo cannot build the model: {error}"]
        assessment = gait_stability(model, ModelIndex.from_model(model), reference_gait(corner))
        if not assessment.stable:
            return [assessment.message]
    return []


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
