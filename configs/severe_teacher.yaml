# A check of the held-out severe impairment's failures (README, "Why the severe wearer falls
# on this actuator"): the sharpened teacher (configs/teacher.yaml, policies/teacher) trained on
# with the severe condition's impairment fixed (hip 30 %, knee and ankle 5 %, knee spasticity
# 1.5 N·m·s/rad; the wearers, supports and strides drawn as in training): a specialist of that
# impairment on the device's actuator. Not held out for it: a bound on what training can do.
#   python train.py --config configs/severe_teacher.yaml --out runs/severe_teacher
extends: teacher.yaml
name: severe_teacher

env:
  impairment:
    hip: {strength: [0.3, 0.3]}
    knee: {strength: [0.05, 0.05], spasticity_nm_s_per_rad: [1.5, 1.5]}
    ankle: {strength: [0.05, 0.05]}

train:
  init_from: policies/teacher
  init_model: final
