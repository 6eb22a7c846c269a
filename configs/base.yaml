# exo_rl run configuration, the default: the generalist, one assist policy for many wearers.
# It holds every key (the schema in YAML form); the wearer, the impairment, the support and the
# stride are drawn per episode from the ranges below. configs/specialist.yaml fixes them to one
# wearer, and loads to the defaults in code.
#
# Schema: exo_rl/config/run.py (RunConfig) and exo_rl/config/env.py (env). Load and check a file,
# and print it resolved, with:  python -m exo_rl.config configs/base.yaml [--set k=v]
# Units are in the key names (_m, _kg, _s, _nm, _deg, ...); degrees only here, radians in code.
# A variant starts with `extends: base.yaml` and sets only what differs; mappings merge key by
# key, any other value (lists too) replaces the one below. Ranges [lo, hi] are sampled
# uniformly per episode; [x, x] fixes the value.
# Write numbers as you like: 1e6 and 3e-4 are fine (the loader reads them as numbers).
# Tests check that this file holds every key and that specialist.yaml loads to the defaults.

name: default                       # run name (in the run folder name): letters, digits, _ - .

env:
  version: 3                        # env version (exo_rl/ExoAssist-v3): 3, the motors' full
                                    # command at the design limits; 2, the belt at the
                                    # single-support speed; 1, the overground wearer; 0, the
                                    # first (keys left out take its version's values)
  wearer:                           # a number: fixed; [lo, hi]: drawn per episode (uniform);
                                    # a list of choices: drawn per episode (each equally likely)
    height_m: [1.60, 1.74]          # stature, m (every draw must fit the exoskeleton, Table 1:
                                    # de Leva's men 1.564-1.741 m, Winter's 1.564-1.764 m)
    mass_kg: [55.0, 85.0]           # body mass, kg; null: by bmi_kg_m2
    bmi_kg_m2: null                 # body-mass index, kg/m² (mass = BMI x stature²), instead
    sex: male                       # male | female (the table's values for that sex)
    table: [de_leva_1996, winter_2009]  # de_leva_1996 | winter_2009 | opensim_gait2354
    thigh_length_scale: 1.0         # thigh length over the table's at the stature (its
                                    # proportions; 0.8-1.2); a range draws wearers of one
                                    # stature with longer and shorter thighs, and a draw the
                                    # exoskeleton does not fit (Table 1) is drawn again
    shank_length_scale: 1.0         # shank length over the table's, likewise
  exo:
    actuated: both                  # both: motors on both legs | impaired: on that leg only
    hip_peak_torque_nm: 60.0        # hip motor torque at full command (the action scale), N·m:
                                    # the design limit (the drive clamps there: never over it);
                                    # v0-v2 ran at the hardware peaks 80 / 60, the limits left
                                    # to the reward's limit terms
    knee_peak_torque_nm: 40.0       # knee motor torque at full command, N·m
    hip_design_limit_nm: 60.0       # hip torque the device is sized for (penalised above), N·m
    knee_design_limit_nm: 40.0      # knee design limit, N·m
    torque_rate_limit_nm_per_s: null  # motor slew-rate limit, N·m/s; null: none
    latency_s: 0.0                  # sensor-to-torque latency, s (whole physics steps; the
                                    # actuator's keys may be ranges, drawn per episode)
    motor_time_constant_s: 0.0      # first-order lag of the torque behind its command, s
                                    # (bandwidth 1 / (2π × this)); 0: none
    joint_friction_nm: 0.0          # Coulomb friction of each motorised joint's drive, N·m
    command_noise: 0.0              # std of a Gaussian error added to each motor's command,
                                    # fraction of its peak (a student's error against its
                                    # teacher, for a teacher to bear it); 0: none
    command_noise_time_s: 0.0       # its correlation time (first-order), s; 0: white
    thigh_link_kg: 1.5              # thigh link with cuff and straps, kg
    shank_link_kg: 1.5              # shank link with cuff and adjuster, kg
    foot_kg: 0.5                    # foot plate and ankle strut, kg
    hip_motor_kg: 1.2               # hip actuator (on the waist frame), kg
    knee_motor_kg: 1.0              # knee actuator (a point mass at the knee), kg
  ankle:                            # passive exoskeleton ankle: spring-damper about neutral
    stiffness_nm_per_rad: 20.0      # spring about 0°, N·m/rad
    damping_nm_s_per_rad: 1.0       # viscous damping, N·m·s/rad
    range_deg: [-20.0, 45.0]        # mechanical stops, deg
  impairment:                       # the impaired leg (stroke hemiparesis, mild to severe)
    side: random                    # left | right | random (drawn per episode)
    hip:
      strength: [0.4, 0.8]          # fraction of healthy strength (torque and its peak), 0-1
      spasticity_nm_s_per_rad: [0.0, 0.0]  # resistance per rad/s above the threshold, N·m·s/rad
      spasticity_threshold_deg_s: 60.0  # stretch velocity above which spasticity resists, deg/s
      spasticity_direction: both    # motion resisted: flexion | extension | both
      rom_deg: null                 # reduced range of motion [lo, hi], deg; null: normal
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
  neural:                           # the wearer's own joint control (healthy values)
    hip_peak_nm_per_kg: 1.8         # healthy hip peak torque per kg body mass, N·m/kg
    knee_peak_nm_per_kg: 2.0        # healthy knee peak, N·m/kg
    ankle_peak_nm_per_kg: 2.0       # healthy ankle peak, N·m/kg
    natural_frequency_hz: 4.0       # bandwidth of the wearer's joint tracking, Hz
    hip_stiffness_nm_per_rad_per_kg: 3.0    # least hip servo stiffness (stance), N·m/rad per kg
    knee_stiffness_nm_per_rad_per_kg: 3.0   # least knee servo stiffness, N·m/rad per kg
    ankle_stiffness_nm_per_rad_per_kg: 5.0  # least ankle servo stiffness, N·m/rad per kg
    damping_ratio: 1.0              # of the wearer's joint tracking, dimensionless
    feedback_delay_s: 0.04          # latency of its support synergy and spasticity, s
                                    # (0 or whole control steps; v0: 0)
    knee_floor_deg: 2.0             # the knee's servo reference bent onto this flexion before
                                    # the 0-deg stop (terminal swing), deg; null: none (v0)
    knee_floor_width_deg: 3.0       # how gradually it bends onto the floor, deg
  support:
    mode: [treadmill, overground]   # suspended (pelvis fixed) | treadmill | overground
    body_weight_support: [0.2, 0.4] # fraction of body weight carried by the harness, 0-1
    walking_speed_m_s: null         # belt / walking speed, m/s; null: the gait's own
    implied_speed: single_support   # the gait's own: the stance ankle's mean speed over
                                    # single_support | heel_strike_to_toe_off (v0, v1)
    weight_share: phase             # two feet on the floor: phase (passed from the trailing
                                    # to the leading foot over double support) | equal (v0)
    centre_of_pressure: rolling     # support force at: rolling (heel to toes over the
                                    # reference stance) | sole (under the ankle; v0)
  gait:
    preset: opensim_refit           # reference gait: opensim_refit | paper
    stride_time_s: [1.1, 1.6]       # stride period, s (the trial's 1.235 down to 77 % of its
                                    # cadence: slow walking after stroke); null: the preset's
    stride_time_cv: 0.02            # stride-to-stride variability of the stride time (CV; v0: 0)
    amplitude_cv: 0.02              # ... of the joints' excursions (CV; v0: 0)
  sim:
    timestep_s: 0.002               # physics step, s
    control_dt_s: 0.02              # policy step, s (50 Hz); a whole multiple of timestep_s
    episode_duration_s: 10.0        # time limit, s; a whole multiple of control_dt_s
    integrator: implicitfast        # implicitfast | Euler | RK4 | implicit
    floor_friction: 1.0             # sliding friction of the floor / belt, dimensionless
    contact_time_constant_s: 0.015  # the toes' contact with the floor (MuJoCo solref), s; >= 2 steps
                                    # (v0: 0.005)
    heel_time_constant_s: 0.05      # the heel's (heel pad, shoe), s; null: the one above (v0)
    contact_damping_ratio: 1.5      # the contacts' damping ratio, dimensionless (v0: 1)
  reward:
    weights:                        # reward = Σ weight · term (terms >= 0; penalties < 0; 0: off)
      tracking_exp: 1.0             # exp(-(error / sigma)²) joint tracking
      design_limit_l1: -10.0        # torque beyond the design limits, linear (no free margin)
      design_limit_l2: -1.0         # torque beyond the design limits, quadratic
      effort_l2: -0.01              # (torque / peak)² (-0.05 before the residual on
                                    # feedforward + PD: it paid the policy to cancel the PD)
      action_rate_l2: -0.01         # change of the command between policy steps (-0.05 before)
      unused_capacity_l1: 0.0       # assist as needed: device torque × the wearer's unused
                                    # capacity (configs/assist_as_needed.yaml switches it on)
      healthy_harm_l2: 0.0          # do no harm: the healthy leg's error beyond the band below
      toe_clearance_l1: 0.0         # a swing toe lower over the floor than the margin below
                                    # (mid-swing; every fall in the held-out suite is a trip)
      toe_clearance_l2: 0.0         # the same shortfall squared: more per mm the lower the toe
    tracking_sigma_deg: 1.0         # tracking error at which tracking_exp falls to 1/e, deg
                                    # (issue 13's 10; issue 15's generalists 5, then 3 on v1,
                                    # whose belt left a 1-3 deg stance bias, then 2; on v2
                                    # feedforward + PD leaves 0.5-1.5 deg)
    impaired_leg_weight: 2.0        # weight of the impaired leg's error (healthy leg: 1; was 3:
                                    # the healthy leg must not be made worse)
    do_no_harm_band_deg: [1.6, 3.6] # (hip, knee) error the healthy leg shows unassisted, deg
                                    # (zero baseline, specialist's wearer: 1.56 / 3.63)
    toe_clearance_margin_mm: 15.0   # mid-swing toe height below which the toe_clearance
                                    # terms count, mm (healthy walkers keep about 13: Winter
                                    # 1992; the reference passes 9 over de Leva's feet, 4 over
                                    # OpenSim's)
    limit_headroom: 0.0             # fraction of each design limit kept free: the limit terms
                                    # count the torque above (1 - this) x 60 / 40 N·m. With the
                                    # peaks at the limits nothing goes over, and 0.1 (v1's
                                    # generalist: 4.6 % over on a 95 kg wearer without it) would
                                    # only pay the policy to pull feedforward + PD off them
  observation:
    lookahead_s: [0.05, 0.1, 0.2]   # times ahead at which the reference is also shown, s
    velocity_clip_deg_s: 1500.0     # joint velocities clipped to ± this, deg/s
    fitting: true                   # show the device's fitting settings (stature, mass, links,
                                    # impaired side, harness, stride time; never the impairment)
    history_steps: 0                # past policy steps also shown (joint angles, velocities,
                                    # actions), newest first; 0: none
    mode: privileged                # privileged: the simulator's state, clock and the wearer's
                                    # reference | sensors: the device's encoders, thigh IMUs,
                                    # insoles, the phase it estimates and its reference there
                                    # (needs baselines.phase: estimated; configs/sensors.yaml)
    sensors:                        # with mode sensors (exo_rl/config/sensors.py: sources)
      encoder_counts_per_rev: 16384 # joint encoder resolution (14 bit)
      velocity_cutoff_hz: 20.0      # low-pass of the encoders' backward difference, Hz
      gyro_noise_deg_s: 0.5         # thigh gyroscope noise, rms per sample, deg/s
      gyro_bias_deg_s: 3.0          # its bias, drawn per episode in ± this, deg/s
      accel_noise_m_s2: 0.2         # thigh accelerometer noise, rms per sample, m/s²
      accel_bias_m_s2: 0.4          # its bias per axis, drawn per episode in ± this, m/s²
      insole_noise_fraction: 0.03   # insole force noise, rms, fraction of body weight
      insole_threshold_fraction: 0.05  # contact above this fraction of body weight
  termination:
    joint_stop_tolerance_deg: 10.0  # this far beyond a mechanical stop ends the episode, deg
    collapse_height_fraction: 0.6   # pelvis below this fraction of standing hip height: collapse

ppo:                                # stable-baselines3 PPO (same names as its arguments)
  learning_rate: 3e-4               # Adam step size
  n_steps: 1024                     # steps per environment per rollout
  batch_size: 512                   # minibatch, steps; must divide n_steps * train.n_envs
  n_epochs: 10                      # passes over each rollout
  gamma: 0.99                       # discount per policy step (0.02 s)
  gae_lambda: 0.95                  # GAE bias/variance trade-off
  clip_range: 0.2                   # PPO probability-ratio clip
  ent_coef: 0.0                     # entropy bonus weight
  vf_coef: 0.5                      # value loss weight
  max_grad_norm: 0.5                # gradient clipping, global L2 norm
  target_kl: null                   # stop an update's epochs above this KL; null: never
  net_arch: [128, 128]              # hidden layer widths (policy and value networks)
  activation: tanh                  # tanh | relu
  log_std_init: -2.5                # initial log std of the Gaussian policy (std 0.082 of
                                    # [-1, 1], 4.9 / 3.3 N·m at the hip / knee; -2, then -1 before)
  use_sde: false                    # state-dependent exploration (gSDE)

train:                              # step counts are environment steps over all envs
  total_timesteps: 6_000_000        # training budget, steps (the generalist's: 19 min on 2 cores
                                    # on 2026-12-24; 3M, then 1.5M before)
  n_envs: 8                         # parallel environments (env i is seeded seed + i)
  vec_env: threads                  # threads: in this process, on a pool of threads (the
                                    # fastest on 2 cores) | dummy: in this process, one after
                                    # another | subproc: one process per env
  vec_env_threads: null             # with vec_env threads: threads, 1-64; null: one per core
  seed: 0                           # seed of PPO and of the training environments
  normalize_observation: true       # running mean / std of observations (VecNormalize)
  normalize_reward: true            # rewards scaled by the return's running std
  checkpoint_every_steps: 100_000   # save the model every this many steps
  eval_every_steps: 100_000         # evaluate during training every this many steps
  eval_episodes: 4                  # episodes per evaluation during training
  residual: true                    # true: the action adds to an analytic baseline's
  residual_base: lagrange_pd        # that baseline: lagrange_pd (the feedforward plus the tuned
                                    # PD of baselines.pd; the policy corrects the best baseline)
                                    # | lagrange (the feedforward alone; v0, v1)
                                    # | phase_profile (baselines.profile; configs/sensors.yaml)
  residual_authority: 1.0           # with lagrange_pd: the fraction of the full command the
                                    # residual may add to its base, 0-1 (0.5: 3 falls of 120 at
                                    # 3M steps and 6 at 6M, against 9 and 11 at 1; README)
  residual_pd_scale: 1.0            # with lagrange_pd: the fraction of the tuned PD gains in
                                    # the residual's base (1: the baseline itself)
  mirror: true                      # true: every episode shown as if the right leg were the
                                    # impaired one (legs swapped, phase half a cycle on; one
                                    # mapping for both sides); needs observation.fitting
  init_from: null                   # a run folder to start from (fine-tuning: its networks,
                                    # noise and observation statistics; it must observe and act
                                    # as this run does); null: a fresh agent
  init_model: best                  # with init_from: its best | final agent
  critic_warmup_steps: 0            # with init_from: steps at first in which PPO trains the
                                    # value network alone (a distilled student's was never
                                    # trained); 0: none
  update_threads: null              # torch threads of the gradient phase; null: the cores
                                    # available (collection runs torch on one thread)
  progress_bar: true                # progress bar while training

baselines:                          # analytic controllers (and the residual policy's base)
  lagrange:                         # feedforward: inverse dynamics of the reference gait
    equations: corrected            # corrected | paper (eqs. 19-20 as printed)
    share: 1.0                      # fraction of the Lagrange torque the exoskeleton gives, 0-1
    phases: all                     # all: whole gait cycle | swing: swing phase only
  pd:                               # PD feedback on the reference (lagrange_pd baseline); tuned
                                    # by configs/sweeps/baselines.yaml (200 trials on this
                                    # file's distribution, 2026-12-24; README "Sweeps"): stiff
                                    # enough to sit on the design limits (the clip) at a few
                                    # degrees of error
    hip_kp_nm_per_rad: 2888.0       # hip stiffness, N·m/rad
    knee_kp_nm_per_rad: 1495.0      # knee stiffness, N·m/rad
    hip_kd_nm_s_per_rad: 1.60       # hip damping, N·m·s/rad
    knee_kd_nm_s_per_rad: 19.5      # knee damping, N·m·s/rad
  profile:                          # phase_profile baseline: mass × (flexion - extension bump)
                                    # on the impaired leg over its cycle (raised cosines);
                                    # tuned by configs/sweeps/profile.yaml (200 trials, the PD's
                                    # budget, 2026-12-24; README "Sweeps")
    hip_flexion_nm_per_kg: 1.27     # peak, N·m/kg
    hip_flexion_peak_percent: 61.6  # when it peaks, % of the leg's cycle (heel strike 0)
    hip_flexion_width_percent: 46.0 # zero to zero, % of the cycle
    hip_extension_nm_per_kg: 0.106
    hip_extension_peak_percent: 33.3
    hip_extension_width_percent: 15.2
    knee_flexion_nm_per_kg: 0.294
    knee_flexion_peak_percent: 7.38
    knee_flexion_width_percent: 18.7
    knee_extension_nm_per_kg: 1.21
    knee_extension_peak_percent: 18.6
    knee_extension_width_percent: 42.2
  phase: simulator                  # the phase (and reference) they read: simulator (the
                                    # observation's) | estimated (a device's, from the hip
                                    # angles and the insoles; exo_rl/control/estimated_phase.py)

evaluation:                         # after training, on held-out seeds
  episodes: 8                       # episodes per controller
  seed: 1000                        # first evaluation seed (episode k: seed + k); must not
                                    # overlap the training seeds train.seed .. + n_envs - 1
  baselines: [zero, lagrange, lagrange_pd, phase_profile, impedance_privileged]  # analytic
                                    # controllers evaluated beside the policy (the last is
                                    # told the impairment: a reference, never "the best")
  episode_duration_s: null          # episode length, s; null: env.sim.episode_duration_s

sizing:                             # motor-sizing grid: python -m exo_rl.studies.sizing --config FILE
  statures: 3                       # statures from the smallest to the largest that fits Table 1
  bmi_kg_m2: [20.0, 25.0, 30.0]     # body-mass indices (mass = BMI x stature²), kg/m²
  cadence_steps_per_min: [80.0, 100.0, 120.0]  # cadences, steps/min (the refit walks at 97)
  body_weight_support: [0.0, 0.2, 0.4]  # fractions of body weight the harness lifts
  strength: [0.0, 0.3, 0.6, 1.0]    # impaired hip and knee strength (fraction of healthy peak)
  samples_per_cycle: 500            # samples per gait cycle
  workers: 2                        # processes computing the grid

distill:                            # DAgger from a privileged teacher (configs/distill.yaml;
                                    # exo_rl/training/distillation.py); train.py runs it in
                                    # place of PPO when a teacher is set
  teacher: null                     # the teacher's run folder (privileged, history_steps 0);
                                    # null: PPO
  teacher_model: best               # best | final: which of its agents teaches
  mixing_steps: 200_000             # env steps over which the teacher's share of driving the
                                    # envs falls from 1 to 0 (then the student drives)
  rollout_steps: 64                 # steps per env between two rounds of fitting
  updates_per_rollout: 32           # Adam steps per round (mean action's squared error)
  batch_size: 1024                  # labelled states per step
  learning_rate: 1.0e-3             # Adam step size
  buffer_steps: 500_000             # labelled states kept (the newest)
