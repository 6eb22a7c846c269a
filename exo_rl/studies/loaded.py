"""Joint torques of the loaded legs along the gait: MuJoCo inverse dynamics with ground reaction.

The question the paper's loaded Adams run answers is which hip and knee torque walking takes with
the wearer on the exoskeleton. Driving a floating model kinematically against foot-floor contact
does not answer it well (:mod:`exo_rl.studies.driven`: over-constrained in double support, the
torques do not converge as the drive stiffens); a walk of the wearer model does, but carries the
impacts of its own contacts (:mod:`exo_rl.studies.walking`). This module computes the torque
directly, as gait analysis does: inverse dynamics of the model along the reference, with the ground
reaction applied to the foot, and the waist held upright (the paper's waist constraint).

**The ground reaction** (in :func:`loaded_cycle`), per leg, at phase φ of the leg's own cycle:

* its vertical part carries the leg's share of the supported weight, (1 - body-weight support)
  × the model's weight (wearer + exoskeleton): all of it in single stance, passed linearly
  from the trailing to the leading leg over each double support (phases 0 to toe-off - 0.5 and
  0.5 to toe-off of the leg's cycle), none in swing;
* it points from the centre of pressure to the hip joint centre, as the environment's support
  synergy does (:func:`exo_rl.envs.support.support_torques`): the ground reaction of
  walking points roughly at the body's centre of mass, over the hips;
* its centre of pressure rolls over stance, linearly in time, from the back of the heel to the
  tip of the toes (:class:`exo_rl.sim.plan.FootGeometry`'s ``heel_x_m`` and ``toe_x_m``) at
  the sole's height.

Because the force points at the hip, it has no moment about the hip: the stance hip torque is
the leg's own (its weight and inertia), and body-weight support does not change it. In walking
the ground reaction passes close to the hip, so this is the simplest model that does not give
the hip a lever the body does not give it; the knee and ankle carry the weight's moment.

It is quasi-static: the body's own vertical and fore-aft accelerations (the ground reaction's
two humps, up to about 1.2 body weights) are not in it. The legs' own inertia is: the torques
are ``mj_inverse`` of the full model (thigh, shank and foot of wearer + exoskeleton, the ankle
following the gait's ankle curve) less the ground reaction's generalised force.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from exo_rl import names
from exo_rl.body import anthropometry as anth
from exo_rl.body.anthropometry import wearer_body
from exo_rl.config.env import EnvConfig
from exo_rl.config.section import fixed_number
from exo_rl.envs.support import stance_share
from exo_rl.gait.reference import GaitReference
from exo_rl.names import SIDES
from exo_rl.sim.index import ModelIndex
from exo_rl.sim.plan import foot_geometry, reference_gait
from exo_rl.studies.driven.model import DriveSettings, build_driven_model

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
# The model for the inverse dynamics: the wearer + exoskeleton, the pelvis held (suspended: the
# waist constraint), the ankle following the gait. Its drives are never stepped.
LOADED_MODEL = DriveSettings(load="human+exo", ankle="gait")
SAMPLES_PER_CYCLE = 500


def weight_share(phase: FloatArray, toe_off_phase: float) -> FloatArray:
    """Fraction of the supported weight on a leg at phase ``phase`` of its own cycle.

    :func:`exo_rl.envs.support.stance_share` (the env's support synergy with ``weight_share:
    phase`` shares the weight so) of each phase: 1 in single stance, 0 in swing, linear over
    the double supports; the two legs' shares add up to 1.
    """
    ph = np.mod(np.asarray(phase, np.float64), 1.0)
    if not 0.5 < toe_off_phase < 1.0:
        raise ValueError(f"toe_off_phase must lie in (0.5, 1) for a walk, got {toe_off_phase}")
    shares = [stance_share(float(x), toe_off_phase) for x in ph.ravel()]
    return np.asarray(shares, dtype=np.float64).reshape(ph.shape)


@dataclass(frozen=True)
class LoadedCycle:
    """Joint torques of both legs over one gait cycle (right heel strike to the next).

    Arrays indexed [sample, side, ...]; sides (left, right), joints (hip, knee, ankle).

    Attributes:
        time_s: gait-clock time, s, (N,).
        q: reference joint angles, rad, (N, 2, 3).
        qd: reference joint velocities, rad/s, (N, 2, 3).
        torque_nm: joint torques (clinical flexor / dorsiflexor), N·m, (N, 2, 3).
        stance: the leg's foot carries weight, (N, 2).
        grf_n: ground reaction on each foot (anterior, vertical), N, (N, 2, 2).
        period_s: stride time, s.
        supported_weight_n: weight the legs carry (less the harness's share), N.
    """

    time_s: FloatArray
    q: FloatArray
    qd: FloatArray
    torque_nm: FloatArray
    stance: BoolArray
    grf_n: FloatArray
    period_s: float
    supported_weight_n: float

    @property
    def power_w(self) -> FloatArray:
        """Joint mechanical power τ·q̇, W, (N, 2, 3)."""
        return np.asarray(self.torque_nm * self.qd, np.float64)


def loaded_cycle(
    cfg: EnvConfig, gait: GaitReference | None = None, n_samples: int = SAMPLES_PER_CYCLE
) -> LoadedCycle:
    """The loaded legs' torques over one cycle of the gait (module docstring).

    Args:
        cfg: the wearer, exoskeleton, ankle and support (its ``body_weight_support``; the
            harness lifts that fraction whatever the support mode) and the gait.
        gait: the reference; None: the config's (:func:`exo_rl.sim.plan.reference_gait`).
        n_samples: samples over the cycle.

    Raises:
        ExoskeletonFitError: if the wearer does not fit Table 1.
    """
    gait = gait if gait is not None else reference_gait(cfg)
    suspended = cfg.model_copy(
        update={"support": cfg.support.model_copy(update={"mode": "suspended"})}
    )
    model = build_driven_model(suspended, LOADED_MODEL)
    index = ModelIndex.from_model(model)
    data = mujoco.MjData(model)
    weight = float(np.sum(model.body_mass)) * -float(model.opt.gravity[2])
    supported = weight * (
        1.0 - fixed_number(cfg.support.body_weight_support, "support.body_weight_support")
    )
    wearer = wearer_body(cfg.wearer)
    seg = anth.segment_parameters(wearer)
    feet = foot_geometry(seg, wearer.height_m)
    sole_z = -seg.ankle_height_m
    times = np.arange(n_samples) / n_samples * gait.period_s
    q, qd, qdd = (np.zeros((n_samples, 2, 3)) for _ in range(3))
    own_phase = np.zeros((n_samples, 2))  # each leg's phase of its own cycle
    for i, side in enumerate(SIDES):
        lag = 0.0 if side == "right" else 0.5  # cycles
        state = gait.state(times, side)
        q[:, i, :2], qd[:, i, :2], qdd[:, i, :2] = state.q, state.qd, state.qdd
        q[:, i, 2], qd[:, i, 2] = gait.ankle_state(times, side)
        if gait.ankle is not None:
            qdd[:, i, 2] = gait.ankle.derivative(times - lag * gait.period_s, 2)
        own_phase[:, i] = np.mod(gait.phase(times) - lag, 1.0)
    share = weight_share(own_phase, gait.toe_off_phase)
    # centre of pressure along the foot (anterior, ankle frame), heel to toe over stance, m
    cop_x = feet.heel_x_m + (feet.toe_x_m - feet.heel_x_m) * own_phase / gait.toe_off_phase
    torque = np.empty((n_samples, 2, 3))
    grf = np.zeros((n_samples, 2, 2))
    qfrc = np.zeros(model.nv)
    feet_bodies = index.foot_body
    hips = index.site[:, names.LEG_SITES.index("hip")]
    for k in range(n_samples):
        data.qpos[index.qpos.ravel()] = q[k].ravel()
        data.qvel[index.dof.ravel()] = qd[k].ravel()
        data.qacc[index.dof.ravel()] = qdd[k].ravel()
        mujoco.mj_inverse(model, data)
        qfrc[:] = 0.0
        for i in range(len(SIDES)):
            if share[k, i] <= 0.0:
                continue
            body = int(feet_bodies[i])
            local = np.array([cop_x[k, i], 0.0, sole_z])
            cop = data.xpos[body] + data.xmat[body].reshape(3, 3) @ local
            strut = data.site_xpos[hips[i]] - cop
            force = share[k, i] * supported * np.array([strut[0] / strut[2], 0.0, 1.0])
            grf[k, i] = force[0], force[2]
            mujoco.mj_applyFT(model, data, force, np.zeros(3), cop, body, qfrc)
        torque[k] = (data.qfrc_inverse - qfrc)[index.dof]
    return LoadedCycle(
        time_s=times,
        q=q,
        qd=qd,
        torque_nm=torque,
        stance=share > 0.0,
        grf_n=grf,
        period_s=gait.period_s,
        supported_weight_n=supported,
    )
