import os
import shutil
import subprocess
import sys

import numpy as np
import oracles
import pytest

from exo_rl.config.env import EnvConfig
from exo_rl.envs.exo_assist import ExoAssistEnv

SUSPENDED = {"mode": "suspended"}


def test_torque_rate_limit_slews_the_motor_command():
    rate = 500.0  # N·m/s
    cfg = EnvConfig(support=SUSPENDED, exo={"torque_rate_limit_nm_per_s": rate})
    env = ExoAssistEnv(cfg)
    env.reset(seed=0)
    env.step(np.array([1.0, 0.0, 0.0, 0.0], np.float32))
    hip = env.physics.index.exo_actuator[0, 0]
    expected = rate * cfg.sim.control_dt_s / cfg.exo.hip_peak_torque_nm
    assert env.data.ctrl[hip] == pytest.approx(expected)
    assert oracles.exo_torques(env.physics)[0, 0] == pytest.approx(rate * cfg.sim.control_dt_s)


@pytest.mark.parametrize("headroom", [0.0, 0.2])
def test_the_limit_terms_count_the_torque_above_the_limit_less_its_headroom(headroom):
    # 56 N·m at the left hip: within its 60 N·m design limit, above 48 N·m (20 % headroom).
    peaks = {"hip_peak_torque_nm": 80.0, "knee_peak_torque_nm": 60.0}  # above the limits
    cfg = EnvConfig(support=SUSPENDED, exo=peaks, reward={"limit_headroom": headroom})
    env = ExoAssistEnv(cfg)
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([0.7, 0.0, 0.0, 0.0], np.float32))
    hip = info["exo_torque_nm"][0]
    assert hip == pytest.approx(56.0)
    threshold = (1.0 - headroom) * cfg.exo.hip_design_limit_nm
    excess = max(0.0, hip - threshold) / threshold
    assert info["raw_design_limit_l1"] == pytest.approx(excess)
    assert info["raw_design_limit_l2"] == pytest.approx(excess**2)
    assert (info["raw_design_limit_l1"] > 0.0) == (headroom > 0.0)


def test_impaired_leg_only_drives_two_motors_on_the_impaired_side():
    cfg = EnvConfig(support=SUSPENDED, exo={"actuated": "impaired"}, impairment={"side": "right"})
    env = ExoAssistEnv(cfg)
    assert env.action_space.shape == (2,)
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([0.5, -0.5], np.float32))
    torque = info["exo_torque_nm"].reshape(2, 2)  # [left, right] x [hip, knee]
    np.testing.assert_array_equal(torque[0], [0.0, 0.0])
    assert torque[1, 0] == pytest.approx(0.5 * cfg.exo.hip_peak_torque_nm)


def test_randomised_impairment_is_drawn_per_episode_from_the_seed():
    cfg = EnvConfig(
        support=SUSPENDED, impairment={"side": "random", "knee": {"strength": (0.1, 0.9)}}
    )
    env = ExoAssistEnv(cfg)
    draws = []
    for seed in range(6):
        env.reset(seed=seed)
        imp = env.physics.impairment
        draws.append((imp.side, imp.knee.strength))
        knee = env.physics.index.human_actuator[("left", "right").index(imp.side), 1]
        peak = cfg.neural.knee_peak_nm_per_kg * cfg.wearer.mass_kg
        assert env.model.actuator_forcerange[knee, 1] == pytest.approx(imp.knee.strength * peak)
    assert len({d[1] for d in draws}) == 6 and {d[0] for d in draws} == {"left", "right"}
    again = ExoAssistEnv(cfg)
    for seed, draw in enumerate(draws):
        again.reset(seed=seed)
        assert (again.physics.impairment.side, again.physics.impairment.knee.strength) == draw


def test_the_history_holds_the_past_steps_newest_first():
    cfg = EnvConfig(support=SUSPENDED, observation={"history_steps": 2})
    env, plain = ExoAssistEnv(cfg), ExoAssistEnv(EnvConfig(support=SUSPENDED))
    layout = env.layout
    remembered = ("joint_angle_rad", "joint_velocity_rad_s", "previous_action")

    def parts(obs):
        return np.concatenate([layout.part(obs, name) for name in remembered])

    def blocks(obs):
        return layout.part(obs, "history").reshape(2, -1)

    np.testing.assert_array_equal(blocks(layout.high)[1], parts(layout.high))  # its bounds
    obs, _ = env.reset(seed=4)
    shown, _ = plain.reset(seed=4)
    np.testing.assert_array_equal(blocks(obs), [parts(obs)] * 2)  # a reset fills every block
    seen = [obs]
    rng = np.random.default_rng(0)
    for _ in range(4):
        action = rng.uniform(-0.3, 0.3, 4).astype(np.float32)
        obs, *_ = env.step(action)
        shown, *_ = plain.step(action)
        np.testing.assert_array_equal(blocks(obs)[0], parts(seen[-1]))
        np.testing.assert_array_equal(blocks(obs)[1], parts(seen[-2] if len(seen) > 1 else seen[0]))
        # the rest of the observation is the plain env's, in the same places
        np.testing.assert_array_equal(obs[: plain.layout.size], shown)
        seen.append(obs)


def test_sb3_vector_env_runs_the_env():
    from stable_baselines3.common.env_util import make_vec_env

    from exo_rl.envs import ENV_ID

    venv = make_vec_env(ENV_ID, n_envs=2, env_kwargs={"config": EnvConfig(support=SUSPENDED)})
    obs = venv.reset()
    obs, reward, _, _ = venv.step(np.zeros((2, 4), np.float32))
    assert obs.shape[0] == 2 and np.all(np.isfinite(obs)) and reward.shape == (2,)
    venv.close()


@pytest.mark.skipif(os.environ.get("MUJOCO_GL", "egl") not in ("egl", "osmesa"), reason="offscreen")
def test_rgb_array_render_and_a_short_video(tmp_path):
    os.environ.setdefault("MUJOCO_GL", "egl")
    from exo_rl.envs.video import record_video

    env = ExoAssistEnv(EnvConfig(support=SUSPENDED), render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    env.close()
    assert frame is not None and frame.shape == (480, 640, 3) and frame.std() > 5.0
    n = record_video(tmp_path / "episode.gif", EnvConfig(support=SUSPENDED), seconds=0.3)
    assert n == 10 and (tmp_path / "episode.gif").stat().st_size > 10_000
    with pytest.raises(ValueError, match=r"\.mp4 or \.gif"):
        record_video(tmp_path / "episode.avi", seconds=0.1)


HUMAN_RENDER_SCRIPT = """
import numpy as np, glfw
from OpenGL import GL
import gymnasium as gym, exo_rl
from exo_rl.config.env import EnvConfig
env = gym.make("exo_rl/ExoAssist-v3", config=EnvConfig(support={"mode": "suspended"}),
               render_mode="human")
env.reset(seed=0)
for _ in range(3):
    assert env.step(np.zeros(4, np.float32))[4]["physics_error"] == ""
viewer = env.unwrapped._renderer.backend._get_viewer("human")
glfw.make_context_current(viewer.window)
width, height = glfw.get_framebuffer_size(viewer.window)
# Mesa keeps the last frame in the back buffer after the swap (Xvfb's front buffer reads 0).
GL.glReadBuffer(GL.GL_BACK)
pixels = np.frombuffer(GL.glReadPixels(0, 0, width, height, GL.GL_RGB, GL.GL_UNSIGNED_BYTE),
                       np.uint8)
print(width, height, float(pixels.std()))
env.close()
"""


@pytest.mark.skipif(shutil.which("Xvfb") is None, reason="needs Xvfb (Debian package xvfb)")
def test_human_render_draws_the_scene_in_a_window():
    # A virtual screen: Xvfb picks a free display and writes its number to the pipe.
    read_fd, write_fd = os.pipe()
    xvfb = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write_fd), "-screen", "0", "1280x1024x24", "-nolisten", "tcp"],
        pass_fds=(write_fd,),
        stderr=subprocess.DEVNULL,
    )
    os.close(write_fd)
    try:
        with os.fdopen(read_fd) as pipe:
            display = pipe.readline().strip()
        env = {**os.environ, "DISPLAY": f":{display}", "MUJOCO_GL": "glfw"}
        run = subprocess.run(
            [sys.executable, "-c", HUMAN_RENDER_SCRIPT],
            env=env,
            capture_output=True,
            text=True,
            timeout=300,
        )
    finally:
        xvfb.terminate()
        xvfb.wait(timeout=30)
    assert run.returncode == 0, run.stderr[-2000:]
    width, height, spread = run.stdout.split()
    assert (int(width), int(height)) == (640, 480)
    assert float(spread) > 5.0  # the window shows the scene, not a blank colour
