"""The driven model: the wearer's servos made stiff joint drives, the joint stops off.

:class:`DriveSettings` says how a run is driven (stiffness, damping, physics step, load, ankle,
a leg held fixed); :func:`build_driven_model` edits the spec of :mod:`exo_rl.sim.builder` to
match and adds the sensors the runs record (drive forces, segment centres of mass). The method
and its accuracy: :mod:`exo_rl.studies.driven`; the runs: :mod:`exo_rl.studies.driven.run`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import mujoco
import numpy as np

from exo_rl import names
from exo_rl.body import anthropometry as anth
from exo_rl.body.anthropometry import wearer_body
from exo_rl.body.exo import exo_links
from exo_rl.body.impairment import healthy
from exo_rl.config.env import EnvConfig
from exo_rl.names import JOINTS, SEGMENTS, SIDES, Side
from exo_rl.sim.builder import build_spec, compile_spec
from exo_rl.sim.plan import ZERO_STRENGTH_FORCE_NM, exo_leg_bodies

Load = Literal["human+exo", "exo"]
AnkleMode = Literal["gait", "passive", "locked"]

# Default drive, chosen on the unloaded run (exo links of the paper's wearer, both gaits, 0.25
# ms step): the torque error falls as 1/k_p, 0.55 N·m at worst at 10⁵ N·m/rad, 0.18 at 3·10⁵,
# 0.06 at 10⁶ (damping 100-200 N·m·s/rad; 20 rings, 8 N·m). The damping is integrated
# implicitly (implicitfast), so a stiff, well-damped drive is stable at this step.
DRIVE_STIFFNESS_NM_PER_RAD = 1e6
DRIVE_DAMPING_NM_S_PER_RAD = 200.0
DRIVE_TIMESTEP_S = 2.5e-4


@dataclass(frozen=True)
class DriveSettings:
    """How a driven run is set up.

    Attributes:
        stiffness_nm_per_rad: k_p of every joint drive, N·m/rad.
        damping_nm_s_per_rad: k_v of every joint drive, N·m·s/rad.
        timestep_s: physics step, s (replaces ``sim.timestep_s``).
        load: ``"human+exo"`` (the loaded run) or ``"exo"`` (exoskeleton links only).
        ankle: ``"passive"`` (spring-damper only), ``"locked"`` (driven at neutral) or
            ``"gait"`` (driven along the gait's ankle curve; neutral for a gait without one).
        fixed_side: a leg held at its neutral pose (hip, knee, ankle at 0), or None.
    """

    stiffness_nm_per_rad: float = DRIVE_STIFFNESS_NM_PER_RAD
    damping_nm_s_per_rad: float = DRIVE_DAMPING_NM_S_PER_RAD
    timestep_s: float = DRIVE_TIMESTEP_S
    load: Load = "human+exo"
    ankle: AnkleMode = "passive"
    fixed_side: Side | None = None

    def __post_init__(self) -> None:
        for name in ("stiffness_nm_per_rad", "damping_nm_s_per_rad", "timestep_s"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0.0):
                raise ValueError(f"DriveSettings.{name} must be a positive number, got {value}")
        if self.load not in ("human+exo", "exo"):
            raise ValueError(f"DriveSettings.load must be 'human+exo' or 'exo', got {self.load!r}")
        if self.ankle not in ("gait", "passive", "locked"):
            raise ValueError(
                f"DriveSettings.ankle must be 'gait', 'passive' or 'locked', got {self.ankle!r}"
            )
        if self.fixed_side not in (None, *SIDES):
            raise ValueError("DriveSettings.fixed_side must be None, 'left' or 'right'")


def _is_driven(side: Side, joint: str, drive: DriveSettings) -> bool:
    return joint != "ankle" or drive.ankle != "passive" or side == drive.fixed_side


def _exo_only(spec: mujoco.MjSpec, cfg: EnvConfig) -> None:
    """Replaces each leg body's inertial by the exoskeleton's parts alone."""
    seg = anth.segment_parameters(wearer_body(cfg.wearer))
    bodies = exo_leg_bodies(seg, exo_links(cfg.exo))
    for side in SIDES:
        for segment, planar in zip(SEGMENTS, bodies, strict=True):
            body = spec.body(names.body_name(side, segment))
            body.mass = planar.mass_kg
            body.ipos = (planar.y_m, 0.0, -planar.x_m)
            body.inertia = (planar.inertia_com_kgm2,) * 3


def _add_sensors(spec: mujoco.MjSpec) -> None:
    """Drive forces and segment centres of mass, recorded by the rollout."""
    for side in SIDES:
        for joint in JOINTS:
            spec.add_sensor(
                name=names.drive_sensor_name(side, joint),
                type=mujoco.mjtSensor.mjSENS_ACTUATORFRC,
                objtype=mujoco.mjtObj.mjOBJ_ACTUATOR,
                objname=names.human_actuator_name(side, joint),
            )
    for side in SIDES:
        for segment in SEGMENTS:
            spec.add_sensor(
                name=names.com_sensor_name(side, segment),
                type=mujoco.mjtSensor.mjSENS_FRAMEPOS,
                objtype=mujoco.mjtObj.mjOBJ_BODY,  # the body's centre of mass (xipos)
                objname=names.body_name(side, segment),
            )


def build_driven_model(cfg: EnvConfig, drive: DriveSettings) -> mujoco.MjModel:
    """The model of ``cfg`` with joint drives in place of the wearer's muscles.

    The wearer's servos become the drives (no torque limit) where a joint is driven, and are
    switched off (a force range of ~0) where it is passive; the exoskeleton's motors and the
    impairment motors stay at zero.

    Raises:
        ExoskeletonFitError: if the wearer does not fit Table 1.
        ModelBuildError: if MuJoCo rejects the model.
    """
    spec = build_spec(cfg, healthy())
    spec.option.timestep = drive.timestep_s
    if drive.load == "exo":
        _exo_only(spec, cfg)
    for side in SIDES:
        for joint in JOINTS:
            actuator = spec.actuator(names.human_actuator_name(side, joint))
            if _is_driven(side, joint, drive):
                actuator.set_to_position(
                    kp=drive.stiffness_nm_per_rad, kv=drive.damping_nm_s_per_rad
                )
                actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE
            else:
                actuator.forcerange = (-ZERO_STRENGTH_FORCE_NM, ZERO_STRENGTH_FORCE_NM)
    for side in SIDES:
        for joint in JOINTS:
            # the stops are the device's safety, not part of a prescribed motion: a drive that
            # follows the reference to its end of range would otherwise push against them
            spec.joint(names.joint_name(side, joint)).limited = mujoco.mjtLimited.mjLIMITED_FALSE
    _add_sensors(spec)
    return compile_spec(spec, cfg)
