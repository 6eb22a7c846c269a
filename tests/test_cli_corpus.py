"""A hostile user's corpus: bad configs and damaged run folders through the command lines.

Every case is what a user may type or leave behind (issue 11's list and more). Each must end
with exit status 2 and a message naming what is wrong (one line where there is one problem),
never a traceback; or, where the input is valid, behave correctly. The CLIs run in this process
(their ``main``), so that the corpus stays fast; ``test_training.py`` runs them as scripts.
"""

from __future__ import annotations

import importlib.util
import json
import shutil
import subprocess
import sys
import textwrap
import time
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

import pytest
from conftest import ROOT

SMOKE = ROOT / "configs" / "smoke.yaml"
# A run of two checkpoints (512 and 1024 steps) and one evaluation, in a few seconds.
TINY = [
    "train.total_timesteps=1024",
    "train.checkpoint_every_steps=512",
    "train.eval_every_steps=512",
]


def _cli(script: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(Path(script).stem + "_cli", ROOT / script)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


TRAIN, EVALUATE = _cli("train.py"), _cli("evaluate.py")
SIZING = importlib.import_module("exo_rl.studies.sizing.__main__")


def refused(
    capsys: pytest.CaptureFixture[str], main: Callable[[list[str]], int], argv: list[str]
) -> str:
    """Runs a CLI that must refuse its input: exit 2, no traceback; returns its message."""
    status = main(argv)
    err = capsys.readouterr().err
    assert status == 2, err
    assert "Traceback" not in err and err.strip(), err
    return err


def one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


# --- configs: refused before anything is built or written ------------------------------------

BAD_CONFIGS = {
    # name: (YAML text over the smoke config, or --set overrides, and what the message names)
    "wearer too tall for the exoskeleton": (["env.wearer.height_m=1.90"], "env.wearer.height_m"),
    "no stature fits a female with de Leva": (["env.wearer.sex=female"], "env.wearer.sex"),
    "mass of 500 kg": (["env.wearer.mass_kg=500"], "env.wearer.mass_kg: got 500"),
    "height of 7.5 m": (["env.wearer.height_m=7.5"], "env.wearer.height_m: got 7.5"),
    "massless exoskeleton links": (
        [f"env.exo.{k}=0" for k in ("thigh_link_kg", "shank_link_kg", "foot_kg")]
        + ["env.exo.hip_motor_kg=0", "env.exo.knee_motor_kg=0"],
        "env.exo.thigh_link_kg",
    ),
    "timestep of 1e-300 s": (["env.sim.timestep_s=1e-300"], "env.sim.timestep_s"),
    "a layer of a billion units": (["ppo.net_arch=[1000000000]"], "ppo.net_arch[0]"),
    "100000 envs": (["train.n_envs=100000"], "train.n_envs: got 100000"),
    "a 300-character name": ([f"name={'n' * 300}"], "at most 64 characters"),
    "motors on the impaired leg of a random side": (
        ["env.exo.actuated=impaired", "env.impairment.side=random"],
        "env.exo.actuated",
    ),
    "infinite episode": (["env.sim.episode_duration_s=.inf"], "env.sim.episode_duration_s"),
    "infinite control step": (["env.sim.control_dt_s=.inf"], "env.sim.control_dt_s"),
    "NaN reward weight": (["env.reward.weights.tracking_exp=.nan"], "tracking_exp: got nan"),
    "infinite reward weight": (["env.reward.weights.effort_l2=-.inf"], "effort_l2: got -inf"),
    "infinite hip peak": (["env.exo.hip_peak_torque_nm=.inf"], "hip_peak_torque_nm: got inf"),
    "infinite servo bandwidth": (["env.neural.natural_frequency_hz=.inf"], "natural_frequency"),
    "infinite walking speed": (["env.support.walking_speed_m_s=.inf"], "walking_speed_m_s"),
    "infinite ankle stiffness": (["env.ankle.stiffness_nm_per_rad=.inf"], "stiffness_nm_per"),
    "infinite floor friction": (["env.sim.floor_friction=.inf"], "env.sim.floor_friction"),
    "a microsecond stride": (["env.gait.stride_time_s=1e-6"], "env.gait.stride_time_s"),
    "NaN in a range": (["env.ankle.range_deg=[-20, .nan]"], "env.ankle.range_deg[1]"),
    "evaluation on the periodic evaluation's seed": (
        ["evaluation.seed=10000"],
        "the evaluations during training",
    ),
    "evaluation on a resumed session's seeds": (
        ["evaluation.seed=20002"],
        "the envs of resumed sessions",
    ),
    "seeds past numpy's range": (["train.seed=4294967295"], "train.seed"),
    "a null section": (["env.wearer=null"], "env.wearer: got null"),
    "a rollout that fills the memory": (
        ["ppo.n_steps=1048576", "train.n_envs=256", "ppo.batch_size=256"],
        "must be <=",
    ),
    "a negative budget": (["train.total_timesteps=-5"], "train.total_timesteps"),
    "a string for a number": (["ppo.learning_rate=fast"], "ppo.learning_rate: got 'fast'"),
    "true for a number": (["ppo.n_epochs=true"], "ppo.n_epochs: got true"),
    "an unknown key": (["ppo.lerning_rate=1e-4"], "did you mean 'learning_rate'"),
    "Euler at a 20 ms step": (
        ["env.sim.integrator=Euler", "env.sim.timestep_s=0.02"],
        "env.sim.timestep_s: 0.02 s with env.sim.integrator Euler cannot hold",
    ),
    "RK4 at a 20 ms step": (
        ["env.sim.integrator=RK4", "env.sim.timestep_s=0.02"],
        "env.sim.timestep_s: 0.02 s with env.sim.integrator RK4 cannot hold",
    ),
    "implicitfast at a 20 ms step": (["env.sim.timestep_s=0.02"], "cannot hold the stiffness"),
}


@pytest.mark.parametrize("case", sorted(BAD_CONFIGS))
def test_train_refuses_a_bad_config_and_writes_nothing(case, tmp_path, capsys):
    overrides, expected = BAD_CONFIGS[case]
    out = tmp_path / "run"
    sets = [arg for override in overrides for arg in ("--set", override)]
    err = refused(capsys, TRAIN.main, ["--config", str(SMOKE), "--out", str(out), *sets])
    assert expected in err
    assert not (out / "config.yaml").exists()


BAD_FILES = {
    "empty file": ("", "holds no settings"),
    "comments only": ("# name: mine\n", "holds no settings"),
    "recursive alias": ("extends: base.yaml\nppo: &p {net_arch: *p}\n", "recursive alias"),
    "alias bomb": (
        "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n"
        + "".join(
            f"{b}: &{b} [{', '.join([f'*{a}'] * 10)}]\n"
            for a, b in zip("abcde", "bcdef", strict=True)
        ),
        "expands to",
    ),
    "5000-deep nesting": ("name: " + "[" * 5000 + "]" * 5000 + "\n", "nested more than"),
    "a null section in the file": ("extends: base.yaml\nppo: null\n", "ppo: got null"),
    "a list at the top": ("- 1\n- 2\n", "the top level must be a mapping"),
    "a Python tag": ("name: !!python/object:os.system x\n", "YAML"),
    "a duplicate key": ("name: a\nname: b\n", "duplicate key"),
    "a tab in the indentation": ("ppo:\n\tn_steps: 3\n", "YAML syntax error"),
    "binary junk": ("\x00\x01\x02", "YAML"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_train_refuses_a_bad_file(case, tmp_path, capsys):
    text, expected = BAD_FILES[case]
    config = tmp_path / "configs" / "mine.yaml"
    config.parent.mkdir()
    shutil.copy(ROOT / "configs" / "base.yaml", config.parent / "base.yaml")
    config.write_text(text)
    err = refused(capsys, TRAIN.main, ["--config", str(config), "--out", str(tmp_path / "r")])
    assert expected in one_line(err) and str(config) in err


def test_an_empty_section_in_a_file_changes_nothing(tmp_path):
    from exo_rl.config.loader import load_run_config

    config = tmp_path / "mine.yaml"
    config.write_text(f"extends: {SMOKE}\nppo:\n  # n_epochs: 5\n")
    assert load_run_config(config) == load_run_config(SMOKE)


def test_train_refuses_an_out_under_a_regular_file(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    err = refused(capsys, TRAIN.main, ["--config", str(SMOKE), "--out", str(blocker / "run")])
    assert "cannot create the run folder" in one_line(err)


def test_a_missing_config_file(tmp_path, capsys):
    err = refused(capsys, TRAIN.main, ["--config", str(tmp_path / "none.yaml")])
    assert "file not found" in one_line(err)


# --- evaluate.py ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("overrides", "expected"),
    [
        (
            ["env.wearer.height_m=1.90", "env.wearer.table=winter_2009"],
            "env.wearer.height_m: got 1.9",
        ),
        (["env.wearer.sex=female"], "env.wearer.sex"),
        (["evaluation.episodes=0"], "evaluation.episodes"),
        (["env.sim.integrator=Euler", "env.sim.timestep_s=0.02"], "cannot hold"),
    ],
)
def test_evaluate_refuses_a_bad_evaluation_config(overrides, expected, tmp_path, capsys):
    sets = [arg for override in overrides for arg in ("--set", override)]
    argv = ["--config", str(SMOKE), "--no-baselines", "--baselines", "zero", *sets]
    err = refused(capsys, EVALUATE.main, [*argv, "--out", str(tmp_path / "report")])
    assert expected in one_line(err)


def test_evaluate_refuses_an_unwritable_out_before_evaluating(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    argv = ["--config", str(SMOKE), "--baselines", "zero", "--out", str(blocker / "report")]
    start = time.perf_counter()
    err = refused(capsys, EVALUATE.main, argv)
    assert "cannot write the report" in one_line(err)
    assert time.perf_counter() - start < 30.0  # refused, not evaluated first


def test_evaluate_refuses_a_missing_run(tmp_path, capsys):
    err = refused(capsys, EVALUATE.main, ["--run", str(tmp_path / "none")])
    assert "no such run folder" in one_line(err)


# --- damaged run folders -------------------------------------------------------------------


@pytest.fixture(scope="module")
def trained(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A finished tiny run (checkpoints at 512 and 1024 steps, a best and a final agent)."""
    out = tmp_path_factory.mktemp("trained") / "run"
    sets = [arg for override in TINY for arg in ("--set", override)]
    assert TRAIN.main(["--config", str(SMOKE), "--out", str(out), *sets]) == 0
    return out


@pytest.fixture
def run_copy(trained: Path, tmp_path: Path) -> Path:
    """A copy of the trained run to damage."""
    return Path(shutil.copytree(trained, tmp_path / "run"))


def resume(run: Path) -> list[str]:
    sets = [arg for override in TINY for arg in ("--set", override)]
    return ["--config", str(SMOKE), "--out", str(run), "--resume", *sets]


def truncate(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def point_latest_at(run: Path, steps: int) -> None:
    latest = {
        "steps": steps,
        "model": f"step_{steps}.zip",
        "vecnormalize": f"step_{steps}_vecnormalize.pkl",
    }
    (run / "checkpoints" / "latest.json").write_text(json.dumps(latest))


DAMAGES: dict[str, tuple[Callable[[Path], None], str]] = {
    "truncated checkpoint": (
        lambda run: truncate(run / "checkpoints" / "step_1024.zip"),
        "step_1024.zip: not a complete SB3 agent",
    ),
    "truncated statistics": (
        lambda run: truncate(run / "checkpoints" / "step_1024_vecnormalize.pkl"),
        "step_1024_vecnormalize.pkl: not complete normalisation statistics",
    ),
    "broken latest.json": (
        lambda run: (run / "checkpoints" / "latest.json").write_text('{"steps": 10'),
        "latest.json: damaged",
    ),
    "latest.json with the wrong keys": (
        lambda run: (run / "checkpoints" / "latest.json").write_text('{"step": 1024}'),
        "latest.json: damaged",
    ),
    "deleted checkpoint": (
        lambda run: (run / "checkpoints" / "step_1024.zip").unlink(),
        "step_1024.zip: missing",
    ),
    "deleted checkpoint index of a finished run": (
        lambda run: (run / "checkpoints" / "latest.json").unlink(),
        "latest.json: missing",
    ),
    "damaged evaluations log": (
        lambda run: (point_latest_at(run, 512), truncate(run / "logs" / "evaluations.npz")),
        "evaluations.npz: damaged",
    ),
}


@pytest.mark.parametrize("case", sorted(DAMAGES))
def test_resume_reports_a_damaged_folder(case, run_copy, capsys):
    damage, expected = DAMAGES[case]
    damage(run_copy)
    err = refused(capsys, TRAIN.main, resume(run_copy))
    assert expected in one_line(err)
    assert "; " in err  # ... and what to do


def test_the_remedy_names_the_complete_checkpoints(run_copy, capsys):
    truncate(run_copy / "checkpoints" / "step_1024.zip")
    err = refused(capsys, TRAIN.main, resume(run_copy))
    assert "pairs found: step_512, step_1024" in err  # step_1024's zip is there, if damaged


EVALUATE_DAMAGES: dict[str, tuple[Callable[[Path], None], str, str]] = {
    "missing latest checkpoint": (
        lambda run: (run / "checkpoints" / "step_1024.zip").unlink(),
        "latest",
        "step_1024.zip: missing",
    ),
    "no checkpoint at all": (
        lambda run: shutil.rmtree(run / "checkpoints"),
        "latest",
        "no checkpoint yet",
    ),
    "truncated best statistics": (
        lambda run: truncate(run / "best_vecnormalize.pkl"),
        "best",
        "best_vecnormalize.pkl: not complete normalisation statistics",
    ),
    "truncated best agent": (
        lambda run: truncate(run / "best_model.zip"),
        "best",
        "best_model.zip: not a complete SB3 agent",
    ),
    "best agent without its statistics": (
        lambda run: (run / "best_vecnormalize.pkl").unlink(),
        "best",
        "best_vecnormalize.pkl: missing",
    ),
    "damaged config": (
        lambda run: (run / "config.yaml").write_text("ppo: [\n"),
        "final",
        "config.yaml: not a valid run config",
    ),
}


@pytest.mark.parametrize("case", sorted(EVALUATE_DAMAGES))
def test_evaluate_reports_a_damaged_run(case, run_copy, tmp_path, capsys):
    damage, which, expected = EVALUATE_DAMAGES[case]
    damage(run_copy)
    argv = ["--config", str(SMOKE), "--run", f"{run_copy}:{which}", "--no-baselines"]
    err = refused(capsys, EVALUATE.main, [*argv, "--out", str(tmp_path / "report")])
    assert expected in err


def test_evaluate_says_when_it_falls_back_from_the_best_agent(run_copy, tmp_path, capsys):
    for name in ("best_model.zip", "best_vecnormalize.pkl"):
        (run_copy / name).unlink()
    report = tmp_path / "report"
    argv = ["--config", str(SMOKE), "--run", str(run_copy), "--no-baselines", "--out", str(report)]
    assert EVALUATE.main(argv) == 0, capsys.readouterr().err
    text = (report / "report.md").read_text()
    assert "no best agent (best_model.zip missing): the final agent was evaluated" in text
    assert "| PPO run (final) |" in text


# --- resume and the run folder's transactions ----------------------------------------------


def test_resume_of_a_finished_run_trains_nothing_and_keeps_everything(run_copy, capsys):
    before = {p.name: p.stat().st_mtime_ns for p in (run_copy / "checkpoints").iterdir()}
    progress = (run_copy / "logs" / "progress.csv").read_text()
    assert TRAIN.main(resume(run_copy)) == 0
    assert "nothing left to train" in capsys.readouterr().out
    after = {p.name: p.stat().st_mtime_ns for p in (run_copy / "checkpoints").iterdir()}
    assert after == before  # no catch-up checkpoint, nothing rewritten
    assert (run_copy / "logs" / "progress.csv").read_text() == progress


def test_resume_of_a_run_killed_after_its_last_checkpoint_finishes_it(run_copy, capsys):
    for name in ("final_model.zip", "final_vecnormalize.pkl", "training.json"):
        (run_copy / name).unlink()
    assert TRAIN.main(resume(run_copy)) == 0, capsys.readouterr().err
    assert (run_copy / "final_model.zip").exists() and (run_copy / "training.json").exists()


def test_the_training_time_counts_every_session_up_to_its_last_checkpoint(run_copy, capsys):
    finished = json.loads((run_copy / "training.json").read_text())
    assert finished["finished"] and finished["steps"] == 1024
    # A session killed after its checkpoint at 512 left the time up to it, unfinished.
    point_latest_at(run_copy, 512)
    entry = {"steps": 512, "wall_time_s": 1000.0, "finished": False}
    (run_copy / "training.json").write_text(json.dumps(entry))
    assert TRAIN.main(resume(run_copy)) == 0, capsys.readouterr().err
    resumed = json.loads((run_copy / "training.json").read_text())
    assert resumed["finished"] and resumed["steps"] == 1024
    assert 1000.0 < resumed["wall_time_s"] < 1000.0 + 600.0


def test_a_damaged_training_time_is_reported(run_copy, tmp_path, capsys):
    (run_copy / "training.json").write_text("{")
    argv = ["--config", str(SMOKE), "--run", str(run_copy), "--no-baselines"]
    err = refused(capsys, EVALUATE.main, [*argv, "--out", str(tmp_path / "report")])
    assert "training.json: damaged" in one_line(err) and "delete it" in err


def test_resume_appends_to_the_logs_and_writes_no_catch_up_checkpoint(run_copy, capsys):
    point_latest_at(run_copy, 512)
    progress = (run_copy / "logs" / "progress.csv").read_text().splitlines()
    monitor = (run_copy / "monitor" / "env_0.monitor.csv").read_text().splitlines()
    evaluations_before = _evaluation_steps(run_copy)
    assert TRAIN.main(resume(run_copy)) == 0, capsys.readouterr().err
    after = (run_copy / "logs" / "progress.csv").read_text().splitlines()
    assert after[: len(progress)] == progress and len(after) > len(progress)
    assert after.count(after[0]) == 1  # one header
    monitor_after = (run_copy / "monitor" / "env_0.monitor.csv").read_text().splitlines()
    assert monitor_after[: len(monitor)] == monitor and len(monitor_after) > len(monitor)
    steps = sorted(p.name for p in (run_copy / "checkpoints").glob("step_*.zip"))
    assert steps == ["step_1024.zip", "step_512.zip"]
    assert _evaluation_steps(run_copy) == [*evaluations_before, 1024]


def _evaluation_steps(run: Path) -> list[int]:
    import numpy as np

    with np.load(run / "logs" / "evaluations.npz") as saved:
        return [int(t) for t in saved["timesteps"]]


def test_a_partial_last_log_line_is_dropped_before_appending(run_copy, capsys):
    point_latest_at(run_copy, 512)
    progress = run_copy / "logs" / "progress.csv"
    complete = progress.read_text()
    progress.write_text(complete + "0.1,0.2,0.")  # killed mid-line
    assert TRAIN.main(resume(run_copy)) == 0, capsys.readouterr().err
    lines = progress.read_text().splitlines()
    assert lines[: len(complete.splitlines())] == complete.splitlines()
    width = len(lines[0].split(","))
    assert all(len(line.split(",")) == width for line in lines)


def test_a_start_that_left_no_checkpoint_does_not_block_a_retry(trained, tmp_path, capsys):
    # What a start killed before its first checkpoint leaves: a config, logs, no checkpoint.
    run = tmp_path / "run"
    (run / "checkpoints").mkdir(parents=True)
    shutil.copytree(trained / "logs", run / "logs")
    for name in ("versions.json", "config.yaml"):  # the order a start writes them in
        shutil.copy(trained / name, run / name)
    sets = [arg for override in TINY for arg in ("--set", override)]
    assert TRAIN.main(["--config", str(SMOKE), "--out", str(run), *sets]) == 0
    assert (run / "final_model.zip").exists()
    assert "resume:" not in (run / "command.txt").read_text()
    assert len((run / "monitor" / "env_0.monitor.csv").read_text().splitlines()) > 2
    assert len(list((run / "logs").glob("events.out.tfevents.*"))) == 1  # the old one removed


def test_a_fresh_start_into_a_finished_run_is_refused(run_copy, capsys):
    sets = [arg for override in TINY for arg in ("--set", override)]
    err = refused(capsys, TRAIN.main, ["--config", str(SMOKE), "--out", str(run_copy), *sets])
    assert "already holds a run; use --resume" in one_line(err)


def test_resume_with_another_config_is_refused(run_copy, capsys):
    err = refused(capsys, TRAIN.main, [*resume(run_copy), "--set", "ppo.n_epochs=3"])
    assert "the config differs" in one_line(err)


def test_a_resume_without_an_index_but_with_checkpoints_is_refused_not_restarted(run_copy, capsys):
    for name in ("checkpoints/latest.json", "final_model.zip", "final_vecnormalize.pkl"):
        (run_copy / name).unlink()
    before = (run_copy / "checkpoints" / "step_1024.zip").read_bytes()
    err = refused(capsys, TRAIN.main, resume(run_copy))
    assert "latest.json: missing, while the folder holds checkpoints" in one_line(err)
    assert "pairs found: step_512, step_1024" in err
    assert (run_copy / "checkpoints" / "step_1024.zip").read_bytes() == before
    sets = [arg for override in TINY for arg in ("--set", override)]
    err = refused(capsys, TRAIN.main, ["--config", str(SMOKE), "--out", str(run_copy), *sets])
    assert "already holds a run" in err


def test_a_folder_with_a_config_no_training_wrote_is_not_taken_over(tmp_path, capsys):
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "config.yaml").write_text(f"extends: {SMOKE}\n# my notes\n")
    err = refused(
        capsys, TRAIN.main, ["--config", str(folder / "config.yaml"), "--out", str(folder)]
    )
    assert "that no training wrote" in one_line(err)
    assert (folder / "config.yaml").read_text().endswith("# my notes\n")


def test_resume_compares_configs_not_their_text(run_copy, capsys):
    config = run_copy / "config.yaml"
    config.write_text("# a note\n" + config.read_text().replace("  use_sde: false\n", ""))
    assert TRAIN.main(resume(run_copy)) == 0, capsys.readouterr().err  # same config
    config.write_text(config.read_text().replace("n_epochs: 2", "n_epochs: 3"))
    err = refused(capsys, TRAIN.main, resume(run_copy))
    assert "differs from the run's config.yaml in ppo.n_epochs" in one_line(err)


def test_resume_refuses_a_checkpoint_the_config_no_longer_describes(run_copy, capsys):
    point_latest_at(run_copy, 512)
    for edit, expected in (
        (("net_arch: [128, 128]", "net_arch: [32]"), "ppo.net_arch [128, 128], the config [32]"),
        (("lookahead_s: [0.05, 0.1, 0.2]", "lookahead_s: [0.05]"), "the observation's shape"),
    ):
        config = run_copy / "config.yaml"
        text = config.read_text()
        config.write_text(text.replace(*edit))
        argv = ["--config", str(config), "--out", str(run_copy), "--resume"]
        err = refused(capsys, TRAIN.main, argv)
        assert expected in one_line(err) and "another config" in err
        config.write_text(text)


def test_an_unreadable_agent_is_not_called_damaged(run_copy, tmp_path, capsys):
    (run_copy / "best_model.zip").unlink()
    (run_copy / "best_model.zip").mkdir()  # what a permission problem looks like, as root too
    argv = ["--config", str(SMOKE), "--run", str(run_copy), "--no-baselines"]
    err = refused(capsys, EVALUATE.main, [*argv, "--out", str(tmp_path / "report")])
    assert "best_model.zip: cannot be read" in one_line(err)


def test_evaluate_refuses_the_trained_runs_own_training_seeds(run_copy, tmp_path, capsys):
    # The evaluation config's own train section says 5000; the run trained on seeds 0 and 1.
    argv = ["--config", str(SMOKE), "--set", "train.seed=5000", "--seed", "0", "--episodes", "2"]
    argv += ["--run", str(run_copy), "--no-baselines", "--out", str(tmp_path / "report")]
    err = refused(capsys, EVALUATE.main, argv)
    assert "overlap the seeds of the training envs, 0..1" in one_line(err)


def test_evaluate_tells_two_runs_of_one_name_apart(run_copy, tmp_path, capsys):
    other = Path(shutil.copytree(run_copy, tmp_path / "other" / "run"))
    report = tmp_path / "report"
    argv = ["--config", str(SMOKE), "--run", str(run_copy), "--run", str(other)]
    assert EVALUATE.main([*argv, "--no-baselines", "--out", str(report)]) == 0
    assert "evaluated 2 policies" in capsys.readouterr().out
    err = refused(capsys, EVALUATE.main, [*argv[:4], "--run", str(run_copy), "--out", str(report)])
    assert "given twice" in one_line(err)


def test_evaluate_refuses_a_folder_that_is_not_a_run(tmp_path, capsys):
    err = refused(capsys, EVALUATE.main, ["--run", str(tmp_path)])
    assert "not a run folder (config.yaml missing)" in one_line(err)


HOLD = textwrap.dedent(
    """
    import sys, time
    from exo_rl.training.lock import RunLock
    with RunLock(sys.argv[1], "python train.py --out held"):
        print("held", flush=True)
        time.sleep(60)
    """
)


def test_a_second_writer_is_refused_with_the_holders_name(run_copy, capsys):
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(run_copy)], stdout=subprocess.PIPE, text=True
    )
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "held"
        for argv in (resume(run_copy), ["--config", str(SMOKE), "--out", str(run_copy)]):
            err = refused(capsys, TRAIN.main, argv)
            assert "in use by another training session" in one_line(err)
            assert f"process {holder.pid}" in err and "python train.py --out held" in err
    finally:
        holder.kill()
        holder.wait()
    # The lock dies with its holder: the next session goes ahead.
    assert TRAIN.main(resume(run_copy)) == 0


# --- motor sizing --------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("overrides", "expected"),
    [
        (["sizing.statures=1"], "sizing.statures"),
        (["sizing.bmi_kg_m2=[.nan]"], "sizing.bmi_kg_m2[0]"),
        (["env.wearer.sex=female"], "env.wearer"),
    ],
)
def test_sizing_refuses_bad_input(overrides, expected, tmp_path, capsys):
    sets = [arg for override in overrides for arg in ("--set", override)]
    argv = ["--config", str(SMOKE), "--out", str(tmp_path / "s"), "--no-progress", *sets]
    err = refused(capsys, SIZING.main, argv)
    assert expected in one_line(err)


def test_sizing_refuses_an_unwritable_out_before_computing(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    argv = ["--config", str(SMOKE), "--out", str(blocker / "s"), "--no-progress"]
    assert "cannot write the report" in one_line(refused(capsys, SIZING.main, argv))


def test_sizing_refuses_a_step_the_policys_walk_cannot_take(run_copy, tmp_path, capsys):
    argv = ["--config", str(SMOKE), "--run", str(run_copy), "--out", str(tmp_path / "s")]
    argv += ["--set", "env.sim.integrator=RK4", "--set", "env.sim.timestep_s=0.02"]
    assert "cannot hold" in one_line(refused(capsys, SIZING.main, [*argv, "--no-progress"]))


def test_sizing_refuses_a_damaged_run(run_copy, tmp_path, capsys):
    truncate(run_copy / "best_model.zip")
    argv = ["--config", str(SMOKE), "--run", str(run_copy), "--out", str(tmp_path / "s")]
    err = refused(capsys, SIZING.main, [*argv, "--no-progress"])
    assert "best_model.zip: not a complete SB3 agent" in one_line(err)
