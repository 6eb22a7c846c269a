# The Lagrange + PD baseline's gains for the device's view (configs/sensors.yaml: the estimated
# phase and the device's reference, the encoders' angles and filtered velocities, the actuator
# drawn per episode), with the same budget as on the simulator's clock
# (configs/sweeps/baselines.yaml): 200 TPE evaluations of 4 validation episodes of 10 s, never
# over the design limits, no falls.
extends: baselines.yaml
name: baselines_sensors
base:
  config: ../sensors.yaml
