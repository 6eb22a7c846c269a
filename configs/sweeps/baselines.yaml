# The Lagrange + PD baseline's gains (lagrange_pd), tuned with a budget of its own: 200
# evaluations of 4 validation episodes of 10 s (seeds 500-503, never the held-out 1000-1007),
# TPE. Objective as the policy's sweeps: the impaired leg's hip + knee RMSE, never over the
# design limits, no falls. The feedforward is the Lagrange baseline's (baselines.lagrange).
# The gains range over four decades, log-uniform: the best (2,888 / 1,495 N·m/rad at hip /
# knee, 2026-12-24) lies inside; two narrower boxes (up to 600 / 400 and 30 / 20 N·m·s/rad,
# then 3,000 / 300) each put it on their edge.
name: baselines
base:
  config: ../base.yaml
trial: evaluate
space:
  baselines.pd.hip_kp_nm_per_rad: {type: float, low: 1.0, high: 30000.0, log: true}
  baselines.pd.knee_kp_nm_per_rad: {type: float, low: 1.0, high: 30000.0, log: true}
  baselines.pd.hip_kd_nm_s_per_rad: {type: float, low: 0.1, high: 1000.0, log: true}
  baselines.pd.knee_kd_nm_s_per_rad: {type: float, low: 0.1, high: 1000.0, log: true}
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
