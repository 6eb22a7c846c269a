import math

import mujoco
import numpy as np
import pytest

from exo_rl import names
from exo_rl.body import anthropometry as anth
from exo_rl.body.anthropometry import wearer_body
from exo_rl.body.exo import ExoskeletonFitError, exo_links, fitting_height_range
from exo_rl.body.impairment import ImpairmentSample, JointImpairment, healthy, sample_impairment
from exo_rl.body.planar import composite
from exo_rl.config.env import EnvConfig, SimConfig, SupportConfig, WearerConfig
from exo_rl.config.exo import AnkleConfig, ExoConfig
from exo_rl.robot.dynamics import inverse_dynamics
from exo_rl.robot.kinematics import dh_from_clinical, joint_positions, sagittal_from_dh
from exo_rl.robot.legs import combined_leg, leg_link_bodies
from exo_rl.sim.builder import ModelBuildError, build_model, build_spec, compile_spec
from exo_rl.sim.index import ModelIndex
from exo_rl.sim.plan import (
    EXO_WAIST_FRAME_KG,
    MIN_SERVO_STRENGTH,
    SUSPENDED_CLEARANCE_M,
    exo_mass_kg,
    mass_breakdown,
    model_plan,
    reference_gait,
    shifted,
    walking_speed_m_s,
)
from exo_rl.sim.pose import lowest_foot_point, reference_angles, reference_pose
from exo_rl.sim.quantities import ModelQuantities, servo_ctrl

MODES = ("suspended", "treadmill", "overground")
DEFAULT = EnvConfig()
WEAK = ImpairmentSample(
    "left", JointImpairment(0.6), JointImpairment(0.3, 0.5, 1.0), JointImpairment(0.3)
)
LIMP = ImpairmentSample("right", JointImpairment(0.0), JointImpairment(0.0), JointImpairment(0.0))
IMPAIRMENTS = {"healthy": healthy(), "weak_left": WEAK, "limp_right": LIMP}


def _fitting_wearers() -> list[WearerConfig]:
    out = []
    for table in anth.TABLES:
        for sex in anth.SEXES:
            try:
                low, high = fitting_height_range(table, sex)
            except ExoskeletonFitError:
                continue  # de Leva's female proportions fit no stature (Table 1)
            out += [WearerConfig(height_m=h, mass_kg=m, sex=sex, table=table) for h, m in
                    ((low, 50.0), (high, 110.0))]  # fmt: skip
    return out


WEARERS = _fitting_wearers()


def _cfg(mode: str = "treadmill", wearer: WearerConfig | None = None, **support) -> EnvConfig:
    return EnvConfig(
        wearer=wearer or WearerConfig(),
        support=SupportConfig(mode=mode, **support),
    )


def _model(mode: str = "treadmill", impairment=WEAK, **kw) -> tuple[EnvConfig, mujoco.MjModel]:
    cfg = _cfg(mode, **kw)
    return cfg, build_model(cfg, impairment)


NAMED_OBJECTS = {
    "body": (mujoco.mjtObj.mjOBJ_BODY, "nbody"),
    "joint": (mujoco.mjtObj.mjOBJ_JOINT, "njnt"),
    "geom": (mujoco.mjtObj.mjOBJ_GEOM, "ngeom"),
    "site": (mujoco.mjtObj.mjOBJ_SITE, "nsite"),
    "actuator": (mujoco.mjtObj.mjOBJ_ACTUATOR, "nu"),
    "camera": (mujoco.mjtObj.mjOBJ_CAMERA, "ncam"),
    "light": (mujoco.mjtObj.mjOBJ_LIGHT, "nlight"),
    "material": (mujoco.mjtObj.mjOBJ_MATERIAL, "nmat"),
    "texture": (mujoco.mjtObj.mjOBJ_TEXTURE, "ntex"),
}


def _unnamed(model: mujoco.MjModel) -> list[str]:
    missing = []
    for kind, (obj, count) in NAMED_OBJECTS.items():
        for i in range(getattr(model, count)):
            if not mujoco.mj_id2name(model, obj, i):
                missing.append(f"{kind} {i}")
    return missing


@pytest.mark.parametrize("wearer", WEARERS, ids=lambda w: f"{w.table}-{w.sex}-{w.height_m:.3f}")
def test_every_variant_compiles_and_is_fully_named(wearer):
    for mode in MODES:
        for impairment in IMPAIRMENTS.values():
            model = build_model(_cfg(mode, wearer), impairment)
            assert _unnamed(model) == []
            assert model.ncam >= 1 and model.nlight >= 1
            ModelIndex.from_model(model)  # every name the env uses resolves


def test_unnamed_element_is_detected():
    spec = build_spec(DEFAULT, WEAK)
    spec.body(names.PELVIS).add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=(0.01, 0, 0))
    missing = _unnamed(spec.compile())
    assert len(missing) == 1 and missing[0].startswith("geom ")


@pytest.mark.parametrize("mode", MODES)
def test_total_mass_is_wearer_plus_exoskeleton(mode):
    for wearer in WEARERS:
        cfg = _cfg(mode, wearer)
        model = build_model(cfg, WEAK)
        expected = wearer.mass_kg + exo_mass_kg(cfg)
        assert abs(mujoco.mj_getTotalmass(model) - expected) < 1e-9
        assert abs(sum(mass_breakdown(cfg).values()) - expected) < 1e-9
    links = exo_links(DEFAULT.exo)
    assert exo_mass_kg(DEFAULT) == pytest.approx(2 * links.leg_mass_kg + EXO_WAIST_FRAME_KG)


def test_compiled_parameters_equal_config():
    cfg = EnvConfig(
        exo=ExoConfig(hip_peak_torque_nm=90.0, knee_peak_torque_nm=55.0),
        ankle=AnkleConfig(stiffness_nm_per_rad=35.0, damping_nm_s_per_rad=2.5, range_deg=(-15, 30)),
        sim=SimConfig(timestep_s=0.001, control_dt_s=0.01, integrator="RK4", floor_friction=0.8),
        support=SupportConfig(mode="treadmill", body_weight_support=0.4, walking_speed_m_s=1.1),
    )
    model = build_model(cfg, WEAK)
    index = ModelIndex.from_model(model)
    assert model.opt.timestep == 0.001
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_AUTORESET
    assert ModelQuantities.from_model(model, index).belt_speed_m_s == 1.1
    np.testing.assert_allclose(model.geom_friction[index.floor_geom, 0], 0.8)
    np.testing.assert_allclose(model.geom_friction[index.foot_geom.ravel(), 0], 0.8)
    for s, side in enumerate(names.SIDES):
        gears = model.actuator_gear[index.exo_actuator[s], 0]
        np.testing.assert_array_equal(gears, [90.0, 55.0])
        np.testing.assert_array_equal(
            model.actuator_ctrlrange[index.exo_actuator[s]], [[-1, 1]] * 2
        )
        hip, knee, ankle = (model.joint(names.joint_name(side, j)).id for j in names.JOINTS)
        np.testing.assert_allclose(model.jnt_range[hip], np.radians([-30.0, 120.0]))
        np.testing.assert_allclose(model.jnt_range[knee], np.radians([0.0, 120.0]))
        np.testing.assert_allclose(model.jnt_range[ankle], np.radians([-15.0, 30.0]))
        assert model.jnt_limited[[hip, knee, ankle]].all()
        assert model.jnt_stiffness[ankle] == 35.0 and model.jnt_stiffness[[hip, knee]].sum() == 0
        assert model.dof_damping[index.dof[s, 2]] == 2.5
        assert model.dof_damping[index.dof[s, :2]].sum() == 0
        assert model.dof_armature[index.dof[s]].sum() == 0
    pelvis = model.body(names.PELVIS)
    total = mujoco.mj_getTotalmass(model)
    gravcomp = model.body_gravcomp[pelvis.id]
    assert gravcomp * pelvis.mass[0] == pytest.approx(0.4 * total, rel=1e-12)


def test_servo_gains_and_limits_follow_the_neural_config():
    """k_p = strength · max(I ωn², k·m), k_v = strength · 2ζ√(k_p,healthy I)."""
    cfg = _cfg("suspended")
    model = build_model(cfg, WEAK)
    index = ModelIndex.from_model(model)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)  # qpos0: the neutral posture
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    wn = 2 * math.pi * cfg.neural.natural_frequency_hz
    for s, side in enumerate(names.SIDES):
        for j, joint in enumerate(names.JOINTS):
            act, dof = index.human_actuator[s, j], index.dof[s, j]
            inertia = full[dof, dof]  # the distal inertia about the joint, from MuJoCo itself
            mass = cfg.wearer.mass_kg
            floor = getattr(cfg.neural, f"{joint}_stiffness_nm_per_rad_per_kg") * mass
            healthy_kp = max(inertia * wn**2, floor)
            strength = max(WEAK.strength(side, joint), MIN_SERVO_STRENGTH)
            kp = model.actuator_gainprm[act, 0]
            assert kp == pytest.approx(strength * healthy_kp, rel=1e-9)
            kv = -model.actuator_biasprm[act, 2]
            healthy_kv = 2 * cfg.neural.damping_ratio * np.sqrt(healthy_kp * inertia)
            assert kv == pytest.approx(strength * healthy_kv, rel=1e-9)
            peak = getattr(cfg.neural, f"{joint}_peak_nm_per_kg") * mass
            limit = WEAK.strength(side, joint) * peak
            np.testing.assert_allclose(model.actuator_forcerange[act], [-limit, limit])
            np.testing.assert_allclose(
                model.actuator_ctrlrange[index.reflex_actuator[s, j]], [-peak, peak]
            )
            assert model.actuator_gear[index.reflex_actuator[s, j], 0] == 1.0
            assert not model.actuator_ctrllimited[act]


def test_zero_strength_servo_produces_no_torque():
    model = build_model(_cfg("suspended"), LIMP)
    index = ModelIndex.from_model(model)
    data = mujoco.MjData(model)
    data.ctrl[index.human_actuator.ravel()] = 1.0
    mujoco.mj_forward(model, data)
    right = names.SIDES.index("right")
    assert np.abs(data.actuator_force[index.human_actuator[right]]).max() < 1e-8
    assert np.abs(data.actuator_force[index.human_actuator[1 - right]]).min() > 1.0


@pytest.mark.parametrize("mode", MODES)
def test_random_exo_actions_with_servos_give_no_warning(mode):
    cfg, model = _model(mode, body_weight_support=0.5)
    index = ModelIndex.from_model(model)
    data = mujoco.MjData(model)
    gait = reference_gait(cfg)
    quantities = ModelQuantities.from_model(model, index)
    data.qpos[:], data.qvel[:] = reference_pose(model, index, cfg, gait, 0.3)
    rng = np.random.default_rng(0)
    for _ in range(round(1.5 / cfg.sim.control_dt_s)):
        q, qd = reference_angles(gait, data.time)
        data.ctrl[index.human_actuator.ravel()] = servo_ctrl(quantities, q, qd).ravel()
        data.ctrl[index.exo_actuator.ravel()] = rng.uniform(-1, 1, size=4)
        mujoco.mj_step(model, data, nstep=cfg.sim.frame_skip)
    assert [w.number for w in data.warning] == [0] * len(data.warning)
    assert np.all(np.isfinite(data.qpos)) and data.time > 1.4


def _dh_points(model, index, data, side):
    s = names.SIDES.index(side)
    seg = anth.segment_parameters(wearer_body(DEFAULT.wearer))
    lengths = (seg.thigh.length_m, seg.shank.length_m, seg.ankle_height_m)
    hip, knee, ankle = data.qpos[index.qpos[s]]
    points = sagittal_from_dh(joint_positions(dh_from_clinical(hip, knee, ankle), lengths))
    hip_xyz = data.site_xpos[index.site[s, 0]]
    return hip_xyz, points


@pytest.mark.parametrize("mode", ["suspended", "overground"])
def test_dh_forward_kinematics_equals_site_positions(mode):
    _, model = _model(mode)
    index = ModelIndex.from_model(model)
    data = mujoco.MjData(model)
    rng = np.random.default_rng(1)
    for _ in range(100):
        data.qpos[:] = rng.uniform(-2.0, 2.0, size=model.nq)
        mujoco.mj_kinematics(model, data)
        for side in names.SIDES:
            s = names.SIDES.index(side)
            hip_xyz, points = _dh_points(model, index, data, side)
            for k, site in ((1, "knee"), (2, "ankle"), (3, "sole")):
                mj = data.site_xpos[index.site[s, names.LEG_SITES.index(site)]]
                expected = hip_xyz + np.array([points[k, 0], 0.0, points[k, 1]])
                np.testing.assert_allclose(mj[[0, 2]], expected[[0, 2]], atol=1e-9, rtol=0)


def test_shank_plus_foot_is_anthropometry_link_2():
    plan = model_plan(DEFAULT, healthy())
    _, link2 = leg_link_bodies(wearer_body(DEFAULT.wearer), exo_links(DEFAULT.exo))
    both = composite([plan.shank, shifted(plan.foot, plan.segments.shank.length_m)])
    for field in ("mass_kg", "x_m", "y_m", "inertia_com_kgm2"):
        assert getattr(both, field) == pytest.approx(getattr(link2, field), abs=1e-12)


SHORT_THIGH = WearerConfig(height_m=1.72, thigh_length_scale=0.9, shank_length_scale=0.96)


@pytest.mark.parametrize(
    "wearer", [WearerConfig(), WEARERS[-1], SHORT_THIGH], ids=["default", "opensim-tall", "scaled"]
)
def test_suspended_inverse_dynamics_equals_lagrange(wearer):
    cfg = _cfg("suspended", wearer)
    model = build_model(cfg, WEAK)
    index = ModelIndex.from_model(model)
    data = mujoco.MjData(model)
    leg = combined_leg(wearer_body(cfg.wearer), exo_links(cfg.exo))
    rng = np.random.default_rng(2)
    for _ in range(200):
        q = rng.uniform([-0.45, 0.05], [2.0, 2.0])  # inside the stops: no limit force
        qd, qdd = rng.uniform(-8, 8, 2), rng.uniform(-80, 80, 2)
        data.qpos[:] = rng.uniform(0.05, 0.5, model.nq)  # the other leg anywhere
        data.qvel[:], data.qacc[:] = rng.uniform(-5, 5, model.nv), rng.uniform(-50, 50, model.nv)
        for side in names.SIDES:
            s = names.SIDES.index(side)
            data.qpos[index.qpos[s]] = (*q, 0.0)
            data.qvel[index.dof[s]] = (*qd, 0.0)
            data.qacc[index.dof[s]] = (*qdd, 0.0)
            mujoco.mj_inverse(model, data)
            dh = inverse_dynamics(leg, dh_from_clinical(*q)[:2], (qd[0], -qd[1]), (qdd[0], -qdd[1]))
            ours = (dh[0], -dh[1])  # D-H τ2 extends the knee; the clinical torque flexes it
            np.testing.assert_allclose(data.qfrc_inverse[index.dof[s, :2]], ours, atol=1e-9, rtol=0)


def test_wearer_outside_table_1_names_the_dimension():
    cfg = _cfg(wearer=WearerConfig(height_m=1.90, mass_kg=80.0))
    with pytest.raises(ExoskeletonFitError, match="shank length"):
        build_model(cfg, healthy())
    with pytest.raises(ExoskeletonFitError, match="thigh length"):
        build_spec(_cfg(wearer=WearerConfig(height_m=1.45, mass_kg=45.0)), healthy())


def test_compile_errors_become_model_build_errors():
    spec = build_spec(DEFAULT, WEAK)
    spec.actuator(names.human_actuator_name("left", "knee")).forcerange = (1.0, -1.0)
    with pytest.raises(ModelBuildError, match=r"wearer 1.7 m / 70.0 kg .*treadmill.*force range"):
        compile_spec(spec, DEFAULT)


def _material_point_velocity(model, data, geom, point, h=1e-7):
    """Finite-difference velocity of the point of ``geom``'s body now at ``point`` (m/s)."""
    body = model.geom_bodyid[geom]
    local = data.xmat[body].reshape(3, 3).T @ (point - data.xpos[body])
    later = mujoco.MjData(model)
    later.qpos[:] = data.qpos
    mujoco.mj_integratePos(model, later.qpos, data.qvel, h)
    mujoco.mj_kinematics(model, later)
    moved = later.xpos[body] + later.xmat[body].reshape(3, 3) @ local
    return (moved - point) / h


@pytest.mark.parametrize("mode", MODES)
def test_reference_pose_stands_on_the_floor(mode):
    cfg, model = _model(mode, impairment=healthy())
    index = ModelIndex.from_model(model)
    data = mujoco.MjData(model)
    gait = reference_gait(cfg)
    for t in np.linspace(0.0, gait.period_s, 9):
        data.qpos[:], data.qvel[:] = reference_pose(model, index, cfg, gait, t)
        mujoco.mj_kinematics(model, data)
        q, qd = reference_angles(gait, t)
        np.testing.assert_allclose(data.qpos[index.qpos.ravel()], q.ravel())
        np.testing.assert_allclose(data.qvel[index.dof.ravel()], qd.ravel())
        bottom, geom = lowest_foot_point(model, data, index)
        if mode == "suspended":
            assert bottom > SUSPENDED_CLEARANCE_M - 1e-9
            continue
        assert abs(bottom) < 1e-3
        point = data.geom_xpos[geom] - [0.0, 0.0, model.geom_size[geom, 0]]
        velocity = _material_point_velocity(model, data, geom, point)
        assert abs(velocity[2]) < 1e-4  # the stance foot neither sinks nor lifts
        if mode == "overground":
            assert abs(velocity[0]) < 1e-4  # nor slides


def test_suspended_feet_clear_in_any_posture():
    _, model = _model("suspended")
    index = ModelIndex.from_model(model)
    data = mujoco.MjData(model)
    rng = np.random.default_rng(3)
    low, high = model.jnt_range[model.jnt_limited.astype(bool)].T
    for _ in range(200):
        data.qpos[:] = rng.uniform(low, high)
        mujoco.mj_kinematics(model, data)
        assert lowest_foot_point(model, data, index)[0] > SUSPENDED_CLEARANCE_M - 1e-9


def test_walking_speed_is_the_gait_s_own_unless_configured():
    speed = walking_speed_m_s(DEFAULT)
    assert 0.8 < speed < 1.4
    assert walking_speed_m_s(_cfg(walking_speed_m_s=1.25)) == 1.25
    slower = EnvConfig(gait=DEFAULT.gait.model_copy(update={"stride_time_s": 2.0}))
    assert walking_speed_m_s(slower) == pytest.approx(
        speed * reference_gait(DEFAULT).period_s / 2.0
    )
    assert _belt_speed_m_s(build_model(DEFAULT, WEAK)) == pytest.approx(speed)
    # v0 and v1 average the stance ankle from heel strike to toe off: pre-swing, when the
    # ankle lifts and rolls forward over the toes, makes it ~12 % slower than single support's
    whole_stance = EnvConfig(version=1)
    assert 0.85 < walking_speed_m_s(whole_stance) / speed < 0.92
    for mode in ("suspended", "overground"):
        assert _belt_speed_m_s(_model(mode)[1]) == 0.0


def test_treadmill_belt_carries_a_planted_foot_backward():
    cfg, model = _model("treadmill", impairment=healthy(), body_weight_support=0.5)
    index = ModelIndex.from_model(model)
    data = mujoco.MjData(model)
    gait = reference_gait(cfg)
    quantities = ModelQuantities.from_model(model, index)
    data.qpos[:], data.qvel[:] = reference_pose(model, index, cfg, gait, 0.25)
    for _ in range(5):
        q, qd = reference_angles(gait, data.time + 0.25)
        data.ctrl[index.human_actuator.ravel()] = servo_ctrl(quantities, q, qd).ravel()
        mujoco.mj_step(model, data, nstep=cfg.sim.frame_skip)
    right = names.SIDES.index("right")
    velocity = np.zeros(6)
    foot = index.foot_body[right]
    mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY, foot, velocity, 0)
    assert velocity[3] == pytest.approx(-_belt_speed_m_s(model), abs=0.15)
    stopped = build_model(_cfg("overground", body_weight_support=0.5), healthy())
    assert _belt_speed_m_s(stopped) == 0.0


def _belt_speed_m_s(model):
    return ModelQuantities.from_model(model, ModelIndex.from_model(model)).belt_speed_m_s


def test_sampled_impairment_builds():
    rng = np.random.default_rng(4)
    for _ in range(3):
        build_model(DEFAULT, sample_impairment(DEFAULT.impairment, rng))


@pytest.mark.parametrize("mode", ["treadmill", "overground"])
def test_qpos0_stands_on_the_soles(mode):
    _, model = _model(mode)
    index = ModelIndex.from_model(model)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    soles = index.site[:, names.LEG_SITES.index("sole")]
    np.testing.assert_allclose(data.site_xpos[soles, 2], 0.0, atol=1e-12)
    hips = index.site[:, names.LEG_SITES.index("hip")]
    standing_m = ModelQuantities.from_model(model, index).standing_hip_height_m
    np.testing.assert_allclose(data.site_xpos[hips, 2], standing_m, atol=1e-12)
    assert abs(lowest_foot_point(model, data, index)[0]) < 1e-12


@pytest.mark.parametrize("heel", [0.05, None])
def test_a_foot_contact_has_its_sphere_s_solref(heel):
    """The heel's contacts with the floor take sim.heel_time_constant_s, the toe's (and the
    heel's when None) sim.contact_time_constant_s: the spheres' values, not a mix with the
    floor's."""
    sim = SimConfig(
        contact_time_constant_s=0.015, heel_time_constant_s=heel, contact_damping_ratio=1.5
    )
    model = build_model(EnvConfig(sim=sim, support=SupportConfig(mode="overground")), healthy())
    index = ModelIndex.from_model(model)
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    data.qpos[index.pelvis_tz_qpos] -= 0.01  # the soles 1 cm into the floor
    mujoco.mj_forward(model, data)
    expected = {}
    for side in range(2):
        heel_geom, toe_geom = index.foot_geom[side]
        expected[int(heel_geom)] = (0.015 if heel is None else heel, 1.5)
        expected[int(toe_geom)] = (0.015, 1.5)
    seen = set()
    for c in range(data.ncon):
        contact = data.contact[c]
        foot = ({int(contact.geom1), int(contact.geom2)} - {index.floor_geom}).pop()
        np.testing.assert_allclose(contact.solref, expected[foot], rtol=1e-12)
        seen.add(foot)
    assert seen == set(expected)
    # the precedence that gives a contact its sphere's solref: the spheres outrank the floor
    for geom in expected:
        assert model.geom_priority[geom] == 1
    assert model.geom_priority[index.floor_geom] == 0
