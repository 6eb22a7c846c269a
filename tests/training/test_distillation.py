"""Distillation (DAgger): the teacher's view of a sensor env, the labels, a student fitted."""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from exo_rl.config.loader import ConfigError, load_run_config
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.training.agent import new_agent
from exo_rl.training.distillation import Labels, student_label, teacher_for
from exo_rl.training.mirror import Mirror
from exo_rl.training.policy import TrainedPolicy, load_policy
from exo_rl.training.residual import residual_base_for, with_feedforward
from exo_rl.training.run_folder import CHECKPOINTS, LATEST, TrainingError, saved_pair
from exo_rl.training.trainer import train

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "configs" / "smoke.yaml"
ACTUATOR = [
    "env.exo.latency_s=[0.005, 0.025]",
    "env.exo.motor_time_constant_s=[0.005, 0.016]",
    "env.exo.joint_friction_nm=[0.0, 1.0]",
    "env.exo.torque_rate_limit_nm_per_s=[2000.0, 4000.0]",
]
SENSORS = [
    "env.observation.mode=sensors",
    "env.observation.history_steps=2",
    "baselines.phase=estimated",
    "train.residual_base=phase_profile",
    "train.mirror=true",
]


@pytest.fixture(scope="module")
def teacher(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A privileged run (the smoke config on the actuator) trained for 512 steps."""
    overrides = [
        "train.total_timesteps=512",
        "train.mirror=true",
        "train.residual_base=phase_profile",
    ]
    run = load_run_config(SMOKE, [*ACTUATOR, *overrides])
    return train(run, tmp_path_factory.mktemp("runs") / "teacher", argv=["test"]).run_dir


def _student_config(teacher: Path, *more: str):
    overrides = [*ACTUATOR, *SENSORS, f"distill.teacher={teacher}", "distill.mixing_steps=256"]
    overrides += ["distill.rollout_steps=64", "distill.updates_per_rollout=64"]
    overrides += ["train.total_timesteps=1024", "train.checkpoint_every_steps=256"]
    overrides += ["train.eval_every_steps=512", *more]
    return load_run_config(SMOKE, overrides)


@pytest.fixture(scope="module")
def student(teacher: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The student distilled from ``teacher`` for 1,024 steps."""
    folder = tmp_path_factory.mktemp("runs") / "student"
    return train(_student_config(teacher), folder, argv=["test"]).run_dir


def test_a_sensor_env_shows_the_teacher_the_observation_of_its_own_env():
    privileged = load_run_config(SMOKE, ACTUATOR).env
    sensors = load_run_config(SMOKE, [*ACTUATOR, *SENSORS]).env
    own, device = ExoAssistEnv(privileged), ExoAssistEnv(sensors)
    rng = np.random.default_rng(3)
    expected, _ = own.reset(seed=11)
    seen, _ = device.reset(seed=11)
    assert seen.shape != expected.shape  # the student's view is another one
    for _ in range(60):
        np.testing.assert_array_equal(device.device.simulator_view, expected)
        action = rng.uniform(-0.5, 0.5, 4).astype(np.float32)
        expected, *_ = own.step(action)
        device.step(action)


def test_the_label_is_the_student_action_that_gives_the_teachers_command():
    run = _student_config(Path("unused"), "train.residual_authority=0.5")
    env = ExoAssistEnv(run.env)
    obs = [env.reset(seed=seed)[0] for seed in range(8)]  # both sides impaired among them
    raw = np.stack(obs)
    mirror = Mirror.for_env(run.env)
    assert len({bool(o[mirror.side] > 0) for o in raw}) == 2
    base = residual_base_for(run)
    student = TrainedPolicy(None, None, base, mirror, 0.5)  # type: ignore[arg-type]
    action = np.random.default_rng(0).uniform(-0.3, 0.3, (8, 4)).astype(np.float32)
    command = with_feedforward(mirror.actions(action, raw), base, raw, 0.5)
    inside = np.all(np.abs(command) < 1.0, axis=1)  # inside the bounds: the way back is exact
    assert inside.sum() >= 6
    label = student_label(command, student, raw)
    np.testing.assert_allclose(label[inside], action[inside], atol=1e-5)
    beyond = student_label(np.ones_like(command), student, raw)
    assert np.all(np.abs(beyond) <= 1.0)


def test_the_aggregate_keeps_the_newest_labels():
    labels = Labels(5, 1, 1)
    labels.add(np.arange(3, dtype=np.float32)[:, None], np.zeros((3, 1), np.float32))
    labels.add(np.arange(3, 7, dtype=np.float32)[:, None], np.ones((4, 1), np.float32))
    assert labels.size == 5
    assert sorted(labels.obs[:, 0].tolist()) == [2, 3, 4, 5, 6]
    obs, actions = labels.sample(50, np.random.default_rng(0))
    assert set(obs[:, 0].tolist()) <= {2, 3, 4, 5, 6}
    assert np.all(actions[obs[:, 0] >= 3] == 1) and np.all(actions[obs[:, 0] == 2] == 0)


def _label_error(policy: TrainedPolicy, teacher: TrainedPolicy, env: ExoAssistEnv) -> float:
    """The squared error of ``policy``'s action against its label, over the states it visits."""
    errors = []
    for seed in (900, 901):
        obs, _ = env.reset(seed=seed)
        for _ in range(80):
            assert env.device is not None
            command, _ = teacher.predict(env.device.simulator_view[None], deterministic=True)
            label = student_label(command, policy, obs[None])
            own, _ = policy.policy_action(obs[None], deterministic=True)
            own = policy.mirror.actions(own, obs[None])  # type: ignore[union-attr]
            errors.append(float(np.mean((own - label) ** 2)))
            obs, _, terminated, truncated, _ = env.step(policy.predict(obs, deterministic=True)[0])
            if terminated or truncated:
                break
    return float(np.mean(errors))


def test_the_distilled_student_acts_as_its_teacher_would(student: Path, teacher: Path):
    assert saved_pair(student, "final")[0].exists() and saved_pair(student, "best")[0].exists()
    with (student / "logs" / "progress.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [int(r["time/total_timesteps"]) for r in rows][-1] == 1024
    assert float(rows[0]["distill/beta"]) == 1.0 and float(rows[-1]["distill/beta"]) == 0.0
    run = load_run_config(student / "config.yaml")
    env = ExoAssistEnv(run.env)
    taught = teacher_for(run)
    distilled = load_policy(student, "final").policy
    untrained = new_agent(run, distilled.stats)  # the same network, no step fitted
    d = distilled
    fresh = TrainedPolicy(untrained, d.stats, d.feedforward, d.mirror, d.authority)
    assert _label_error(distilled, taught, env) < 0.5 * _label_error(fresh, taught, env)


def test_a_distillation_resumes_from_its_checkpoint(student: Path, teacher: Path, tmp_path):
    finished = train(_student_config(teacher), student, resume=True, argv=["test"])
    assert finished.session_steps == 0 and finished.steps == 1024
    folder = tmp_path / "copy"
    shutil.copytree(student, folder)
    for path in saved_pair(folder, "final"):
        path.unlink()
    latest = folder / CHECKPOINTS / LATEST
    entry = json.loads(latest.read_text())
    entry.update(steps=512, model="step_512.zip", vecnormalize="step_512_vecnormalize.pkl")
    latest.write_text(json.dumps(entry))
    resumed = train(_student_config(teacher), folder, resume=True, argv=["test"])
    assert (resumed.steps, resumed.session_steps) == (1024, 512)
    assert load_policy(folder, "final").run.distill.teacher == str(teacher)


def test_a_teacher_that_cannot_teach_is_refused(student: Path, tmp_path):
    with pytest.raises(TrainingError, match=r"distill\.teacher .*not a run folder"):
        teacher_for(_student_config(tmp_path / "none"))
    with pytest.raises(TrainingError, match="privileged observation without history"):
        teacher_for(_student_config(student))  # a sensor run teaches no one


def test_only_a_student_on_the_devices_view_is_distilled(tmp_path):
    with pytest.raises(ConfigError, match=r"distill\.teacher .*env\.observation\.mode"):
        load_run_config(SMOKE, ["distill.teacher=runs/x"])


def test_the_shipped_teacher_teaches_the_shipped_config():
    run = load_run_config(ROOT / "configs" / "distill.yaml")
    assert run.distill.teacher == "policies/teacher"
    shipped = ROOT / run.distill.teacher
    if not (shipped / "config.yaml").is_file():
        pytest.skip(f"{shipped} is not shipped")
    teacher = teacher_for(run.model_copy(update={"distill": run.distill.model_copy(
        update={"teacher": str(shipped)})}))  # fmt: skip
    env = ExoAssistEnv(run.env)
    env.reset(seed=5)
    assert env.device is not None
    command, _ = teacher.predict(env.device.simulator_view[None], deterministic=True)
    assert command.shape == (1, 4) and np.all(np.abs(command) <= 1.0)
