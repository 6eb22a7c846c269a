# The student of the teacher trained among shorter shanks (configs/teacher_shanks.yaml,
# shipped in policies/teacher_shanks, its final agent): configs/distill_proportions.yaml (the
# same sensor observation, actuator draws, residual base, network and DAgger budget) on the
# same wearers, the shank 0.88-1.04 times as long as the table gives.
#   python train.py --config configs/distill_shanks.yaml --out runs/distill_shanks
extends: distill_proportions.yaml
name: distill_shanks

env:
  wearer:
    shank_length_scale: [0.88, 1.04]

distill:
  teacher: policies/teacher_shanks
  teacher_model: final
