# Seeds x conditions: the default config trained with 5 seeds, every trial evaluated on the same
# validation episodes; the report gives the objective's mean and 95 % confidence interval over
# the seeds (one full default training each: about 13 min on 2 cores).
name: seeds
base:
  config: ../base.yaml
trial: train
space:
  train.seed: {type: categorical, choices: [0, 1, 2, 3, 4]}
objective:
  policy: trained
  metrics:
    legs.impaired.hip.tracking_rmse_deg: 1.0
    legs.impaired.knee.tracking_rmse_deg: 1.0
constraints:
  exo.fraction_over_limit_any: 0.0
  episode.fell: 0.0
validation: {seed: 500, episodes: 8}
sampler: {type: grid}
trials: 5
