# The teacher, sharpened: the privileged reference on the device's actuator
# (configs/privileged_actuator.yaml, shipped in policies/privileged_actuator) trained on from
# its best agent with the tracking kernel of the simulator's generalist (σ = 1 deg, base.yaml)
# in place of the sensor policy's 3 deg. The sensor config widened σ because PPO on the
# device's view found no slope at 1 deg from the profile's 3 / 7 deg; this agent starts at
# 1-2 deg, where σ = 1 has slope and σ = 3 little (exp(-(1/3)²) = 0.89).
#   python train.py --config configs/teacher.yaml --out runs/teacher
extends: privileged_actuator.yaml
name: teacher

env:
  reward:
    tracking_sigma_deg: 1.0

train:
  init_from: policies/privileged_actuator
  init_model: best
  total_timesteps: 3_000_000
