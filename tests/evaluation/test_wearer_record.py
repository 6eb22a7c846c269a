"""The wearer's torques, the ground reactions and the feet in the record, checked against MuJoCo.

Each recorded quantity is compared with an independent route through the simulator: the
torques with the joint's total actuator force (``qfrc_actuator``), the servo's support
feedforward with the target the servo was given, the ground reactions with MuJoCo's own
per-body contact forces (``cfrc_ext``) and with the weight the floor carries, the feet with
the floor.
"""

import math

import mujoco
import numpy as np
import pytest

from exo_rl.config.env import EnvConfig
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.evaluation.cycles import gait_events
from exo_rl.evaluation.record import ANTERIOR, SUPERIOR
from exo_rl.evaluation.rollout import record_episode
from exo_rl.names import JOINTS, SIDES

SECONDS = 6.0
LEFT = 0


@pytest.fixture(scope="module")
def env():
    environment = ExoAssistEnv(EnvConfig(sim={"episode_duration_s": SECONDS}))
    yield environment
    environment.close()


class _Pd:
    """A PD on the impaired (left) knee from the observation: the exoskeleton does something."""

    def __init__(self, env):
        self.env = env

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        env = self.env
        q, _ = env.wearer_controller.reference(env._t)
        action = np.zeros(env.action_space.shape, np.float32)
        error = q[LEFT, 1] - env.physics.joint_angles()[LEFT, 1]
        action[1] = np.float32(np.clip(3.0 * error, -1.0, 1.0))
        return action, state


def test_every_torque_on_a_leg_joint_is_recorded(env):
    """Servo + resistance + exoskeleton = MuJoCo's actuator force on the joint, every step."""
    physics_steps = []

    def check():
        servo, resistance = env.physics.wearer_torques()
        exo = np.zeros((2, 3))
        d, index = env.data, env.physics.index
        exo[:, :2] = (
            d.actuator_force[index.exo_actuator] * env.model.actuator_gear[index.exo_actuator, 0]
        )
        physics_steps.append((servo + resistance + exo, d.qfrc_actuator[index.dof].copy()))

    env.reset(seed=3)
    env.physics_step_hook = check
    try:
        policy = _Pd(env)
        obs = None
        for _ in range(150):
            action, _ = policy.predict(obs)
            env.step(action)
    finally:
        env.physics_step_hook = None
    assert len(physics_steps) == 150 * env.cfg.sim.frame_skip
    for recorded, mujoco_total in physics_steps:
        np.testing.assert_allclose(recorded, mujoco_total, atol=1e-9)
    assert max(np.max(np.abs(r[LEFT, 1])) for r, _ in physics_steps) > 1.0


def test_the_record_holds_the_servos_the_feedforward_and_the_device(env):
    record = record_episode(env, _Pd(env), seed=4)
    assert record.truncated and not record.failure
    capacity = record.wearer_capacity_nm
    np.testing.assert_allclose(capacity, env.physics.wearer_capacity_nm)
    assert np.all(np.abs(record.wearer_torque_nm) <= capacity * (1 + 1e-9))
    # the impaired leg is weaker: its capacity is strength × the healthy leg's
    strength = [env.physics.impairment.strength("left", j) for j in JOINTS]
    np.testing.assert_allclose(capacity[0], np.array(strength) * capacity[1], rtol=1e-6)
    # the spastic knee resists: a resistance torque on the impaired knee only
    assert np.max(np.abs(record.resistance_torque_nm[:, 0, 1])) > 0.1
    assert np.all(record.resistance_torque_nm[:, 1] == 0.0)
    # the support feedforward holds the body up: the healthy ankle's in stance, not in swing
    stance = record.contact[:, 1] > 0.5
    ankle = record.support_torque_nm[:, 1, 2]
    assert np.sqrt(np.mean(ankle[stance] ** 2)) > 20.0 > 5.0 > np.sqrt(np.mean(ankle[~stance] ** 2))
    # interaction power: the device's torque times the joint's speed
    np.testing.assert_allclose(
        record.interaction_power_w, record.exo_torque_nm * record.qd[:, :, :2]
    )


def test_the_support_feedforward_is_what_the_servos_were_given(env):
    """ctrl = q_ref + lead q̇_ref + τ_support / k_p,healthy (wearer_control.servo_target)."""
    env.reset(seed=5)
    wearer = env.wearer_controller
    for _ in range(60):
        env.step(np.zeros(env.action_space.shape, np.float32))
        t_mid = env._t - 0.5 * env.dt
        q_ref, qd_ref = wearer.reference(t_mid)
        ctrl = env.data.ctrl[env.physics.index.human_actuator]
        support = env.support_torque_nm()
        expected = (ctrl - q_ref - wearer.servo_lead_s * qd_ref) * wearer.servo_kp
        np.testing.assert_allclose(support, expected, atol=1e-6)


def test_ground_reactions_match_mujoco_and_carry_the_weight(env):
    record = record_episode(env, None, seed=6)
    # MuJoCo's own route: the contact forces on the foot bodies (mj_rnePostConstraint)
    mujoco.mj_rnePostConstraint(env.model, env.data)
    cfrc = env.data.cfrc_ext[env.physics.index.foot_body]  # (2, 6): torque, then force
    np.testing.assert_allclose(env.physics.ground_forces(), cfrc[:, [3, 5]], rtol=1e-6, atol=1e-6)
    # over whole gait cycles the floor carries the weight the harness leaves (the mean over
    # each control step's physics steps: a sample at the step's end is 3.7 % off)
    events = gait_events(record)["right"]
    inside = (record.time_s > events.cycle_start_s[0]) & (record.time_s <= events.cycle_end_s[-1])
    vertical = record.ground_force_n[inside, :, SUPERIOR].sum(axis=1)
    assert np.mean(vertical) == pytest.approx(env.physics.supported_weight_n, rel=0.005)
    assert np.all(record.ground_force_n[:, :, SUPERIOR] >= 0.0)
    # (next to) nothing on a foot in the air: contact is sensed at a step's end, the force is
    # the step's mean, so a step that lifts the foot still carries some of its force
    swing = record.contact < 0.5
    force = np.abs(record.ground_force_n[:, :, SUPERIOR])
    assert np.mean(force[swing]) < 0.02 * np.mean(force[~swing])
    assert np.max(np.abs(record.ground_force_n[:, :, ANTERIOR])) > 10.0


def test_the_feet_stand_on_the_floor_and_clear_it_in_swing(env):
    record = record_episode(env, None, seed=7)
    heel = record.foot_point_m[:, :, 0, SUPERIOR]
    stance = record.contact > 0.5
    assert np.all(np.min(record.foot_point_m[stance][:, :, SUPERIOR], axis=1) < 0.005)
    assert np.max(heel[~stance]) > 0.05  # the heel rises several cm in swing
    # the heel moves back under the body in stance on the treadmill belt
    for i, side in enumerate(SIDES):
        events = gait_events(record)[side]
        start, toe_off = events.cycle_start_s[0], events.cycle_toe_off_s[0]
        x = np.interp([start, toe_off], record.time_s, record.foot_point_m[:, i, 0, ANTERIOR])
        assert x[1] < x[0] - 0.2, side
    assert math.isfinite(float(np.mean(record.foot_point_m)))
