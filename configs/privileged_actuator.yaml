# The device's actuator with the simulator's view: sensors.yaml (the same wearers, actuator
# draws, reward and residual base) but the privileged observation (the simulator's clock, the
# wearer's reference, exact velocities, the pelvis). Two uses: the privileged reference the
# sensor policy is measured against (only the observation differs), and the teacher the
# sensor student is distilled from (configs/distill.yaml; exo_rl.training.distillation).
extends: sensors.yaml
name: privileged_actuator

env:
  observation:
    mode: privileged
    history_steps: 0                # its exact velocities and last command stand for the
                                    # sensors' history; and the compiled step writes this
                                    # observation in sensor mode too, so a sensor env shows
                                    # the teacher its own view (distillation)

baselines:
  phase: simulator                  # the phase this observation shows
