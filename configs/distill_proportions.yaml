# The student of the teacher trained among wearers of varied proportions
# (configs/teacher_proportions.yaml, shipped in policies/teacher_proportions, its final agent):
# configs/distill_clearance.yaml (the same sensor observation, actuator draws, residual base,
# network and DAgger budget) on the same wearers, the thigh 0.88-1.04 and the shank 0.94-1.04
# times as long as the table gives (a draw the exoskeleton does not fit is drawn again).
#   python train.py --config configs/distill_proportions.yaml --out runs/distill_proportions
extends: distill_clearance.yaml
name: distill_proportions

env:
  wearer:
    thigh_length_scale: [0.88, 1.04]
    shank_length_scale: [0.94, 1.04]

distill:
  teacher: policies/teacher_proportions
  teacher_model: final
