"""The observation of ``observation.mode: sensors``: what the device measures and infers.

Layout: :func:`exo_rl.envs.observations.make_sensor_layout`. Each control step
:class:`SensorObservation` reads the device's sensors (:mod:`exo_rl.device.sensors`: encoders,
thigh IMUs, insoles), updates its gait-phase estimator (:mod:`exo_rl.device.phase_estimation`,
from the encoders' hip angles and the insoles) and shows the reference of the device's model
of the wearer at the estimated phase (:class:`exo_rl.device.phase_estimation.DeviceReference`).
The previous action and the fitting are the device's own; they are taken from the simulator's
observation, which the compiled step writes in either mode. Nothing of the simulator's clock,
the wearer's reference or the pelvis reaches this observation.

The estimator's prior, the device's gait, is that of :func:`exo_rl.device.fitting.device_env`
at the episode's fitting: the config's centre at the stature, mass and stride time entered.
"""

from __future__ import annotations

import math
from collections import OrderedDict

import mujoco
import numpy as np
from numpy.typing import NDArray

from exo_rl.config.env import EnvConfig
from exo_rl.device.fitting import Fitting, device_env, episode_fitting
from exo_rl.device.phase_estimation import PhasePortrait
from exo_rl.device.sensors import DeviceSensors, Readings, SensorAddresses
from exo_rl.envs.observations import ObservationLayout
from exo_rl.sim.plan import reference_gait

Float32Array = NDArray[np.float32]
ESTIMATORS_KEPT = 64  # phase estimators kept for fittings seen again (a few kB each)
_HIPS = [0, 2]  # the hips among the encoders (motor order)


class SensorObservation:
    """The sensor observation of one env (see the module docstring)."""

    def __init__(self, cfg: EnvConfig, layout: ObservationLayout, simulator: ObservationLayout):
        """For an env of ``cfg``: its sensor ``layout`` and the compiled step's ``simulator``."""
        self.cfg, self.layout, self.simulator = cfg, layout, simulator
        self.sensors = DeviceSensors(cfg.observation.sensors, cfg.sim.control_dt_s)
        self._model: mujoco.MjModel | None = None
        self._where: SensorAddresses | None = None
        self._estimators: OrderedDict[Fitting, PhasePortrait] = OrderedDict()
        self.estimator: PhasePortrait | None = None
        self.phase = 0.0  # the right leg's estimated phase, [0, 1)
        # the simulator's (privileged) observation of this step, as the compiled step wrote
        # it: the view a privileged teacher takes of the student's state (distillation)
        self.simulator_view = np.zeros(simulator.size, np.float32)
        self._previous = np.zeros(layout.size, np.float32)

    def start(
        self,
        episode: EnvConfig,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        simulated: Float32Array,
        rng: np.random.Generator,
    ) -> Float32Array:
        """The first observation of an episode of config ``episode`` (its model and data)."""
        if model is not self._model or self._where is None:
            self._model, self._where = model, SensorAddresses.from_model(model)
        self.estimator = self._estimator(episode_fitting(episode))
        self.estimator.reset()
        readings = self.sensors.reset(self._where, data, rng)
        return self._write(readings, simulated, first=True)

    def next(
        self, data: mujoco.MjData, simulated: Float32Array, rng: np.random.Generator
    ) -> Float32Array:
        """The observation after a control step."""
        if self._where is None:
            raise RuntimeError("SensorObservation.next before start")
        return self._write(self.sensors.read(self._where, data, rng), simulated, first=False)

    def _estimator(self, fitting: Fitting) -> PhasePortrait:
        estimator = self._estimators.pop(fitting, None)
        if estimator is None:
            if len(self._estimators) >= ESTIMATORS_KEPT:
                self._estimators.popitem(last=False)
            gait = reference_gait(device_env(self.cfg, fitting))
            estimator = PhasePortrait(gait, self.cfg.sim.control_dt_s)
        self._estimators[fitting] = estimator
        return estimator

    def _write(self, readings: Readings, simulated: Float32Array, first: bool) -> Float32Array:
        layout, estimator = self.layout, self.estimator
        assert estimator is not None
        self.simulator_view = simulated  # a new array every step, never written into
        self.phase = estimator.update(readings.angle_rad[_HIPS], readings.contact)
        values = np.zeros(layout.size)
        parts: dict[str, object] = {
            "encoder_angle_rad": readings.angle_rad,
            "encoder_velocity_rad_s": readings.velocity_rad_s,
            "thigh_gyro_rad_s": readings.gyro_rad_s,
            "thigh_accel_m_s2": readings.accel_m_s2.ravel(),
            "insole_contact": readings.contact,
            "gait_phase_sin_cos": (
                math.sin(2.0 * math.pi * self.phase),
                math.cos(2.0 * math.pi * self.phase),
            ),
            "reference_angle_rad": estimator.reference.at(
                self.phase, self.cfg.observation.lookahead_s
            ),
            "previous_action": self.simulator.part(simulated, "previous_action"),
        }
        if "fitting" in layout.slices:
            parts["fitting"] = self.simulator.part(simulated, "fitting")
        for name, value in parts.items():
            values[layout.slices[name]] = np.asarray(value, dtype=np.float64)
        if "history" in layout.slices:
            self._remember(values, first)
        obs = np.clip(values, layout.low, layout.high).astype(np.float32)
        self._previous = obs
        return obs

    def _remember(self, values: NDArray[np.float64], first: bool) -> None:
        """The history blocks: the newest the previous observation's, each older one further."""
        layout = self.layout
        source = values if first else self._previous
        newest = np.concatenate([source[layout.slices[name]] for name in layout.history_parts])
        history = layout.slices["history"]
        block = newest.size
        if first:
            values[history] = np.tile(newest, (history.stop - history.start) // block)
        else:
            older = self._previous[history.start : history.stop - block]
            values[history] = np.concatenate([newest, older])
