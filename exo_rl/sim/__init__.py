"""The MuJoCo model of the wearer and the exoskeleton.

- :mod:`exo_rl.sim.plan`: every number the model holds, from the config (no simulator).
- :mod:`exo_rl.sim.builder`: the MjSpec built from ``exo_rl/assets/`` and the plan, compiled.
- :mod:`exo_rl.sim.index`: the ids and addresses of a compiled model, by name.
- :mod:`exo_rl.sim.quantities`: the physical values read off a compiled model.
- :mod:`exo_rl.sim.pose`: the state on the reference gait (resets).
- :mod:`exo_rl.sim.stability`: whether the physics step can hold the model's stiffest modes.
- :mod:`exo_rl.sim.checks`: the config rules that need the body's or the model's numbers.
"""
