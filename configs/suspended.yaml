# The wearer suspended: pelvis fixed, feet clear of the ground (a leg-swing exercise; no
# contacts, so body-weight support has no effect here).
extends: specialist.yaml
name: suspended

env:
  support:
    mode: suspended
