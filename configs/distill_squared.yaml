# The student of the teacher paid for clearance squared (configs/teacher_squared.yaml,
# shipped in policies/teacher_squared, its final agent): configs/distill_shanks.yaml (the same
# sensor observation, actuator draws, residual base, network, DAgger budget and wearers) with
# that teacher's reward (toe_clearance_l2 at -7.5, toe_clearance_l1 off) for the run's own
# reports.
#   python train.py --config configs/distill_squared.yaml --out runs/distill_squared
extends: distill_shanks.yaml
name: distill_squared

env:
  reward:
    weights:
      toe_clearance_l1: 0.0
      toe_clearance_l2: -7.5

distill:
  teacher: policies/teacher_squared
  teacher_model: final
