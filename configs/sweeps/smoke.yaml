# A sweep in about a minute on a laptop CPU (2 workers), for tests and CI: four trials of the
# smoke run config (2,048 steps each), the learning rate and the network's width searched at
# random, each trial evaluated on 2 validation episodes of 2 s.
name: smoke
base:
  config: ../smoke.yaml
trial: train
space:
  ppo.learning_rate: {type: float, low: 1.0e-4, high: 1.0e-3, log: true}
  ppo.net_arch: {type: categorical, choices: [[32, 32], [64, 64]]}
objective:
  policy: trained
  metrics:
    legs.impaired.hip.tracking_rmse_deg: 1.0
    legs.impaired.knee.tracking_rmse_deg: 1.0
  direction: minimize
constraints:
  exo.fraction_over_limit_any: 0.0
validation: {seed: 500, episodes: 2}
sampler: {type: random, seed: 0}
pruner: {type: median, n_startup_trials: 2}
trials: 4
heartbeat: {interval_s: 2, grace_s: 10, max_retry: 1}
