"""Lagrange dynamics of the two-link swing leg (paper section 3.1), corrected and as published.

Coordinates are the paper's (Fig. 10): q = (θ1, θ2) with θ1 the hip angle measured from the
downward vertical and θ2 the knee angle relative to the thigh, in the same sense of rotation.
θ1 > 0 swings the thigh forward (hip flexion); θ2 > 0 swings the shank forward relative to the
thigh, so anatomical knee flexion is θ2 < 0 (OpenSim's ``knee_angle`` sign). The mapping to the
clinical angles is :func:`exo_rl.robot.kinematics.dh_from_clinical` (its first two entries).

Torques τ = (τ1, τ2) act in the directions of θ1 and θ2: τ1 > 0 flexes the hip, τ2 > 0 extends
the knee. The equations of motion are M(q) q̈ + c(q, q̇) + g(q) = τ, with the standard result of
NOTES.md item 5; :func:`paper_inverse_dynamics` keeps eqs. 19-20 exactly as printed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from exo_rl.gait.reference import GaitReference
from exo_rl.robot.kinematics import clinical_from_dh, dh_from_clinical

FloatArray = NDArray[np.float64]

STANDARD_GRAVITY = 9.81  # m/s², the paper's g
# Which Lagrange torques: exo_rl's derivation ("corrected") or eqs. 19-20 as printed ("paper").
Equations = Literal["corrected", "paper"]


@dataclass(frozen=True)
class TwoLinkLeg:
    """Parameters of the two-link swing leg, named after the paper's symbols (SI units).

    Attributes:
        m1: thigh mass M1, kg.
        l1: thigh length l1 (hip to knee), m.
        lc1: distance from the hip to the thigh's centre of mass, m.
        i1: thigh moment of inertia about its centre of mass (sagittal axis), kg·m².
        m2: mass M2 of shank and foot as one body, kg.
        lc2: distance from the knee to the centre of mass of shank+foot, m.
        i2: moment of inertia of shank+foot about its centre of mass, kg·m².
        g: gravitational acceleration, m/s².
        delta1: angle of the thigh's centre of mass off the thigh axis, rad, positive in the
            sense of θ (anterior of the axis when the leg hangs); 0 in the paper's model.
        delta2: the same for shank+foot off the shank axis (the foot lies ahead of the ankle);
            lc1 and lc2 are then the distances from the joint to the centre of mass.
    """

    m1: float
    l1: float
    lc1: float
    i1: float
    m2: float
    lc2: float
    i2: float
    g: float = STANDARD_GRAVITY
    delta1: float = 0.0
    delta2: float = 0.0

    def __post_init__(self) -> None:
        for name in ("m1", "l1", "lc1", "i1", "m2", "lc2", "i2", "g"):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0.0:
                raise ValueError(f"TwoLinkLeg.{name} must be a finite number >= 0, got {value}")
        for name in ("m1", "l1", "m2"):
            if getattr(self, name) == 0.0:
                raise ValueError(f"TwoLinkLeg.{name} must be > 0")
        for name in ("delta1", "delta2"):
            value = getattr(self, name)
            if not np.isfinite(value) or abs(value) >= np.pi / 2:
                raise ValueError(f"TwoLinkLeg.{name} must be a finite angle in (-π/2, π/2) rad")


def _as_state(name: str, value: ArrayLike) -> FloatArray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[-1] != 2:
        raise ValueError(f"{name} must have shape (2,) or (N, 2), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr


def _states(**arrays: ArrayLike) -> list[FloatArray]:
    parsed = [_as_state(name, value) for name, value in arrays.items()]
    shapes = {a.shape for a in parsed}
    if len(shapes) != 1:
        listed = ", ".join(f"{n} {a.shape}" for n, a in zip(arrays, parsed, strict=True))
        raise ValueError(f"state arrays must share one shape, got {listed}")
    return parsed


def mass_matrix(leg: TwoLinkLeg, q: ArrayLike) -> FloatArray:
    """Joint-space inertia M(q), kg·m², shape (2, 2) or (N, 2, 2); q in rad, (2,) or (N, 2)."""
    (qa,) = _states(q=q)
    c2 = np.cos(qa[..., 1] + leg.delta2)
    m22 = leg.i2 + leg.m2 * leg.lc2**2
    m12 = m22 + leg.m2 * leg.l1 * leg.lc2 * c2
    m11 = leg.i1 + leg.m1 * leg.lc1**2 + leg.m2 * leg.l1**2 + m12 + leg.m2 * leg.l1 * leg.lc2 * c2
    out = np.empty((*qa.shape[:-1], 2, 2))
    out[..., 0, 0] = m11
    out[..., 0, 1] = m12
    out[..., 1, 0] = m12
    out[..., 1, 1] = m22
    return out


def coriolis_centrifugal(leg: TwoLinkLeg, q: ArrayLike, qd: ArrayLike) -> FloatArray:
    """Velocity-product torques c(q, q̇), N·m: the C(q, q̇) q̇ term of the equations of motion."""
    qa, qda = _states(q=q, qd=qd)
    h = leg.m2 * leg.l1 * leg.lc2 * np.sin(qa[..., 1] + leg.delta2)
    w1, w2 = qda[..., 0], qda[..., 1]
    return np.stack([-h * (2.0 * w1 * w2 + w2**2), h * w1**2], axis=-1)


def gravity_torques(
    leg: TwoLinkLeg, q: ArrayLike, hip_acceleration: ArrayLike | None = None
) -> FloatArray:
    """Gravity torques g(q), N·m: the torque that holds the leg still at q.

    Args:
        leg: the two-link parameters.
        q: (θ1, θ2) in rad, shape (2,) or (N, 2).
        hip_acceleration: linear acceleration of the hip joint (anterior, superior), m/s², shape
            (2,) or like q; None for a hip fixed in an inertial frame (the paper's model). In the
            hip's frame it adds the pseudo-force -m·a to every link, so gravity becomes
            (-a_x, -(g + a_z)).
    """
    (qa,) = _states(q=q)
    a_x, a_up = np.zeros(qa.shape[:-1]), np.zeros(qa.shape[:-1])
    if hip_acceleration is not None:
        acc = np.broadcast_to(_as_state("hip_acceleration", hip_acceleration), qa.shape)
        a_x, a_up = acc[..., 0], acc[..., 1]
    g_down = leg.g + a_up

    def lever(angle: FloatArray) -> FloatArray:
        return np.asarray(g_down * np.sin(angle) + a_x * np.cos(angle), dtype=np.float64)

    t1, t12 = qa[..., 0], qa[..., 0] + qa[..., 1]
    g2 = leg.m2 * leg.lc2 * lever(t12 + leg.delta2)
    g1 = leg.m1 * leg.lc1 * lever(t1 + leg.delta1) + leg.m2 * leg.l1 * lever(t1) + g2
    return np.stack([g1, g2], axis=-1)


def inverse_dynamics(
    leg: TwoLinkLeg,
    q: ArrayLike,
    qd: ArrayLike,
    qdd: ArrayLike,
    hip_acceleration: ArrayLike | None = None,
) -> FloatArray:
    """Joint torques τ = M(q) q̈ + c(q, q̇) + g(q) (NOTES.md item 5).

    With the paper's model the hip is fixed and θ1 is measured from the vertical. For a hip
    that moves and a pelvis that tilts, give θ1 as the thigh's angle from the vertical
    (pelvis tilt + hip flexion) and the hip joint's acceleration: the result is then the hip
    and knee torque of the swing leg on a moving pelvis.

    Args:
        leg: the two-link parameters.
        q: (θ1, θ2) in rad, shape (2,) or (N, 2).
        qd: angular velocities, rad/s, same shape.
        qdd: angular accelerations, rad/s², same shape.
        hip_acceleration: hip joint acceleration (anterior, superior), m/s², or None (fixed hip).

    Returns:
        τ = (τ1 hip, τ2 knee), N·m, same shape as q.

    Raises:
        ValueError: on mismatched shapes or non-finite input.
    """
    qa, qda, qdda = _states(q=q, qd=qd, qdd=qdd)
    inertial = (mass_matrix(leg, qa) @ qdda[..., None])[..., 0]
    bias = coriolis_centrifugal(leg, qa, qda) + gravity_torques(leg, qa, hip_acceleration)
    return inertial + bias


def forward_dynamics(leg: TwoLinkLeg, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> FloatArray:
    """Joint accelerations q̈ = M(q)⁻¹ (τ - c(q, q̇) - g(q)), rad/s², same shape as q."""
    qa, qda, taua = _states(q=q, qd=qd, tau=tau)
    rhs = taua - coriolis_centrifugal(leg, qa, qda) - gravity_torques(leg, qa)
    return np.asarray(np.linalg.solve(mass_matrix(leg, qa), rhs[..., None])[..., 0], np.float64)


def paper_inverse_dynamics(
    leg: TwoLinkLeg, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike
) -> FloatArray:
    """Eqs. 19-20 exactly as printed, for comparison only (see NOTES.md items 4-5).

    The paper's model has its centres of mass on the link axes: ``delta1`` and ``delta2`` must
    be 0 here.

    They differ from :func:`inverse_dynamics` by exactly
    Δτ1 = I2 (θ̈1 + θ̈2) and Δτ2 = I2 θ̈1 + M2 l1 lc2 sin θ2 (θ̇1² - θ̇1 θ̇2) (correct minus printed).
    """
    if leg.delta1 != 0.0 or leg.delta2 != 0.0:
        raise ValueError("eqs. 19-20 have no centre-of-mass offsets: use delta1 = delta2 = 0")
    qa, qda, qdda = _states(q=q, qd=qd, qdd=qdd)
    t1, t2 = qa[..., 0], qa[..., 1]
    w1, w2 = qda[..., 0], qda[..., 1]
    a1, a2 = qdda[..., 0], qdda[..., 1]
    m1, m2, l1, lc1, lc2, i1, i2, g = (
        leg.m1, leg.m2, leg.l1, leg.lc1, leg.lc2, leg.i1, leg.i2, leg.g,
    )  # fmt: skip
    c2, s2, s1, s12 = np.cos(t2), np.sin(t2), np.sin(t1), np.sin(t1 + t2)
    tau1 = (
        m1 * a1 * lc1**2
        + m2 * a1 * l1**2
        + m2 * (2.0 * a1 + a2) * l1 * lc2 * c2
        - m2 * (2.0 * w1 * w2 + w2**2) * l1 * lc2 * s2
        + m2 * (a1 + a2) * lc2**2
        + m1 * g * lc1 * s1
        + m2 * g * l1 * s1
        + m2 * g * lc2 * s12
        + i1 * a1
    )
    tau2 = (
        m2 * (a1 + a2) * lc2**2
        + m2 * l1 * lc2 * a1 * c2
        + m2 * l1 * lc2 * w1 * w2 * s2
        + m2 * g * lc2 * s12
        + i2 * a2
    )
    return np.stack([tau1, tau2], axis=-1)


@dataclass(frozen=True)
class GaitTorques:
    """Swing-leg torques along one gait cycle of a reference gait.

    Attributes:
        phase: the leg's own gait phase, shape (N,), in [0, 1), 0 = its heel strike.
        time_s: time since that heel strike, s, shape (N,).
        tau_nm: joint torques in the clinical sense, N·m, shape (N, 2): hip flexor torque
            (= τ1), knee flexor torque (= -τ2).
        stance: True where the leg is in stance, shape (N,).
    """

    phase: FloatArray
    time_s: FloatArray
    tau_nm: FloatArray
    stance: NDArray[np.bool_]

    def peak_abs(self, part: Literal["swing", "stance", "cycle"]) -> FloatArray:
        """Largest |torque| of hip and knee over swing, stance or the whole cycle, N·m, (2,)."""
        masks = {"swing": ~self.stance, "stance": self.stance, "cycle": np.ones_like(self.stance)}
        if part not in masks:
            raise ValueError(f"part must be 'swing', 'stance' or 'cycle', got {part!r}")
        return np.asarray(np.abs(self.tau_nm[masks[part]]).max(axis=0), dtype=np.float64)


def gait_torques(
    leg: TwoLinkLeg,
    gait: GaitReference,
    n_samples: int = 1001,
    equations: Equations = "corrected",
) -> GaitTorques:
    """Hip and knee torque of the free two-link leg driven along the gait (paper's Fig. 12).

    The two-link model describes the swing leg; over stance it gives the torque the leg would
    need if its foot were free (no ground reaction), which is what the paper's theoretical curve
    shows too.

    Args:
        leg: two-link parameters (e.g. :func:`exo_rl.robot.legs.combined_leg`).
        gait: reference gait (clinical angles).
        n_samples: samples over one cycle (phase 0 to 1, end excluded).
        equations: ``"corrected"`` (:func:`inverse_dynamics`) or ``"paper"`` (eqs. 19-20).

    Returns:
        The torques over one cycle of the right leg.
    """
    if n_samples < 2:
        raise ValueError(f"n_samples must be >= 2, got {n_samples}")
    solvers = {"corrected": inverse_dynamics, "paper": paper_inverse_dynamics}
    if equations not in solvers:
        raise ValueError(f"equations must be 'corrected' or 'paper', got {equations!r}")
    phase = np.arange(n_samples) / n_samples
    ref = gait.cycle_state(n_samples)  # = gait.state_at_phase(phase)
    q, qd, qdd = (dh_from_clinical(x[:, 0], x[:, 1])[:, :2] for x in (ref.q, ref.qd, ref.qdd))
    tau = solvers[equations](leg, q, qd, qdd)
    return GaitTorques(
        phase=phase,
        time_s=phase * gait.period_s,
        tau_nm=clinical_from_dh(tau),
        stance=gait.in_stance(phase),
    )
