"""The driven runs (exo_rl.studies.driven): the paper's unloaded Adams run in MuJoCo, checked
against the Lagrange torques of exo_rl.robot.dynamics for the same links."""

from __future__ import annotations

import re

import mujoco
import numpy as np
import pytest

from exo_rl import names
from exo_rl.body.anthropometry import PAPER_WEARER
from exo_rl.body.exo import exo_links
from exo_rl.config.env import EnvConfig, GaitConfig, SupportConfig, WearerConfig
from exo_rl.names import SEGMENTS, SIDES
from exo_rl.robot.dynamics import inverse_dynamics
from exo_rl.robot.kinematics import clinical_from_dh, dh_from_clinical
from exo_rl.robot.legs import combined_leg, exo_only_leg
from exo_rl.studies.driven.model import DriveSettings, build_driven_model
from exo_rl.studies.driven.run import (
    DrivenCase,
    DrivenRun,
    drive,
    drive_many,
    inverse_along_reference,
)

PAPER_WEARER_CONFIG = WearerConfig(height_m=1.80, mass_kg=75.16, table="opensim_gait2354")
UNLOADED = DriveSettings(load="exo", ankle="locked", fixed_side="left")
RIGHT = SIDES.index("right")
LEFT = SIDES.index("left")


def _suspended(preset: str) -> EnvConfig:
    return EnvConfig(
        wearer=PAPER_WEARER_CONFIG,
        support=SupportConfig(mode="suspended"),
        gait=GaitConfig(preset=preset),
    )


def _lagrange(case: DrivenCase, times: np.ndarray, exo_only: bool) -> np.ndarray:
    """exo_rl.robot.dynamics' right-leg torque along the case's reference, clinical, (N, 2)."""
    ref = case.reference().state(times, "right")
    q, qd, qdd = (dh_from_clinical(x[:, 0], x[:, 1])[:, :2] for x in (ref.q, ref.qd, ref.qdd))
    links = exo_links(case.cfg.exo)
    leg = exo_only_leg(PAPER_WEARER, links) if exo_only else combined_leg(PAPER_WEARER, links)
    return clinical_from_dh(inverse_dynamics(leg, q, qd, qdd))


@pytest.fixture(scope="module", params=["opensim_refit", "paper"])
def unloaded(request: pytest.FixtureRequest) -> tuple[DrivenCase, DrivenRun]:
    case = DrivenCase(_suspended(request.param), UNLOADED, start_s=0.0, duration_s=2.5)
    return case, drive(case)


@pytest.mark.parametrize("preset", ["opensim_refit", "paper"])
@pytest.mark.parametrize("load", ["exo", "human+exo"])
def test_inverse_dynamics_along_the_reference_equals_lagrange(preset: str, load: str) -> None:
    """mj_inverse of the MuJoCo legs = the two-link Lagrange torques of the same links.

    Exo links only is the paper's unloaded run (exo_only_leg); wearer + exo with the ankle
    locked is combined_leg (COM offsets kept), the sim.plan promise.
    """
    drive_settings = DriveSettings(load=load, ankle="locked", fixed_side="left")  # type: ignore[arg-type]
    case = DrivenCase(_suspended(preset), drive_settings)
    times = np.linspace(0.0, case.reference().period_s, 200, endpoint=False)
    mujoco_tau = inverse_along_reference(case, times)[:, RIGHT]
    lagrange = _lagrange(case, times, exo_only=load == "exo")
    assert np.abs(lagrange).max() > 5.0  # a real torque, not zeros on both sides
    np.testing.assert_allclose(mujoco_tau, lagrange, rtol=0.0, atol=1e-9)


def test_driven_unloaded_run_agrees_with_lagrange(unloaded: tuple[DrivenCase, DrivenRun]) -> None:
    """The stiff drive (the Adams method) reproduces the exact torque to the stated tolerance:
    within 0.03 N·m RMS and 0.1 N·m at worst from 0.3 s on; its start-up spike (it starts with
    no error, so it needs a few ms to build the torque) is under 1 N·m after 50 ms."""
    case, run = unloaded
    lagrange = _lagrange(case, run.time_s, exo_only=True)
    err = run.torque_nm[:, RIGHT] - lagrange
    steady = run.time_s >= 0.3
    assert np.sqrt(np.mean(err[steady] ** 2, axis=0)).max() < 0.03
    assert np.abs(err[steady]).max() < 0.1
    assert np.abs(err[run.time_s >= 0.05]).max() < 1.0
    assert run.tracking_error_deg[RIGHT].max() < 0.01  # over the whole run, start included


def test_the_fixed_leg_stays_at_its_neutral_pose(unloaded: tuple[DrivenCase, DrivenRun]) -> None:
    _, run = unloaded
    assert np.abs(np.rad2deg(run.q[:, LEFT])).max() < 0.2
    np.testing.assert_array_equal(run.q_ref[:, LEFT], 0.0)


def test_samples_pair_each_state_with_its_own_drive_force(
    unloaded: tuple[DrivenCase, DrivenRun],
) -> None:
    """The torque at sample k is the PD law at that sample's angle and the velocity after the
    step (the implicit integrator's damping)."""
    case, run = unloaded
    gait = case.reference()
    qd_ref = gait.state(run.time_s, "right").qd
    s = case.drive
    qd_next = run.qd[:, RIGHT, :2] + run.qdd[:, RIGHT, :2] * s.timestep_s
    expected = s.stiffness_nm_per_rad * (run.q_ref[:, RIGHT, :2] - run.q[:, RIGHT, :2])
    expected += s.damping_nm_s_per_rad * (qd_ref - qd_next)
    np.testing.assert_allclose(run.torque_nm[:, RIGHT], expected, rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(np.diff(run.time_s), s.timestep_s, rtol=1e-9)


def test_the_unloaded_model_carries_the_exo_links_only() -> None:
    model = build_driven_model(_suspended("opensim_refit"), UNLOADED)
    exo = exo_links(EnvConfig().exo)
    for side in SIDES:
        legs = [model.body(names.body_name(side, seg)).mass[0] for seg in SEGMENTS]
        assert sum(legs) == pytest.approx(exo.leg_mass_kg - exo.hip_motor_kg, rel=1e-12)
    sensor = model.sensor(names.drive_sensor_name("right", "knee"))
    assert sensor.type[0] == mujoco.mjtSensor.mjSENS_ACTUATORFRC


def test_batched_runs_equal_single_runs() -> None:
    cases = [
        DrivenCase(_suspended(p), UNLOADED, start_s=0.1 * k, duration_s=0.2)
        for k, p in enumerate(["opensim_refit", "paper", "opensim_refit"])
    ]
    batched = drive_many(cases, n_threads=2, batch_size=2)
    for case, run in zip(cases, batched, strict=True):
        single = drive(case)
        np.testing.assert_array_equal(run.torque_nm, single.torque_nm)
        assert run.time_s[0] == pytest.approx(case.start_s)


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("stiffness_nm_per_rad", 0.0, "stiffness_nm_per_rad must be a positive number"),
        ("timestep_s", float("nan"), "timestep_s must be a positive number"),
        ("load", "human", "load must be 'human\\+exo' or 'exo'"),
        ("ankle", "free", "ankle must be 'gait', 'passive' or 'locked'"),
        ("fixed_side", "middle", "fixed_side must be None"),
    ],
)
def test_bad_drive_settings_are_refused(field: str, value: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        DriveSettings(**{field: value})  # type: ignore[arg-type]


def test_inverse_needs_every_coordinate_prescribed() -> None:
    walking = EnvConfig(support=SupportConfig(mode="overground"))
    with pytest.raises(ValueError, match=re.escape("'suspended' and drive.ankle 'locked'")):
        inverse_along_reference(DrivenCase(walking, UNLOADED), np.zeros(1))
