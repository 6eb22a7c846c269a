# The held-out suite: conditions outside the generalist's training ranges (configs/base.yaml),
# and the specialist's wearer (configs/specialist.yaml) at the centre of them.
#   python evaluate.py --run runs/default --suite configs/eval/heldout.yaml
# Each condition starts from `common` (the specialist's wearer, the impaired side drawn per
# episode, so that each condition's episodes have both sides) and sets what makes it; the
# report shows each key beside the range the runs were trained on, marked inside / outside.
name: heldout
description: One policy on wearers, impairments, strides and supports it was not trained on.
episodes: 8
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
  short:
    description: a shorter wearer (1.57 m, near the smallest the exoskeleton fits, 1.564 m)
    set: {env.wearer.height_m: 1.57}
  tall:
    description: a taller wearer (1.76 m, Winter's segments; de Leva's do not fit at 1.76 m)
    set: {env.wearer.height_m: 1.76, env.wearer.table: winter_2009}
  opensim_body:
    description: a body table never trained on (OpenSim Gait2354's segments, 1.72 m)
    set: {env.wearer.height_m: 1.72, env.wearer.table: opensim_gait2354}
  light:
    description: a light wearer (48 kg, BMI 16.6)
    set: {env.wearer.mass_kg: 48.0}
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
  mild:
    description: a mild impairment (hip 90 %, knee and ankle 70 %, no spasticity)
    set:
      env.impairment.hip.strength: [0.9, 0.9]
      env.impairment.knee.strength: [0.7, 0.7]
      env.impairment.knee.spasticity_nm_s_per_rad: [0.0, 0.0]
      env.impairment.ankle.strength: [0.7, 0.7]
  slow_stride:
    description: a slower stride (1.75 s, 71 % of the trial's cadence)
    set: {env.gait.stride_time_s: 1.75}
  fast_stride:
    description: a faster stride (1.0 s, 124 % of the trial's cadence)
    set: {env.gait.stride_time_s: 1.0}
  low_support:
    description: less body-weight support on the treadmill (10 %)
    set: {env.support.body_weight_support: 0.1}
  high_support:
    description: more body-weight support on the treadmill (50 %)
    set: {env.support.body_weight_support: 0.5}
  overground:
    description: overground with the specialist's harness (30 %; a training mode)
    set: {env.support.mode: overground}
  overground_low_support:
    description: overground with less support (15 %)
    set: {env.support.mode: overground, env.support.body_weight_support: 0.15}
