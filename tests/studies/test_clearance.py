"""The reference's toe clearance from the analytic kinematics, against MuJoCo's model."""

import mujoco
import numpy as np
import pytest

from exo_rl.config.env import EnvConfig
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.names import FOOT_POINTS, MID_SWING, SIDES
from exo_rl.sim.pose import reference_angles, reference_pose
from exo_rl.studies import clearance

BODIES = [("de_leva_1996", 1.70), ("winter_2009", 1.76), ("opensim_gait2354", 1.72)]


def _env(table, height):
    env = ExoAssistEnv(EnvConfig(wearer={"table": table, "height_m": height}))
    env.reset(seed=0)
    return env


@pytest.mark.parametrize(("table", "height"), BODIES)
def test_the_foot_points_are_the_models(table, height):
    """Heel and toe spheres' lowest points at reference poses: D-H chain against MuJoCo."""
    env = _env(table, height)
    model, p = env.model, env.physics
    data = mujoco.MjData(model)
    for t in np.linspace(0.0, env.gait.period_s, 9, endpoint=False):
        qpos, _ = reference_pose(model, p.index, p.cfg, env.gait, t, data)
        data.qpos[:] = qpos
        mujoco.mj_kinematics(model, data)
        geoms = p.index.foot_geom  # [side, (heel, toe)]
        mj = data.geom_xpos[geoms][..., [0, 2]] - [0.0, model.geom_size[geoms[0, 0], 0]]
        hips = data.site_xpos[p.hip_sites][:, [0, 2]]
        q = reference_angles(env.gait, t)[0]
        ours = clearance.foot_points_m(q, p.plan.segments, p.plan.foot_geometry)
        np.testing.assert_allclose(ours, mj - hips[:, None, :], atol=1e-9)


def test_the_reference_clearance_is_the_models_and_depends_on_the_body():
    """The lowest mid-swing toe height, from MuJoCo's reset poses, equals the study's."""
    got = {}
    for table, height in BODIES:
        env = _env(table, height)
        model, p, gait = env.model, env.physics, env.gait
        data = mujoco.MjData(model)
        lo, hi = (gait.toe_off_phase + f * (1.0 - gait.toe_off_phase) for f in MID_SWING)
        right_toe = p.index.foot_geom[SIDES.index("right"), FOOT_POINTS.index("toe")]
        lowest = np.inf
        for phase in np.arange(400) / 400:  # the right leg's own phase
            if lo <= phase < hi:
                data.qpos[:] = reference_pose(model, p.index, p.cfg, gait, phase * gait.period_s)[0]
                mujoco.mj_kinematics(model, data)
                toe = data.geom_xpos[right_toe, 2] - model.geom_size[right_toe, 0]
                lowest = min(lowest, toe)  # the reset puts the lowest foot point at z = 0
        study = clearance.reference_clearance_m(gait, p.plan.segments, p.plan.foot_geometry)
        assert study[SIDES.index("right")] == pytest.approx(lowest, abs=1e-6)
        assert study[0] == pytest.approx(study[1], abs=2e-4)  # the legs walk alike
        got[table] = lowest
    # the same angles on the OpenSim body's shorter legs leave its toes about half the room
    assert 0.008 < got["de_leva_1996"] < 0.011 and 0.008 < got["winter_2009"] < 0.011
    assert 0.003 < got["opensim_gait2354"] < 0.6 * got["de_leva_1996"]


def test_the_study_prints_every_body(capsys):
    assert clearance.main([]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines() if line.startswith("| ")]
    assert len(rows) == 1 + len(clearance.BODIES)
    assert "| opensim_gait2354 | 1.72 | 4.3 |" in rows
