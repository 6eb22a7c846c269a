"""The sensors a hip-knee exoskeleton carries: their resolution, noise and bias.

Part of the env's config (``env.observation.sensors``), read with ``observation.mode:
sensors`` (:mod:`exo_rl.device.sensors` models them). The defaults are a device built from
common parts, each with its source: a 14-bit absolute magnetic encoder at each motorised joint
(e.g. AMS AS5047P/AS5048A, 16384 counts per turn); a 6-axis MEMS IMU on each thigh cuff (Bosch
BMI160 datasheet: gyroscope noise density 0.007 °/s/√Hz, about 0.1 °/s rms over 200 Hz, and
zero-rate offset ± 3 °/s; accelerometer noise density 180 µg/√Hz, 1.8 mg ≈ 0.02 m/s² rms over
100 Hz, and zero-g offset ± 40 mg ≈ 0.4 m/s²), the noise here raised for the cuff's strap and
soft tissue; force-sensing insoles read as contact against a threshold of body weight.
"""

from __future__ import annotations

from pydantic import Field

from exo_rl.config.section import Section


class SensorConfig(Section):
    """Resolution, noise and per-episode bias of the device's sensors (module docstring)."""

    encoder_counts_per_rev: int = Field(
        16384, ge=64, le=1 << 24, description="joint encoder resolution, counts per turn"
    )
    velocity_cutoff_hz: float = Field(
        20.0,
        ge=0.5,
        le=500.0,
        description="first-order low-pass of the encoders' backward-difference velocity, Hz",
    )
    gyro_noise_deg_s: float = Field(
        0.5, ge=0.0, le=100.0, description="thigh gyroscope white noise, rms per sample, deg/s"
    )
    gyro_bias_deg_s: float = Field(
        3.0,
        ge=0.0,
        le=100.0,
        description="its bias, drawn per episode uniformly in ± this (turn-on offset), deg/s",
    )
    accel_noise_m_s2: float = Field(
        0.2, ge=0.0, le=50.0, description="thigh accelerometer white noise, rms per sample, m/s²"
    )
    accel_bias_m_s2: float = Field(
        0.4, ge=0.0, le=50.0, description="its bias per axis, drawn per episode in ± this, m/s²"
    )
    insole_noise_fraction: float = Field(
        0.03,
        ge=0.0,
        le=1.0,
        description="insole force noise, rms per sample, fraction of body weight",
    )
    insole_threshold_fraction: float = Field(
        0.05,
        ge=0.0,
        le=1.0,
        description="an insole reads contact above this fraction of body weight",
    )
