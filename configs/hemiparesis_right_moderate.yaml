# Moderate stroke hemiparesis of the right leg (about the defaults of base.yaml, mirrored).
# strength: fraction of the healthy joint torque (and of its peak) the wearer still produces,
#   drawn per episode from [lo, hi]: the hip at about half, knee and ankle at about a third.
# spasticity_nm_s_per_rad: extra resisting torque per rad/s of stretch velocity above
#   spasticity_threshold_deg_s: quadriceps spasticity resisting knee flexion (~2.5-5 N·m at a
#   350 deg/s knee swing).
extends: specialist.yaml
name: hemiparesis_right_moderate

env:
  impairment:
    side: right
    hip:
      strength: [0.5, 0.7]
      spasticity_nm_s_per_rad: [0.0, 0.0]
    knee:
      strength: [0.25, 0.4]
      spasticity_nm_s_per_rad: [0.5, 1.0]
      spasticity_threshold_deg_s: 60.0
      spasticity_direction: flexion  # spastic extensors (quadriceps): knee flexion is resisted
    ankle:
      strength: [0.2, 0.4]
      spasticity_nm_s_per_rad: [0.0, 0.0]
