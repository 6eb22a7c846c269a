# The Lagrange feedforward baseline's own settings on a grid: the share of the torque the
# exoskeleton supplies and whether it assists in swing only (8 evaluations of 4 validation
# episodes). The residual policy trains on this feedforward too (baselines.lagrange).
name: lagrange
base:
  config: ../base.yaml
trial: evaluate
space:
  baselines.lagrange.share: {type: categorical, choices: [0.25, 0.5, 0.75, 1.0]}
  baselines.lagrange.phases: {type: categorical, choices: [all, swing]}
objective:
  policy: lagrange
  metrics:
    legs.impaired.hip.tracking_rmse_deg: 1.0
    legs.impaired.knee.tracking_rmse_deg: 1.0
constraints:
  exo.fraction_over_limit_any: 0.0
  episode.fell: 0.0
validation: {seed: 500, episodes: 4}
sampler: {type: grid}
trials: 8
