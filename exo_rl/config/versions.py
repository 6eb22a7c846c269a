"""The env's versions: which dynamics each ``exo_rl/ExoAssist-v<N>`` has.

:mod:`exo_rl.envs` registers one Gymnasium id per version; a config names its version in
``env.version`` (:class:`exo_rl.config.env.EnvConfig`). The config fields' defaults are the
latest version's; an older version's dynamics differ in the keys of its table, which a
config of that version takes where it does not set them itself. Gymnasium's convention: a
change that can change learning results is a new version, and the old one is kept so that
its results stay reproducible.

- v0: the first version.
- v1: the overground wearer (issue 13): the support synergy's centre of pressure rolls from
  heel to toes and two feet share the weight by the gait's phase, a softer foot contact with a
  heel softer than the forefoot, the knee's servo reference floored before the extension
  stop, a neural feedback delay, and stride-to-stride variability of the wearer's stride time
  and amplitude.
- v2: the treadmill's belt at the speed the stance ankle moves over single support
  (``support.implied_speed``, issue 15): v0 and v1 average it from heel strike to toe off, about
  12 % lower for the trial's gait, and a planted foot the belt carries too slowly leaves every
  controller a stance bias (hip flexed, knee extended) on both legs.
- v3: the motors' full command at the design limits (``exo.hip_peak_torque_nm`` 60 and
  ``knee_peak_torque_nm`` 40 N·m, issue 15): the drive clamps the torque there, as a device's
  current limit does, so that no controller goes over them; v0-v2 scale the action to the
  motors' hardware peaks (80 / 60 N·m) and leave the limits to the reward (v1 and v2 counting
  them from 0.9 of each, ``reward.limit_headroom``).
"""

from __future__ import annotations

from typing import Literal

EnvVersion = Literal[0, 1, 2, 3]
LATEST_VERSION: EnvVersion = 3
# The motors' hardware peaks, v0-v2's action scale (N·m).
_HARDWARE_PEAKS: dict[tuple[str, str], object] = {
    ("exo", "hip_peak_torque_nm"): 80.0,
    ("exo", "knee_peak_torque_nm"): 60.0,
}
# Each older version's defaults: the keys a config of that version takes where it leaves them
# out.
VERSION_DEFAULTS: dict[EnvVersion, dict[tuple[str, str], object]] = {
    0: {
        ("support", "centre_of_pressure"): "sole",
        ("support", "weight_share"): "equal",
        ("sim", "contact_time_constant_s"): 0.005,
        ("sim", "contact_damping_ratio"): 1.0,
        ("sim", "heel_time_constant_s"): None,
        ("neural", "feedback_delay_s"): 0.0,
        ("neural", "knee_floor_deg"): None,
        ("gait", "stride_time_cv"): 0.0,
        ("gait", "amplitude_cv"): 0.0,
        ("observation", "fitting"): False,
        ("support", "implied_speed"): "heel_strike_to_toe_off",
        **_HARDWARE_PEAKS,
    },
    1: {
        ("support", "implied_speed"): "heel_strike_to_toe_off",
        ("reward", "limit_headroom"): 0.1,
        **_HARDWARE_PEAKS,
    },
    2: {("reward", "limit_headroom"): 0.1, **_HARDWARE_PEAKS},
    3: {},
}
# Of those, the keys an older version does not have (a later one added them): fixed at the
# defaults above. The others it had as options (v0: rolling and phase shares, any single
# contact), so its configs may choose them, as its run folders did.
VERSION_FIXED: dict[EnvVersion, tuple[tuple[str, str], ...]] = {
    0: (
        ("sim", "heel_time_constant_s"),
        ("neural", "feedback_delay_s"),
        ("neural", "knee_floor_deg"),
        ("gait", "stride_time_cv"),
        ("gait", "amplitude_cv"),
        ("support", "implied_speed"),
    ),
    1: (("support", "implied_speed"),),
    2: (),
    3: (),
}
# Keys a version gained after run folders of it had been saved (v1 changed while issue 13 was
# open: the soft heel; issue 15 added the fitting and the limits' headroom), with the value
# those folders ran with: a saved config of that version
# that lacks the key takes it (exo_rl.training.run_folder.saved_config).
ADDED_LATER: dict[EnvVersion, dict[tuple[str, str], object]] = {
    0: {},
    1: {
        ("sim", "heel_time_constant_s"): None,
        ("observation", "fitting"): False,
        ("reward", "limit_headroom"): 0.0,
    },
    2: {},
    3: {},
}
# Training keys added after run folders had been saved, with the value those folders ran with:
# a saved config that lacks one takes it (the residual's base was the feedforward until
# issue 15 made feedforward + PD the default).
TRAIN_ADDED_LATER: dict[str, object] = {"residual_base": "lagrange"}


def saved_overrides(data: object) -> tuple[str, ...]:
    """The ``--set`` overrides that load a saved run config (``data``: its YAML) as trained.

    No ``env.version``: v0. A key its version gained later (:data:`ADDED_LATER`), or a
    training key added later (:data:`TRAIN_ADDED_LATER`), that it lacks: the value it ran
    with. Not a mapping: none (the loader reports it).
    """
    if not isinstance(data, dict):
        return ()
    train = data.get("train")
    trained = train if isinstance(train, dict) else {}
    overrides = [f"train.{k}={v}" for k, v in TRAIN_ADDED_LATER.items() if k not in trained]
    env = data.get("env")
    if not isinstance(env, dict):
        return tuple(overrides)
    if "version" not in env:
        return (*overrides, "env.version=0")
    version = env["version"]
    exact = isinstance(version, int) and not isinstance(version, bool)
    added = ADDED_LATER.get(version, {}) if exact else {}  # a bad version: the loader says so
    for (section, key), value in added.items():
        held = env.get(section)
        if not isinstance(held, dict) or key not in held:
            overrides.append(f"env.{section}.{key}={'null' if value is None else value}")
    return tuple(overrides)
