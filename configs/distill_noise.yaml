# The student of the teacher trained under its students' command error
# (configs/teacher_noise.yaml, shipped in policies/teacher_noise, its final agent):
# configs/distill_squared.yaml (the same sensor observation, actuator draws, residual base,
# network, DAgger budget, wearers and reward) but for the teacher. The student's own envs have no
# command error: its error is its imitation's.
#   python train.py --config configs/distill_noise.yaml --out runs/distill_noise
extends: distill_squared.yaml
name: distill_noise

distill:
  teacher: policies/teacher_noise
  teacher_model: final
