# The teacher that keeps its toes off the floor: the sharpened teacher (configs/teacher.yaml,
# policies/teacher) trained on with the reward's toe_clearance_l1 switched on. Every fall of
# the held-out suite's 32 episodes a condition, of every controller, follows a swing toe
# touching the floor in mid-swing (README, "The device's view"); the tracking reward alone
# pays a policy to follow the reference's own 9 mm of clearance closely (4 mm over the OpenSim
# body's feet), and the student's healthy toe passed 5 mm over the floor where unassisted it
# passed 11. The same wearers, actuator draws and budget as the teacher's. Shipped in
# policies/teacher_clearance (its final agent).
#   python train.py --config configs/teacher_clearance.yaml --out runs/teacher_clearance5
extends: teacher.yaml
name: teacher_clearance

env:
  reward:
    weights:
      toe_clearance_l1: -5.0        # a toe on the floor in mid-swing costs five steps'
                                    # tracking (at -1 PPO left the clearance as it was:
                                    # README, "Paying for clearance")
    toe_clearance_margin_mm: 15.0

train:
  init_from: policies/teacher
  init_model: final
