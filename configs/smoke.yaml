# A tiny budget for tests and CI: trains, checkpoints and evaluates in seconds on a CPU.
# 2 envs x 256 steps = 512-step rollouts (4 minibatches of 128), 4 rollouts in all.
extends: base.yaml
name: smoke

env:
  sim:
    episode_duration_s: 2.0         # s (100 policy steps)

ppo:
  n_steps: 256
  batch_size: 128
  n_epochs: 2

train:
  total_timesteps: 2048
  n_envs: 2
  checkpoint_every_steps: 1024
  eval_every_steps: 1024
  eval_episodes: 1
  progress_bar: false

evaluation:
  episodes: 1
