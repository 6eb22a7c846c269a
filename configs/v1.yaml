# ExoAssist-v1's dynamics (exo_rl/config/versions.py), for results of the second env version
# (issue 13's overground wearer, the first three generalists): the treadmill's belt at the
# stance ankle's mean speed from heel strike to toe off, about 12 % slower than the planted
# foot's reference over single support (v2's). support.implied_speed is a setting v1 does not
# have: it may only hold this value. Overground, v1 and v2 are the same env. The reward is
# the third generalist's (tracking sigma 3 deg; 1 since v2's residual on feedforward + PD), and
# so are its motors' peaks, exploration, residual base and baselines' gains.
extends: base.yaml
name: v1

env:
  version: 1
  support:
    implied_speed: heel_strike_to_toe_off  # fixed: v1's belt
  exo:                              # v1's motors at their hardware peaks (base.yaml sets v3's)
    hip_peak_torque_nm: 80.0
    knee_peak_torque_nm: 60.0
  reward:
    tracking_sigma_deg: 3.0
    weights: {effort_l2: -0.05, action_rate_l2: -0.05}
    limit_headroom: 0.1

ppo:
  log_std_init: -2.0

train:
  total_timesteps: 3_000_000        # the third generalist's budget
  residual_base: lagrange           # the residual on the feedforward alone

baselines:
  pd:                               # the gains the v1 results were compared with: the 2026-12-17
    hip_kp_nm_per_rad: 1.88         # study on the specialist's wearer, whose no-limit constraint
    knee_kp_nm_per_rad: 259.0       # counted a knee clipped to 40 N·m as over it (base.yaml's
    hip_kd_nm_s_per_rad: 3.29       # are the 2026-12-24 study's)
    knee_kd_nm_s_per_rad: 18.8
