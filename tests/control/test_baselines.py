"""The analytic baselines: the Lagrange feedforward is exo_rl.robot.dynamics on the reference."""

import numpy as np
import pytest

from exo_rl.body.anthropometry import wearer_body
from exo_rl.body.exo import exo_links
from exo_rl.config.env import EnvConfig
from exo_rl.control.baselines import (
    TABLE_SAMPLES,
    FeedforwardPD,
    LagrangeFeedforward,
    MotorMap,
    ZeroAssist,
    motors_of,
)
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.robot.dynamics import inverse_dynamics, paper_inverse_dynamics
from exo_rl.robot.kinematics import clinical_from_dh, dh_from_clinical
from exo_rl.robot.legs import combined_leg
from exo_rl.sim.plan import reference_gait

SUSPENDED = EnvConfig(support={"mode": "suspended"})


def _env(cfg=SUSPENDED):
    env = ExoAssistEnv(cfg)
    return env, MotorMap.for_config(cfg, motors_of(cfg))


def _dynamics_torque(cfg, gait, phase, side, equations):
    """Clinical (hip, knee) torque of the combined leg along the reference at ``phase``."""
    leg = combined_leg(
        wearer_body(cfg.wearer), exo_links(cfg.exo), com_offsets=equations == "corrected"
    )
    ref = gait.state(phase * gait.period_s, side)
    q, qd, qdd = (dh_from_clinical(x[0], x[1])[:2] for x in (ref.q, ref.qd, ref.qdd))
    solve = inverse_dynamics if equations == "corrected" else paper_inverse_dynamics
    return clinical_from_dh(solve(leg, q, qd, qdd))


@pytest.mark.parametrize("equations", ["corrected", "paper"])
def test_lagrange_torque_equals_the_dynamics_on_the_reference(equations):
    env, motors = _env()
    ff = LagrangeFeedforward(SUSPENDED, env.layout, motors, equations=equations)
    phases = np.arange(0, TABLE_SAMPLES, 37) / TABLE_SAMPLES  # table nodes: exact
    torque = ff.torque_nm(phases)
    for k, p in enumerate(phases):
        for s, side in enumerate(("left", "right")):
            expected = _dynamics_torque(SUSPENDED, reference_gait(SUSPENDED), p, side, equations)
            np.testing.assert_allclose(torque[k, 2 * s : 2 * s + 2], expected, rtol=1e-9, atol=1e-9)
    # Between nodes: linear interpolation of a smooth curve, within 0.05 N·m.
    mid = (np.arange(50) + 0.5) / 50
    expected = np.array(
        [_dynamics_torque(SUSPENDED, reference_gait(SUSPENDED), p, "right", equations) for p in mid]
    )
    np.testing.assert_allclose(ff.torque_nm(mid)[:, 2:], expected, atol=0.05)


def test_the_commanded_action_is_the_clipped_torque_over_the_peak():
    # Design limits low enough that the swing peaks exceed them.
    cfg = EnvConfig(
        support={"mode": "suspended"}, exo={"hip_design_limit_nm": 30, "knee_design_limit_nm": 20}
    )
    env, motors = _env(cfg)
    ff = LagrangeFeedforward(cfg, env.layout, motors)
    clipped_somewhere = False
    for phase in np.linspace(0.0, 0.95, 20):
        obs, _ = env.reset(seed=0, options={"phase": float(phase)})
        action, state = ff.predict(obs, deterministic=True)
        assert state is None and action.dtype == np.float32 and action.shape == (4,)
        torque = ff.torque_nm(np.array(phase))
        limit = motors.limit_nm
        np.testing.assert_allclose(
            action * motors.peak_nm, np.clip(torque, -limit, limit), rtol=1e-6, atol=1e-4
        )
        clipped_somewhere |= bool(np.any(np.abs(torque) > limit))
        _, _, _, _, info = env.step(action)
        np.testing.assert_allclose(
            info["exo_torque_nm"], np.clip(torque, -limit, limit), rtol=1e-5, atol=1e-3
        )
    assert clipped_somewhere


def test_share_and_swing_only_scale_and_gate_the_torque():
    env, motors = _env()
    full = LagrangeFeedforward(SUSPENDED, env.layout, motors)
    half = LagrangeFeedforward(SUSPENDED, env.layout, motors, share=0.5)
    swing = LagrangeFeedforward(SUSPENDED, env.layout, motors, phases="swing")
    phases = np.linspace(0.0, 0.999, 200)
    np.testing.assert_allclose(half.torque_nm(phases), 0.5 * full.torque_nm(phases))
    right_stance = reference_gait(SUSPENDED).in_stance(phases)
    np.testing.assert_array_equal(swing.torque_nm(phases)[right_stance, 2:], 0.0)
    far_from_toe_off = np.abs(phases - reference_gait(SUSPENDED).toe_off_phase) > 0.01
    swing_only = ~right_stance & far_from_toe_off
    np.testing.assert_allclose(
        swing.torque_nm(phases)[swing_only, 2:], full.torque_nm(phases)[swing_only, 2:]
    )
    with pytest.raises(ValueError, match="share"):
        LagrangeFeedforward(SUSPENDED, env.layout, motors, share=1.5)


def test_pd_adds_feedback_on_the_observed_error_and_batches():
    env, motors = _env()
    ff = LagrangeFeedforward(SUSPENDED, env.layout, motors)
    pd = FeedforwardPD(SUSPENDED, env.layout, motors, (100.0, 60.0), (0.0, 0.0))
    obs, _ = env.reset(seed=0, options={"phase": 0.7})
    # At reset the state is on the reference: no position error, the feedforward alone.
    np.testing.assert_allclose(pd.predict(obs)[0], ff.predict(obs)[0], atol=2e-3)
    lagging = obs.copy()
    angles = env.layout.slices["joint_angle_rad"]
    lagging[angles.start + 1] -= 0.05  # left knee 0.05 rad below its reference
    delta = (pd.predict(lagging)[0] - pd.predict(obs)[0]) * motors.peak_nm
    np.testing.assert_allclose(delta, [0.0, 60.0 * 0.05, 0.0, 0.0], atol=1e-4)
    batch = np.stack([obs, lagging])
    np.testing.assert_allclose(pd.predict(batch)[0], [pd.predict(obs)[0], pd.predict(lagging)[0]])
    with pytest.raises(ValueError, match="shape"):
        pd.predict(obs[:-1])


def test_zero_assist_and_the_motor_map_of_impaired_leg_motors():
    cfg = EnvConfig(support={"mode": "suspended"}, exo={"actuated": "impaired"})
    env, motors = _env(cfg)
    assert motors.motors == (0, 1) == env.action_motors  # the default impaired side is left
    obs, _ = env.reset(seed=0)
    action, _ = ZeroAssist(env.layout, motors).predict(obs)
    np.testing.assert_array_equal(action, np.zeros(2, np.float32))
    ff = LagrangeFeedforward(cfg, env.layout, motors)
    assert ff.predict(obs)[0].shape == (2,)
    with pytest.raises(ValueError, match="random"):
        motors_of(EnvConfig(exo={"actuated": "impaired"}, impairment={"side": "random"}))
