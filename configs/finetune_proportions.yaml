# The proportions pair's student (configs/distill_proportions.yaml, shipped in
# policies/distill_proportions, its best agent) trained on by PPO on its own view: DAgger fits
# the student to its teacher's commands at the states it visits, and where it cannot imitate
# (the wearer out of the teacher's range, the sensors' delay) it never learns from what its own
# errors cost; PPO does, from the return it loses when it trips. The same sensor observation,
# actuator draws, residual base, wearers and reward as the student's (the tracking at
# sigma = 3 deg, the toe's clearance paid linearly); PPO's first 250k steps train the value
# network alone (the student's was never trained: train.critic_warmup_steps), its step size a
# third of a fresh run's so as to correct the imitation rather than relearn it.
#   python train.py --config configs/finetune_proportions.yaml --out runs/finetune_proportions
extends: distill_proportions.yaml
name: finetune_proportions

ppo:
  learning_rate: 1.0e-4

train:
  total_timesteps: 2_000_000
  init_from: policies/distill_proportions
  init_model: best
  critic_warmup_steps: 250_000

distill:
  teacher: null
