# The default wearer walking overground (base.yaml: on the treadmill): the pelvis free fore-aft
# as well, the harness of an overground body-weight-support system carrying 30 % as in base.
extends: specialist.yaml
name: overground

env:
  support:
    mode: overground                # pelvis free fore-aft and vertically
  exo:                              # the motors at their hardware peaks (the limits left to
    hip_peak_torque_nm: 80.0        # the reward), as in this config's results
    knee_peak_torque_nm: 60.0
  observation:
    fitting: false                  # the observation, reward and budget of this config's
  reward:                           # results in the README (issue 13), before the generalist
    tracking_sigma_deg: 10.0
    weights: {effort_l2: -0.05, action_rate_l2: -0.05}
    impaired_leg_weight: 3.0
    limit_headroom: 0.0             # penalised from the limits themselves

ppo:
  log_std_init: -1.0                # the exploration of this config's results (before issue 15's -2)

train:
  total_timesteps: 1_500_000
  residual_base: lagrange           # the residual on the feedforward alone

baselines:
  pd:                               # lagrange_pd's gains tuned overground with the treadmill's
    hip_kp_nm_per_rad: 569.0        # budget (configs/sweeps/baselines_overground.yaml; README,
    knee_kp_nm_per_rad: 21.1        # Sweeps): the treadmill's go over the design limits here
    hip_kd_nm_s_per_rad: 24.8
    knee_kd_nm_s_per_rad: 2.46
