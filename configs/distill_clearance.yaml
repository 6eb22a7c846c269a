# The student of the teacher that keeps its toes off the floor: configs/distill.yaml (the same
# observation, actuator draws, residual base, network and DAgger budget) taught by
# configs/teacher_clearance.yaml's final agent (shipped in policies/teacher_clearance), with
# that teacher's reward (its toe_clearance_l1 on) for the run's own reports. Shipped in
# policies/distill_clearance (taught by runs/teacher_clearance5, the same agent).
#   python train.py --config configs/distill_clearance.yaml --out runs/distill_clearance
extends: distill.yaml
name: distill_clearance

env:
  reward:
    weights:
      toe_clearance_l1: -5.0
    toe_clearance_margin_mm: 15.0

distill:
  teacher: policies/teacher_clearance
  teacher_model: final
