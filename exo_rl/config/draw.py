"""Conditions drawn per episode: the wearer, the support, the stride and the actuator.

A config's wearer (stature, mass or body-mass index, sex, anthropometric table), its support
(mode, body-weight support), its stride time and its actuator (latency, motor lag, drive
friction, slew-rate limit: domain randomisation of the device) each hold a fixed value or
what an episode draws from: a range [lo, hi] (uniform) or a list of choices (equally
likely). The impairment has its own draw (:func:`exo_rl.body.impairment.sample_impairment`).
:func:`draw_env` turns a config into the fixed config of one episode, which is what the
model, the reference gait and the analytic baselines are built from; a config that draws
nothing is returned as it is, and draws nothing from the generator, so a fixed config's
episodes are what they were before draws existed (the actuator's keys come last: a config
that does not draw them draws everything else as before).

Pure config and numpy: no model is built here.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from exo_rl.config.env import EnvConfig
from exo_rl.config.section import Drawn, drawn_bounds

# The drawn keys, (section, key), in the order an episode draws them.
DRAWN_NUMBERS = (
    ("wearer", "height_m"),
    ("wearer", "mass_kg"),
    ("wearer", "bmi_kg_m2"),
    ("support", "body_weight_support"),
    ("gait", "stride_time_s"),
    ("wearer", "thigh_length_scale"),  # last: a config that fixes them draws as before
    ("wearer", "shank_length_scale"),
)
# The actuator's drawn keys: drawn last in an episode (:func:`draw_actuator`), after its
# impairment, phase and strides, so that a config that draws them walks the same episodes as
# one that does not (the device differs, not the wearer).
ACTUATOR_NUMBERS = (
    ("exo", "latency_s"),
    ("exo", "motor_time_constant_s"),
    ("exo", "joint_friction_nm"),
    ("exo", "torque_rate_limit_nm_per_s"),
    ("exo", "command_noise"),
)
DRAWN_CHOICES = (("wearer", "sex"), ("wearer", "table"), ("support", "mode"))
# What a drawn number is rounded to: the resolution a clinic enters and sets it with (a
# stature in mm, a mass in 100 g, the harness in 1 % of body weight, a stride in ms). The
# fitting the observation shows (float32) then names the same wearer as the config.
RESOLUTION = {
    "height_m": 1e-3,
    "mass_kg": 0.1,
    "bmi_kg_m2": 0.1,
    "body_weight_support": 0.01,
    "stride_time_s": 1e-3,
    "thigh_length_scale": 1e-3,  # a segment in about 0.4 mm
    "shank_length_scale": 1e-3,
    "latency_s": 1e-4,  # the actuator's: finer than a physics step, which the env rounds to
    "motor_time_constant_s": 1e-4,
    "joint_friction_nm": 1e-3,
    "torque_rate_limit_nm_per_s": 1.0,
    "command_noise": 1e-3,
}


def _value(cfg: EnvConfig, section: str, key: str) -> Any:
    return getattr(getattr(cfg, section), key)


def _draws(value: object) -> bool:
    """Whether a fixed value or a range / list of choices varies from episode to episode."""
    if isinstance(value, tuple):
        return len(set(value)) > 1 if isinstance(value[0], str) else value[0] != value[1]
    return False


def drawn_keys(cfg: EnvConfig) -> tuple[str, ...]:
    """The dotted keys (``wearer.height_m``, ...) that vary per episode, impairment included."""
    keys = [
        f"{section}.{key}"
        for section, key in (*DRAWN_NUMBERS, *DRAWN_CHOICES, *ACTUATOR_NUMBERS)
        if _draws(_value(cfg, section, key))
    ]
    imp = cfg.impairment
    if imp.side == "random":
        keys.append("impairment.side")
    for joint in ("hip", "knee", "ankle"):
        j = getattr(imp, joint)
        for key in ("strength", "spasticity_nm_s_per_rad"):
            if _draws(getattr(j, key)):
                keys.append(f"impairment.{joint}.{key}")
        if j.rom_deg is not None and any(_draws(b) for b in j.rom_deg):
            keys.append(f"impairment.{joint}.rom_deg")
    return tuple(keys)


def _unfixed(cfg: EnvConfig) -> list[str]:
    """The keys that hold a range or choices, and a mass given by body-mass index."""
    keys = [
        f"{s}.{k}"
        for s, k in (*DRAWN_NUMBERS, *DRAWN_CHOICES, *ACTUATOR_NUMBERS)
        if isinstance(_value(cfg, s, k), tuple)
    ]
    return keys + (["wearer.bmi_kg_m2"] if cfg.wearer.bmi_kg_m2 is not None and not keys else [])


def is_fixed(cfg: EnvConfig) -> bool:
    """Whether ``cfg``'s body, support and stride are one episode's (the impairment may draw)."""
    return not _unfixed(cfg)


def require_fixed(cfg: EnvConfig, what: str) -> None:
    """Raises ValueError if ``cfg`` still draws its body, support or stride (:func:`draw_env`)."""
    unfixed = _unfixed(cfg)
    if unfixed:
        raise ValueError(
            f"{what} needs one episode's config, but {', '.join(unfixed)} still draw (a range, "
            "choices, or a mass by body-mass index): draw one with "
            "exo_rl.config.draw.draw_env (or centre_env)"
        )


def _drawn_number(
    value: Drawn | None, rng: np.random.Generator | None, resolution: float
) -> float | None:
    """A fixed value as it is; a range's draw (its midpoint without a generator), rounded."""
    if value is None or isinstance(value, float | int):
        return value
    lo, hi = value
    if lo == hi:
        return float(lo)
    x = (lo + hi) / 2.0 if rng is None else rng.uniform(lo, hi)
    return float(min(max(round(x / resolution) * resolution, lo), hi))


def _drawn_choice(value: Any, rng: np.random.Generator | None) -> Any:
    if not isinstance(value, tuple):
        return value
    return value[0] if rng is None or len(value) == 1 else value[int(rng.integers(len(value)))]


def _fixed_body(cfg: EnvConfig, rng: np.random.Generator | None) -> EnvConfig:
    """``cfg`` with its wearer, support and stride drawn (the actuator's keys as they are)."""
    keys = (*DRAWN_NUMBERS, *DRAWN_CHOICES)
    if not any(isinstance(_value(cfg, s, k), tuple) for s, k in keys) and (
        cfg.wearer.bmi_kg_m2 is None
    ):
        return cfg
    updates: dict[str, dict[str, Any]] = {"wearer": {}, "support": {}, "gait": {}}
    for section, key in DRAWN_NUMBERS:
        updates[section][key] = _drawn_number(_value(cfg, section, key), rng, RESOLUTION[key])
    for section, key in DRAWN_CHOICES:
        updates[section][key] = _drawn_choice(_value(cfg, section, key), rng)
    wearer = updates["wearer"]
    if wearer["bmi_kg_m2"] is not None:  # the mass the index gives at the drawn stature
        mass = round(wearer["bmi_kg_m2"] * wearer["height_m"] ** 2 / RESOLUTION["mass_kg"])
        wearer["mass_kg"], wearer["bmi_kg_m2"] = mass * RESOLUTION["mass_kg"], None
    sections = {
        name: getattr(cfg, name).model_copy(update=values) for name, values in updates.items()
    }
    return cfg.model_copy(update=sections)


def _fixed_actuator(cfg: EnvConfig, rng: np.random.Generator | None) -> EnvConfig:
    """``cfg`` with its actuator's keys drawn."""
    if not any(isinstance(_value(cfg, s, k), tuple) for s, k in ACTUATOR_NUMBERS):
        return cfg
    values = {
        key: _drawn_number(_value(cfg, section, key), rng, RESOLUTION[key])
        for section, key in ACTUATOR_NUMBERS
    }
    return cfg.model_copy(update={"exo": cfg.exo.model_copy(update=values)})


def draw_env(cfg: EnvConfig, rng: np.random.Generator, actuator: bool = True) -> EnvConfig:
    """One episode's config: each range drawn uniformly, each list of choices uniformly.

    A drawn number is rounded to its :data:`RESOLUTION` (and kept inside its range).
    The numbers are drawn in the order of :data:`DRAWN_NUMBERS`, then the choices in that of
    :data:`DRAWN_CHOICES`; a fixed key draws nothing. A body-mass index becomes the mass it
    gives at the drawn stature (``bmi_kg_m2`` is then None). The impairment keeps its ranges
    (drawn by :func:`exo_rl.body.impairment.sample_impairment`). The actuator's keys
    (:data:`ACTUATOR_NUMBERS`) come last, unless ``actuator`` is False: then they stay as
    they are, for :func:`draw_actuator` to draw after the episode's other draws (the env's
    order).
    """
    body = _fixed_body(cfg, rng)
    return _fixed_actuator(body, rng) if actuator else body


def draw_actuator(cfg: EnvConfig, rng: np.random.Generator) -> EnvConfig:
    """``cfg`` with the actuator's ranges drawn (latency, lag, friction, slew, noise)."""
    return _fixed_actuator(cfg, rng)


def centre_env(cfg: EnvConfig) -> EnvConfig:
    """The config at the centre of its draws: each range's midpoint, each list's first choice.

    What a single model stands for where one is needed before any episode (the spaces, the
    checks of a nominal wearer).
    """
    return _fixed_actuator(_fixed_body(cfg, None), None)


def drawn_range(cfg: EnvConfig, dotted: str) -> tuple[Any, ...]:
    """What ``cfg`` draws for a dotted key: (lo, hi) of a number, the choices of a choice.

    A fixed value gives itself once; a mass given by body-mass index gives the range of
    masses over the stature's range.
    """
    section, key = dotted.split(".", 1)
    if dotted == "wearer.mass_kg" and cfg.wearer.bmi_kg_m2 is not None:
        (h_lo, h_hi), (b_lo, b_hi) = (
            drawn_bounds(cfg.wearer.height_m),
            drawn_bounds(cfg.wearer.bmi_kg_m2),
        )
        return (b_lo * h_lo**2, b_hi * h_hi**2)
    value = _value(cfg, section, key)
    if (section, key) in DRAWN_CHOICES:
        return value if isinstance(value, tuple) else (value,)
    if value is None:
        return (None,)
    return drawn_bounds(value)


def inside(value: Any, allowed: tuple[Any, ...]) -> bool:
    """Whether ``value`` (a number or a choice) lies in what :func:`drawn_range` gave."""
    if isinstance(value, str) or (allowed and isinstance(allowed[0], str)):
        return value in allowed
    if value is None or allowed[0] is None:
        return value is allowed[0]
    lo, hi = allowed[0], allowed[-1]
    return bool(lo - 1e-9 <= value <= hi + 1e-9) and math.isfinite(value)
