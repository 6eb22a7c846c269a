# A check of the held-out severe impairment's failures (README, "Why the severe wearer falls
# on this actuator"): the sharpened teacher (configs/teacher.yaml, policies/teacher) trained on
# with the impairment ranges widened to hold the severe condition's values (hip 30 %, knee and
# ankle 5 %, knee spasticity 1.5 N·m·s/rad): is it the training's coverage that fails them?
# (The OpenSim body cannot join the draws: its table fits statures of 1.705-1.817 m only.)
#   python train.py --config configs/coverage_teacher.yaml --out runs/coverage_teacher
extends: teacher.yaml
name: coverage_teacher

env:
  impairment:
    hip: {strength: [0.3, 0.8]}
    knee: {strength: [0.05, 0.5], spasticity_nm_s_per_rad: [0.0, 1.5]}
    ankle: {strength: [0.05, 0.5]}

train:
  init_from: policies/teacher
  init_model: final
