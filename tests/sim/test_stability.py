"""The step-stability assessment (exo_rl.sim.stability) against analytic results and MuJoCo itself.

Three independent checks: (1) on a single hinge servo, whose ω = sqrt(kp / I) and damping rate
kv / I are known, the figures and bounds equal the formulas, and MuJoCo's own integrators hold
the state just below the bound and lose it just above; (2) on the wearer model, the spectral
radius of MuJoCo's one-step map (finite differences of mj_step) stays below 1 below the bound;
(3) the configurations: every file under configs/ and the stability sweep's wearers at the
default step hold, the coarse steps that blow up do not.
"""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from exo_rl.body.impairment import sample_impairment
from exo_rl.config.env import EnvConfig
from exo_rl.config.loader import load_run_config
from exo_rl.sim.builder import build_model
from exo_rl.sim.checks import corner_envs
from exo_rl.sim.index import ModelIndex
from exo_rl.sim.plan import reference_gait
from exo_rl.sim.pose import cycle_poses
from exo_rl.sim.stability import (
    RK4_IMAGINARY_LIMIT,
    RK4_REAL_LIMIT,
    StabilityAssessment,
    assess_stability,
)

ROOT = Path(__file__).resolve().parents[2]
POSES = 12

# A hinge with a point-like ball 0.5 m below it (I = m (L² + 2/5 r²)), gravity off, a position
# servo (kp, kv) or a pure damper (an affine bias -kv·velocity), and a joint spring k.
L_M, R_M, MASS_KG = 0.5, 0.02, 2.0
INERTIA = MASS_KG * (L_M**2 + 0.4 * R_M**2)
HINGE = """
<mujoco>
  <option integrator="{integrator}" timestep="{h}" gravity="0 0 0">
    <flag autoreset="disable"/>
  </option>
  <worldbody><body>
    <joint name="hinge" type="hinge" axis="0 1 0" stiffness="{k}"/>
    <geom type="sphere" size="{r}" mass="{m}" pos="0 0 -{l}" contype="0" conaffinity="0"/>
  </body></worldbody>
  <actuator>{actuator}</actuator>
</mujoco>
"""
SERVO = '<position name="servo" joint="hinge" kp="{kp}" kv="{kv}"/>'
DAMPER = '<general name="damper" joint="hinge" biastype="affine" biasprm="0 0 -{kv}"/>'


def hinge(integrator: str, h: float, kp: float, kv: float, k: float = 0.0) -> mujoco.MjModel:
    actuator = SERVO.format(kp=kp, kv=kv) if kp > 0.0 else DAMPER.format(kv=kv)
    xml = HINGE.format(integrator=integrator, h=h, k=k, r=R_M, m=MASS_KG, l=L_M, actuator=actuator)
    return mujoco.MjModel.from_xml_string(xml)


def assess(model: mujoco.MjModel) -> StabilityAssessment:
    return assess_stability(model, [model.qpos0])


def amplitude_growth(model: mujoco.MjModel, steps: int = 200) -> float:
    """Growth of |q| + h|q̇| in a free response from q = 1 mrad, h·q̇ = 1 mrad: the largest over
    the last 50 steps over the largest over the first 50 (inf once it overflows)."""
    data = mujoco.MjData(model)
    h = model.opt.timestep
    data.qpos[0], data.qvel[0] = 1e-3, 1e-3 / h
    seen = []
    for _ in range(steps):
        mujoco.mj_step(model, data)
        seen.append(abs(data.qpos[0]) + h * abs(data.qvel[0]))
    growth = max(seen[-50:]) / max(seen[:50])
    return growth if math.isfinite(growth) else math.inf


def test_hinge_figures_equal_the_analytic_omega_and_damping_rate():
    kp, kv, k = 100.0, 3.0, 20.0
    omega, rate, h = math.sqrt((kp + k) / INERTIA), kv / INERTIA, 1e-3
    euler = assess(hinge("Euler", h, kp, kv, k))
    assert euler.omega_dt == pytest.approx(omega * h, rel=1e-9)
    assert euler.damping_dt == pytest.approx(rate * h, rel=1e-9)
    assert euler.max_timestep_s == pytest.approx(4.0 / (rate + math.sqrt(rate**2 + 4 * omega**2)))
    assert euler.joint == "hinge" and euler.actuator == "servo" and euler.stable
    implicit = assess(hinge("implicitfast", h, kp, kv, k))
    assert implicit.max_timestep_s == pytest.approx(2.0 / omega, rel=1e-9)
    assert implicit.damping_dt == 0.0  # the servo's damping is implicit
    undamped_rk4 = assess(hinge("RK4", h, kp, 0.0))
    assert undamped_rk4.max_timestep_s == pytest.approx(
        RK4_IMAGINARY_LIMIT / math.sqrt(kp / INERTIA), rel=1e-6
    )
    damper_rk4 = assess(hinge("RK4", h, 0.0, kv))
    assert damper_rk4.condition == "damping" and damper_rk4.actuator == "damper"
    assert damper_rk4.max_timestep_s == pytest.approx(RK4_REAL_LIMIT / rate, rel=1e-6)
    spring_only = assess(hinge("Euler", h, 0.0, 0.0, k))
    assert spring_only.actuator is None and spring_only.joint == "hinge"
    assert spring_only.max_timestep_s == pytest.approx(2.0 / math.sqrt(k / INERTIA))


def test_rk4_real_limit_is_the_root_of_its_stability_polynomial():
    z = -RK4_REAL_LIMIT
    assert abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24) == pytest.approx(1.0, abs=1e-8)


# (integrator, kp, kv): undamped and critically damped servos; a pure damper. For a critically
# damped servo Euler holds ω·h < 2√2 - 2 = 0.83, below both of its one-term bounds (2 and 1).
BOUNDARY_CASES = [
    ("Euler", 100.0, 0.0),
    ("Euler", 100.0, 2.0 * math.sqrt(100.0 * INERTIA)),
    ("Euler", 0.0, 3.0),
    ("RK4", 100.0, 0.0),
    ("RK4", 100.0, 2.0 * math.sqrt(100.0 * INERTIA)),
    ("RK4", 0.0, 3.0),
    ("implicitfast", 100.0, 0.0),
]


@pytest.mark.parametrize(("integrator", "kp", "kv"), BOUNDARY_CASES)
def test_mujoco_holds_the_hinge_just_below_the_bound_and_loses_it_just_above(integrator, kp, kv):
    bound = assess(hinge(integrator, 1e-3, kp, kv)).max_timestep_s
    below = hinge(integrator, 0.97 * bound, kp, kv)
    above = hinge(integrator, 1.03 * bound, kp, kv)
    assert assess(below).stable and not assess(above).stable
    assert amplitude_growth(below) < 1.01  # bounded (undamped semi-implicit Euler: an ellipse)
    assert amplitude_growth(above) > 10.0  # grows step after step


def one_step_map(model: mujoco.MjModel, qpos: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    """∂x'/∂x of one mj_step at rest at ``qpos``, x = (qpos, qvel), by central differences.

    The servos' set points are the pose itself, so that no servo saturates (a clamped actuator
    has neither stiffness nor damping).
    """
    index = ModelIndex.from_model(model)
    data = mujoco.MjData(model)
    n = model.nq + model.nv  # hinges only: qpos is the tangent space
    out = np.zeros((n, n))
    for j in range(n):
        ends = []
        for sign in (1.0, -1.0):
            mujoco.mj_resetData(model, data)
            x = np.concatenate([qpos, np.zeros(model.nv)])
            x[j] += sign * eps
            data.qpos[:], data.qvel[:] = x[: model.nq], x[model.nq :]
            data.ctrl[index.human_actuator.ravel()] = qpos[index.qpos.ravel()]
            mujoco.mj_step(model, data)
            ends.append(np.concatenate([data.qpos, data.qvel]))
        out[:, j] = (ends[0] - ends[1]) / (2.0 * eps)
    return out


def spectral_radius(model: mujoco.MjModel, poses: list[np.ndarray], h: float) -> float:
    model.opt.timestep = h
    return max(float(np.max(np.abs(np.linalg.eigvals(one_step_map(model, q))))) for q in poses)


def suspended_model(integrator: str) -> tuple[mujoco.MjModel, list[np.ndarray]]:
    """The default wearer held in the frame (no pelvis joints, no floor), and the gait's poses."""
    cfg = EnvConfig(support={"mode": "suspended"}, sim={"integrator": integrator})
    model = build_model(cfg, sample_impairment(cfg.impairment, np.random.default_rng(0)))
    return model, cycle_poses(model, ModelIndex.from_model(model), reference_gait(cfg), POSES)


@pytest.mark.parametrize(
    # (integrator, factor below which MuJoCo's map must hold, factor above which it must not)
    ("integrator", "unstable_above"),
    [("RK4", 1.02), ("Euler", 1.3), ("implicitfast", None)],
)
def test_mujocos_one_step_map_holds_the_wearer_below_the_bound(integrator, unstable_above):
    """RK4's bound is exact for the linear model; Euler's is conservative by ~13 % on coupled
    modes; implicitfast's ignores the implicit damping (linearly it would hold 3x more)."""
    model, poses = suspended_model(integrator)
    bound = assess_stability(model, poses).max_timestep_s
    assert spectral_radius(model, poses, 0.98 * bound) < 1.0 + 1e-6
    if unstable_above is not None:
        assert spectral_radius(model, poses, unstable_above * bound) > 1.0 + 1e-3


def config_assessment(path: str, overrides: list[str] = ()) -> StabilityAssessment:  # type: ignore[assignment]
    """The least stable corner of the config's draws (each end of every range, every choice)."""
    env = load_run_config(path, list(overrides)).env
    worst = None
    for cfg in corner_envs(env):
        model = build_model(cfg, sample_impairment(cfg.impairment, np.random.default_rng(0)))
        poses = cycle_poses(model, ModelIndex.from_model(model), reference_gait(cfg), POSES)
        result = assess_stability(model, poses)
        if worst is None or result.ratio > worst.ratio:
            worst = result
    assert worst is not None
    return worst


@pytest.mark.parametrize("path", sorted(str(p) for p in (ROOT / "configs").glob("*.yaml")))
def test_every_config_holds(path):
    result = config_assessment(path)
    assert result.stable and result.ratio < 0.25, result.message
    assert "holds the model" in result.message


# Measured on the default config (10 s episodes of zero exoskeleton torque): these blow up in
# 4-75 steps, or (Euler 0.005, 0.004) chatter with the servos at their force limits.
UNSTABLE = [
    ("Euler", 0.02),
    ("RK4", 0.02),
    ("implicitfast", 0.02),
    ("implicit", 0.02),
    ("Euler", 0.01),
    ("RK4", 0.01),
    ("Euler", 0.005),
    ("Euler", 0.004),
]
STABLE = [("implicitfast", 0.002), ("implicitfast", 0.01), ("Euler", 0.0025), ("RK4", 0.005)]


@pytest.mark.parametrize(("integrator", "timestep"), UNSTABLE + STABLE)
def test_coarse_steps_are_judged_unstable_and_fine_ones_stable(integrator, timestep):
    overrides = [f"env.sim.integrator={integrator}", f"env.sim.timestep_s={timestep}"]
    result = config_assessment(str(ROOT / "configs" / "specialist.yaml"), overrides)
    assert result.stable == ((integrator, timestep) in STABLE), result.message
    if not result.stable:  # the ankle's small inertia under its servo sets every limit
        assert result.joint == "right_ankle_dorsiflexion"
        assert result.actuator == "human_right_ankle_dorsiflexion"
        message = result.message
        assert f"env.sim.timestep_s: {timestep:g} s" in message
        assert f"env.sim.integrator {integrator} cannot hold" in message


def test_message_of_euler_at_20_ms_names_the_figures_and_a_fix():
    result = config_assessment(
        str(ROOT / "configs" / "specialist.yaml"),
        ["env.sim.integrator=Euler", "env.sim.timestep_s=0.02"],
    )
    assert result.ratio > 5.0 and result.condition == "damping"
    assert result.omega_dt == pytest.approx(3.6, abs=0.1)
    assert result.message.endswith("use a step <= 0.002 s (or implicitfast, <= 0.01 s)")


def test_the_stability_sweeps_wearers_hold_at_the_default_step(monkeypatch):
    spec = importlib.util.spec_from_file_location("sweep", ROOT / "scripts" / "stability_sweep.py")
    assert spec is not None and spec.loader is not None
    sweep = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, spec.name, sweep)  # its dataclasses look their module up
    spec.loader.exec_module(sweep)
    worst = 0.0
    for wearer in sweep.wearers():  # full strength: the stiffest servos
        cfg = EnvConfig(wearer=wearer, support={"mode": "suspended"})
        model = build_model(cfg, sample_impairment(cfg.impairment, np.random.default_rng(0)))
        poses = cycle_poses(model, ModelIndex.from_model(model), reference_gait(cfg), 4)
        result = assess_stability(model, poses)
        worst = max(worst, result.ratio)
    assert worst < 0.3


def test_bad_input_is_refused():
    model = hinge("Euler", 1e-3, 100.0, 1.0)
    with pytest.raises(ValueError, match="at least one pose"):
        assess_stability(model, [])
    with pytest.raises(ValueError, match="shape"):
        assess_stability(model, [np.zeros(3)])
