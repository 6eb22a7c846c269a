"""The run configuration files, their loader (extends, overrides, errors), dump and CLI."""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import Any

import pytest
import yaml
from conftest import run_module

from exo_rl.config.__main__ import main
from exo_rl.config.draw import drawn_keys
from exo_rl.config.loader import ConfigError, dump_run_config, load_run_config
from exo_rl.config.run import RunConfig

CONFIG_DIR = Path(__file__).resolve().parents[2] / "configs"
CONFIG_FILES = sorted(CONFIG_DIR.glob("*.yaml"))


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(textwrap.dedent(text))
    return path


def load_text(tmp_path: Path, text: str, overrides: tuple[str, ...] = ()) -> RunConfig:
    return load_run_config(write(tmp_path, "run.yaml", text), overrides)


def error_of(tmp_path: Path, text: str, overrides: tuple[str, ...] = ()) -> str:
    with pytest.raises(ConfigError) as caught:
        load_text(tmp_path, text, overrides)
    message = str(caught.value)
    # pydantic's own wording and tracebacks never reach the user.
    assert "Input should be" not in message and "validation error" not in message
    return message


def key_paths(data: Any, prefix: tuple[str, ...] = ()) -> set[tuple[str, ...]]:
    if not isinstance(data, dict) or not data:
        return {prefix}
    return set().union(*(key_paths(v, (*prefix, str(k))) for k, v in data.items()))


# --- the files in configs/ -----------------------------------------------------------------


def test_the_specialist_is_the_defaults_in_code():
    specialist = load_run_config(CONFIG_DIR / "specialist.yaml")
    assert specialist == RunConfig(name="specialist")


def test_base_is_the_generalist():
    """base.yaml draws the wearer, impairment, support and stride per episode."""
    keys = set(drawn_keys(load_run_config(CONFIG_DIR / "base.yaml").env))
    assert {
        "wearer.height_m",
        "wearer.mass_kg",
        "wearer.table",
        "support.mode",
        "support.body_weight_support",
        "gait.stride_time_s",
        "impairment.side",
        "impairment.hip.strength",
        "impairment.knee.spasticity_nm_s_per_rad",
    } <= keys
    assert drawn_keys(RunConfig().env) == ()


def test_base_holds_every_key():
    written = yaml.safe_load((CONFIG_DIR / "base.yaml").read_text())
    assert key_paths(written) == key_paths(RunConfig().model_dump())


@pytest.mark.parametrize("path", CONFIG_FILES, ids=[p.name for p in CONFIG_FILES])
def test_every_config_file_loads(path: Path):
    config = load_run_config(path)
    assert config.name == ("default" if path.stem == "base" else path.stem)


def test_variants_set_what_their_names_say():
    healthy = load_run_config(CONFIG_DIR / "healthy.yaml").env.impairment
    for joint in (healthy.hip, healthy.knee, healthy.ankle):
        assert joint.strength == (1.0, 1.0) and joint.spasticity_nm_s_per_rad == (0.0, 0.0)

    mild = load_run_config(CONFIG_DIR / "hemiparesis_left_mild.yaml").env.impairment
    severe = load_run_config(CONFIG_DIR / "hemiparesis_left_severe.yaml").env.impairment
    moderate = load_run_config(CONFIG_DIR / "hemiparesis_right_moderate.yaml").env.impairment
    assert (mild.side, severe.side, moderate.side) == ("left", "left", "right")
    for joint in ("hip", "knee", "ankle"):
        weak = [getattr(i, joint).strength for i in (mild, moderate, severe)]
        assert weak == sorted(weak, reverse=True), joint  # weaker with severity
    assert severe.knee.spasticity_nm_s_per_rad[0] > mild.knee.spasticity_nm_s_per_rad[1]

    assert load_run_config(CONFIG_DIR / "bws_40.yaml").env.support.body_weight_support == 0.4
    assert load_run_config(CONFIG_DIR / "suspended.yaml").env.support.mode == "suspended"


def test_smoke_config_is_tiny():
    smoke = load_run_config(CONFIG_DIR / "smoke.yaml")
    assert smoke.train.total_timesteps == 2048 and smoke.train.n_envs == 2
    assert smoke.rollout_steps == 512 and smoke.rollout_steps % smoke.ppo.batch_size == 0
    assert smoke.evaluation.episodes == 1 and smoke.env.sim.episode_duration_s == 2.0
    assert smoke.train.progress_bar is False


# --- extends -------------------------------------------------------------------------------


def test_extends_merges_mappings_key_by_key_and_replaces_other_values(tmp_path: Path):
    write(
        tmp_path,
        "common/grand.yaml",
        """
        ppo: {n_epochs: 3, net_arch: [64, 64, 64]}
        train: {seed: 7}
        """,
    )
    write(
        tmp_path,
        "common/parent.yaml",
        """
        extends: grand.yaml
        ppo: {learning_rate: 1.0e-3, n_steps: 512}
        env: {support: {mode: overground}}
        """,
    )
    config = load_text(
        tmp_path,
        """
        extends: common/parent.yaml
        ppo: {learning_rate: 5e-4, net_arch: [32]}
        env: {support: {body_weight_support: 0.5}}
        """,
    )
    assert config.ppo.learning_rate == 5e-4  # child over parent
    assert config.ppo.n_steps == 512 and config.ppo.n_epochs == 3  # kept from below
    assert config.ppo.net_arch == (32,)  # lists replace, never merge
    assert config.train.seed == 7
    assert config.env.support.mode == "overground"
    assert config.env.support.body_weight_support == 0.5


def test_an_empty_section_changes_nothing(tmp_path: Path):
    write(tmp_path, "parent.yaml", "ppo: {n_epochs: 3}\n")
    config = load_text(tmp_path, "extends: parent.yaml\nppo:\n  # n_epochs: 5\n")
    assert config.ppo.n_epochs == 3


@pytest.mark.parametrize("text", ["", "# only a comment\n"])
def test_an_empty_file_is_refused(tmp_path: Path, text: str):
    # A file holding nothing is a mistake more often than a wish for every default.
    with pytest.raises(ConfigError, match="holds no settings"):
        load_text(tmp_path, text)


def test_a_file_with_only_a_name_is_the_defaults(tmp_path: Path):
    assert load_text(tmp_path, "name: default\n") == RunConfig()


# --- coercion and overrides ----------------------------------------------------------------


def test_pyyaml_strings_become_numbers(tmp_path: Path):
    # PyYAML reads 1e6 and 3e-4 (no dot) as strings.
    config = load_text(
        tmp_path,
        """
        ppo: {learning_rate: 3e-4, n_steps: "2048"}
        train: {total_timesteps: 1e6, checkpoint_every_steps: 5.0e+4, eval_every_steps: 2e4}
        """,
    )
    assert config.ppo.learning_rate == 3e-4
    assert config.ppo.n_steps == 2048
    assert config.train.total_timesteps == 1_000_000
    assert isinstance(config.train.total_timesteps, int)
    assert config.train.checkpoint_every_steps == 50_000
    assert config.train.eval_every_steps == 20_000


def test_overrides(tmp_path: Path):
    config = load_text(
        tmp_path,
        "ppo: {learning_rate: 1e-3}\n",
        (
            "ppo.learning_rate=1e-4",
            "train.total_timesteps=1e6",
            "train.progress_bar=false",
            "ppo.net_arch=[64, 64]",
            "env.support.mode=suspended",
            "ppo.target_kl=0.02",
            "name = tuned",
        ),
    )
    assert config.ppo.learning_rate == 1e-4
    assert config.train.total_timesteps == 1_000_000
    assert config.train.progress_bar is False
    assert config.ppo.net_arch == (64, 64)
    assert config.env.support.mode == "suspended"
    assert config.env.support.body_weight_support == 0.3  # the rest of the section stays
    assert config.ppo.target_kl == 0.02
    assert config.name == "tuned"


def test_later_overrides_win_and_mappings_merge(tmp_path: Path):
    config = load_text(
        tmp_path,
        "name: run\n",
        ("train.seed=1", "train.seed=2", "env.support={mode: overground}"),
    )
    assert config.train.seed == 2
    assert config.env.support.mode == "overground"
    assert config.env.support.body_weight_support == 0.3


# --- rejected configurations ---------------------------------------------------------------


def test_unknown_key_suggests_the_right_one_and_lists_the_section(tmp_path: Path):
    message = error_of(tmp_path, "ppo: {learning_rat: 1e-4}\n")
    assert message.startswith(f"{tmp_path / 'run.yaml'}: ppo.learning_rat: unknown key")
    assert "did you mean 'learning_rate'?" in message
    assert "Valid keys of ppo: learning_rate, n_steps, batch_size," in message


def test_unknown_section_and_nested_env_key(tmp_path: Path):
    message = error_of(tmp_path, "pp: {n_steps: 1}\nenv: {support: {mdoe: suspended}}\n")
    assert "2 problems" in message
    assert "\n  pp: unknown key; did you mean 'ppo'? Valid keys of the top level: extends," in (
        message
    )
    assert "\n  env.support.mdoe: unknown key; did you mean 'mode'?" in message


def test_unknown_key_without_a_close_match_still_lists_the_valid_keys(tmp_path: Path):
    message = error_of(tmp_path, "baselines: {lagrange: {zzzz: 1}}\n")
    assert "baselines.lagrange.zzzz: unknown key. Valid keys of baselines.lagrange: equations," in (
        message
    )


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("ppo: {learning_rate: abc}", "ppo.learning_rate: got 'abc'; expected a number"),
        ("train: {n_envs: 1.5}", "train.n_envs: got 1.5; expected a whole number"),
        ('train: {n_envs: "1.5"}', "train.n_envs: got 1.5; expected a whole number"),
        ("train: {n_envs: eight}", "train.n_envs: got 'eight'; expected an integer"),
        ("train: {n_envs: true}", "train.n_envs: got true; expected an integer"),
        ("ppo: {gamma: yes}", "ppo.gamma: got true; expected a number"),
        ("train: {progress_bar: maybe}", "train.progress_bar: got 'maybe'; expected true or false"),
        ("ppo: {activation: elu}", "ppo.activation: got 'elu'; expected one of 'tanh' or 'relu'"),
        ("ppo: {net_arch: []}", "ppo.net_arch: got []; expected at least 1 item(s)"),
        ("ppo: {net_arch: [64, 0]}", "ppo.net_arch[1]: got 0; expected a number >= 1"),
        ("ppo: {learning_rate: .nan}", "ppo.learning_rate: got nan; expected a finite number"),
        ("ppo: 3", "ppo: got 3; expected a mapping of keys (a section"),
        (
            "env: {support: {body_weight_support: 1.2}}",
            "env.support.body_weight_support: got 1.2; expected a number in [0.0, 1.0], or a range",
        ),
        ("train: {eval_every_steps: 0}", "train.eval_every_steps: got 0; expected a number >= 1"),
        (
            "train: {checkpoint_every_steps: -5}",
            "train.checkpoint_every_steps: got -5; expected a number >= 1",
        ),
        (
            "evaluation: {baselines: [zero, pid]}",
            "evaluation.baselines[1]: got 'pid'; expected one",
        ),
        ("name: my run", "name: got 'my run'; expected a string matching"),
    ],
)
def test_bad_values_name_key_value_and_expectation(tmp_path: Path, text: str, expected: str):
    assert f"run.yaml: {expected}" in error_of(tmp_path, text)


def test_batch_size_must_divide_the_rollout(tmp_path: Path):
    message = error_of(tmp_path, "ppo: {batch_size: 100}\n")
    assert message.endswith(
        "run.yaml: ppo.batch_size (100) must divide ppo.n_steps * train.n_envs "
        "(1024 * 8 = 8192) so that every minibatch is full"
    )


def test_rollout_must_hold_more_than_one_step(tmp_path: Path):
    message = error_of(tmp_path, "ppo: {n_steps: 1, batch_size: 2}\ntrain: {n_envs: 1}\n")
    assert "ppo.n_steps * train.n_envs (1 * 1 = 1) must be > 1" in message


def test_control_step_must_be_a_multiple_of_the_timestep(tmp_path: Path):
    message = error_of(tmp_path, "env: {sim: {control_dt_s: 0.003}}\n")
    assert "env.sim.control_dt_s (0.003) must be a whole multiple of env.sim.timestep_s" in message


def test_evaluation_rules(tmp_path: Path):
    message = error_of(
        tmp_path, "evaluation: {seed: 5, episode_duration_s: 1.01, baselines: [zero, zero]}\n"
    )
    assert "run.yaml: evaluation.baselines lists zero more than once" in message
    message = error_of(tmp_path, "evaluation: {seed: 5, episode_duration_s: 1.01}\n")
    assert "2 problems" in message
    assert "evaluation.episode_duration_s (1.01) must be a whole multiple of" in message
    assert "evaluation seeds 5..12 (evaluation.seed, evaluation.episodes) overlap" in message


def test_several_problems_are_reported_together(tmp_path: Path):
    message = error_of(
        tmp_path,
        """
        ppo: {learning_rate: abc, n_epochs: 0}
        train: {vec_env: processes}
        """,
    )
    lines = message.splitlines()
    assert lines[0] == f"{tmp_path / 'run.yaml'}: 3 problems"
    assert lines[1].startswith("  ppo.learning_rate: got 'abc'")
    assert lines[2].startswith("  ppo.n_epochs: got 0")
    assert lines[3].startswith("  train.vec_env: got 'processes'")


def test_a_problem_from_an_extended_file_or_override_says_where_it_came_from(tmp_path: Path):
    parent = write(tmp_path, "parent.yaml", "ppo: {n_epochs: 0}\n")
    message = error_of(tmp_path, "extends: parent.yaml\n", ("ppo.gamma=2",))
    assert f"ppo.n_epochs: got 0; expected a number >= 1 (from {parent})" in message
    assert "ppo.gamma: got 2; expected a number <= 1.0 (from --set ppo.gamma=2)" in message


def test_a_child_value_hides_the_parents_source(tmp_path: Path):
    write(tmp_path, "parent.yaml", "ppo: {n_epochs: 3}\n")
    message = error_of(tmp_path, "extends: parent.yaml\nppo: {n_epochs: 0}\n")
    assert message.endswith("ppo.n_epochs: got 0; expected a number >= 1")


def test_missing_file(tmp_path: Path):
    with pytest.raises(ConfigError, match=r"nope\.yaml: file not found"):
        load_run_config(tmp_path / "nope.yaml")


def test_missing_extends_file(tmp_path: Path):
    message = error_of(tmp_path, "extends: gone.yaml\n")
    assert message == (
        f"{tmp_path / 'run.yaml'}: extends: 'gone.yaml': file not found ({tmp_path / 'gone.yaml'})"
    )


def test_extends_cycle(tmp_path: Path):
    a, b = (
        write(tmp_path, "a.yaml", "extends: b.yaml\n"),
        write(tmp_path, "b.yaml", "extends: a.yaml\n"),
    )
    with pytest.raises(ConfigError) as caught:
        load_run_config(a)
    cycle = " -> ".join(str(p.resolve()) for p in (a, b, a))
    assert str(caught.value) == f"{b}: extends: 'a.yaml' makes a cycle: {cycle}"


def test_a_file_extending_itself(tmp_path: Path):
    assert "extends: 'run.yaml' makes a cycle" in error_of(tmp_path, "extends: run.yaml\n")


def test_extends_must_be_a_file_name(tmp_path: Path):
    assert "extends: got [1, 2]; expected a file name" in error_of(tmp_path, "extends: [1, 2]\n")


@pytest.mark.parametrize(
    ("override", "expected"),
    [
        ("ppo.learning_rate", "--set 'ppo.learning_rate': expected dotted.key=value"),
        ("=3", "--set '=3': expected dotted.key=value"),
        ("ppo..gamma=0.9", "--set 'ppo..gamma=0.9': expected dotted.key=value"),
        ("ppo.net_arch=[64", "--set 'ppo.net_arch=[64': the value is not valid YAML"),
        ("extends=x.yaml", "--set 'extends=x.yaml': 'extends' can only be given in a file"),
    ],
)
def test_malformed_override(tmp_path: Path, override: str, expected: str):
    assert f"run.yaml: {expected}" in error_of(tmp_path, "name: run\n", (override,))


def test_override_of_an_unknown_key(tmp_path: Path):
    message = error_of(tmp_path, "name: run\n", ("ppo.learnig_rate=1e-4",))
    assert "ppo.learnig_rate: unknown key; did you mean 'learning_rate'?" in message
    assert message.endswith("(from --set ppo.learnig_rate=1e-4)")


def test_override_below_a_value(tmp_path: Path):
    message = error_of(tmp_path, "name: run\n", ("ppo.gamma.x=1",))
    assert "ppo.gamma: got {'x': 1}; expected a number (from --set ppo.gamma.x=1)" in message


@pytest.mark.parametrize("text", ["- ppo\n- train\n", "just a string\n", "42\n"])
def test_top_level_must_be_a_mapping(tmp_path: Path, text: str):
    message = error_of(tmp_path, text)
    assert message.startswith(
        f"{tmp_path / 'run.yaml'}: the top level must be a mapping of keys "
        "(extends, name, env, ppo, train, baselines, evaluation, sizing, distill), got a "
    )


def test_yaml_syntax_error_names_file_and_line(tmp_path: Path):
    message = error_of(tmp_path, "ppo:\n  learning_rate: 1e-4\n n_steps: [1, 2\n")
    assert message.startswith(f"{tmp_path / 'run.yaml'}: YAML syntax error at line 3, column")


def test_yaml_syntax_error_in_an_extended_file_names_that_file(tmp_path: Path):
    write(tmp_path, "parent.yaml", "ppo: {learning_rate: 1e-4\n")
    message = error_of(tmp_path, "extends: parent.yaml\n")
    assert message.startswith(f"{tmp_path / 'parent.yaml'}: YAML syntax error at line")


def test_duplicate_keys_are_refused(tmp_path: Path):
    message = error_of(tmp_path, "ppo: {n_epochs: 3}\ntrain: {seed: 1}\nppo: {gamma: 0.9}\n")
    assert message == (
        f"{tmp_path / 'run.yaml'}: YAML syntax error at line 3, column 1: "
        "duplicate key 'ppo' (first given at line 1)"
    )


def test_anchors_and_merge_keys_work_within_a_file(tmp_path: Path):
    config = load_text(
        tmp_path,
        """
        env:
          impairment:
            knee: &weak {strength: [0.2, 0.2], spasticity_direction: flexion}
            ankle: {<<: *weak, strength: [0.1, 0.1]}
        """,
    )
    assert config.env.impairment.ankle.strength == (0.1, 0.1)
    assert config.env.impairment.ankle.spasticity_direction == "flexion"


def test_python_tags_are_refused(tmp_path: Path):
    message = error_of(tmp_path, "name: !!python/object/apply:os.getcwd []\n")
    assert "YAML syntax error" in message


def test_config_error_is_a_value_error():
    assert issubclass(ConfigError, ValueError)
    error = ConfigError("x.yaml", ["a: one", "b: two"])
    assert error.source == "x.yaml" and error.problems == ("a: one", "b: two")
    assert str(error) == "x.yaml: 2 problems\n  a: one\n  b: two"


# --- dump and the command line -------------------------------------------------------------


@pytest.mark.parametrize("name", ["base.yaml", "hemiparesis_left_severe.yaml"])
def test_dump_load_round_trip(tmp_path: Path, name: str):
    config = load_run_config(
        CONFIG_DIR / name, ("ppo.net_arch=[64, 32, 16]", "ppo.target_kl=0.015", "name=rt")
    )
    text = dump_run_config(config)
    assert key_paths(yaml.safe_load(text)) == key_paths(RunConfig().model_dump())
    reloaded = load_run_config(write(tmp_path, "resolved.yaml", text))
    assert reloaded == config
    assert reloaded.ppo.net_arch == (64, 32, 16)
    assert dump_run_config(reloaded) == text


def test_cli_prints_the_resolved_yaml(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    status = main([str(CONFIG_DIR / "smoke.yaml"), "--set", "train.seed=3"])
    out, err = capsys.readouterr()
    assert status == 0 and err == ""
    config = load_run_config(write(tmp_path, "out.yaml", out))
    assert config == load_run_config(CONFIG_DIR / "smoke.yaml", ("train.seed=3",))


def test_cli_reports_a_bad_config_with_status_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    path = write(tmp_path, "bad.yaml", "ppo: {learning_rat: 1e-4}\n")
    status = main([str(path)])
    out, err = capsys.readouterr()
    assert status == 2 and out == ""
    assert err.startswith(f"{path}: ppo.learning_rat: unknown key; did you mean 'learning_rate'?")
    assert "Traceback" not in err


def test_python_m_exo_rl_config_prints_a_file_resolved():
    done = run_module("exo_rl.config", "configs/smoke.yaml", "--set", "train.seed=3")
    assert done.returncode == 0, done.stderr
    expected = load_run_config(CONFIG_DIR / "smoke.yaml", ("train.seed=3",))
    assert done.stdout == dump_run_config(expected)
