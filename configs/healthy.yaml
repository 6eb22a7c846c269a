# A wearer without impairment: full strength, no spasticity, normal range of motion on both
# legs. The exoskeleton only has to follow (or help along) the reference gait; useful as the
# reference point of every impaired variant.
extends: specialist.yaml
name: healthy

env:
  impairment:
    hip: {strength: [1.0, 1.0], spasticity_nm_s_per_rad: [0.0, 0.0], rom_deg: null}
    knee: {strength: [1.0, 1.0], spasticity_nm_s_per_rad: [0.0, 0.0], rom_deg: null}
    ankle: {strength: [1.0, 1.0], spasticity_nm_s_per_rad: [0.0, 0.0], rom_deg: null}
  reward:
    impaired_leg_weight: 1.0        # no impaired leg: both legs' tracking errors count alike
