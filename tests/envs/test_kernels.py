"""The compiled step (exo_rl.envs.kernels and the functions it calls) equals independent oracles.

Each part is checked against a separate definition (GaitReference.state for the reference,
the oracles of ``oracles.py`` for the reflexes, servo targets, observation and reward,
mj_jacSite and mj_applyFT for the support feedforward, MuJoCo's contact list for the foot
contacts), on real steps of the environment in every support mode and exoskeleton option.
"""

import dataclasses
import inspect
import math
from pathlib import Path

import mujoco
import numpy as np
import oracles
import pytest
from numba.core.registry import CPUDispatcher

from exo_rl import names
from exo_rl.body.anthropometry import segment_parameters, wearer_body
from exo_rl.body.impairment import JointImpairment
from exo_rl.config.env import EnvConfig
from exo_rl.config.reward import TERM_NAMES
from exo_rl.envs import (
    compiled,
    kernels,
    observations,
    physics,
    reference,
    rewards,
    support,
    wearer_control,
)
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.envs.support import MIN_STRUT_HEIGHT_M
from exo_rl.envs.wearer_control import resistance_torque
from exo_rl.gait.reference import load_gait
from exo_rl.names import FOOT_POINTS, JOINTS, LEG_SITES, MID_SWING, SIDES

# The kernels sum in the definitions' order; what differs is the evaluation of the series
# (angle-sum recurrence against numpy's cos/sin of n ω t) and J_soleᵀ F (hinge axes against
# mj_applyFT): a few ulp of the values.
RTOL = 1e-12
ATOL = 1e-12
OBS_ATOL = 1e-6  # float32 observation: the float64 values round to within one float32 ulp


@pytest.mark.parametrize("preset", ["opensim_refit", "paper"])
def test_reference_kernel_equals_the_series(preset):
    gait = load_gait(preset)
    rows = reference.gait_coefficients(gait)
    for t in np.linspace(-2.0, 40.0, 97):
        for i, side in enumerate(SIDES):
            state = gait.state(t, side)
            ankle, ankle_rate = gait.ankle_state(t, side)
            values = zip([*state.q, ankle], [*state.qd, ankle_rate], strict=True)
            for j, (q, qd) in enumerate(values):
                got = reference.joint_reference(rows, len(JOINTS) * i + j, float(t))
                np.testing.assert_allclose(got, (q, qd), rtol=1e-10, atol=1e-11)


def test_floored_reference_equals_the_definition_and_keeps_off_the_floor():
    floor, width = math.radians(4.0), math.radians(3.0)
    q = np.radians(np.linspace(-30.0, 60.0, 181))
    qd = np.linspace(-6.0, 6.0, q.size)
    pairs = zip(q, qd, strict=True)
    got = np.array([reference.floored_reference(a, b, floor, width) for a, b in pairs])
    want = np.stack(oracles.floored_reference(q, qd, floor, width), axis=1)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-15)
    assert np.all(got[:, 0] > floor)
    far = q > floor + 12 * width  # well above the floor: the reference itself
    np.testing.assert_allclose(got[far], np.stack([q, qd], axis=1)[far], rtol=1e-5, atol=1e-6)
    assert np.all(np.abs(got[q < floor - 6 * width, 1]) < 0.01)  # the velocity fades under it
    # the angle's derivative is the velocity's factor (one definition of both)
    dq = np.gradient(got[:, 0], q)
    np.testing.assert_allclose(dq[1:-1] * qd[1:-1], got[1:-1, 1], rtol=2e-3, atol=1e-3)
    assert reference.floored_reference(-1.0, 2.0, -math.inf, width) == (-1.0, 2.0)


def test_the_gait_clock_runs_the_wearers_strides():
    rng = np.random.default_rng(4)
    period = 1.2
    clock = reference.gait_clock(period, 60.0, 0.03, 0.05, rng)
    starts, strides, amplitudes = clock.T
    assert starts[0] == 0.0 and strides[0] == period and amplitudes[0] == amplitudes[1] == 1.0
    np.testing.assert_allclose(starts[1:], np.cumsum(strides)[:-1], rtol=1e-12)
    assert starts[-1] + strides[-1] > 60.0
    deviations = strides[1:] / period - 1.0
    assert 0.02 < np.std(deviations) < 0.04 and np.max(np.abs(deviations)) <= 0.09 + 1e-12
    assert 0.03 < np.std(amplitudes[2:] - 1.0) < 0.07
    for t in np.concatenate([rng.uniform(0.0, 62.0, 300), starts[:5], [70.0]]):
        got = reference.gait_time(clock, period, t)
        np.testing.assert_allclose(got, oracles.gait_time(clock, period, t), rtol=1e-12, atol=1e-12)
    # τ passes the reference's heel strikes at the wearer's own
    taus = [reference.gait_time(clock, period, t)[0] for t in starts[:20]]
    np.testing.assert_allclose(taus, period * np.arange(20), atol=1e-9)
    # the varied reference against GaitReference at τ (a compiled and a numpy definition)
    gait = load_gait("opensim_refit")
    rows = reference.gait_coefficients(gait)
    for t in rng.uniform(0.0, 60.0, 50):
        at = reference.gait_time(clock, gait.period_s, t)
        got = np.array([reference.varied_reference(rows, k, at) for k in range(6)])
        q, qd = oracles.reference(gait, clock, t)
        np.testing.assert_allclose(got[:, 0], q.ravel(), rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(got[:, 1], qd.ravel(), rtol=1e-9, atol=1e-10)
    # none: the identity, no rows drawn
    assert reference.gait_clock(period, 60.0, 0.0, 0.0, rng).shape == (0, 3)
    assert reference.gait_time(np.zeros((0, 3)), period, 3.7) == (3.7, 1.0, 1.0, 0.0)


def test_resistance_kernel_equals_the_definition():
    rng = np.random.default_rng(3)
    for _ in range(300):
        imp = JointImpairment(
            spasticity_nm_s_per_rad=float(rng.choice([0.0, rng.uniform(0.1, 5.0)])),
            spasticity_threshold_rad_s=float(rng.uniform(0.0, 2.0)),
            rom_rad=None if rng.uniform() < 0.5 else (-0.2, 0.6),
            spasticity_direction=int(rng.choice([-1, 0, 1])),
        )
        lo, hi = (-np.inf, np.inf) if imp.rom_rad is None else imp.rom_rad
        q, qd = rng.uniform(-1.0, 1.5), rng.uniform(-6.0, 6.0)
        expected = oracles.resistance_torque(imp, q, qd)
        got = resistance_torque(
            q,
            qd,
            imp.spasticity_nm_s_per_rad,
            imp.spasticity_threshold_rad_s,
            float(imp.spasticity_direction),
            lo,
            hi,
            300.0,
        )
        assert got == pytest.approx(expected, rel=1e-15, abs=0)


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


def _support_by_jacobian(env, contacts, cop, gait_time_s):
    """The support feedforward (support.support_torques) with mj_jac and arrays, its phase
    shares at gait time ``gait_time_s``."""
    p, m, d = env.physics, env.model, env.data
    tau = d.qfrc_bias[p.index.dof] - d.qfrc_passive[p.index.dof]
    if contacts.sum() == 0 or p.index.mode == "suspended":
        return tau
    shares = oracles.support_shares(p, contacts, gait_time_s)
    jac = np.zeros((3, m.nv))
    for side in np.flatnonzero(contacts):
        strut = d.site_xpos[p.index.site[side, LEG_SITES.index("hip")]] - cop[side]
        force = shares[side] * np.array([strut[0] / max(strut[2], MIN_STRUT_HEIGHT_M), 1.0])
        mujoco.mj_jac(m, d, jac, None, cop[side], int(p.index.foot_body[side]))
        tau = tau - (force[0] * jac[0] + force[1] * jac[2])[p.index.dof]
    return tau


def _cop_compiled(env, gait_time_s):
    """support.centre_of_pressure at gait time ``gait_time_s``, shape (2, 3)."""
    cop, d = np.empty((2, 3)), env.data
    support.centre_of_pressure(env._constants[0], gait_time_s, d.site_xpos, d.geom_xpos, cop)
    return cop


def _support_compiled(env, contacts, cop, gait_time_s):
    """support.support_torques on the current state, shape (6,)."""
    d, tau = env.data, np.empty(6)
    support.support_torques(
        env._constants[0],
        gait_time_s,
        *(d.qfrc_bias, d.qfrc_passive, cop, d.site_xpos, d.xanchor, d.xaxis, contacts, tau),
    )
    return tau


def _observation_by_definition(env, action):
    """The observation built from the array accessors and the oracle's dict-based build."""
    p, t, gait, clock = env.physics, env._t, env.gait, env.wearer_controller.clock
    times = [t, *(t + np.asarray(env.cfg.observation.lookahead_s))]
    phase = 2.0 * np.pi * float(gait.phase(oracles.gait_time(clock, gait.period_s, t)[0]))
    return oracles.build_observation(
        env.layout,
        {
            "joint_angle_rad": p.joint_angles().ravel(),
            "joint_velocity_rad_s": p.joint_velocities().ravel(),
            "pelvis_height_m": np.array([p.pelvis_height()]),
            "pelvis_velocity_m_s": p.pelvis_velocity(),
            "gait_phase_sin_cos": np.array([np.sin(phase), np.cos(phase)]),
            "reference_angle_rad": np.concatenate(
                [
                    oracles.reference(gait, clock, ti, env.cfg.neural)[0][:, :2].ravel()
                    for ti in times
                ]
            ),
            "foot_contact": _contacts_by_loop(env),
            "previous_action": action,
            **({"fitting": _fitting_by_definition(env)} if "fitting" in env.layout.slices else {}),
        },
    )


def _fitting_by_definition(env):
    """The fitting's values from the episode's config and the anthropometric tables."""
    cfg = env.episode_config
    seg = segment_parameters(wearer_body(cfg.wearer))
    mode = cfg.support.mode
    return np.array(
        [
            cfg.wearer.height_m,
            cfg.wearer.mass_kg,
            seg.thigh.length_m,
            seg.shank.length_m,
            env.gait.period_s,
            0.0 if mode == "suspended" else cfg.support.body_weight_support,
            1.0 if env.physics.impairment.side == "left" else -1.0,
            float(mode == "overground"),
        ]
    )


def _healthy(p):
    """1.0 at the healthy leg's hip and knee, shape (4,)."""
    healthy = np.zeros((2, 2))
    healthy[1 - SIDES.index(p.impairment.side)] = 1.0
    return healthy.ravel()


def _reward_by_definition(env, motors, action, previous_action):
    """The reward and weighted terms from oracles.TERMS; ``motors`` index the actuated ones."""
    p, cfg = env.physics, env.cfg
    servo, capacity = oracles.servo_torques(p)
    weights = np.ones((2, 2))
    weights[SIDES.index(p.impairment.side)] = cfg.reward.impaired_leg_weight
    exo = cfg.exo
    x = oracles.RewardInputs(
        q=p.joint_angles()[:, :2].ravel(),
        q_ref=oracles.reference(env.gait, env.wearer_controller.clock, env._t, cfg.neural)[0][
            :, :2
        ].ravel(),
        joint_weights=weights.ravel(),
        tracking_sigma_rad=cfg.reward.tracking_sigma_rad,
        exo_torque_nm=oracles.exo_torques(p).ravel()[motors],
        # the limit terms count from the design limits less the reward's headroom
        design_limit_nm=(1.0 - cfg.reward.limit_headroom)
        * np.array([exo.hip_design_limit_nm, exo.knee_design_limit_nm] * 2)[motors],
        peak_torque_nm=np.array([exo.hip_peak_torque_nm, exo.knee_peak_torque_nm] * 2)[motors],
        action=action,
        previous_action=previous_action,
        wearer_torque_nm=servo.ravel()[motors],
        capacity_nm=capacity.ravel()[motors],
        harm_band_rad=np.tile(np.radians(cfg.reward.do_no_harm_band_deg), 2),
        healthy=_healthy(p),
        toe_height_m=p.foot_points()[:, FOOT_POINTS.index("toe"), 1],
        mid_swing=_in_mid_swing(env),
        clearance_margin_m=cfg.reward.toe_clearance_margin_mm / 1000.0,
    )
    raw = oracles.compute_terms(x)
    return (*oracles.combine(raw, cfg.reward.weights.model_dump()), raw)


def _in_mid_swing(env):
    """1.0 for a leg in the middle half of its reference swing (the left half a cycle later)."""
    tau = oracles.gait_time(env.wearer_controller.clock, env.gait.period_s, env._t)[0]
    right = tau / env.gait.period_s % 1.0
    own = np.array([(right - 0.5) % 1.0, right])
    toe_off = env.gait.toe_off_phase
    lo, hi = (toe_off + f * (1.0 - toe_off) for f in MID_SWING)
    return ((own >= lo) & (own < hi)).astype(float)


SPASTIC_ROM = {
    "side": "right",
    "knee": {
        "strength": (0.4, 0.4),
        "spasticity_nm_s_per_rad": (2.0, 2.0),
        "spasticity_direction": "flexion",
        "rom_deg": (0.0, 45.0),
    },
    "hip": {"spasticity_nm_s_per_rad": (1.0, 1.0), "spasticity_threshold_deg_s": 20.0},
}
# The motors' hardware peaks above the design limits (v0-v2's), so that the limit terms act.
PEAKS = {"hip_peak_torque_nm": 80.0, "knee_peak_torque_nm": 60.0}
CASES = {
    "treadmill, peaks at the limits": {},
    "treadmill": {"exo": PEAKS},
    "overground, v0": {"version": 0, "support": {"mode": "overground"}},
    "overground, rolling centre of pressure": {
        "exo": PEAKS,
        "support": {"mode": "overground", "centre_of_pressure": "rolling", "weight_share": "equal"},
    },
    "overground, rolling, phase shares": {
        "exo": PEAKS,
        "support": {
            "mode": "overground",
            "centre_of_pressure": "rolling",
            "weight_share": "phase",
        },
    },
    "overground, knee floor": {
        "exo": PEAKS,
        "support": {"mode": "overground"},
        "neural": {"knee_floor_deg": 6.0, "knee_floor_width_deg": 2.0},
    },
    "suspended": {"exo": PEAKS, "support": {"mode": "suspended"}},
    "impaired motors, spasticity, range": {
        "exo": {"actuated": "impaired", **PEAKS},
        "impairment": SPASTIC_ROM,
        "support": {"mode": "suspended"},
    },
    "rate limit, body-weight support": {
        "exo": {"torque_rate_limit_nm_per_s": 2000.0, **PEAKS},
        "support": {"body_weight_support": 0.4},
    },
}


@pytest.mark.parametrize("case", CASES)
def test_steps_equal_the_definitions(case):
    # the wearer's feedback without delay (test_the_wearer_feedback_acts_its_delay_late)
    neural = {"feedback_delay_s": 0.0, **CASES[case].get("neural", {})}
    env = ExoAssistEnv(EnvConfig(**{**CASES[case], "neural": neural}))
    n_act = env.action_space.shape[0]
    motors = np.asarray(env._constants[0]["motor_of_action"][:n_act])
    obs, _ = env.reset(seed=11)
    np.testing.assert_allclose(obs, _observation_by_definition(env, np.zeros(n_act)), atol=0)
    rng = np.random.default_rng(11)
    previous, stance_steps, reflex_steps, over_limit_steps = np.zeros(n_act), 0, 0, 0
    exo_cmd = np.zeros(4)
    max_delta = np.asarray(env._constants[0]["max_delta"])
    for _ in range(120):
        p = env.physics
        contacts = _contacts_by_loop(env)
        np.testing.assert_array_equal(p.foot_contacts(), contacts)
        tau = oracles.gait_time(env.wearer_controller.clock, env.gait.period_s, env._t)[0]
        cop = oracles.centre_of_pressure(p, tau)
        np.testing.assert_allclose(_cop_compiled(env, tau), cop, rtol=0, atol=1e-12)
        support = _support_by_jacobian(env, contacts, cop, tau)
        by_applyft = oracles.support_by_applyft(p, contacts, cop, tau)
        np.testing.assert_allclose(by_applyft, support, rtol=RTOL, atol=1e-9)
        compiled_support = _support_compiled(env, contacts, cop, tau).reshape(2, 3)
        np.testing.assert_allclose(compiled_support, support, rtol=RTOL, atol=1e-9)
        stance_steps += contacts.any()
        servo_target, reflex_torque = oracles.wearer_command(
            env.wearer_controller,
            env._t + env.dt / 2,
            p.joint_angles(),
            p.joint_velocities(),
            support,
            env.cfg.neural,
        )
        action = rng.uniform(-1.3, 1.3, n_act).astype(np.float32)
        clipped = np.clip(action, -1.0, 1.0).astype(np.float64)
        obs, reward, terminated, _, info = env.step(action)
        assert not terminated, info["failure"]
        ctrl = env.data.ctrl
        np.testing.assert_allclose(
            ctrl[p.index.human_actuator], servo_target, rtol=RTOL, atol=1e-11
        )
        lo, hi = env.model.actuator_ctrlrange[p.index.reflex_actuator].transpose(2, 0, 1)
        reflex = np.clip(reflex_torque, lo, hi)
        np.testing.assert_allclose(ctrl[p.index.reflex_actuator], reflex, rtol=RTOL, atol=ATOL)
        reflex_steps += np.any(reflex != 0.0)
        target = np.zeros(4)
        target[motors] = clipped
        exo_cmd = exo_cmd + np.clip(target - exo_cmd, -max_delta, max_delta)
        np.testing.assert_allclose(ctrl[p.index.exo_actuator.ravel()], exo_cmd, rtol=RTOL)
        # The observation carries the action just applied (clipped).
        np.testing.assert_allclose(obs, _observation_by_definition(env, clipped), atol=OBS_ATOL)
        total, weighted, raw = _reward_by_definition(env, motors, clipped, previous)
        assert reward == pytest.approx(total, rel=RTOL)
        for name in TERM_NAMES:
            assert info[f"reward_{name}"] == pytest.approx(weighted[name], rel=RTOL, abs=ATOL)
            assert info[f"raw_{name}"] == pytest.approx(raw[name], rel=RTOL, abs=ATOL)
        np.testing.assert_allclose(info["exo_torque_nm"], oracles.exo_torques(p).ravel(), rtol=RTOL)
        clock, period = env.wearer_controller.clock, env.gait.period_s
        assert info["gait_time_s"] == pytest.approx(oracles.gait_time(clock, period, env._t)[0])
        over_limit_steps += info["raw_design_limit_l1"] > 0.0
        previous = clipped
    assert stance_steps > 0 or env.physics.index.mode == "suspended"
    if env.cfg.exo.hip_peak_torque_nm > env.cfg.exo.hip_design_limit_nm:
        assert over_limit_steps > 0  # the design-limit term was exercised
    else:
        assert over_limit_steps == 0  # at full command the motors sit at the limits
    if case.startswith("impaired"):
        assert reflex_steps > 0  # spasticity or the range limit acted


def test_the_wearer_feedback_acts_its_delay_late():
    """Support and spasticity reach the motors delay_steps late; impedance, contracture not."""
    delay_steps = 3
    cfg = EnvConfig(
        support={"mode": "overground", "centre_of_pressure": "rolling", "weight_share": "phase"},
        impairment=SPASTIC_ROM,
        neural={"feedback_delay_s": delay_steps * 0.02},
    )
    env = ExoAssistEnv(cfg)
    delay = env._constants[0]["delay_s"]
    assert delay == pytest.approx(0.06)
    env.reset(seed=5)
    p = env.physics
    imp = [p.impairment.joint(side, joint) for side in SIDES for joint in JOINTS]
    spastic_only = [dataclasses.replace(j, rom_rad=None) for j in imp]
    contracture_only = [dataclasses.replace(j, spasticity_nm_s_per_rad=0.0) for j in imp]
    sensed, reflex_steps = [], 0
    for step in range(80):
        contacts = _contacts_by_loop(env)
        tau = oracles.gait_time(env.wearer_controller.clock, env.gait.period_s, env._t + delay)[0]
        cop = oracles.centre_of_pressure(p, tau)
        support = oracles.support_by_applyft(p, contacts, cop, tau)
        q, qd = p.joint_angles().ravel(), p.joint_velocities().ravel()
        spastic = [
            oracles.resistance_torque(j, a, b) for j, a, b in zip(spastic_only, q, qd, strict=True)
        ]
        sensed.append((support, np.array(spastic)))
        acting_support, acting_spastic = sensed[max(step - delay_steps, 0)]
        contracture = [
            oracles.resistance_torque(j, a, b)
            for j, a, b in zip(contracture_only, q, qd, strict=True)
        ]
        target, _ = oracles.wearer_command(
            env.wearer_controller,
            env._t + env.dt / 2,
            q.reshape(2, 3),
            qd.reshape(2, 3),
            acting_support,
            cfg.neural,
        )
        _, _, terminated, _, info = env.step(np.zeros(4, np.float32))
        assert not terminated, info["failure"]
        ctrl = env.data.ctrl
        np.testing.assert_allclose(ctrl[p.index.human_actuator], target, rtol=RTOL, atol=1e-9)
        lo, hi = env.model.actuator_ctrlrange[p.index.reflex_actuator].transpose(2, 0, 1)
        reflex = np.clip((acting_spastic + np.array(contracture)).reshape(2, 3), lo, hi)
        np.testing.assert_allclose(ctrl[p.index.reflex_actuator], reflex, rtol=RTOL, atol=ATOL)
        reflex_steps += np.any(acting_spastic != 0.0)
    assert reflex_steps > 0
    # the delay is felt: the support acting now differs from the one sensed now
    assert not np.allclose(sensed[-1][0], sensed[-1 - delay_steps][0])


def _first_failure(cfg, n_steps=300):
    env = ExoAssistEnv(cfg)
    env.reset(seed=0)
    for _ in range(n_steps):
        _, _, terminated, truncated, info = env.step(np.zeros(4, np.float32))
        if terminated or truncated:
            return env, terminated, truncated, info
    return env, False, False, info


def test_a_joint_beyond_its_stop_ends_the_episode_and_is_named():
    # With a 0.01° tolerance the impaired knee, which locks straight in stance, soon presses
    # past its 0° stop (the stop is soft: it gives by a fraction of a degree under load).
    env, terminated, truncated, info = _first_failure(
        EnvConfig(termination={"joint_stop_tolerance_deg": 0.01})
    )
    assert terminated and not truncated
    side, joint = info["failure"].removeprefix("joint_stop: ").split()
    k = 3 * SIDES.index(side) + JOINTS.index(joint)
    q = env.physics.joint_angles().ravel()[k]
    lo, hi = (bound.ravel()[k] for bound in env.physics.joint_range)
    assert q < lo - math.radians(0.01) or q > hi + math.radians(0.01)
    assert info["physics_error"] == ""


def test_a_collapse_ends_the_episode_only_where_the_pelvis_can_fall():
    strict = {"collapse_height_fraction": 0.97}  # above the walking pelvis's lowest point
    env, terminated, _, info = _first_failure(EnvConfig(termination=strict))
    assert terminated and info["failure"] == "collapse"
    assert env.physics.pelvis_height() < 0.97 * env.physics.quantities.standing_hip_height_m
    suspended = EnvConfig(termination=strict, support={"mode": "suspended"})
    _, terminated, _, _ = _first_failure(suspended, n_steps=100)
    assert not terminated


STEP_MODULES = (kernels, observations, physics, reference, rewards, support, wearer_control)


def test_every_step_function_is_cached_on_the_sources_of_the_whole_step():
    # numba keys a disk cache on the function's own file only: a kernel would keep the old
    # code of an edited function it calls from another module. compiled adds every source.
    sources = {path.resolve() for path in compiled.STEP_SOURCES}
    assert Path(inspect.getfile(names)).resolve() in sources
    n_compiled = 0
    for module in STEP_MODULES:
        assert Path(inspect.getfile(module)).resolve() in sources
        for fn in vars(module).values():
            if isinstance(fn, CPUDispatcher) and fn.py_func.__module__ == module.__name__:
                assert isinstance(fn._cache, compiled._StepCache), fn
                key = fn._cache._index_key((), fn.targetctx.codegen())
                assert key[-1] == compiled.source_digest()
                n_compiled += 1
    assert n_compiled >= 15


def test_the_source_digest_changes_with_any_source(tmp_path, monkeypatch):
    files = [tmp_path / "a.py", tmp_path / "b.py"]
    for f in files:
        f.write_text("x = 1\n")
    monkeypatch.setattr(compiled, "STEP_SOURCES", tuple(files))
    digest = compiled.source_digest.__wrapped__
    before = digest()
    files[1].write_text("x = 2\n")
    assert digest() != before
