"""ThreadedVecEnv (train.vec_env: threads): DummyVecEnv's results, the envs stepped on threads."""

import gc
import subprocess
import sys
import threading
import traceback
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

from exo_rl.config.env import EnvConfig
from exo_rl.config.loader import ConfigError, load_run_config
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.training.run_folder import MONITOR
from exo_rl.training.threaded_vec_env import ThreadedVecEnv, available_cores, copied_info
from exo_rl.training.trainer import train
from exo_rl.training.vec_env import normalized, vec_env_for

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "configs" / "smoke.yaml"
# Episodes of 15 steps that the time limit truncates (and often a collapse ends before).
MIXED = ("env.sim.episode_duration_s=0.3", "env.termination.collapse_height_fraction=0.95")
# 10-step episodes, each on a newly built model (the impaired side drawn per episode).
REBUILT = ("env.sim.episode_duration_s=0.2", "env.impairment.side=random")
WORKERS = "ThreadedVecEnv-"  # the worker threads' names start so


def _pair(sets, n_envs, n_threads, seed=3):
    """A DummyVecEnv and a ThreadedVecEnv of vec_env_for, same seeds (smoke.yaml + sets).

    Unmirrored, and residual on the feedforward in the envs' step: the mirrored view and the
    residual on feedforward + PD wrap either (tests/training/test_mirror.py and
    tests/envs/test_feedforward.py test them).
    """
    sets = (*sets, "train.mirror=false", "train.residual_base=lagrange")
    dummy = vec_env_for(load_run_config(SMOKE, [*sets, "train.vec_env=dummy"]), n_envs, seed)
    run = load_run_config(
        SMOKE, [*sets, "train.vec_env=threads", f"train.vec_env_threads={n_threads}"]
    )
    threads = vec_env_for(run, n_envs, seed)
    assert isinstance(threads, ThreadedVecEnv) and threads.n_threads == n_threads
    return dummy, threads


def _same_infos(a, b):
    """Equal infos; Monitor's episode "t" (wall time) aside."""
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        assert x.keys() == y.keys()
        for key, value in x.items():
            if key == "episode":
                assert {**value, "t": 0} == {**y[key], "t": 0}
            elif isinstance(value, np.ndarray):
                assert value.dtype == y[key].dtype and np.array_equal(value, y[key])
            else:
                assert value == y[key] and type(value) is type(y[key]), key


def _same_steps(dummy, threads, n_steps, seed=0):
    """Steps both with the same random actions; returns (terminations, truncations)."""
    rng = np.random.default_rng(seed)
    shape = (dummy.num_envs, *dummy.action_space.shape)
    ends = np.zeros(2, int)
    for _ in range(n_steps):
        actions = rng.uniform(-1, 1, shape).astype(np.float32)
        expected, got = dummy.step(actions), threads.step(actions)
        for want, have in zip(expected[:3], got[:3], strict=True):
            assert want.dtype == have.dtype and np.array_equal(want, have)
        _same_infos(expected[3], got[3])
        for done, info in zip(got[2], got[3], strict=True):
            if done:
                assert "terminal_observation" in info
                ends[int(info["TimeLimit.truncated"])] += 1
    for want, have in zip(dummy.reset_infos, threads.reset_infos, strict=True):
        assert want == have
    return tuple(ends)


@pytest.mark.parametrize(("n_envs", "n_threads"), [(5, 3), (8, 2)])
def test_the_same_trajectories_as_dummy_through_terminations_and_truncations(n_envs, n_threads):
    dummy, threads = _pair(MIXED, n_envs, n_threads)
    assert np.array_equal(dummy.reset(), threads.reset())
    terminated, truncated = _same_steps(dummy, threads, 40)
    assert terminated >= n_envs and truncated >= n_envs // 2  # several autoresets each way
    threads.close()


def test_the_same_trajectories_when_every_reset_builds_a_new_model():
    dummy, threads = _pair(REBUILT, 5, 3)
    assert np.array_equal(dummy.reset(), threads.reset())
    truncated, sides = 0, set()
    for k in range(25):
        truncated += _same_steps(dummy, threads, 1, seed=k)[1]
        sides |= {info["impaired_side"] for info in threads.reset_infos}
    assert truncated == 10 and sides == {"left", "right"}  # models rebuilt for the other side
    threads.close()


def test_seeds_and_options_are_used_by_one_reset_as_dummy_uses_them():
    dummy, threads = _pair(MIXED, 5, 3)
    for venv in (dummy, threads):
        venv.seed(11)
        venv.set_options([{"phase": 0.1 * i} for i in range(5)])
    assert np.array_equal(dummy.reset(), threads.reset())
    assert threads._seeds == [None] * 5 and threads._options == [{}] * 5
    assert threads.reset_infos == dummy.reset_infos
    assert [info["time_s"] for info in threads.reset_infos] != [0.0] * 5  # the phases took
    assert threads.get_attr("np_random_seed") == list(range(11, 16))
    _same_steps(dummy, threads, 20, seed=1)
    # A reset with neither seed nor options continues each env's generator.
    assert np.array_equal(dummy.reset(), threads.reset())
    _same_steps(dummy, threads, 10, seed=2)
    threads.close()


def test_the_same_normalised_trajectories_under_vecnormalize():
    dummy, threads = _pair(MIXED, 5, 3)
    run = load_run_config(SMOKE)
    dummy, threads = (normalized(run, venv, training=True) for venv in (dummy, threads))
    assert np.array_equal(dummy.reset(), threads.reset())
    _same_steps(dummy, threads, 30)
    assert np.array_equal(dummy.obs_rms.mean, threads.obs_rms.mean)
    assert np.array_equal(dummy.ret_rms.var, threads.ret_rms.var)
    threads.close()


class _Toy(gym.Env):
    """Dict observations, episodes of random length, infos with nested and repeated values."""

    observation_space = gym.spaces.Dict(
        {"x": gym.spaces.Box(-1.0, 1.0, (3,)), "n": gym.spaces.Discrete(4)}
    )
    action_space = gym.spaces.Box(-1.0, 1.0, (2,))

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return self._obs(), {"start": float(self.np_random.uniform())}

    def step(self, action):
        obs, end = self._obs(), self.np_random.uniform() < 0.2
        shared = np.asarray(action, np.float64) * 2
        info = {"nested": {"a": [1, 2]}, "twice": shared, "again": shared}
        return obs, float(np.sum(action)), bool(end), False, info

    def _obs(self):
        x = self.np_random.uniform(-1, 1, 3).astype(np.float32)
        return {"x": x, "n": int(self.np_random.integers(4))}


def test_dict_observations_and_any_info_as_dummy():
    dummy = DummyVecEnv([_Toy for _ in range(5)])
    threads = ThreadedVecEnv([_Toy for _ in range(5)], n_threads=3)
    dummy.seed(4)
    threads.seed(4)
    for want, have in zip(dummy.reset().values(), threads.reset().values(), strict=True):
        assert np.array_equal(want, have)
    rng = np.random.default_rng(0)
    for _ in range(30):
        actions = rng.uniform(-1, 1, (5, 2)).astype(np.float32)
        expected, got = dummy.step(actions), threads.step(actions)
        for key in expected[0]:
            assert np.array_equal(expected[0][key], got[0][key])
        assert np.array_equal(expected[1], got[1]) and np.array_equal(expected[2], got[2])
        for want, have in zip(expected[3], got[3], strict=True):
            assert want.keys() == have.keys() and want["nested"] == have["nested"]
            assert have["twice"] is have["again"]  # copied as deepcopy copies (one copy)
            if "terminal_observation" in want:
                assert want["terminal_observation"].keys() == have["terminal_observation"].keys()
    threads.close()


def test_copied_info_copies_as_deepcopy_does():
    array = np.arange(3.0)
    flat = {"a": 1.0, "b": "x", "c": True, "d": None, "e": array, "f": np.float32(2)}
    copy = copied_info(flat)
    assert copy == {**flat, "e": copy["e"]} and np.array_equal(copy["e"], array)
    assert copy["e"] is not array and copy is not flat
    copy = copied_info({"a": array, "b": array})  # one array twice: one copy, twice
    assert copy["a"] is copy["b"] and copy["a"] is not array
    nested = {"episode": {"r": 1.0}, "list": [array]}
    copy = copied_info(nested)
    assert copy["episode"] == {"r": 1.0} and copy["episode"] is not nested["episode"]
    assert copy["list"][0] is not array


def _envs(n):
    return [lambda: Monitor(ExoAssistEnv(EnvConfig())) for _ in range(n)]


def test_an_exception_in_a_worker_reaches_the_caller_and_the_env_stays_usable():
    threads = ThreadedVecEnv(_envs(5), n_threads=3)
    threads.reset()
    with pytest.raises(ValueError, match=r"action must have shape \(4,\)"):
        threads.step(np.zeros((5, 3), np.float32))
    actions = np.zeros((5, 4), np.float32)
    actions[4, 1] = np.nan  # env 4: the last one handed out
    with pytest.raises(ValueError, match="action must be finite") as raised:
        threads.step(actions)
    assert any("env 4 of a ThreadedVecEnv" in note for note in raised.value.__notes__)
    frames = traceback.extract_tb(raised.value.__traceback__)
    assert any(frame.name == "_step_envs" for frame in frames)  # raised in a thread's loop ...
    assert frames[-1].filename.endswith("exo_assist.py")  # ... by the env's step
    actions[1, 0] = np.inf  # two envs raise: the lowest one's exception
    with pytest.raises(ValueError, match="action must be finite") as raised:
        threads.step(actions)
    assert any("env 1 of a ThreadedVecEnv" in note for note in raised.value.__notes__)
    obs, _, _, infos = threads.step(np.zeros((5, 4), np.float32))
    assert obs.shape == (5, *threads.observation_space.shape) and len(infos) == 5
    threads.close()


def test_env_method_get_attr_and_set_attr_reach_the_envs_indexed():
    threads = ThreadedVecEnv(_envs(5), n_threads=3)
    threads.set_attr("marker", "a")
    threads.set_attr("marker", "b", indices=[1, 4])
    assert threads.get_attr("marker") == ["a", "b", "a", "a", "b"]
    assert threads.get_attr("marker", indices=range(3, 5)) == ["a", "b"]
    seeds = threads.env_method("reset", seed=20, indices=[2])
    assert len(seeds) == 1 and threads.get_attr("np_random_seed", indices=2) == [20]
    assert threads.env_method("get_wrapper_attr", "dt", indices=[0, 3]) == [0.02, 0.02]
    assert threads.env_is_wrapped(Monitor) == [True] * 5
    threads.close()


def test_threads_are_as_asked_and_close_joins_them():
    before = threading.active_count()
    with pytest.raises(ValueError, match="n_threads must be at least 1"):
        ThreadedVecEnv(_envs(1), n_threads=0)
    for n_envs, n_threads, expected in ((2, 5, 2), (3, None, min(3, available_cores()))):
        venv = ThreadedVecEnv(_envs(n_envs), n_threads=n_threads)
        assert venv.n_threads == expected  # one per env at most; None: the cores
        venv.close()
    threads = ThreadedVecEnv(_envs(4), n_threads=3)
    assert threading.active_count() == before + 2
    threads.reset()
    threads.close()
    assert threading.active_count() == before
    threads.close()  # a second close does nothing
    with pytest.raises(RuntimeError, match="closed"):
        threads.step(np.zeros((4, 4), np.float32))
    with pytest.raises(RuntimeError, match="closed"):
        threads.reset()


def test_a_vec_env_never_closed_stops_its_threads_when_collected():
    threads = ThreadedVecEnv(_envs(3), n_threads=3)
    threads.reset()
    threads.step(np.zeros((3, 4), np.float32))
    workers = [t for t in threading.enumerate() if t.name.startswith(WORKERS)]
    assert len(workers) == 2
    del threads
    gc.collect()
    for worker in workers:
        worker.join(timeout=10)
        assert not worker.is_alive()


def test_the_interpreter_exits_with_a_vec_env_never_closed():
    script = (
        "import numpy as np\n"
        "from exo_rl.config.env import EnvConfig\n"
        "from exo_rl.envs.exo_assist import ExoAssistEnv\n"
        "from exo_rl.training.threaded_vec_env import ThreadedVecEnv\n"
        "venv = ThreadedVecEnv([lambda: ExoAssistEnv(EnvConfig()) for _ in range(2)], 2)\n"
        "venv.reset()\n"
        "venv.step(np.zeros((2, 4), np.float32))\n"
        "print('stepped')\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0 and done.stdout == "stepped\n", done.stderr[-3000:]


def test_the_thread_count_is_checked():
    with pytest.raises(ConfigError, match=r"train\.vec_env_threads: got"):
        load_run_config(SMOKE, ["train.vec_env=threads", "train.vec_env_threads=0"])
    with pytest.raises(ConfigError, match=r"train\.vec_env_threads: got"):
        load_run_config(SMOKE, ["train.vec_env_threads=65"])
    assert load_run_config(SMOKE, ["train.vec_env_threads=null"]).train.vec_env_threads is None


@pytest.mark.slow
def test_ppo_trained_on_threads_equals_ppo_trained_on_dummy(tmp_path):
    sets = ["train.total_timesteps=1024", "train.eval_every_steps=100000"]
    models, monitors = [], []
    for kind in ("dummy", "threads"):
        run = load_run_config(SMOKE, [*sets, f"train.vec_env={kind}"])
        result = train(run, tmp_path / kind, argv=["test"])
        models.append(PPO.load(result.final_model).policy.state_dict())
        files = sorted((result.run_dir / MONITOR).glob("*.csv"))
        assert [f.name for f in files] == ["env_0.monitor.csv", "env_1.monitor.csv"]
        # Every episode's reward and length (the wall times aside).
        rows = [line.split(",")[:2] for f in files for line in f.read_text().splitlines()[2:]]
        monitors.append(rows)
    assert models[0].keys() == models[1].keys()
    assert all(torch.equal(models[0][k], models[1][k]) for k in models[0])
    assert monitors[0] == monitors[1] and len(monitors[0]) >= 10


class _SleepyEnv(gym.Env):
    """A toy env whose step sleeps (the GIL released, as in mj_step); it records the thread
    of each step and whether two threads were ever inside one step at once."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def __init__(self, threads_seen, worker_sleep_s=0.005):
        self.threads_seen, self.inside, self.overlapped = threads_seen, False, False
        self.worker_sleep_s = worker_sleep_s

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return np.zeros(1, np.float32), {}

    def step(self, action):
        self.overlapped |= self.inside
        self.inside = True
        self.threads_seen.append(threading.get_ident())
        in_worker = threading.current_thread().name.startswith("ThreadedVecEnv-")
        threading.Event().wait(self.worker_sleep_s if in_worker else 0.005)
        self.inside = False
        return np.zeros(1, np.float32), 0.0, False, False, {}


def test_the_worker_threads_step_envs():
    seen = []
    threads = ThreadedVecEnv([lambda: _SleepyEnv(seen) for _ in range(4)], n_threads=2)
    threads.reset()
    for _ in range(20):
        threads.step(np.zeros((4, 1), np.float32))
    threads.close()
    counts = {ident: seen.count(ident) for ident in set(seen)}
    assert len(counts) == 2 and threading.get_ident() in counts
    assert min(counts.values()) >= 20  # both share the 80 steps


class _InterruptOnce:
    """A worker's outbox whose first get raises KeyboardInterrupt (Ctrl-C while waiting)."""

    def __init__(self, outbox):
        self.outbox, self.raised = outbox, False

    def get(self):
        if not self.raised:
            self.raised = True
            raise KeyboardInterrupt
        return self.outbox.get()


def test_a_step_after_an_interrupted_wait_lets_that_round_finish_first():
    seen = []
    # The worker's steps take 50 ms: when the wait is interrupted it is inside one, and the
    # next step, run at once, would reach that env within 30 ms.
    envs = [lambda: _SleepyEnv(seen, worker_sleep_s=0.05) for _ in range(6)]
    threads = ThreadedVecEnv(envs, n_threads=2)
    threads.reset()
    worker = threads._workers[0]
    worker.outbox = _InterruptOnce(worker.outbox)
    with pytest.raises(KeyboardInterrupt):  # the worker is still stepping its envs
        threads.step(np.zeros((6, 1), np.float32))
    threads.step(np.zeros((6, 1), np.float32))
    envs = threads.get_attr("unwrapped")
    threads.close()
    assert not any(env.overlapped for env in envs)  # never two threads in one env
    assert len(seen) == 12
