# The student of the teacher that keeps its toes off the floor: configs/distill.yaml (the same
# observation, actuator draws, residual base, network and DAgger budget) taught by
# configs/teacher_clearance.yaml's final agent, with that teacher's reward (its
# toe_clearance_l1 on) for the run's own reports.
#   python train.py --config configs/teacher_clearance.yaml --out runs/teacher_clearance5
#   python train.py --config configs/distill_clearance.yaml --out runs/distill_clearance
extends: distill.yaml
name: distill_clearance

env:
  reward:
    weights:
      toe_clearance_l1: -5.0
    toe_clearance_margin_mm: 15.0

distill:
  teacher: runs/teacher_clearance5
  teacher_model: final
