# The device's view taught: sensors.yaml's student (the same observation without its history,
# the same actuator draws, residual base and network), its policy fitted by DAgger to the
# commands of the privileged teacher on the same actuator (configs/teacher.yaml, shipped in
# policies/teacher: configs/privileged_actuator.yaml trained on at σ = 1 deg) at the states the
# student visits, instead of trained by PPO (exo_rl/training/distillation.py). The first
# teacher's student: --set distill.teacher=policies/privileged_actuator
# --set distill.teacher_model=best (README, "The device's view").
#   python train.py --config configs/distill.yaml --out runs/distill
extends: sensors.yaml
name: distill

env:
  observation:
    history_steps: 0                # no history: with two steps of it the student tracked
                                    # no better and fell twice in the suite against once
                                    # (the first teacher's; README, "The device's view")

train:
  total_timesteps: 2_000_000        # env steps of DAgger, over all envs

distill:
  teacher: policies/teacher         # the privileged teacher sharpened (configs/teacher.yaml)
  teacher_model: final
  mixing_steps: 200_000             # the teacher drives at first, the student after these
