# The Lagrange + PD baseline's gains for the overground config (configs/overground.yaml), with
# the same budget as on the treadmill (configs/sweeps/baselines.yaml): 200 TPE evaluations of 4
# validation episodes of 10 s, never over the design limits, no falls.
extends: baselines.yaml
name: baselines_overground
base:
  config: ../overground.yaml
