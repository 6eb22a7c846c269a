# The OpenSim body's falls taken apart: its own body at 1.72 m (the held-out suite's
# opensim_body), de Leva's segments at its proportions (the thigh 0.907 and the shank 0.958 of
# de Leva's at that stature: the same reference toe clearance, 4.3 mm), and de Leva's own
# (9.3 mm; python -m exo_rl.studies.clearance), each with the held-out suite's `common`
# otherwise (configs/eval/heldout.yaml). A wearer that falls on the second as on the first
# falls for the proportions, not for the body table (README, "The device's view").
#   python evaluate.py --run RUN --suite configs/eval/proportions.yaml --baselines zero
name: proportions
description: The OpenSim body's proportions on de Leva's segments, beside the OpenSim body.
episodes: 32
seed: 2000

common:
  env.wearer.height_m: 1.72
  env.wearer.mass_kg: 70.0
  env.wearer.table: de_leva_1996
  env.wearer.thigh_length_scale: 1.0
  env.wearer.shank_length_scale: 1.0
  env.impairment.side: random
  env.impairment.hip.strength: [0.6, 0.6]
  env.impairment.knee.strength: [0.3, 0.3]
  env.impairment.knee.spasticity_nm_s_per_rad: [0.5, 0.5]
  env.impairment.ankle.strength: [0.3, 0.3]
  env.support.mode: treadmill
  env.support.body_weight_support: 0.3
  env.gait.stride_time_s: null

conditions:
  opensim_body:
    description: OpenSim Gait2354's segments at 1.72 m (the held-out suite's opensim_body)
    set: {env.wearer.table: opensim_gait2354}
  opensim_proportions:
    description: de Leva's segments at the OpenSim body's proportions (thigh 0.907, shank 0.958)
    set: {env.wearer.thigh_length_scale: 0.907, env.wearer.shank_length_scale: 0.958}
  de_leva:
    description: de Leva's segments at 1.72 m, their own proportions
    set: {}
