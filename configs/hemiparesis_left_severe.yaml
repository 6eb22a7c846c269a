# Severe stroke hemiparesis of the left leg.
# strength: fraction of the healthy joint torque (and of its peak) the wearer still produces,
#   drawn per episode from [lo, hi]: a weak hip, a knee that barely extends on its own and a
#   near-paralysed ankle (foot drop).
# spasticity_nm_s_per_rad: extra resisting torque per rad/s of stretch velocity above
#   spasticity_threshold_deg_s: strong quadriceps spasticity (stiff-knee gait: knee flexion in
#   swing is resisted, ~8-14 N·m at a 350 deg/s swing) and plantarflexor spasticity
#   (dorsiflexion is resisted), both from a low threshold.
extends: specialist.yaml
name: hemiparesis_left_severe

env:
  impairment:
    side: left
    hip:
      strength: [0.3, 0.45]
      spasticity_nm_s_per_rad: [0.0, 0.0]
    knee:
      strength: [0.1, 0.2]
      spasticity_nm_s_per_rad: [1.5, 2.5]
      spasticity_threshold_deg_s: 30.0
      spasticity_direction: flexion  # spastic extensors (quadriceps): knee flexion is resisted
    ankle:
      strength: [0.0, 0.1]
      spasticity_nm_s_per_rad: [0.1, 0.3]
      spasticity_threshold_deg_s: 30.0
      spasticity_direction: flexion  # spastic plantarflexors: dorsiflexion is resisted
