# Mild stroke hemiparesis of the left leg.
# strength: fraction of the healthy joint torque (and of its peak) the wearer still produces,
#   drawn per episode from [lo, hi]: mild weakness, the ankle (distal) weakest.
# spasticity_nm_s_per_rad: extra resisting torque per rad/s of stretch velocity above
#   spasticity_threshold_deg_s; here a slight catch of the quadriceps (resisting knee flexion),
#   felt only in fast swing (~1.5 N·m at a 350 deg/s knee swing at the upper value).
extends: specialist.yaml
name: hemiparesis_left_mild

env:
  impairment:
    side: left
    hip:
      strength: [0.8, 0.9]
      spasticity_nm_s_per_rad: [0.0, 0.0]
    knee:
      strength: [0.6, 0.8]
      spasticity_nm_s_per_rad: [0.0, 0.3]
      spasticity_threshold_deg_s: 90.0
      spasticity_direction: flexion  # spastic extensors (quadriceps): knee flexion is resisted
    ankle:
      strength: [0.5, 0.7]
      spasticity_nm_s_per_rad: [0.0, 0.0]
