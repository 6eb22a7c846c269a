"""The device's sensors: joint encoders, thigh IMUs and insoles, read from the simulation.

What a hip-knee exoskeleton measures each control step (``observation.mode: sensors``; its
numbers: :class:`exo_rl.config.sensors.SensorConfig`):

- **Encoders** at the motorised joints: the joint angle rounded to the encoder's resolution
  (2π / counts per turn). Their velocity is the backward difference of two readings one
  control step apart through a first-order low-pass (``velocity_cutoff_hz``), never the
  simulator's joint velocity; the first reading of an episode has no predecessor and reads 0.
- **IMUs** on the thigh cuffs (MuJoCo's ``gyro`` and ``accelerometer`` at a site half-way
  down each thigh, :func:`exo_rl.sim.builder.build_spec`): the sagittal angular velocity
  (flexion positive: the gyro's reading along the hip's axis) and the specific force in the
  thigh's frame (anterior, along the thigh toward the hip), each with white noise per sample
  and a bias drawn once per episode (a turn-on offset). The accelerometer is MuJoCo's, from
  the forward pass's acceleration: under the implicit integrators the servos' damping acts
  implicitly and the realised acceleration differs from it (about a quarter, RMS, on a
  walking thigh; the explicit integrator's agrees, ``tests/device/test_sensors.py``).
- **Insoles**: each foot's net normal force on the floor (a MuJoCo contact sensor summing its
  contacts) as a fraction of body weight, with noise, read as contact above a threshold.

MuJoCo computes its sensors in a step's forward pass, before it integrates: the IMUs' and
insoles' readings after a control step are of the state one physics step (2 ms) before its
end, a sample's age on a device; the encoders read the joints at the end. The noise comes from
the generator passed in (the env's, so an episode is reproducible).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from exo_rl import names
from exo_rl.config.sensors import SensorConfig
from exo_rl.names import MOTORISED_JOINTS, SIDES, JointName, Side
from exo_rl.robot.dynamics import STANDARD_GRAVITY

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
_ANTERIOR, _LATERAL, _ALONG = 0, 1, 2  # a thigh site's axes: x anterior, y, z toward the hip
_VERTICAL = 2  # world z


@dataclass(frozen=True)
class Readings:
    """One control step's readings (every array in the sensor observation's units and order).

    Attributes:
        angle_rad: the encoders, (4,): left hip, knee, right hip, knee.
        velocity_rad_s: their filtered backward difference, (4,).
        gyro_rad_s: the thighs' sagittal angular velocity (flexion +), (2,): left, right.
        accel_m_s2: the thighs' specific force (anterior, along the thigh), (2, 2).
        contact: the insoles' contact, 0 or 1, (2,).
    """

    angle_rad: FloatArray
    velocity_rad_s: FloatArray
    gyro_rad_s: FloatArray
    accel_m_s2: FloatArray
    contact: FloatArray


@dataclass(frozen=True, eq=False)  # arrays: no generated == or hash
class SensorAddresses:
    """Where a model keeps what the sensors read (looked up by name once per model).

    Attributes:
        qpos: qpos address of each motorised joint, (4,) in motor order.
        gyro: sensordata address of each thigh's gyroscope (3 values), (2,).
        accel: of each thigh's accelerometer (3 values), (2,).
        insole: of each foot's net floor force (3 values, world frame), (2,).
        hip_axis: each hip's axis in its thigh's frame (the flexion direction), (2, 3).
        weight_n: the wearer's and the device's weight, N.
    """

    qpos: IntArray
    gyro: IntArray
    accel: IntArray
    insole: IntArray
    hip_axis: FloatArray
    weight_n: float

    @classmethod
    def from_model(cls, model: mujoco.MjModel) -> SensorAddresses:
        """Looks the device's joints and sensors up.

        Raises:
            KeyError: a model built without the device's sensors (``observation.mode``).
        """

        def sensor(name: str) -> int:
            i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, name)
            if i < 0:
                raise KeyError(f"the model has no sensor {name!r}: build it with sensors")
            return int(model.sensor_adr[i])

        def joint(side: Side, name: JointName) -> int:
            found = mujoco.mj_name2id(
                model, mujoco.mjtObj.mjOBJ_JOINT, names.joint_name(side, name)
            )
            return int(found)

        joints = [joint(side, j) for side in SIDES for j in MOTORISED_JOINTS]
        hips = [joint(side, "hip") for side in SIDES]
        return cls(
            qpos=np.array(model.jnt_qposadr[joints], np.intp),
            gyro=np.array([sensor(names.thigh_gyro_sensor_name(s)) for s in SIDES], np.intp),
            accel=np.array(
                [sensor(names.thigh_accelerometer_sensor_name(s)) for s in SIDES], np.intp
            ),
            insole=np.array([sensor(names.insole_sensor_name(s)) for s in SIDES], np.intp),
            hip_axis=np.array(model.jnt_axis[hips], np.float64),
            weight_n=float(np.sum(model.body_mass)) * STANDARD_GRAVITY,
        )


class DeviceSensors:
    """The sensors of one device over an episode: :meth:`reset`, then :meth:`read` each step."""

    def __init__(self, cfg: SensorConfig, dt_s: float) -> None:
        """Sensors of ``cfg`` read every ``dt_s`` seconds (the control period)."""
        self.cfg, self.dt_s = cfg, float(dt_s)
        self.resolution_rad = 2.0 * math.pi / cfg.encoder_counts_per_rev
        tau = 1.0 / (2.0 * math.pi * cfg.velocity_cutoff_hz)
        self.alpha = self.dt_s / (self.dt_s + tau)  # the discrete first-order low-pass
        self._last = np.zeros(len(SIDES) * len(MOTORISED_JOINTS))
        self._velocity = np.zeros_like(self._last)
        self._gyro_bias = np.zeros(len(SIDES))
        self._accel_bias = np.zeros((len(SIDES), 2))

    def reset(
        self, where: SensorAddresses, data: mujoco.MjData, rng: np.random.Generator
    ) -> Readings:
        """A new episode: new biases, the filter emptied; the first readings."""
        cfg = self.cfg
        self._gyro_bias = rng.uniform(-1.0, 1.0, len(SIDES)) * math.radians(cfg.gyro_bias_deg_s)
        self._accel_bias = rng.uniform(-1.0, 1.0, (len(SIDES), 2)) * cfg.accel_bias_m_s2
        self._last = self.encoders(data.qpos[where.qpos])
        self._velocity = np.zeros_like(self._last)
        return self._readings(where, data, rng, self._last)

    def read(
        self, where: SensorAddresses, data: mujoco.MjData, rng: np.random.Generator
    ) -> Readings:
        """This control step's readings (the encoders' velocity against the last step's)."""
        angle = self.encoders(data.qpos[where.qpos])
        difference = (angle - self._last) / self.dt_s
        self._velocity = self._velocity + self.alpha * (difference - self._velocity)
        self._last = angle
        return self._readings(where, data, rng, angle)

    def encoders(self, q: NDArray[Any]) -> FloatArray:
        """Joint angles as the encoders give them: rounded to their resolution, rad."""
        return np.round(np.asarray(q, np.float64) / self.resolution_rad) * self.resolution_rad

    def _readings(
        self,
        where: SensorAddresses,
        data: mujoco.MjData,
        rng: np.random.Generator,
        angle: FloatArray,
    ) -> Readings:
        cfg, sd = self.cfg, data.sensordata
        gyro = np.array([sd[a : a + 3] @ where.hip_axis[s] for s, a in enumerate(where.gyro)])
        gyro += self._gyro_bias + rng.normal(0.0, math.radians(cfg.gyro_noise_deg_s), len(SIDES))
        accel = np.array([sd[a : a + 3][[_ANTERIOR, _ALONG]] for a in where.accel])
        accel += self._accel_bias + rng.normal(0.0, cfg.accel_noise_m_s2, accel.shape)
        force = np.array([-sd[a + _VERTICAL] for a in where.insole]) / where.weight_n
        force += rng.normal(0.0, cfg.insole_noise_fraction, len(SIDES))
        contact = (force > cfg.insole_threshold_fraction).astype(np.float64)
        return Readings(angle, self._velocity.copy(), gyro, accel, contact)
