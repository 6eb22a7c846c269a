# The device's view: the generalist (base.yaml) observing only what a hip-knee exoskeleton
# measures, its actuator as it is. The observation is the joint encoders (14 bit, velocity by
# a filtered difference), the thigh IMUs (noise, a bias drawn per episode), the insoles
# (noisy, thresholded), the gait phase the device estimates from them and its reference gait
# at that phase, its last command and its fitting; no simulator clock, no wearer's reference,
# no pelvis (exo_rl/envs/sensor_observation.py). Each episode draws its actuator: latency,
# the torque loop's lag, the drives' friction and the slew-rate limit. The design limits are
# base.yaml's. The baselines read the estimated phase too, their gains tuned on this file
# (configs/sweeps/baselines_sensors.yaml, profile_sensors.yaml).
extends: base.yaml
name: sensors

env:
  exo:
    # Assumed ranges of an embedded assist device (not measured on one): sensing, computing
    # and the bus to the drives take 5-25 ms; a torque loop of 10-30 Hz bandwidth is a lag
    # of 5-16 ms; a back-driven gear train's friction up to 1 N·m; the command's slew limited
    # to 2,000-4,000 N·m/s (the full 60 N·m in 15-30 ms).
    latency_s: [0.005, 0.025]
    motor_time_constant_s: [0.005, 0.016]
    joint_friction_nm: [0.0, 1.0]
    torque_rate_limit_nm_per_s: [2000.0, 4000.0]
  reward:
    tracking_sigma_deg: 3.0         # the tuned PD on the device's view leaves 2.6 / 4.5 deg,
                                    # where σ = 1 deg gives the tracking term no slope
                                    # (exp(-(3/1)²) ≈ 1e-4): the first run at σ = 1 stayed
                                    # at a return of 30-50 for 3.2M steps (README)
  observation:
    mode: sensors
    history_steps: 2                # the last two steps' encoders and commands (the latency
                                    # and lag make the state a function of the past commands)

train:
  residual_base: phase_profile      # the policy corrects the best baseline on the device's
                                    # view (as the default corrects the best on the
                                    # simulator's): on the tuned PD it reached 9.6 / 18.2 deg
                                    # at 2.6M steps against the profile's 3.05 / 7.18 (README)

baselines:
  phase: estimated                  # the only phase the sensor observation has
  pd:                               # tuned on this file (configs/sweeps/baselines_sensors.yaml,
                                    # 200 trials, 2026-12-24): far softer at the hip than on
                                    # the simulator's clock (2,888 / 1,495 N·m/rad), whose
                                    # stiffness turns a phase error into torque that moves
                                    # the thigh the estimator reads
    hip_kp_nm_per_rad: 93.0
    knee_kp_nm_per_rad: 725.0
    hip_kd_nm_s_per_rad: 0.305
    knee_kd_nm_s_per_rad: 51.1
  profile:                          # tuned on this file (configs/sweeps/profile_sensors.yaml,
                                    # 200 trials, 2026-12-24; its best trial's values: rounded
                                    # to three figures they give 1.53 + 4.76 deg on the
                                    # validation episodes against 1.41 + 4.63)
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
