"""The reference's toe clearance from the analytic kinematics, against MuJoCo's model."""

import mujoco
import numpy as np
import pytest

from exo_rl.config.env import EnvConfig
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.names import FOOT_POINTS, MID_SWING, SIDES
from exo_rl.sim.pose import reference_angles, reference_pose
from exo_rl.studies import clearance

# (table, stature, thigh and shank length scales): the last, de Leva's segments with the
# OpenSim body's proportions
BODIES = [
    ("de_leva_1996", 1.70, 1.0, 1.0),
    ("winter_2009", 1.76, 1.0, 1.0),
    ("opensim_gait2354", 1.72, 1.0, 1.0),
    ("de_leva_1996", 1.72, 0.907, 0.958),
]


def _env(table, height, thigh=1.0, shank=1.0):
    wearer = {"table": table, "height_m": height, "thigh_length_scale": thigh}
    env = ExoAssistEnv(EnvConfig(wearer={**wearer, "shank_length_scale": shank}))
    env.reset(seed=0)
    return env


@pytest.mark.parametrize("body", BODIES)
def test_the_foot_points_are_the_models(body):
    """Heel and toe spheres' lowest points at reference poses: D-H chain against MuJoCo."""
    env = _env(*body)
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
    for body in BODIES:
        env = _env(*body)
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
        got[body] = lowest
    leva, winter, opensim, leva_short = (got[b] for b in BODIES)
    # the same angles on the OpenSim body's shorter legs leave its toes about half the room,
    # and de Leva's segments shortened to its proportions the same room: its feet are theirs
    assert 0.008 < leva < 0.011 and 0.008 < winter < 0.011
    assert 0.003 < opensim < 0.6 * leva
    assert leva_short == pytest.approx(opensim, abs=3e-4)


def test_the_study_prints_every_body(capsys):
    assert clearance.main([]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines() if line.startswith("| ")]
    assert len(rows) == 1 + len(clearance.BODIES)
    assert "| opensim_gait2354 | 1.72 | 1, 1 | 4.3 |" in rows
    assert "| de_leva_1996 | 1.72 | 0.907, 0.958 | 4.3 |" in rows


def _drawn(shank):
    wearer = {"height_m": 1.72, "mass_kg": 70.0, "thigh_length_scale": 0.95}
    return EnvConfig(wearer={**wearer, "shank_length_scale": shank})


def test_the_drawn_clearances_follow_the_drawn_shanks():
    """A fixed wearer draws its own clearance; drawn shanks spread it, the shorter lower."""
    fixed = clearance.drawn_clearances_m(_drawn(0.96), 3, seed=1)
    np.testing.assert_array_equal(fixed, np.min(clearance.body_clearance_m(_drawn(0.96))))
    short, long = (float(np.min(clearance.body_clearance_m(_drawn(s)))) for s in (0.9, 1.04))
    assert short < fixed[0] < long  # the same angles on a shorter shank pass the toe lower
    drawn = clearance.drawn_clearances_m(_drawn([0.9, 1.04]), 12, seed=1)
    assert np.all((drawn > short - 1e-9) & (drawn < long + 1e-9))
    assert drawn.min() < fixed[0] < drawn.max()
    np.testing.assert_array_equal(drawn, clearance.drawn_clearances_m(_drawn([0.9, 1.04]), 12, 1))


def test_the_study_prints_the_drawn_wearers_share(capsys):
    sets = ["--set", "env.wearer.shank_length_scale=[0.88,1.04]"]
    assert clearance.main([*sets, "--draws", "4", "--below", "100"]) == 0
    out = capsys.readouterr().out
    assert "Over 4 wearers drawn from configs/base.yaml (seed 0)" in out
    assert out.rstrip().endswith("mm; 100.0 % below 100 mm")


def test_the_study_names_bad_input(capsys):
    assert clearance.main(["--config", "missing.yaml"]) == clearance.EXIT_BAD_INPUT
    assert "missing.yaml: file not found" in capsys.readouterr().err
    never = ["--set", "env.wearer.height_m=1.60", "--set", "env.wearer.thigh_length_scale=0.85"]
    assert clearance.main([*never, "--draws", "1"]) == clearance.EXIT_BAD_INPUT
    assert "fits the exoskeleton" in capsys.readouterr().err
