# Assist as needed: the generalist (base.yaml) with the two rehabilitation terms of the reward
# switched on. The device's torque costs in proportion to the wearer's capacity it leaves
# unused (unused_capacity_l1: help where the wearer's own servo is at its limit, not where it
# could do the work), and the healthy leg's error beyond what it shows unassisted costs
# (healthy_harm_l2, its band reward.do_no_harm_band_deg). The residual's base is feedforward
# + PD at half the tuned gains: on the tuned PD itself the device's share is the base's,
# whatever the price, and at 0.3 of them the policy gave back torque but tracked 1.5 x worse
# than the default over three seeds (README "Assist as needed": the pilots and both bases).
extends: base.yaml
name: assist_as_needed

env:
  reward:
    weights:
      unused_capacity_l1: -0.3      # per step; the tracking term gives at most 1
      healthy_harm_l2: -0.1

train:
  residual_pd_scale: 0.5            # of baselines.pd's gains, in the residual's base only
