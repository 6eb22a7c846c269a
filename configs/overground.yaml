# The default wearer walking overground (base.yaml: on the treadmill): the pelvis free fore-aft
# as well, the harness of an overground body-weight-support system carrying 30 % as in base.
extends: base.yaml
name: overground

env:
  support:
    mode: overground                # pelvis free fore-aft and vertically
