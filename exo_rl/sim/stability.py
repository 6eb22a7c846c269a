"""Can the physics step hold the model? MuJoCo does not warn before a step too long diverges.

The wearer's servos (position actuators, force = kp (ctrl - q) - kv q̇) and the exoskeleton's
passive ankle spring make the legs stiff and damped: with the small inertia of the foot about the
ankle the fastest mode has ω ≈ 180 rad/s. A step that cannot hold such a mode makes the state
grow step after step (MuJoCo's warnings come only once it is huge, if ever: the servos' force
limits turn the growth into chatter that ends the episode at a joint stop). This module estimates,
from the compiled model, the largest step each integrator holds.

The linearised model at a pose: M q̈ + C q̇ + K q = 0, with M the joint-space mass matrix
(``mj_fullM``), K and C the stiffness and damping of every actuator with an affine bias (a position
servo's bias is -kp·length - kv·velocity: kp = -biasprm[1] = gainprm[0], kv = -biasprm[2]) mapped
onto the dofs through its moment arms (joint transmission: the gear), plus the joints' passive
stiffness and damping. Which terms an integrator treats implicitly (MuJoCo documentation,
Computation > Numerical integration, https://mujoco.readthedocs.io/en/stable/computation/):
Euler is semi-implicit (velocity first, then position with the new velocity) and implicit in the
joints' damping only; implicitfast and implicit are implicit in all velocity derivatives (actuator
and joint damping); RK4 is explicit. No integrator treats stiffness implicitly.

The largest step per integrator (stability regions of the linear test equation: Hairer & Wanner,
Solving Ordinary Differential Equations II, 2nd ed., 1996, §IV.2; semi-implicit Euler: the
eigenvalues of its 2×2 step map on ẍ + r ẋ + ω² x = 0, by Jury's criterion):

- Euler: (ω h)² + 2 r h < 4, i.e. h < 4 / (r + sqrt(r² + 4 ω²)), with ω² the largest eigenvalue of
  M⁻¹K and r that of M⁻¹C (C: the actuators' damping, which Euler treats explicitly). Without
  damping it is ω h < 2, without stiffness r h < 2. Exact for one damped servo; for coupled modes
  it is conservative, as the largest ω and r need not belong to one mode.
- RK4: h μ inside the region |1 + z + z²/2 + z³/6 + z⁴/24| < 1 for every eigenvalue μ of the
  first-order system [[0, I], [-M⁻¹K, -M⁻¹C]] (C: all damping). Exact for the linear model; on
  the axes ω h < 2√2 (undamped) and r h < 2.785 (stiffness-free).
- implicitfast, implicit: ω h < 2, the semi-implicit Euler bound of the stiffness alone. The
  implicit damping would hold stiffer modes (up to ω h < 2 + 2√2 for a critically damped servo),
  but MuJoCo drops the damping derivative of an actuator whose force is clamped by its
  forcerange, as the wearer's servos are whenever they saturate; measured on the default
  model (ankle stiffness swept), failures start just above ω h = 2.

Contacts and joint stops are not assessed: they are constraints, which MuJoCo's ``refsafe``
keeps stable by softening any time constant below two steps (at a coarse step h, a time
constant of, say, 5 ms becomes 2 h).
Tests (``tests/sim/test_stability.py``): on a single hinge the figures equal sqrt(kp / I) and
kv / I, and MuJoCo's free response holds just below each bound and grows just above it; on the
wearer, the spectral radius of MuJoCo's one-step map (finite differences of ``mj_step``) stays
below 1 below the bound.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from exo_rl.gait.reference import GaitReference
from exo_rl.sim.builder import INTEGRATORS
from exo_rl.sim.index import ModelIndex
from exo_rl.sim.pose import cycle_poses

FloatArray = NDArray[np.float64]
Condition = Literal["stiffness", "damping"]

SEMI_IMPLICIT_EULER_LIMIT = 2.0  # ω h of an undamped oscillator (and r h of a pure damper)
# RK4 on the real axis: the real root of z³ + 4 z² + 12 z + 24 = 0 (|R(z)| = 1, z ≠ 0).
RK4_REAL_LIMIT = 2.785293563
RK4_IMAGINARY_LIMIT = 2.0 * math.sqrt(2.0)  # |R(iy)|² = 1 - y⁶/72 + y⁸/576 < 1 for y < 2√2
_RK4_REGION_RADIUS = 3.0  # the region lies within |z| < 2.97: a ray leaves it before this
_BISECTIONS = 30  # halvings of each eigenvalue's bracket (relative error 1e-9)
_NO_LIMIT_S = 1.0  # the step reported for a mode with neither stiffness nor damping, s
_EXPLICIT_INTEGRATORS = ("Euler", "RK4")
# Poses along the gait cycle at which the step's stability is assessed: the largest stable step
# is within 0.7 % of that over 400 poses (default model, each integrator).
STABILITY_POSES = 12


@dataclass(frozen=True)
class StabilityAssessment:
    """Whether the model's step holds its stiffest modes, at the worst of the poses assessed.

    Attributes:
        integrator: the integrator, by its config name (``env.sim.integrator``).
        timestep_s: the model's physics step, s.
        max_timestep_s: the largest step this integrator holds, s.
        condition: what limits the step: the mode's "stiffness" or its explicit "damping".
        joint: where the limiting mode's stiffness or damping acts most (MJCF joint name).
        actuator: the actuator that gives the limiting mode most of its stiffness or damping
            (MJCF name), or None where a joint's own spring or damper does.
        omega_dt: ω·h of the stiffest mode (ω² the largest eigenvalue of M⁻¹K), dimensionless.
        damping_dt: r·h of the fastest explicitly integrated damping (r the largest eigenvalue of
            M⁻¹C), dimensionless; 0 for the implicit integrators.
        implicit_max_timestep_s: the largest step implicitfast (or implicit) holds, s.
    """

    integrator: str
    timestep_s: float
    max_timestep_s: float
    condition: Condition
    joint: str
    actuator: str | None
    omega_dt: float
    damping_dt: float
    implicit_max_timestep_s: float

    @property
    def ratio(self) -> float:
        """The step over the largest stable step; above 1 the step cannot hold the model."""
        return self.timestep_s / self.max_timestep_s

    @property
    def stable(self) -> bool:
        """True if the step holds the model (ratio below 1)."""
        return self.ratio < 1.0

    @property
    def message(self) -> str:
        """One line for a person: the verdict, the figures, and the fix if one is needed."""
        source = f"joint {self.joint}"
        if self.actuator:
            source = f"servo {self.actuator} ({source})"
        what = f"{self.condition} of {source}"
        figures = f"ω·dt = {self.omega_dt:.2f}"
        if self.integrator in _EXPLICIT_INTEGRATORS:
            figures += f", damping rate·dt = {self.damping_dt:.2f}"
        figures += f"; stable below a step of {self.max_timestep_s:.3g} s"
        setting = (
            f"env.sim.timestep_s: {self.timestep_s:g} s with env.sim.integrator {self.integrator}"
        )
        if self.stable:
            return f"{setting} holds the model ({figures})"
        fix = f"use a step <= {_round_step_down(self.max_timestep_s):g} s"
        if self.integrator in _EXPLICIT_INTEGRATORS:
            fix += f" (or implicitfast, <= {_round_step_down(self.implicit_max_timestep_s):g} s)"
        return f"{setting} cannot hold the {what} ({figures}): {fix}"


@dataclass(frozen=True)
class _Linearised:
    """M and the actuator moment arms at every pose; the gains the integrator sees explicitly."""

    mass: FloatArray  # (P, nv, nv)
    moment: FloatArray  # (P, nu, nv)
    kp: FloatArray  # (nu,): each actuator's stiffness (0 unless its bias is affine)
    kv: FloatArray  # (nu,): its damping where the integrator treats it explicitly, else 0
    joint_k: FloatArray  # (nv,): the joints' passive stiffness, per dof
    joint_c: FloatArray  # (nv,): their damping per dof where treated explicitly, else 0

    def stiffness(self) -> FloatArray:
        """K at every pose, shape (P, nv, nv)."""
        return _sum_of_gains(self.moment, self.kp, self.joint_k)

    def damping(self) -> FloatArray:
        """The explicitly integrated C at every pose, shape (P, nv, nv)."""
        return _sum_of_gains(self.moment, self.kv, self.joint_c)


def gait_stability(
    model: mujoco.MjModel,
    index: ModelIndex,
    gait: GaitReference,
    scratch: mujoco.MjData | None = None,
) -> StabilityAssessment:
    """The model's step assessed over its gait cycle (:data:`STABILITY_POSES` poses).

    Args:
        model: the compiled model of the environment.
        index: its ids.
        gait: the reference gait the wearer walks.
        scratch: optional MjData of ``model`` to compute in (its state is overwritten).
    """
    return assess_stability(model, cycle_poses(model, index, gait, STABILITY_POSES), scratch)


def assess_stability(
    model: mujoco.MjModel, poses: Sequence[ArrayLike], scratch: mujoco.MjData | None = None
) -> StabilityAssessment:
    """Assesses the model's step at each pose and returns the worst (see the module docstring).

    Args:
        model: the compiled model (its ``opt.timestep`` and ``opt.integrator`` are assessed).
        poses: qpos vectors, shape (nq,) each: poses the model passes through (M depends on the
            pose; the gains do not).
        scratch: optional MjData of ``model`` to compute in (its state is overwritten); a new one
            by default.

    Returns:
        The assessment at the pose with the smallest largest stable step.

    Raises:
        ValueError: if no pose is given, a pose has the wrong shape, or the model has tendon
            springs or dampers (not assessed).
    """
    if len(poses) == 0:
        raise ValueError("assess_stability needs at least one pose")
    if np.any(model.tendon_stiffness) or np.any(model.tendon_damping):
        raise ValueError("tendon springs and dampers are not assessed by assess_stability")
    integrator = {int(v): k for k, v in INTEGRATORS.items()}[int(model.opt.integrator)]
    data = scratch if scratch is not None else mujoco.MjData(model)
    lin = _linearise(model, poses, integrator, data)
    omega_sq, omega_modes = _top_modes(lin.mass, lin.stiffness())
    rate, rate_modes = _top_modes(lin.mass, lin.damping())
    omega = np.sqrt(omega_sq)
    tiny = np.finfo(np.float64).tiny
    if integrator == "Euler":  # (ω h)² + 2 r h < 4, solved for h
        h_max = 2.0 * SEMI_IMPLICIT_EULER_LIMIT / (rate + np.sqrt(rate**2 + 4.0 * omega_sq) + tiny)
        p = int(np.argmin(h_max))
        by_stiffness = bool(omega_sq[p] * h_max[p] >= 2.0 * rate[p])
        mode: NDArray[Any] = omega_modes[p] if by_stiffness else rate_modes[p]
    elif integrator == "RK4":
        h_max, mu, rk4_modes = _rk4_bounds(lin)
        p = int(np.argmin(h_max))
        by_stiffness = bool(abs(mu[p].imag) >= abs(mu[p].real))
        mode = rk4_modes[p]
    else:
        h_max = SEMI_IMPLICIT_EULER_LIMIT / np.maximum(omega, tiny)
        p, by_stiffness = int(np.argmin(h_max)), True
        mode = omega_modes[p]
    condition: Condition = "stiffness" if by_stiffness else "damping"
    joint, actuator = _source(model, lin, p, mode, condition)
    h = float(model.opt.timestep)
    return StabilityAssessment(
        integrator=integrator,
        timestep_s=h,
        max_timestep_s=float(h_max[p]),
        condition=condition,
        joint=joint,
        actuator=actuator,
        omega_dt=float(omega[p]) * h,
        damping_dt=float(rate[p]) * h,
        implicit_max_timestep_s=SEMI_IMPLICIT_EULER_LIMIT / max(float(np.max(omega)), tiny),
    )


def _linearise(
    model: mujoco.MjModel, poses: Sequence[ArrayLike], integrator: str, data: mujoco.MjData
) -> _Linearised:
    """M and the moment arms at each pose; the stiffness and damping the integrator sees."""
    nv, nu = model.nv, model.nu
    mass, moment = np.zeros((len(poses), nv, nv)), np.zeros((len(poses), nu, nv))
    for p, pose in enumerate(poses):
        qpos = np.asarray(pose, dtype=np.float64)
        if qpos.shape != (model.nq,):
            raise ValueError(f"a pose must have shape ({model.nq},), got {qpos.shape}")
        data.qpos[:] = qpos
        mujoco.mj_fwdPosition(model, data)  # the mass matrix and the actuator moments
        mujoco.mj_fullM(model, data, mass[p])
        if nu:
            mujoco.mju_sparse2dense(
                moment[p],
                data.actuator_moment,
                data.moment_rownnz,
                data.moment_rowadr,
                data.moment_colind,
            )
    flags, off = int(model.opt.disableflags), mujoco.mjtDisableBit
    acting = np.asarray(model.actuator_biastype == mujoco.mjtBias.mjBIAS_AFFINE)
    if flags & off.mjDSBL_ACTUATION:
        acting = np.zeros(nu, dtype=bool)
    explicit_kv = integrator in _EXPLICIT_INTEGRATORS
    explicit_joint_damping = integrator == "RK4" or (
        integrator == "Euler" and bool(flags & off.mjDSBL_EULERDAMP)
    )
    springs = not flags & off.mjDSBL_SPRING
    dampers = explicit_joint_damping and not flags & off.mjDSBL_DAMPER
    return _Linearised(
        mass=mass,
        moment=moment,
        kp=np.where(acting, -model.actuator_biasprm[:, 1], 0.0),
        kv=np.where(acting & explicit_kv, -model.actuator_biasprm[:, 2], 0.0),
        joint_k=np.array(model.jnt_stiffness[model.dof_jntid]) if springs else np.zeros(nv),
        joint_c=np.array(model.dof_damping) if dampers else np.zeros(nv),
    )


def _sum_of_gains(moment: FloatArray, gains: FloatArray, joints: FloatArray) -> FloatArray:
    """Σ_a gain_a m_a m_aᵀ + diag(joints) at every pose, shape (P, nv, nv)."""
    return np.asarray(np.einsum("pai,a,paj->pij", moment, gains, moment) + np.diag(joints))


def _top_modes(mass: FloatArray, matrix: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Largest λ of matrix·x = λ M x at each pose and its mode x, shapes (P,) and (P, nv).

    With M = L Lᵀ (Cholesky), L⁻¹ matrix L⁻ᵀ is symmetric; its eigenvectors y give x = L⁻ᵀ y.
    """
    inv = np.linalg.inv(np.linalg.cholesky(mass))
    values, vectors = np.linalg.eigh(inv @ matrix @ np.swapaxes(inv, 1, 2))
    modes = np.einsum("pji,pj->pi", inv, vectors[:, :, -1])
    return np.maximum(values[:, -1], 0.0), np.asarray(modes)


def _rk4_bounds(lin: _Linearised) -> tuple[FloatArray, NDArray[np.complex128], NDArray[Any]]:
    """At each pose: RK4's largest step, the eigenvalue that sets it and its mode (q part)."""
    n_pose, nv = lin.mass.shape[:2]
    m_inv = np.linalg.inv(lin.mass)
    system = np.zeros((n_pose, 2 * nv, 2 * nv))
    system[:, :nv, nv:] = np.eye(nv)
    system[:, nv:, :nv] = -m_inv @ lin.stiffness()
    system[:, nv:, nv:] = -m_inv @ lin.damping()
    mu, vectors = np.linalg.eig(system)
    size = np.abs(mu)
    lo = np.zeros(mu.shape)
    hi = np.minimum(_RK4_REGION_RADIUS / np.maximum(size, np.finfo(np.float64).tiny), _NO_LIMIT_S)
    for _ in range(_BISECTIONS):  # along each ray z = s·μ, the s where |R(z)| reaches 1
        mid = 0.5 * (lo + hi)
        z = mid * mu
        inside = np.abs(1.0 + z * (1.0 + z / 2.0 * (1.0 + z / 3.0 * (1.0 + z / 4.0)))) <= 1.0
        lo, hi = np.where(inside, mid, lo), np.where(inside, hi, mid)
    k = np.argmin(lo, axis=1)
    rows = np.arange(n_pose)
    return lo[rows, k], mu[rows, k], vectors[rows, :nv, k]


def _source(
    model: mujoco.MjModel, lin: _Linearised, pose: int, mode: NDArray[Any], condition: Condition
) -> tuple[str, str | None]:
    """The joint and the actuator (None: the joint's own spring or damper) behind a mode's limit.

    Each actuator adds gain·|m·x|² to the mode's xᴴKx (or xᴴCx), each joint's spring or damper
    gain·|x_i|²: the largest term names the source.
    """
    gains, joints = (lin.kp, lin.joint_k) if condition == "stiffness" else (lin.kv, lin.joint_c)
    moment = lin.moment[pose]
    actuator_terms = gains * np.abs(moment @ mode) ** 2
    joint_terms = joints * np.abs(mode) ** 2
    if actuator_terms.size and np.max(actuator_terms) >= np.max(joint_terms):
        a = int(np.argmax(actuator_terms))
        dof, actuator = int(np.argmax(np.abs(moment[a]))), str(model.actuator(a).name)
        return str(model.joint(int(model.dof_jntid[dof])).name), actuator
    dof = int(np.argmax(joint_terms))
    return str(model.joint(int(model.dof_jntid[dof])).name), None


def _round_step_down(step_s: float) -> float:
    """The largest step of the form {1, 2, 5} × 10^k strictly below ``step_s``, s."""
    exponent = math.floor(math.log10(step_s))
    for mantissa in (5.0, 2.0, 1.0):
        candidate = float(f"{mantissa * 10.0**exponent:.12g}")
        if candidate < step_s:
            return candidate
    return float(f"{0.5 * 10.0**exponent:.12g}")
