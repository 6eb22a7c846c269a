"""The exported policy's interface: what a device integrator needs beside the ONNX file.

:func:`interface` describes one exported run as plain data (written as ``policy.json``):

- ``input``: the tensor's name and shape, and each part of the observation (its slice, units
  and entries, :data:`exo_rl.envs.observations.PART_UNITS`): raw values, the normalisation is
  inside the graph;
- ``output``: the motors the action's entries drive, their peak torques, design limits and
  slew-rate limit (the torque is the command × the peak; training did not clip it to the
  design limit, which the reward keeps);
- ``control_period_s``: the step the policy was trained at;
- ``residual``: for a residual policy, its base (the analytic controller the action adds to,
  run on the device's side: ``clip(authority · action + base(observation), -1, 1)``) with its
  gains, and the file of its tables for one wearer (:func:`exo_rl.export.exporter.base_tables`);
  None otherwise;
- ``source``: the run folder, the agent used, its training steps and the packages' versions;
- ``onnx``, ``onnx_sha256`` (and ``residual.tables_sha256``): the files, as they were checked.
"""

from __future__ import annotations

from typing import Any

from exo_rl.config.env import EnvConfig
from exo_rl.config.run import RunConfig
from exo_rl.envs.observations import FITTING, PART_UNITS, ObservationLayout
from exo_rl.names import MOTOR_JOINT, MOTORISED_JOINTS, N_MOTOR, SIDES

SCHEMA = "exo_rl.export/1"
INPUT = "observation"
OUTPUT = "action"
MOTOR_NAMES = tuple(f"{side} {joint}" for side in SIDES for joint in MOTORISED_JOINTS)
TABLES_NOTE = (
    "numpy .npz, for the wearer of the fitting it holds: phase (n,), feedforward_nm (n, 4: "
    "each motor's torque at the right leg's phase), reference_velocity_rad_s (n, 4, the "
    "same), kp_nm_per_rad and kd_nm_s_per_rad (4,; 0 without a PD), fitting "
    "(stature m, mass kg, stride s); linear interpolation over the phase "
    "atan2(sin, cos) / 2 pi mod 1 of the observation's gait_phase_sin_cos"
)
NO_TABLES_NOTE = (
    "the run draws its wearers: export with --wearer CONFIG (a config of one wearer) for the "
    "base's tables of that wearer"
)


def _parts(layout: ObservationLayout) -> list[dict[str, Any]]:
    parts = []
    for name, part in layout.slices.items():
        entry: dict[str, Any] = {
            "name": name,
            "start": part.start,
            "stop": part.stop,
            "units": PART_UNITS[name],
        }
        if name == "fitting":
            entry["entries"] = [f for f, _, _ in FITTING]
        parts.append(entry)
    return parts


def _residual(
    run: RunConfig, pd_gains: dict[str, float] | None, tables: str | None
) -> dict[str, Any] | None:
    t = run.train
    if not t.residual:
        return None
    lag = run.baselines.lagrange
    base: dict[str, Any] = {
        "base": t.residual_base,
        "authority": t.residual_authority,
        "command": "clip(authority * action + base_action(observation), -1, 1) per motor; "
        "base_action = clip(clip(base torque, -design limit, +design limit) / peak, -1, 1)",
        "tables": tables,
        "tables_note": TABLES_NOTE if tables else NO_TABLES_NOTE,
        "feedforward": {
            "equations": lag.equations,
            "share": lag.share,
            "phases": lag.phases,
            "what": "the Lagrange torque of the reference gait for the wearer's fitting, over "
            "the gait phase (exo_rl.control.baselines.LagrangeFeedforward)",
        },
        "pd": None,
    }
    if pd_gains is not None:
        base["pd"] = {
            **pd_gains,
            "what": "kp (q_ref - q) + kd (qd_ref - qd) on each motor's joint, the same gains on "
            "both legs (exo_rl.control.baselines.FeedforwardPD)",
        }
    return base


def _motor_parts(layout: ObservationLayout) -> dict[str, Any]:
    """Where the motors' joint angles and velocities are (their part, the entries in it)."""
    if layout.sensors:
        index, angles, velocities = (
            list(range(N_MOTOR)),
            "encoder_angle_rad",
            "encoder_velocity_rad_s",
        )
        note = (
            "the sensor observation: the device computes it (exo_rl.envs.sensor_observation: "
            "encoders, the velocity filter, the thigh IMUs, the insoles, the phase estimator "
            "of exo_rl.device.phase_estimation and its reference table)"
        )
    else:
        index, angles, velocities = list(MOTOR_JOINT), "joint_angle_rad", "joint_velocity_rad_s"
        note = "the simulator's state, clock and the wearer's reference (privileged)"
    return {
        "observation_mode": "sensors" if layout.sensors else "privileged",
        "observation_note": note,
        "motor_angles": {"part": angles, "index": index},
        "motor_velocities": {"part": velocities, "index": index},
    }


def interface(
    run: RunConfig,
    env: EnvConfig,
    layout: ObservationLayout,
    motors: tuple[int, ...],
    source: dict[str, Any],
    pd_gains: dict[str, float] | None = None,
    tables: str | None = None,
) -> dict[str, Any]:
    """The interface of a run's exported policy (module docstring).

    Args:
        run: the run's config (its residual base and options).
        env: the env the export was checked on (its exoskeleton and control period).
        layout: its observation layout.
        motors: the motor each action entry drives (positions in :data:`MOTOR_NAMES`).
        source: the run folder, the agent used, its steps and versions.
        pd_gains: a residual base's PD gains as the policy runs them, or None.
        tables: the file of a residual base's tables for one wearer, or None.
    """
    exo = env.exo
    return {
        "schema": SCHEMA,
        "onnx": None,  # the exporter names the file
        "input": {
            "name": INPUT,
            "shape": ["batch", layout.size],
            "dtype": "float32",
            "parts": _parts(layout),
            "low": layout.low.tolist(),
            "high": layout.high.tolist(),
            **_motor_parts(layout),
        },
        "output": {
            "name": OUTPUT,
            "shape": ["batch", len(motors)],
            "dtype": "float32",
            "range": [-1.0, 1.0],
            "motors": [MOTOR_NAMES[m] for m in motors],
            "motor_index": list(motors),
            "peak_torque_nm": [exo.motor_peaks_nm[m] for m in motors],
            "design_limit_nm": [exo.motor_limits_nm[m] for m in motors],
            "torque_rate_limit_nm_per_s": exo.torque_rate_limit_nm_per_s,
            "actuator_trained_on": {  # a value, or the range drawn per episode in training
                key: getattr(run.env.exo, key)
                for key in ("latency_s", "motor_time_constant_s", "joint_friction_nm")
            },
            "units": "the policy's own action (a residual's, before its base is added); the "
            "motor's command, a fraction of its peak torque, clinical signs (flexion +)",
            "torque_note": "torque = command x peak, N·m. In training the motors applied it as "
            "it was (the design limit is the reward's, not a clip), each command stepping "
            "toward the new one by at most torque_rate_limit_nm_per_s x control_period_s "
            "when that is set; clipping at the design limit on the device is a safety choice",
        },
        "control_period_s": env.sim.control_dt_s,
        "residual": _residual(run, pd_gains, tables),
        "source": source,
    }
