name: finetune_proportions
env:
  version: 3
  wearer:
    height_m: [1.6, 1.74]
    mass_kg: [55.0, 85.0]
    bmi_kg_m2: null
    sex: male
    table: [de_leva_1996, winter_2009]
    thigh_length_scale: [0.88, 1.04]
    shank_length_scale: [0.94, 1.04]
  exo:
    actuated: both
    hip_peak_torque_nm: 60.0
    knee_peak_torque_nm: 40.0
    hip_design_limit_nm: 60.0
    knee_design_limit_nm: 40.0
    torque_rate_limit_nm_per_s: [2000.0, 4000.0]
    latency_s: [0.005, 0.025]
    motor_time_constant_s: [0.005, 0.016]
    joint_friction_nm: [0.0, 1.0]
    command_noise: 0.0
    command_noise_time_s: 0.0
    thigh_link_kg: 1.5
    shank_link_kg: 1.5
    foot_kg: 0.5
    hip_motor_kg: 1.2
    knee_motor_kg: 1.0
  ankle:
    stiffness_nm_per_rad: 20.0
    damping_nm_s_per_rad: 1.0
    range_deg: [-20.0, 45.0]
  impairment:
    side: random
    hip:
      strength: [0.4, 0.8]
      spasticity_nm_s_per_rad: [0.0, 0.0]
      spasticity_threshold_deg_s: 60.0
      spasticity_direction: both
      rom_deg: null
    knee:
      strength: [0.1, 0.5]
      spasticity_nm_s_per_rad: [0.0, 1.0]
      spasticity_threshold_deg_s: 60.0
      spasticity_direction: both
      rom_deg: null
    ankle:
      strength: [0.1, 0.5]
      spasticity_nm_s_per_rad: [0.0, 0.0]
      spasticity_threshold_deg_s: 60.0
      spasticity_direction: both
      rom_deg: null
  neural:
    hip_peak_nm_per_kg: 1.8
    knee_peak_nm_per_kg: 2.0
    ankle_peak_nm_per_kg: 2.0
    natural_frequency_hz: 4.0
    hip_stiffness_nm_per_rad_per_kg: 3.0
    knee_stiffness_nm_per_rad_per_kg: 3.0
    ankle_stiffness_nm_per_rad_per_kg: 5.0
    damping_ratio: 1.0
    feedback_delay_s: 0.04
    knee_floor_deg: 2.0
    knee_floor_width_deg: 3.0
  support:
    mode: [treadmill, overground]
    body_weight_support: [0.2, 0.4]
    walking_speed_m_s: null
    implied_speed: single_support
    weight_share: phase
    centre_of_pressure: rolling
  gait:
    preset: opensim_refit
    stride_time_s: [1.1, 1.6]
    stride_time_cv: 0.02
    amplitude_cv: 0.02
  sim:
    timestep_s: 0.002
    control_dt_s: 0.02
    episode_duration_s: 10.0
    integrator: implicitfast
    floor_friction: 1.0
    contact_time_constant_s: 0.015
    heel_time_constant_s: 0.05
    contact_damping_ratio: 1.5
  reward:
    weights:
      tracking_exp: 1.0
      design_limit_l1: -10.0
      design_limit_l2: -1.0
      effort_l2: -0.01
      action_rate_l2: -0.01
      unused_capacity_l1: 0.0
      healthy_harm_l2: 0.0
      toe_clearance_l1: -5.0
      toe_clearance_l2: 0.0
    tracking_sigma_deg: 3.0
    limit_headroom: 0.0
    impaired_leg_weight: 2.0
    do_no_harm_band_deg: [1.6, 3.6]
    toe_clearance_margin_mm: 15.0
  observation:
    mode: sensors
    sensors:
      encoder_counts_per_rev: 16384
      velocity_cutoff_hz: 20.0
      gyro_noise_deg_s: 0.5
      gyro_bias_deg_s: 3.0
      accel_noise_m_s2: 0.2
      accel_bias_m_s2: 0.4
      insole_noise_fraction: 0.03
      insole_threshold_fraction: 0.05
    lookahead_s: [0.05, 0.1, 0.2]
    velocity_clip_deg_s: 1500.0
    fitting: true
    history_steps: 0
  termination:
    joint_stop_tolerance_deg: 10.0
    collapse_height_fraction: 0.6
ppo:
  learning_rate: 0.0001
  n_steps: 1024
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  target_kl: null
  net_arch: [128, 128]
  activation: tanh
  log_std_init: -2.5
  use_sde: false
train:
  total_timesteps: 2000000
  n_envs: 8
  vec_env: threads
  vec_env_threads: null
  seed: 0
  normalize_observation: true
  normalize_reward: true
  checkpoint_every_steps: 100000
  eval_every_steps: 100000
  eval_episodes: 4
  residual: true
  residual_base: phase_profile
  residual_authority: 1.0
  residual_pd_scale: 1.0
  mirror: true
  init_from: policies/distill_proportions
  init_model: best
  critic_warmup_steps: 250000
  update_threads: null
  progress_bar: true
baselines:
  lagrange:
    equations: corrected
    share: 1.0
    phases: all
  pd:
    hip_kp_nm_per_rad: 93.0
    knee_kp_nm_per_rad: 725.0
    hip_kd_nm_s_per_rad: 0.305
    knee_kd_nm_s_per_rad: 51.1
  profile:
    hip_flexion_nm_per_kg: 1.2976648506547896
    hip_flexion_peak_percent: 60.8917725303212
    hip_flexion_width_percent: 36.69755983735619
    hip_extension_nm_per_kg: 0.2600627701726577
    hip_extension_peak_percent: 55.15564110527052
    hip_extension_width_percent: 12.383224765897
    knee_flexion_nm_per_kg: 0.003320410652044005
    knee_flexion_peak_percent: 17.00178204838145
    knee_flexion_width_percent: 28.10140668492432
    knee_extension_nm_per_kg: 0.3344837981538884
    knee_extension_peak_percent: 17.90193525532523
    knee_extension_width_percent: 55.81909391132619
  phase: estimated
evaluation:
  episodes: 8
  seed: 1000
  baselines: [zero, lagrange, lagrange_pd, phase_profile, impedance_privileged]
  episode_duration_s: null
sizing:
  statures: 3
  bmi_kg_m2: [20.0, 25.0, 30.0]
  cadence_steps_per_min: [80.0, 100.0, 120.0]
  body_weight_support: [0.0, 0.2, 0.4]
  strength: [0.0, 0.3, 0.6, 1.0]
  samples_per_cycle: 500
  workers: 2
distill:
  teacher: null
  teacher_model: final
  mixing_steps: 200000
  rollout_steps: 64
  updates_per_rollout: 32
  batch_size: 1024
  learning_rate: 0.001
  buffer_steps: 500000
