"""The ONNX export: the file reproduces the PyTorch policy, its interface describes the
observation exactly, the README's device loop (numpy and ONNX Runtime only) drives the env with
the policy's own commands, and bad input exits 2 leaving nothing behind."""

import itertools
import json
import os
import re

import numpy as np
import onnxruntime as ort
import pytest
from conftest import ROOT, run_module

from exo_rl.config.loader import load_run_config
from exo_rl.envs.exo_assist import ExoAssistEnv
from exo_rl.envs.observations import FITTING_NAMES
from exo_rl.export import exporter
from exo_rl.export.exporter import export_run, record_observations
from exo_rl.export.graph import ExportError
from exo_rl.export.runtime import OnnxPolicy
from exo_rl.training.policy import load_policy
from exo_rl.training.trainer import train

SHIPPED = ROOT / "policies" / "generalist"
CENTRE = ROOT / "configs" / "specialist.yaml"


@pytest.fixture(scope="module")
def shipped_export(tmp_path_factory: pytest.TempPathFactory):
    out = tmp_path_factory.mktemp("export") / "policy.onnx"
    done = run_module("exo_rl.export", str(SHIPPED), "--out", str(out), "--wearer", str(CENTRE))
    assert done.returncode == 0, done.stderr[-3000:]
    assert "max |difference|" in done.stdout
    return out


def test_the_interface_lays_out_every_entry_of_the_observation_once(shipped_export):
    spec = json.loads(shipped_export.with_suffix(".json").read_text())
    env = ExoAssistEnv(load_run_config(CENTRE).env)
    parts = spec["input"]["parts"]
    assert [p["name"] for p in parts] == list(env.layout.slices)
    assert parts[0]["start"] == 0 and parts[-1]["stop"] == env.observation_space.shape[0]
    assert all(a["stop"] == b["start"] for a, b in itertools.pairwise(parts))
    assert spec["input"]["shape"] == ["batch", env.observation_space.shape[0]]
    assert spec["output"]["motors"] == ["left hip", "left knee", "right hip", "right knee"]
    assert spec["output"]["peak_torque_nm"] == [60.0, 40.0, 60.0, 40.0]
    assert spec["residual"]["base"] == "lagrange_pd" and spec["residual"]["tables"]
    assert 0.0 <= spec["parity"]["max_abs_difference"] <= 1e-5
    assert spec["source"]["agent"] == "best" and spec["source"]["agent_steps"] > 0
    assert len(spec["onnx_sha256"]) == 64 and len(spec["residual"]["tables_sha256"]) == 64
    session = ort.InferenceSession(str(shipped_export), providers=["CPUExecutionProvider"])
    assert [i.name for i in session.get_inputs()] == [spec["input"]["name"]]


def test_onnx_runtime_matches_the_pytorch_policy_on_new_observations(shipped_export):
    wearer = load_run_config(CENTRE).env
    # another wearer than the export recorded (right leg impaired: the mirror's other branch)
    other = load_run_config(CENTRE, ["env.impairment.side=right"]).env
    policy = load_policy(SHIPPED, "best", other).policy
    observations = record_observations(policy, ExoAssistEnv(other), episodes=2, steps=100)
    left = ExoAssistEnv(wearer)
    observations = np.concatenate([observations, record_observations(policy, left, 1, 100)])
    side = left.layout.slices["fitting"].start + FITTING_NAMES.index("impaired_side_left")
    sides = observations[:, side]
    assert set(np.unique(sides)) == {-1.0, 1.0}  # both sides, both branches of the graph
    onnx = OnnxPolicy(shipped_export.with_suffix(".json")).action(observations)
    torch_actions, _ = policy.policy_action(observations, deterministic=True)
    assert np.max(np.abs(onnx - torch_actions)) <= 1e-5
    single = OnnxPolicy(shipped_export.with_suffix(".json")).action(observations[0])
    assert single.shape == (4,)


def _readme_loop() -> str:
    text = (ROOT / "README.md").read_text()
    match = re.search(r"<!-- device-loop -->\n```python\n(.*?)```", text, re.S)
    assert match, "README: the device loop block is missing"
    return match.group(1)


def _loop_command(folder):
    code = _readme_loop()
    assert not re.search(r"^\s*(import|from)\s+(exo_rl|torch|stable_baselines3)", code, re.M)
    namespace: dict = {}
    cwd = os.getcwd()
    os.chdir(folder)
    try:
        exec(compile(code, "README.md device loop", "exec"), namespace)
    finally:
        os.chdir(cwd)
    return namespace["command"]


def test_the_readmes_device_loop_walks_the_wearer_with_the_policys_commands(shipped_export):
    command = _loop_command(shipped_export.parent)
    wearer = load_run_config(CENTRE).env
    policy = load_policy(SHIPPED, "best", wearer).policy
    env = ExoAssistEnv(wearer)
    obs, _ = env.reset(seed=7)
    worst = 0.0
    for _ in range(250):  # 5 s: four strides
        ours = command(obs)
        theirs, _ = policy.predict(obs, deterministic=True)
        worst = max(worst, float(np.max(np.abs(ours - theirs))))
        obs, _, terminated, _, info = env.step(ours.astype(np.float32))
        assert not terminated, info
    assert worst <= 1e-5


def test_a_sensor_policy_exports_and_the_readmes_loop_runs_it_on_the_sensor_observation(tmp_path):
    """A residual sensor-mode policy (configs/sensors.yaml, a few steps) on one wearer."""
    sensors = ROOT / "configs" / "sensors.yaml"
    smoke = ["train.total_timesteps=512", "train.eval_every_steps=100000", "train.n_envs=2"]
    smoke += ["ppo.n_steps=256", "ppo.batch_size=128", "train.progress_bar=false"]
    folder = train(load_run_config(sensors, smoke), tmp_path / "run", argv=["test"]).run_dir
    one = ["env.observation.mode=sensors", "env.observation.history_steps=2"]
    one += ["baselines.phase=estimated"]
    wearer = load_run_config(CENTRE, one).env
    done = export_run(folder, tmp_path / "out" / "policy.onnx", "final", wearer)
    spec = json.loads(done.interface.read_text())
    assert spec["input"]["observation_mode"] == "sensors"
    assert spec["input"]["motor_angles"] == {"part": "encoder_angle_rad", "index": [0, 1, 2, 3]}
    assert spec["output"]["actuator_trained_on"]["latency_s"] == [0.005, 0.025]
    assert done.max_abs_difference <= 1e-5 and done.tables is not None
    command = _loop_command(done.interface.parent)
    policy = load_policy(folder, "final", wearer).policy
    env = ExoAssistEnv(wearer)
    obs, _ = env.reset(seed=3)
    worst = 0.0
    for _ in range(100):
        ours = command(obs)
        theirs, _ = policy.predict(obs, deterministic=True)
        worst = max(worst, float(np.max(np.abs(ours - theirs))))
        obs, _, terminated, _, _ = env.step(ours.astype(np.float32))
        if terminated:
            break
    assert worst <= 1e-5


def test_a_plain_policy_exports_without_a_base(tmp_path):
    run = load_run_config(
        ROOT / "configs" / "smoke.yaml",
        [
            "train.total_timesteps=512",
            "train.eval_every_steps=100000",
            "train.residual=false",
            "train.mirror=false",
            "train.normalize_observation=false",
        ],
    )
    folder = train(run, tmp_path / "plain", argv=["test"]).run_dir
    out = tmp_path / "plain.onnx"
    done = export_run(folder, out, "final")
    spec = json.loads(done.interface.read_text())
    assert spec["residual"] is None and done.tables is None
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plain", "plain.json", "plain.onnx"]
    assert done.max_abs_difference <= 1e-5 and done.observations > 0


def test_an_export_that_does_not_match_leaves_no_file(tmp_path, monkeypatch):
    monkeypatch.setattr(exporter, "TOLERANCE", -1.0)  # nothing passes
    out = tmp_path / "policy.onnx"
    with pytest.raises(ExportError, match="differ from the policy's"):
        export_run(SHIPPED, out, "best", load_run_config(CENTRE).env)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["runs/no_such_run", "--out", "OUT.onnx"], "not a run folder"),
        ([f"{SHIPPED}:worst", "--out", "OUT.onnx"], "must be one of"),
        ([str(SHIPPED), "--out", "OUT.txt"], "ending in .onnx"),
        ([str(SHIPPED), "--out", "OUT.onnx", "--set", "env.wearer.mass_kg=80"], "give --wearer"),
        ([str(SHIPPED), "--out", "OUT.onnx", "--wearer", "configs/nope.yaml"], "nope.yaml"),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, args, message):
    done = run_module("exo_rl.export", *(a.replace("OUT", str(tmp_path / "x")) for a in args))
    assert done.returncode == 2, done.stderr[-2000:]
    assert message in done.stderr and "Traceback" not in done.stderr
    assert list(tmp_path.iterdir()) == []


def test_an_onnx_file_changed_after_its_export_is_refused(shipped_export, tmp_path):
    for path in shipped_export.parent.iterdir():
        (tmp_path / path.name).write_bytes(path.read_bytes())
    onnx = tmp_path / shipped_export.name
    onnx.write_bytes(onnx.read_bytes() + b"\0")
    with pytest.raises(ValueError, match="sha256"):
        OnnxPolicy(tmp_path / "policy.json")
