# The teacher that keeps its toes off the floor (configs/teacher_clearance.yaml,
# policies/teacher_clearance) trained on among wearers of varied proportions: at one stature
# the thigh 0.88-1.04 and the shank 0.94-1.04 times as long as the table gives (a draw the
# exoskeleton does not fit, paper Table 1, is drawn again). The three body tables' thighs span
# 0.220-0.245 of stature and their shanks 0.239-0.249; the OpenSim body (held out), whose
# thigh and shank are 9 % and 4 % shorter than de Leva's at the same stature, fell in 13 of 32
# episodes: its reference passes its toes 4 mm over the floor, 9 mm on the trained bodies
# (python -m exo_rl.studies.clearance). The same budget as the clearance teacher's.
#   python train.py --config configs/teacher_proportions.yaml --out runs/teacher_proportions
extends: teacher_clearance.yaml
name: teacher_proportions

env:
  wearer:
    thigh_length_scale: [0.88, 1.04]
    shank_length_scale: [0.94, 1.04]

train:
  init_from: policies/teacher_clearance
  init_model: final
