# ExoAssist-v0's dynamics (exo_rl/config/versions.py), for results of the first env version:
# the support synergy's force at a fixed point under the ankle, equal shares over double
# support, the stiff foot contact, no neural delay, no knee floor, no stride variability.
# The neural and gait keys, sim.heel_time_constant_s and support.implied_speed are settings v0
# does not have: they may only hold these values (set env.version: 3 to choose others); the
# other support keys and the other sim keys are v0's defaults, options v0 had.
extends: specialist.yaml
name: v0

env:
  version: 0
  neural:
    feedback_delay_s: 0.0
    knee_floor_deg: null
  support:
    weight_share: equal
    centre_of_pressure: sole
    implied_speed: heel_strike_to_toe_off  # fixed: v0's belt at the stance-mean speed
  gait:
    stride_time_cv: 0.0
    amplitude_cv: 0.0
  sim:
    contact_time_constant_s: 0.005
    heel_time_constant_s: null      # fixed: v0 has one contact for heel and toes
    contact_damping_ratio: 1.0
  observation:
    fitting: false                  # v0's observation: no fitting part
  exo:                              # v0's motors at their hardware peaks (base.yaml sets v3's)
    hip_peak_torque_nm: 80.0
    knee_peak_torque_nm: 60.0
  reward:                           # the reward of v0's results (issue 15 sharpened the
    tracking_sigma_deg: 10.0        # default's)
    weights: {effort_l2: -0.05, action_rate_l2: -0.05}
    impaired_leg_weight: 3.0
    limit_headroom: 0.0             # penalised from the limits themselves

ppo:
  log_std_init: -1.0                # the exploration of v0's results (before issue 15's -2)

train:
  total_timesteps: 1_500_000        # the budget of v0's results
  residual_base: lagrange           # the residual on the feedforward alone

baselines:
  pd:                               # the lagrange_pd gains of v0's results (by hand, before
    hip_kp_nm_per_rad: 100.0        # configs/sweeps/baselines.yaml tuned the defaults)
    knee_kp_nm_per_rad: 60.0
    hip_kd_nm_s_per_rad: 5.0
    knee_kd_nm_s_per_rad: 3.0
