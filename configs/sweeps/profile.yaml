# The phase-scheduled profile baseline (phase_profile), tuned with the same budget as the
# Lagrange + PD's gains (configs/sweeps/baselines.yaml): 200 evaluations of 4 validation
# episodes of 10 s (seeds 500-503, never the held-out 1000-1007), TPE, the same objective
# (the impaired leg's hip + knee RMSE, never over the design limits, no falls). Each joint's
# flexion and extension bump: its peak per body mass, its timing and its width.
name: profile
base:
  config: ../base.yaml
trial: evaluate
space:
  baselines.profile.hip_flexion_nm_per_kg: {type: float, low: 0.0, high: 1.5}
  baselines.profile.hip_flexion_peak_percent: {type: float, low: 0.0, high: 100.0}
  baselines.profile.hip_flexion_width_percent: {type: float, low: 10.0, high: 60.0}
  baselines.profile.hip_extension_nm_per_kg: {type: float, low: 0.0, high: 1.5}
  baselines.profile.hip_extension_peak_percent: {type: float, low: 0.0, high: 100.0}
  baselines.profile.hip_extension_width_percent: {type: float, low: 10.0, high: 60.0}
  baselines.profile.knee_flexion_nm_per_kg: {type: float, low: 0.0, high: 1.5}
  baselines.profile.knee_flexion_peak_percent: {type: float, low: 0.0, high: 100.0}
  baselines.profile.knee_flexion_width_percent: {type: float, low: 10.0, high: 60.0}
  baselines.profile.knee_extension_nm_per_kg: {type: float, low: 0.0, high: 1.5}
  baselines.profile.knee_extension_peak_percent: {type: float, low: 0.0, high: 100.0}
  baselines.profile.knee_extension_width_percent: {type: float, low: 10.0, high: 60.0}
objective:
  policy: phase_profile
  metrics:
    legs.impaired.hip.tracking_rmse_deg: 1.0
    legs.impaired.knee.tracking_rmse_deg: 1.0
constraints:
  exo.fraction_over_limit_any: 0.0
  episode.fell: 0.0
validation: {seed: 500, episodes: 4}
sampler: {type: tpe, seed: 0, n_startup_trials: 20}
trials: 200
