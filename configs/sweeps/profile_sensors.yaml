# The phase-scheduled profile (phase_profile) for the device's view (configs/sensors.yaml: it
# walks on the estimated phase), with the same budget as on the simulator's clock
# (configs/sweeps/profile.yaml): 200 TPE evaluations of 4 validation episodes of 10 s.
extends: profile.yaml
name: profile_sensors
base:
  config: ../sensors.yaml
