# ExoAssist-v2's motors (exo_rl/config/versions.py), for the fourth generalist's results: the
# action scaled to the motors' hardware peaks, 80 / 60 N·m, the design limits left to the
# reward's limit terms (from 0.9 of each), and that generalist's reward, exploration, budget and
# residual base (the feedforward alone). Its baselines' gains are base.yaml's (the re-tuned ones
# it was evaluated against).
extends: base.yaml
name: v2

env:
  version: 2
  exo:
    hip_peak_torque_nm: 80.0
    knee_peak_torque_nm: 60.0
  reward:
    tracking_sigma_deg: 2.0
    weights: {effort_l2: -0.05, action_rate_l2: -0.05}
    limit_headroom: 0.1

ppo:
  log_std_init: -2.0

train:
  total_timesteps: 3_000_000
  residual_base: lagrange
