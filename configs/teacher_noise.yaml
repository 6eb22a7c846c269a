# The squared-clearance teacher (configs/teacher_squared.yaml, policies/teacher_squared)
# trained on under a command error of its students' size: a Gaussian error of 0.05-0.10 of
# each motor's peak (drawn per episode), correlated over 50 ms, added to its command before the
# motors. Its students imitate it to 0.06 of the peak on average, and that teacher, given an
# error of this size (0.075, 50 ms), fell where they fall (8 failed episodes of 480 on the
# held-out suite, 4 without; README, "The students' error, put on their teacher"). A teacher
# that walks under the error should give a student that walks under its own imitation error.
# The same wearers, reward and budget as the squared teacher's; its students' envs have no
# command error (configs/distill_noise.yaml).
#   python train.py --config configs/teacher_noise.yaml --out runs/teacher_noise
extends: teacher_squared.yaml
name: teacher_noise

env:
  exo:
    command_noise: [0.05, 0.10]
    command_noise_time_s: 0.05

train:
  init_from: policies/teacher_squared
  init_model: final
