import mujoco
import numpy as np
import pytest

from exo_rl.gait.storage import clinical_from_opensim
from exo_rl.robot import kinematics as kin

PAPER_LENGTHS = (0.517, 0.415, 0.063)  # m, the worked examples of section 2.3
JOINT_RANGE = np.deg2rad([[-30.0, 120.0], [-120.0, 0.0], [-20.0, 45.0]])  # D-H, Table 1/3


def test_fk_worked_example_to_four_decimals():
    pose = kin.forward_kinematics([np.pi / 2, 0.0, np.pi / 6], PAPER_LENGTHS)
    expected = np.array(
        [[-0.5, -0.866, 0, -0.0315], [0.866, -0.5, 0, 0.9866], [0, 0, 1, 0], [0, 0, 0, 1]]
    )
    np.testing.assert_allclose(np.round(pose, 4), expected, atol=1e-12)


def test_printed_eq2_misses_l3_in_y():
    theta = np.array([np.pi / 2, 0.0, np.pi / 6])
    printed = kin.paper_forward_kinematics(theta, PAPER_LENGTHS)
    correct = kin.forward_kinematics(theta, PAPER_LENGTHS)
    l3 = PAPER_LENGTHS[2]
    assert printed[1, 3] - correct[1, 3] == pytest.approx((1.0 - l3) * np.sin(theta.sum()))
    np.testing.assert_array_equal(printed[0], correct[0])


def test_ik_worked_example_to_the_printed_precision():
    # The printed pose (0.6867, 0.6725) with a 60° foot; the paper's φ = π/2 is a misprint.
    # The pose is printed to four decimals, so θ comes back within 1e-4 rad of (π/6, π/6, 0).
    theta = kin.inverse_kinematics(0.6867, 0.6725, np.pi / 3, PAPER_LENGTHS, knee="positive")
    np.testing.assert_allclose(theta, [np.pi / 6, np.pi / 6, 0.0], atol=1e-4)
    pose = kin.forward_kinematics(theta, PAPER_LENGTHS)
    np.testing.assert_allclose(pose[:2, 3], [0.6867, 0.6725], atol=5e-5)


def test_printed_ik_pose_is_not_a_rotation():
    printed = np.array(
        [[0.5, 0.866, 0, 0.6867], [0.866, 0.5, 0, 0.6725], [0, 0, 1, 0], [0, 0, 0, 1]]
    )
    with pytest.raises(ValueError, match="not a rotation"):
        kin.inverse_kinematics_from_pose(printed, PAPER_LENGTHS)
    consistent = printed.copy()
    consistent[0, 1] = -0.866
    theta = kin.inverse_kinematics_from_pose(consistent, PAPER_LENGTHS, knee="positive")
    np.testing.assert_allclose(theta, [np.pi / 6, np.pi / 6, 0.0], atol=1e-3)


def test_printed_eq6_does_not_invert_eq2():
    theta = kin.paper_inverse_kinematics(0.6867, 0.6725, np.pi / 3, PAPER_LENGTHS)
    # θ1 comes out 30° too large (measured from another axis); θ2 and θ3 are right.
    np.testing.assert_allclose(np.rad2deg(theta), [59.9962, 29.9991, 0.0029], atol=1e-4)
    pose = kin.forward_kinematics(theta, PAPER_LENGTHS)
    assert np.hypot(pose[0, 3] - 0.6867, pose[1, 3] - 0.6725) > 0.1
    printed_phi = kin.paper_inverse_kinematics(0.6867, 0.6725, np.pi / 2, PAPER_LENGTHS)
    np.testing.assert_allclose(np.rad2deg(printed_phi), [57.2505, 19.8819, -37.3686], atol=1e-4)


def _random_theta(rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.uniform(JOINT_RANGE[:, 0], JOINT_RANGE[:, 1], size=(n, 3))


@pytest.mark.parametrize("knee", ["negative", "positive"])
def test_fk_ik_round_trip_both_branches(knee):
    rng = np.random.default_rng(0)
    theta = _random_theta(rng, 20000)
    if knee == "positive":
        theta[:, 1] = -theta[:, 1]
    lengths = (0.45, 0.40, 0.07)
    pose = kin.forward_kinematics(theta, lengths)
    back = kin.inverse_kinematics_from_pose(pose, lengths, knee=knee)
    np.testing.assert_allclose(kin.forward_kinematics(back, lengths), pose, atol=1e-14, rtol=0)
    away_from_straight = np.abs(theta[:, 1]) > 1e-3
    np.testing.assert_allclose(back[away_from_straight], theta[away_from_straight], atol=1e-9)


def test_ik_at_full_extension_and_batched_shapes():
    lengths = (0.5, 0.4, 0.06)
    pose = kin.forward_kinematics([[0.3, 0.0, 0.1], [-0.2, 0.0, 0.0]], lengths)
    back = kin.inverse_kinematics_from_pose(pose, lengths)
    assert back.shape == (2, 3)
    assert np.all(np.isfinite(back))
    np.testing.assert_allclose(kin.forward_kinematics(back, lengths), pose, atol=1e-14)


def test_unreachable_pose_says_distance_and_reach():
    with pytest.raises(ValueError, match=r"hip-to-ankle distance 2 m .*reach \[0.1, 0.9\] m"):
        kin.inverse_kinematics(2.0 + 0.06, 0.0, 0.0, (0.5, 0.4, 0.06))
    with pytest.raises(ValueError, match="outside the reach"):
        kin.inverse_kinematics(0.06 + 0.01, 0.0, 0.0, (0.5, 0.4, 0.06))


@pytest.mark.parametrize(
    ("theta", "lengths", "message"),
    [
        ([0.1, 0.2], PAPER_LENGTHS, "shape"),
        ([0.1, np.nan, 0.0], PAPER_LENGTHS, "finite"),
        ([0.1, 0.2, 0.3], (0.5, 0.4), "lengths"),
        ([0.1, 0.2, 0.3], (0.5, -0.4, 0.06), "> 0"),
    ],
)
def test_bad_fk_input(theta, lengths, message):
    with pytest.raises(ValueError, match=message):
        kin.forward_kinematics(theta, lengths)


def test_bad_ik_input():
    with pytest.raises(ValueError, match="finite"):
        kin.inverse_kinematics(np.nan, 0.5, 0.0, PAPER_LENGTHS)
    with pytest.raises(ValueError, match="knee"):
        kin.inverse_kinematics(0.5, 0.5, 0.0, PAPER_LENGTHS, knee="up")  # type: ignore[arg-type]


def test_opensim_mapping_flips_the_knee_only():
    np.testing.assert_array_equal(clinical_from_opensim(20.0, -60.0), [20.0, 60.0])
    theta = kin.dh_from_clinical(*clinical_from_opensim(0.3, -1.0))
    np.testing.assert_array_equal(theta, [0.3, -1.0, 0.0])  # OpenSim knee_angle is D-H θ2


def test_clinical_mapping_round_trip_and_signs():
    theta = kin.dh_from_clinical(0.3, 0.5, 0.1)
    np.testing.assert_array_equal(theta, [0.3, -0.5, 0.1])
    np.testing.assert_array_equal(kin.clinical_from_dh(theta), [0.3, 0.5, 0.1])
    # Hip flexion swings the knee forward; knee flexion takes the ankle behind the knee.
    knee, ankle = kin.sagittal_from_dh(kin.joint_positions(theta, PAPER_LENGTHS))[1:3]
    assert knee[0] > 0.0
    assert ankle[0] < knee[0] + PAPER_LENGTHS[1] * np.sin(0.3)


def _mujoco_chain(lengths) -> mujoco.MjModel:
    l1, l2, l3 = lengths
    xml = f"""
    <mujoco>
      <worldbody>
        <body name="thigh">
          <joint name="hip" type="hinge" axis="0 -1 0"/>
          <inertial pos="0 0 {-l1 / 2}" mass="1" diaginertia="0.01 0.01 0.01"/>
          <site name="hip"/>
          <body name="shank" pos="0 0 {-l1}">
            <joint name="knee" type="hinge" axis="0 -1 0"/>
            <inertial pos="0 0 {-l2 / 2}" mass="1" diaginertia="0.01 0.01 0.01"/>
            <site name="knee"/>
            <body name="foot" pos="0 0 {-l2}">
              <joint name="ankle" type="hinge" axis="0 -1 0"/>
              <inertial pos="0 0 {-l3 / 2}" mass="1" diaginertia="0.01 0.01 0.01"/>
              <site name="ankle"/>
              <site name="sole" pos="0 0 {-l3}"/>
            </body>
          </body>
        </body>
      </worldbody>
    </mujoco>"""
    return mujoco.MjModel.from_xml_string(xml)


def test_joint_positions_match_mujoco_kinematics():
    """MuJoCo world frame: x anterior, z superior; hinges about -y turn down towards forward."""
    lengths = (0.46, 0.41, 0.07)
    model = _mujoco_chain(lengths)
    data = mujoco.MjData(model)
    rng = np.random.default_rng(1)
    for theta in _random_theta(rng, 50):
        data.qpos[:] = theta
        mujoco.mj_kinematics(model, data)
        sim = np.array([data.site(n).xpos[[0, 2]] for n in ("hip", "knee", "ankle", "sole")])
        ours = kin.sagittal_from_dh(kin.joint_positions(theta, lengths))
        np.testing.assert_allclose(ours, sim, atol=1e-12)
        pose = kin.forward_kinematics(theta, lengths)
        np.testing.assert_allclose(kin.sagittal_from_dh(pose[:2, 3]), sim[3], atol=1e-12)
