# A quick suite for comparing candidate trainings (the README's reward and history evidence):
# six of the held-out suite's conditions (configs/eval/heldout.yaml, the same definitions),
# 4 episodes each, about a minute per run on 2 cores.
#   python evaluate.py --run RUN_A:latest --run RUN_B:latest --suite configs/eval/quick.yaml
name: quick
description: Six held-out conditions, for comparing candidate trainings.
episodes: 4
seed: 1000

common:
  env.wearer.height_m: 1.7
  env.wearer.mass_kg: 70.0
  env.wearer.table: de_leva_1996
  env.wearer.thigh_length_scale: 1.0  # each body table's own proportions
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
  centre:
    description: the specialist's wearer, left leg impaired (inside every training range)
    set: {env.impairment.side: left}
  centre_right:
    description: the specialist's wearer, right leg impaired
    set: {env.impairment.side: right}
  heavy:
    description: a heavy wearer (95 kg, BMI 32.9)
    set: {env.wearer.mass_kg: 95.0}
  severe:
    description: a severe impairment (hip 30 %, knee and ankle 5 %, a very spastic knee)
    set:
      env.impairment.hip.strength: [0.3, 0.3]
      env.impairment.knee.strength: [0.05, 0.05]
      env.impairment.knee.spasticity_nm_s_per_rad: [1.5, 1.5]
      env.impairment.ankle.strength: [0.05, 0.05]
  slow_stride:
    description: a slower stride (1.75 s, 71 % of the trial's cadence)
    set: {env.gait.stride_time_s: 1.75}
  overground_low_support:
    description: overground with less support (15 %)
    set: {env.support.mode: overground, env.support.body_weight_support: 0.15}
