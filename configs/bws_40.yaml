# Treadmill walking with 40 % body-weight support (base.yaml: 30 %), as early in gait training.
extends: specialist.yaml
name: bws_40

env:
  support:
    body_weight_support: 0.4        # fraction of body weight carried by the harness
