"""The wearer as the device models it: the config's centre at the settings a clinician enters.

The fitting is what a device is told (stature, mass, the stride time set); its model of the
wearer is the config's centre (its first anthropometric table and sex) at those values, never
the episode's drawn body. The analytic baselines' feedforward, the device's reference gait and
its phase estimator's prior are all built from this one model.
"""

from __future__ import annotations

from exo_rl.config.draw import centre_env, require_fixed
from exo_rl.config.env import EnvConfig
from exo_rl.config.section import fixed_number
from exo_rl.sim.plan import reference_gait

# A fitting's values as a cache key: stature, mass and stride time, rounded far below any
# difference a device could enter (the observation is float32).
Fitting = tuple[float, float, float]
FITTING_DECIMALS = 4


def device_env(env_cfg: EnvConfig, fitting: Fitting | None) -> EnvConfig:
    """The wearer as the device models it: ``env_cfg``'s centre at the entered fitting.

    The device knows what the clinician enters (stature, mass, the stride time set), not the
    body's segment table: its model is the config's centre (its first table and sex,
    :func:`exo_rl.config.draw.centre_env`) at that stature, mass and stride time. Without a
    fitting (an observation without one), ``env_cfg`` itself, which must then be fixed.
    """
    centre = centre_env(env_cfg)
    if fitting is None:
        require_fixed(env_cfg, "a device model of a wearer without a fitting")
        return centre
    if fitting == episode_fitting(centre):  # the centre's own wearer, exactly
        return centre
    height, mass, stride = fitting
    wearer = centre.wearer.model_copy(update={"height_m": height, "mass_kg": mass})
    gait = centre.gait.model_copy(update={"stride_time_s": stride})
    return centre.model_copy(update={"wearer": wearer, "gait": gait})


def episode_fitting(episode: EnvConfig) -> Fitting:
    """The fitting one episode's config shows (as its observation rounds it)."""
    w = episode.wearer
    return (
        round(fixed_number(w.height_m, "wearer.height_m"), FITTING_DECIMALS),
        round(fixed_number(w.mass_kg, "wearer.mass_kg"), FITTING_DECIMALS),
        round(reference_gait(episode).period_s, FITTING_DECIMALS),
    )
