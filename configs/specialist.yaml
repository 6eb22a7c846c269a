# The specialist: the generalist's settings (base.yaml) on one wearer, the defaults in code:
# 1.70 m, 70 kg (de Leva's male segments), the left leg impaired (hip 60 %, knee and ankle 30 %
# of healthy strength, a spastic knee), on the treadmill with 30 % body-weight support, at the
# trial's own stride (1.235 s). The held-out suite's centre condition is this wearer.
extends: base.yaml
name: specialist

env:
  wearer:
    height_m: 1.7
    mass_kg: 70.0
    table: de_leva_1996
  impairment:
    side: left
    hip:
      strength: [0.6, 0.6]
    knee:
      strength: [0.3, 0.3]
      spasticity_nm_s_per_rad: [0.5, 0.5]
    ankle:
      strength: [0.3, 0.3]
  support:
    mode: treadmill
    body_weight_support: 0.3
  gait:
    stride_time_s: null

train:
  mirror: false                     # one side only: the mirrored view would only relabel it
