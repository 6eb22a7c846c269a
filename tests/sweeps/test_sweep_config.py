"""Sweep configs: what loads, and every bad one refused with exit 2 and a line naming the key."""

from __future__ import annotations

import importlib.util
import math
import textwrap
from pathlib import Path

import optuna
import pytest
from conftest import ROOT

from exo_rl.config.loader import ConfigError, load_run_config
from exo_rl.sweeps.config import load_sweep
from exo_rl.sweeps.objective import episode_value, mean_value, metric_keys
from exo_rl.sweeps.study import StudyError, make_pruner, open_storage, open_study, worker_seed

SWEEPS = ROOT / "configs" / "sweeps"
SMOKE = SWEEPS / "smoke.yaml"


def _sweep_cli():
    spec = importlib.util.spec_from_file_location("sweep_cli", ROOT / "sweep.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


SWEEP = _sweep_cli()


def _write(tmp_path: Path, body: str) -> Path:
    """A sweep config in tmp_path/configs/sweeps/, its base the repository's smoke config."""
    folder = tmp_path / "configs" / "sweeps"
    folder.mkdir(parents=True)
    path = folder / "mine.yaml"
    head = f"name: mine\nbase:\n  config: {ROOT / 'configs' / 'smoke.yaml'}\n"
    path.write_text(head + textwrap.dedent(body))
    return path


SPACE = "space:\n  ppo.learning_rate: {type: float, low: 1.0e-4, high: 1.0e-3, log: true}\n"

BAD = {
    "an unknown dotted key": (
        "space:\n  ppo.learnin_rate: {type: float, low: 0.1, high: 0.2}\n",
        "space.ppo.learnin_rate: ppo.learnin_rate: unknown key; did you mean 'learning_rate'?",
    ),
    "an unknown section": (
        "space:\n  ppx.learning_rate: {type: float, low: 0.1, high: 0.2}\n",
        "space.ppx.learning_rate: ppx: unknown key; did you mean 'ppo'?",
    ),
    "a value the run config refuses": (
        "space:\n  ppo.learning_rate: {type: float, low: 0.1, high: 2.0}\n",
        "space.ppo.learning_rate: ppo.learning_rate: got 2.0; expected a number <= 1.0",
    ),
    "an empty range": (
        "space:\n  ppo.learning_rate: {type: float, low: 1.0e-3, high: 1.0e-4}\n",
        "space.ppo.learning_rate: high must be > low (got low 0.001, high 0.0001)",
    ),
    "a log range through zero": (
        "space:\n  ppo.ent_coef: {type: float, low: 0.0, high: 0.01, log: true}\n",
        "space.ppo.ent_coef: low must be > 0 with log: true, got 0",
    ),
    "an int range with a fraction": (
        "space:\n  ppo.n_epochs: {type: int, low: 2.5, high: 10}\n",
        "space.ppo.n_epochs: low must be a whole number",
    ),
    "no choices": (
        "space:\n  ppo.activation: {type: categorical, choices: []}\n",
        "space.ppo.activation: choices must list at least one value",
    ),
    "an unknown parameter type": (
        "space:\n  ppo.n_epochs: {type: integer, low: 2, high: 10}\n",
        "space.ppo.n_epochs.type: got 'integer'; expected one of 'float', 'int' or 'categorical'",
    ),
    "an objective that is not a metric": (
        SPACE + "objective:\n  metrics: {legs.impaired.knee.tracking_rms_deg: 1.0}\n",
        "objective.metrics: 'legs.impaired.knee.tracking_rms_deg' is not a metric of the "
        "evaluation; did you mean 'legs.impaired.knee.tracking_rmse_deg'?",
    ),
    "a constraint that is not a metric": (
        SPACE + "constraints: {exo.time_over_limit: 0.0}\n",
        "constraints: 'exo.time_over_limit' is not a metric of the evaluation",
    ),
    "a grid over a float range": (
        SPACE + "sampler: {type: grid}\n",
        "sampler.type: 'grid' needs every parameter categorical",
    ),
    "validation on the held-out seeds": (
        SPACE + "validation: {seed: 1000}\n",
        "validation.seed: episodes 1000..1003 overlap the base config's held-out evaluation "
        "seeds 1000..1000",
    ),
    "validation on the training seeds": (
        SPACE + "validation: {seed: 0}\n",
        "validation: the trials' run config refuses it: evaluation: seeds 0..3 "
        "(evaluation.seed, evaluation.episodes) overlap the seeds of the training envs",
    ),
    "a baseline objective for a trained trial": (
        SPACE + "objective: {policy: lagrange_pd}\n",
        "objective.policy: trial 'train' scores the trained policy",
    ),
    "a pruner for evaluations only": (
        "trial: evaluate\nobjective: {policy: lagrange_pd}\npruner: {type: median}\n"
        "space:\n  baselines.pd.hip_kp_nm_per_rad: {type: float, low: 0, high: 300}\n",
        "pruner.type: trial 'evaluate' has no evaluations during training",
    ),
    "an unknown key of the sweep": (SPACE + "trails: 5\n", "trails: unknown key; did you mean"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_a_bad_sweep_config_exits_2_naming_it(case, tmp_path, capsys):
    body, expected = BAD[case]
    path = _write(tmp_path, body)
    status = SWEEP.main(["--config", str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert status == 2, err
    assert "Traceback" not in err
    assert str(path) in err and expected in err, err
    assert not (tmp_path / "out" / "study.db").exists()


def test_a_missing_base_config_is_named(tmp_path, capsys):
    path = tmp_path / "mine.yaml"
    path.write_text("name: mine\nbase: {config: nowhere.yaml}\n" + SPACE)
    assert SWEEP.main(["--config", str(path), "--out", str(tmp_path / "out")]) == 2
    assert "base.config: 'nowhere.yaml': file not found" in capsys.readouterr().err


def test_a_bad_storage_url_exits_2_naming_it(tmp_path, capsys):
    argv = ["--config", str(SMOKE), "--out", str(tmp_path), "--storage", "nosuchdb://x/y"]
    assert SWEEP.main(argv) == 2
    err = capsys.readouterr().err
    assert "--storage nosuchdb://x/y: cannot open it" in err and "Traceback" not in err


@pytest.mark.parametrize("name", sorted(p.name for p in SWEEPS.glob("*.yaml")))
def test_every_shipped_sweep_config_loads(name):
    sweep = load_sweep(SWEEPS / name)
    assert sweep.config.space
    run = sweep.trial_run({})
    assert run.evaluation.seed == sweep.config.validation.seed


def test_a_trial_s_run_config_has_its_parameters_and_the_best_the_held_out_seeds():
    sweep = load_sweep(SMOKE)
    params = {"ppo.learning_rate": 2.5e-4, "ppo.net_arch": "[64, 64]"}
    trial = sweep.trial_run(params)
    assert trial.ppo.learning_rate == 2.5e-4 and trial.ppo.net_arch == (64, 64)
    assert trial.evaluation.seed == 500 and trial.evaluation.episodes == 2
    best = sweep.best_run(params)
    held_out = load_run_config(ROOT / "configs" / "smoke.yaml")
    assert best.evaluation == held_out.evaluation
    assert best.model_copy(update={"ppo": held_out.ppo}) == held_out


def test_sweep_overrides_reach_the_base_run_config():
    sweep = load_sweep(SMOKE, ("trials=7",), ("train.total_timesteps=1024",))
    assert sweep.config.trials == 7 and sweep.base.train.total_timesteps == 1024
    with pytest.raises(ConfigError, match=r"train\.total_timestep: unknown key"):
        load_sweep(SMOKE, (), ("train.total_timestep=1024",))


def test_the_metric_schema_is_the_evaluation_s():
    keys = metric_keys()
    for key in (
        "legs.left.knee.tracking_rmse_deg",
        "legs.impaired.knee.tracking_rmse_deg",
        "legs.healthy.hip.tracking_rmse_deg",
        "legs.impaired.hip.rmse_vs_healthy_deg",
        "legs.impaired.knee.peak_torque_nm.swing",
        "exo.fraction_over_limit_any",
        "exo.positive_power_w",
        "episode.fell",
        "episode.return",
        "episode.reward_terms.design_limit_l1",
    ):
        assert key in keys, key
    assert "legs.healthy.hip.rmse_vs_healthy_deg" not in keys  # the impaired leg's only
    assert "episode.seed" not in keys and "episode.failure" not in keys  # not numbers


def test_a_role_reads_each_episode_s_own_leg():
    left = {"episode": {"impaired_side": "left", "fell": True}, "legs": {"left": {"x": 1.0}}}
    right = {"episode": {"impaired_side": "right", "fell": False}, "legs": {"right": {"x": 3.0}}}
    assert episode_value(left, "legs.impaired.x") == 1.0
    assert episode_value(right, "legs.impaired.x") == 3.0
    assert math.isnan(episode_value(right, "legs.healthy.x"))
    assert mean_value([left, right], "legs.impaired.x") == 2.0
    assert mean_value([left, right], "episode.fell") == 0.5
    assert math.isnan(mean_value([left, right], "legs.healthy.x"))


@pytest.mark.parametrize(
    ("pruner", "expected"),
    [
        ("{type: none}", optuna.pruners.NopPruner),
        ("{type: median, n_startup_trials: 2}", optuna.pruners.MedianPruner),
        ("{type: successive_halving, min_resource: 1024}", optuna.pruners.SuccessiveHalvingPruner),
    ],
)
def test_the_pruner_is_the_config_s(pruner, expected, tmp_path):
    path = _write(tmp_path, SPACE + f"pruner: {pruner}\n")
    sweep = load_sweep(path)
    assert isinstance(make_pruner(sweep.config), expected)


def test_a_worker_alone_keeps_its_seed_and_others_get_their_own():
    assert worker_seed(7, 0, 0, other_machines=False) == 7  # a new study's only worker
    assert worker_seed(None, 1, 5, other_machines=True) is None
    seeds = {
        worker_seed(7, 1, 0, other_machines=False),  # the command's second worker
        worker_seed(7, 0, 4, other_machines=False),  # a resumed study: new parameters
        worker_seed(7, 0, 0, other_machines=True),  # another machine may run index 0 too
    }
    assert len(seeds) == 3 and 7 not in seeds
    assert worker_seed(7, 1, 4, other_machines=False) == worker_seed(7, 1, 4, False)


def test_a_base_that_changes_only_what_the_space_sets_is_the_same_study(tmp_path):
    """configs/base.yaml's PD gains changed after the baselines study: it still opens."""
    path = SWEEPS / "baselines.yaml"
    storage = open_storage(f"sqlite:///{tmp_path / 'study.db'}", load_sweep(path).config.heartbeat)
    open_study(load_sweep(path), storage, "b")
    gains = ("baselines.pd.hip_kp_nm_per_rad=1.0", "baselines.pd.knee_kd_nm_s_per_rad=2.0")
    open_study(load_sweep(path, (), gains), storage, "b")
    with pytest.raises(StudyError, match="made by another sweep config"):
        open_study(load_sweep(path, (), ("evaluation.episodes=3",)), storage, "b")
