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
"""

from __future__ import annotations

from typing import Literal

EnvVersion = Literal[0, 1, 2]
LATEST_VERSION: EnvVersion = 2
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
        ("reward", "limit_headroom"): 0.0,
        ("support", "implied_speed"): "heel_strike_to_toe_off",
    },
    1: {("support", "implied_speed"): "heel_strike_to_toe_off"},
    2: {},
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
}
