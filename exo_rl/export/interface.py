"""The exported policy's interface: what a device integrator needs beside the ONNX file.

:func:`interface` describes one exported run as plain data (written as ``policy.json``):

- ``input``: the tensor's name and shape, and each part of the observation (its slice, units
  and entries, :data:`exo_rl.envs.observations.PART_UNITS`): raw values, the normalisation is
  inside the graph;
- ``output``: the motors the action's entries drive, their peak torques and design limits
  (the torque is the entry × the peak, clipped to ± the limit);
- ``control_period_s``: the step the policy was trained at;
- ``residual``: for a residual policy, its base (the analytic controller the action adds to,
  run on the device's side: ``clip(authority · action + base(observation), -1, 1)``) with its
  gains, and the file of its tables for one wearer (:func:`exo_rl.export.exporter.base_tables`);
  None otherwise;
- ``source``: the run folder, the agent used, its training steps and the packages' versions.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from exo_rl.config.run import RunConfig
from exo_rl.envs.observations import FITTING, PART_UNITS, ObservationLayout
from exo_rl.names import MOTORISED_JOINTS, SIDES

SCHEMA = "exo_rl.export/1"
INPUT = "observation"
OUTPUT = "action"
MOTOR_NAMES = tuple(f"{side} {joint}" for side in SIDES for joint in MOTORISED_JOINTS)
TABLES_NOTE = (
    "numpy .npz, for the wearer of the fitting it holds: phase (n,), feedforward_nm (n, 2: hip, "
    "knee of the right leg at its phase; the left leg at phase - 0.5), "
    "reference_velocity_rad_s (n, 4), kp_nm_per_rad and kd_nm_s_per_rad (4,), fitting "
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


def _residual(run: RunConfig, tables: str | None) -> dict[str, Any] | None:
    t = run.train
    if not t.residual:
        return None
    base: dict[str, Any] = {
        "base": t.residual_base,
        "authority": t.residual_authority,
        "tables": tables,
        "tables_note": TABLES_NOTE if tables else NO_TABLES_NOTE,
        "command": "clip(authority * action + base(observation), -1, 1) per motor, then x peak "
        "torque, clipped to the design limit",
        "feedforward": {
            "equations": run.baselines.lagrange.equations,
            "share": run.baselines.lagrange.share,
            "phases": run.baselines.lagrange.phases,
            "what": "the Lagrange torque of the reference gait for the wearer's fitting, over "
            "the gait phase (exo_rl.control.baselines.LagrangeFeedforward)",
        },
    }
    if t.residual_base == "lagrange_pd":
        pd = run.baselines.pd
        scale = t.residual_pd_scale
        base["pd"] = {
            "hip_kp_nm_per_rad": scale * pd.hip_kp_nm_per_rad,
            "knee_kp_nm_per_rad": scale * pd.knee_kp_nm_per_rad,
            "hip_kd_nm_s_per_rad": scale * pd.hip_kd_nm_s_per_rad,
            "knee_kd_nm_s_per_rad": scale * pd.knee_kd_nm_s_per_rad,
            "what": "kp (q_ref - q) + kd (qd_ref - qd) on each motor's joint "
            "(exo_rl.control.baselines.FeedforwardPD)",
        }
    return base


def interface(
    run: RunConfig,
    layout: ObservationLayout,
    motors: tuple[int, ...],
    onnx_file: str,
    source: dict[str, Any],
    tables: str | None = None,
) -> dict[str, Any]:
    """The interface of a run's exported policy (module docstring).

    Args:
        run: the run's config.
        layout: its observation layout.
        motors: the motor each action entry drives (positions in :data:`MOTOR_NAMES`).
        onnx_file: the ONNX file's name, relative to the JSON's folder.
        source: the run folder, the agent used, its steps and versions.
        tables: the file of a residual base's tables for one wearer, or None.
    """
    exo = run.env.exo
    return {
        "schema": SCHEMA,
        "onnx": Path(onnx_file).name,
        "input": {
            "name": INPUT,
            "shape": ["batch", layout.size],
            "dtype": "float32",
            "parts": _parts(layout),
            "low": layout.low.tolist(),
            "high": layout.high.tolist(),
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
            "units": "fraction of the motor's peak torque; clinical signs (flexion +)",
        },
        "control_period_s": run.env.sim.control_dt_s,
        "residual": _residual(run, tables),
        "source": source,
    }
