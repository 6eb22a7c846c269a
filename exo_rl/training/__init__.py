"""PPO training of assist policies (stable-baselines3), its run folder and its callbacks."""
