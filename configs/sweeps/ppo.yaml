# PPO's hyperparameters on the default config, each trial a third of the default budget
# (500k steps, about 4 min on 2 cores), pruned on its evaluations during training (median of
# the trials before it at the same step). Objective: the impaired leg's hip + knee RMSE on 4
# validation episodes (seeds 500-503), never over the design limits, no falls.
name: ppo
base:
  config: ../base.yaml
  set: [train.total_timesteps=5e5, train.eval_every_steps=1e5, train.eval_episodes=2]
trial: train
space:
  ppo.learning_rate: {type: float, low: 3.0e-5, high: 1.0e-3, log: true}
  ppo.n_epochs: {type: int, low: 3, high: 20}
  ppo.gamma: {type: categorical, choices: [0.97, 0.98, 0.99, 0.995]}
  ppo.gae_lambda: {type: float, low: 0.8, high: 0.99}
  ppo.clip_range: {type: categorical, choices: [0.1, 0.2, 0.3]}
  ppo.ent_coef: {type: float, low: 1.0e-6, high: 1.0e-2, log: true}
  ppo.log_std_init: {type: float, low: -2.0, high: 0.0}
  ppo.net_arch: {type: categorical, choices: [[64, 64], [128, 128], [256, 256]]}
objective:
  policy: trained
  metrics:
    legs.impaired.hip.tracking_rmse_deg: 1.0
    legs.impaired.knee.tracking_rmse_deg: 1.0
constraints:
  exo.fraction_over_limit_any: 0.0
  episode.fell: 0.0
validation: {seed: 500, episodes: 4}
sampler: {type: tpe, seed: 0, n_startup_trials: 8}
pruner: {type: median, n_startup_trials: 5, n_warmup_steps: 200000}
trials: 40
