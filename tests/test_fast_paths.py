"""The environment's per-step fast paths equal the definitions they stand in for.

The step works on floats (exo_rl.envs.physics.Physics): GaitTable.sample stands for
GaitTable.at, ObservationLayout.pack for build, RewardFastPath for compute_terms + combine,
the list accessors of Physics for the array ones. Each test compares the two, and the env-level
tests rebuild observation, reward and servo commands of real steps from the definitions.
"""

import math

import mujoco
import numpy as np
import pytest

from exo_rl import rewards
from exo_rl.config import EnvConfig
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.gait.reference import GaitTable, load_gait
from exo_rl.names import LEG_SITES
from exo_rl.observations import make_layout
from exo_rl.rewards import TERM_NAMES, RewardFastPath, RewardInputs

# Relative tolerance of the reward fast path: np.dot may sum in another order than the fast
# path's running sum (on OpenBLAS for these sizes it does not, and the values are identical).
SUM_ORDER_RTOL = 1e-15
MIN_STRUT_HEIGHT_M = 0.2  # exo_rl.envs.physics._MIN_STRUT_HEIGHT_M


@pytest.mark.parametrize("preset", ["opensim_refit", "paper"])
def test_gait_table_sample_equals_at(preset):
    table = GaitTable(load_gait(preset))
    times = np.concatenate([np.linspace(-2.0, 7.0, 301), [-1e-17, 0.0, table.period_s]])
    columns = range(12)
    flat = table.sample(times.tolist(), columns)
    for k, t in enumerate(times):
        q, qd = table.at(float(t))
        np.testing.assert_array_equal(flat[12 * k : 12 * (k + 1)], [*q.ravel(), *qd.ravel()])
    hip_knee = (0, 1, 3, 4)
    q, _ = table.at(1.234)
    assert table.sample((1.234,), hip_knee) == q[:, :2].ravel().tolist()
    assert table.phase(1.234) == float(load_gait(preset).phase(1.234))


def test_pack_equals_build():
    layout = make_layout(n_lookahead=3, n_actions=4, velocity_clip_rad_s=20.0)
    rng = np.random.default_rng(0)
    for _ in range(200):
        parts = {
            name: rng.normal(scale=10.0 ** rng.uniform(-3, 2), size=s.stop - s.start)
            for name, s in layout.slices.items()
        }
        fast = layout.pack({name: part.tolist() for name, part in parts.items()})
        np.testing.assert_array_equal(fast, layout.build(parts))
        assert fast.dtype == np.float32
    parts_list = {name: part.tolist() for name, part in parts.items()}
    with pytest.raises(ValueError, match="missing"):
        layout.pack({k: v for k, v in parts_list.items() if k != "foot_contact"})
    with pytest.raises(ValueError, match="values"):
        layout.pack({**parts_list, "foot_contact": [0.0]})


@pytest.mark.parametrize("n_torques", [4, 2])
def test_reward_fast_path_equals_the_named_terms(n_torques):
    rng = np.random.default_rng(n_torques)
    weights = {"tracking_exp": 1.0, "design_limit_l2": -1.0, "effort_l2": -0.05}
    limit = np.array([60.0, 40.0] * (n_torques // 2))
    peak = np.array([80.0, 60.0] * (n_torques // 2))
    joint_weights = np.array([3.0, 3.0, 1.0, 1.0])
    fast = RewardFastPath(joint_weights, math.radians(10.0), limit, peak, weights)
    for _ in range(500):
        x = RewardInputs(
            q=rng.normal(scale=0.5, size=4),
            q_ref=rng.normal(scale=0.5, size=4),
            joint_weights=joint_weights,
            tracking_sigma_rad=math.radians(10.0),
            exo_torque_nm=rng.uniform(-1.0, 1.0, n_torques) * peak,
            design_limit_nm=limit,
            peak_torque_nm=peak,
            action=rng.uniform(-1.0, 1.0, n_torques),
            previous_action=rng.uniform(-1.0, 1.0, n_torques),
        )
        total, raw, weighted = fast(
            x.q.tolist(),
            x.q_ref.tolist(),
            x.exo_torque_nm.tolist(),
            x.action.tolist(),
            x.previous_action.tolist(),
        )
        named_total, named_weighted = rewards.combine(rewards.compute_terms(x), weights)
        named_raw = rewards.compute_terms(x)
        assert raw == pytest.approx(tuple(named_raw.values()), rel=SUM_ORDER_RTOL, abs=0.0)
        assert weighted == pytest.approx(tuple(named_weighted.values()), rel=SUM_ORDER_RTOL)
        assert total == pytest.approx(named_total, rel=SUM_ORDER_RTOL)
        assert total == sum(weighted) and tuple(named_raw) == TERM_NAMES


def _contacts_by_loop(env):
    """Foot contacts the way one reads them off data.contact, one contact at a time."""
    index, data = env.physics.index, env.data
    touching = np.zeros(2)
    for g1, g2 in data.contact.geom[: data.ncon]:
        other = g2 if g1 == index.floor_geom else g1 if g2 == index.floor_geom else -1
        for side in range(2):
            if other in index.foot_geom[side]:
                touching[side] = 1.0
    return touching


def _support_by_jacobian(env, contacts):
    """The support feedforward of Physics.support_torques with mj_jacSite and arrays."""
    p, m, d = env.physics, env.model, env.data
    tau = d.qfrc_bias[p.index.dof] - d.qfrc_passive[p.index.dof]
    if contacts.sum() == 0 or p.index.mode == "suspended":
        return tau
    share = p.supported_weight_n / contacts.sum()
    jac = np.zeros((3, m.nv))
    for side in np.flatnonzero(contacts):
        sole = p.index.site[side, LEG_SITES.index("sole")]
        strut = d.site_xpos[p.index.site[side, LEG_SITES.index("hip")]] - d.site_xpos[sole]
        force = share * np.array([strut[0] / max(strut[2], MIN_STRUT_HEIGHT_M), 1.0])
        mujoco.mj_jacSite(m, d, jac, None, sole)
        tau = tau - (force[0] * jac[0] + force[1] * jac[2])[p.index.dof]
    return tau


def _observation_by_definition(env, previous_action):
    """The observation built from the array accessors and the layout's dict-based build."""
    p, t = env.physics, env._t
    times = [t, *(t + np.asarray(env.cfg.observation.lookahead_s))]
    phase = 2.0 * np.pi * float(env.gait.phase(t))
    return env.layout.build(
        {
            "joint_angle_rad": p.joint_angles().ravel(),
            "joint_velocity_rad_s": p.joint_velocities().ravel(),
            "pelvis_height_m": np.array([p.pelvis_height()]),
            "pelvis_velocity_m_s": p.pelvis_velocity(),
            "gait_phase_sin_cos": np.array([np.sin(phase), np.cos(phase)]),
            "reference_angle_rad": np.concatenate(
                [env.wearer.reference(ti)[0][:, :2].ravel() for ti in times]
            ),
            "foot_contact": _contacts_by_loop(env),
            "previous_action": previous_action,
        }
    )


def _reward_by_definition(env, action, previous_action):
    p, cfg = env.physics, env.cfg
    weights = np.ones((2, 2))
    weights[("left", "right").index(p.impairment.side)] = cfg.reward.impaired_leg_weight
    exo = cfg.exo
    x = RewardInputs(
        q=p.joint_angles()[:, :2].ravel(),
        q_ref=env.wearer.reference(env._t)[0][:, :2].ravel(),
        joint_weights=weights.ravel(),
        tracking_sigma_rad=cfg.reward.tracking_sigma_rad,
        exo_torque_nm=p.exo_torques().ravel(),
        design_limit_nm=np.array([exo.hip_design_limit_nm, exo.knee_design_limit_nm] * 2),
        peak_torque_nm=np.array([exo.hip_peak_torque_nm, exo.knee_peak_torque_nm] * 2),
        action=np.clip(action, -1.0, 1.0),
        previous_action=previous_action,
    )
    return rewards.combine(rewards.compute_terms(x), cfg.reward.weights)


@pytest.mark.parametrize("mode", ["treadmill", "overground", "suspended"])
def test_steps_equal_the_definitions(mode):
    env = ExoAssistEnv(EnvConfig(support={"mode": mode}))
    obs, _ = env.reset(seed=11)
    np.testing.assert_array_equal(obs, _observation_by_definition(env, np.zeros(4)))
    rng = np.random.default_rng(11)
    previous, stance_steps = np.zeros(4), 0
    for _ in range(120):
        p = env.physics
        contacts = _contacts_by_loop(env)
        np.testing.assert_array_equal(p.foot_contacts(), contacts)
        support = _support_by_jacobian(env, contacts)
        np.testing.assert_array_equal(p.support_torques(contacts), support)
        stance_steps += contacts.any()
        command = env.wearer.command(
            env._t + env.dt / 2, p.joint_angles(), p.joint_velocities(), support
        )
        action = rng.uniform(-1.3, 1.3, 4)
        obs, reward, terminated, _, info = env.step(action.astype(np.float32))
        assert not terminated, info["failure"]
        np.testing.assert_array_equal(env.data.ctrl[p.index.human_actuator], command.servo_target)
        np.testing.assert_array_equal(obs, _observation_by_definition(env, previous))
        total, weighted = _reward_by_definition(env, action.astype(np.float32), previous)
        assert reward == pytest.approx(total, rel=SUM_ORDER_RTOL)
        for name in TERM_NAMES:
            assert info[f"reward_{name}"] == pytest.approx(weighted[name], rel=SUM_ORDER_RTOL)
        previous = np.clip(action.astype(np.float32), -1.0, 1.0).astype(np.float64)
    assert stance_steps > 0 or mode == "suspended"
