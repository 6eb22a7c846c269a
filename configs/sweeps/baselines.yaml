# The Lagrange + PD baseline's gains (lagrange_pd), tuned with a budget of its own: 200
# evaluations of 4 validation episodes of 10 s (seeds 500-503, never the held-out 1000-1007),
# TPE. Objective as the policy's sweeps: the impaired leg's hip + knee RMSE, never over the
# design limits, no falls. The feedforward is the Lagrange baseline's (baselines.lagrange).
name: baselines
base:
  config: ../base.yaml
trial: evaluate
space:
  baselines.pd.hip_kp_nm_per_rad: {type: float, low: 0.0, high: 600.0}
  baselines.pd.knee_kp_nm_per_rad: {type: float, low: 0.0, high: 400.0}
  baselines.pd.hip_kd_nm_s_per_rad: {type: float, low: 0.0, high: 30.0}
  baselines.pd.knee_kd_nm_s_per_rad: {type: float, low: 0.0, high: 20.0}
objective:
  policy: lagrange_pd
  metrics:
    legs.impaired.hip.tracking_rmse_deg: 1.0
    legs.impaired.knee.tracking_rmse_deg: 1.0
constraints:
  exo.fraction_over_limit_any: 0.0
  episode.fell: 0.0
validation: {seed: 500, episodes: 4}
sampler: {type: tpe, seed: 0, n_startup_trials: 20}
trials: 200
