"""Studies beside the environment: the paper's Adams runs in MuJoCo, the walk, sizing."""
