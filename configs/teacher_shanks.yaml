# The proportions teacher (configs/teacher_proportions.yaml, policies/teacher_proportions)
# trained on among wearers whose shank is as short as 0.88 of the table's (0.94 before). Its
# falls on the OpenSim body come from the proportions, not the body table: de Leva's segments
# at the OpenSim body's proportions (thigh 0.907, shank 0.958 at 1.72 m, inside the trained
# ranges) fell as often (README, "The device's view"): 2.7 % of its training wearers had a
# reference that passes the toe under 4.5 mm over the floor (the OpenSim body's 4.3), with
# these shanks 14.3 % (the median 7.0 mm, 8.2 before: python -m exo_rl.studies.clearance
# --config configs/teacher_shanks.yaml --draws 300). The same budget as the proportions
# teacher's.
#   python train.py --config configs/teacher_shanks.yaml --out runs/teacher_shanks
extends: teacher_proportions.yaml
name: teacher_shanks

env:
  wearer:
    shank_length_scale: [0.88, 1.04]

train:
  init_from: policies/teacher_proportions
  init_model: final
