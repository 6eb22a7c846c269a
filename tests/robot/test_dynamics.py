import mujoco
import numpy as np
import pytest

from exo_rl.robot import dynamics as dyn

LEG = dyn.TwoLinkLeg(m1=9.5, l1=0.44, lc1=0.19, i1=0.16, m2=4.6, lc2=0.27, i2=0.11)
# The same with centres of mass off the link axes (the foot lies ahead of the shank axis).
OFFSET_LEG = dyn.TwoLinkLeg(
    m1=9.5, l1=0.44, lc1=0.19, i1=0.16, m2=4.6, lc2=0.27, i2=0.11, delta1=-0.02, delta2=0.06
)


def _mujoco_two_link(leg: dyn.TwoLinkLeg, sliding_hip: bool = False) -> mujoco.MjModel:
    """The same chain in MuJoCo: hinges about -y so that +θ swings the link forward (+x).

    With ``sliding_hip`` the hip rides on x and z slides (a moving pelvis of 10 kg).
    """
    i1, i2 = (f"{i!r} {i!r} {i!r}" for i in (leg.i1, leg.i2))
    com1, com2 = (
        f"{float(lc * np.sin(d))!r} 0 {float(-lc * np.cos(d))!r}"
        for lc, d in ((leg.lc1, leg.delta1), (leg.lc2, leg.delta2))
    )
    leg_xml = f"""
        <body name="thigh">
          <joint name="hip" type="hinge" axis="0 -1 0"/>
          <inertial pos="{com1}" mass="{leg.m1!r}" diaginertia="{i1}"/>
          <body name="shank_foot" pos="0 0 {-leg.l1!r}">
            <joint name="knee" type="hinge" axis="0 -1 0"/>
            <inertial pos="{com2}" mass="{leg.m2!r}" diaginertia="{i2}"/>
          </body>
        </body>"""
    if sliding_hip:
        leg_xml = f"""
        <body name="pelvis">
          <joint name="x" type="slide" axis="1 0 0"/>
          <joint name="z" type="slide" axis="0 0 1"/>
          <inertial pos="0 0 0" mass="10" diaginertia="1 1 1"/>
          {leg_xml}
        </body>"""
    xml = f"""
    <mujoco>
      <option gravity="0 0 {-leg.g}"/>
      <worldbody>{leg_xml}
      </worldbody>
    </mujoco>"""
    return mujoco.MjModel.from_xml_string(xml)


@pytest.fixture(scope="module", params=["on-axis", "offset"])
def sim(request):
    leg = LEG if request.param == "on-axis" else OFFSET_LEG
    model = _mujoco_two_link(leg)
    return leg, model, mujoco.MjData(model)


def _random_states(n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    q = rng.uniform([-0.6, -2.1], [2.1, 0.0], size=(n, 2))
    qd = rng.uniform(-8.0, 8.0, size=(n, 2))
    qdd = rng.uniform(-80.0, 80.0, size=(n, 2))
    return q, qd, qdd


def test_inverse_dynamics_matches_mj_inverse(sim):
    leg, model, data = sim
    q, qd, qdd = _random_states(500)
    ours = dyn.inverse_dynamics(leg, q, qd, qdd)
    for k in range(len(q)):
        data.qpos[:], data.qvel[:], data.qacc[:] = q[k], qd[k], qdd[k]
        mujoco.mj_inverse(model, data)
        np.testing.assert_allclose(ours[k], data.qfrc_inverse, atol=1e-9, rtol=0)


def test_mass_matrix_and_bias_match_mujoco(sim):
    leg, model, data = sim
    q, qd, _ = _random_states(100, seed=1)
    full = np.zeros((2, 2))
    for k in range(len(q)):
        data.qpos[:], data.qvel[:] = q[k], qd[k]
        mujoco.mj_forward(model, data)
        mujoco.mj_fullM(model, data, full)
        np.testing.assert_allclose(dyn.mass_matrix(leg, q[k]), full, atol=1e-12)
        bias = dyn.coriolis_centrifugal(leg, q[k], qd[k]) + dyn.gravity_torques(leg, q[k])
        np.testing.assert_allclose(bias, data.qfrc_bias, atol=1e-10)


def test_moving_hip_matches_mj_inverse_with_a_sliding_hip():
    """The hip on x/z sliders: MuJoCo's hinge forces equal ours with the hip's acceleration."""
    model = _mujoco_two_link(LEG, sliding_hip=True)
    data = mujoco.MjData(model)
    q, qd, qdd = _random_states(200, seed=7)
    acc = np.random.default_rng(8).uniform(-6.0, 6.0, size=q.shape)
    ours = dyn.inverse_dynamics(LEG, q, qd, qdd, hip_acceleration=acc)
    for k in range(len(q)):
        data.qpos[2:], data.qvel[2:] = q[k], qd[k]
        data.qacc[:] = np.concatenate([acc[k], qdd[k]])
        mujoco.mj_inverse(model, data)
        np.testing.assert_allclose(ours[k], data.qfrc_inverse[2:], atol=1e-9, rtol=0)
    fixed = dyn.inverse_dynamics(LEG, q, qd, qdd)
    assert np.abs(ours - fixed).max() > 10.0


def test_forward_dynamics_inverts_inverse_dynamics():
    q, qd, qdd = _random_states(200, seed=2)
    tau = dyn.inverse_dynamics(LEG, q, qd, qdd)
    np.testing.assert_allclose(dyn.forward_dynamics(LEG, q, qd, tau), qdd, atol=1e-9)


def test_forward_dynamics_matches_mujoco(sim):
    leg, model, data = sim
    q, qd, _ = _random_states(50, seed=3)
    tau = np.random.default_rng(4).uniform(-50, 50, size=q.shape)
    for k in range(len(q)):
        data.qpos[:], data.qvel[:], data.qfrc_applied[:] = q[k], qd[k], tau[k]
        mujoco.mj_forward(model, data)
        np.testing.assert_allclose(dyn.forward_dynamics(leg, q[k], qd[k], tau[k]), data.qacc)


def test_published_equations_differ_by_exactly_the_named_terms():
    """NOTES.md items 4-5: eq. 19 misses I2 (θ̈1+θ̈2); eq. 20 uses I2 θ̈2 for I2 (θ̈1+θ̈2) and
    M2 l1 lc2 θ̇1 θ̇2 sin θ2 for M2 l1 lc2 θ̇1² sin θ2."""
    q, qd, qdd = _random_states(300, seed=5)
    diff = dyn.inverse_dynamics(LEG, q, qd, qdd) - dyn.paper_inverse_dynamics(LEG, q, qd, qdd)
    h = LEG.m2 * LEG.l1 * LEG.lc2 * np.sin(q[:, 1])
    expected = np.stack(
        [
            LEG.i2 * (qdd[:, 0] + qdd[:, 1]),
            LEG.i2 * qdd[:, 0] + h * (qd[:, 0] ** 2 - qd[:, 0] * qd[:, 1]),
        ],
        axis=-1,
    )
    np.testing.assert_allclose(diff, expected, atol=1e-10)
    assert np.abs(diff).max() > 1.0  # the misprints matter at gait-like states


def test_static_gravity_holds_the_leg():
    q = np.array([0.4, -0.7])
    tau = dyn.inverse_dynamics(LEG, q, [0.0, 0.0], [0.0, 0.0])
    np.testing.assert_allclose(tau, dyn.gravity_torques(LEG, q))
    # Hanging straight down needs no torque; flexing the hip forward needs a flexor torque.
    np.testing.assert_allclose(dyn.gravity_torques(LEG, [0.0, 0.0]), [0.0, 0.0], atol=1e-15)
    assert dyn.gravity_torques(LEG, [0.3, 0.0])[0] > 0.0


@pytest.mark.parametrize(
    ("q", "qd", "qdd", "message"),
    [
        ([0.1, 0.2, 0.3], [0, 0, 0], [0, 0, 0], "shape"),
        ([0.1, np.nan], [0, 0], [0, 0], "finite"),
        ([[0.1, 0.2]], [0, 0], [0, 0], "share one shape"),
    ],
)
def test_bad_state_input(q, qd, qdd, message):
    with pytest.raises(ValueError, match=message):
        dyn.inverse_dynamics(LEG, q, qd, qdd)


def test_published_equations_refuse_offset_centres_of_mass():
    with pytest.raises(ValueError, match="offsets"):
        dyn.paper_inverse_dynamics(OFFSET_LEG, [0.1, -0.2], [0.0, 0.0], [0.0, 0.0])


def test_bad_leg_parameters():
    with pytest.raises(ValueError, match="m2"):
        dyn.TwoLinkLeg(m1=9.0, l1=0.4, lc1=0.2, i1=0.1, m2=-1.0, lc2=0.2, i2=0.1)
    with pytest.raises(ValueError, match="l1"):
        dyn.TwoLinkLeg(m1=9.0, l1=float("nan"), lc1=0.2, i1=0.1, m2=1.0, lc2=0.2, i2=0.1)
