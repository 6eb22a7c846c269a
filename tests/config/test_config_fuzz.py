"""Property-based fuzz of the loader: whatever a user writes at whatever key, it is refused with
a ConfigError naming the problem, or accepted as a config that dumps and loads back equal."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from conftest import ROOT
from fuzz_strategies import FUZZ, SUITE, as_yaml_mapping, hostile_overrides
from hypothesis import given, settings

from exo_rl.config.loader import ConfigError, dump_run_config, load_run_config

SMOKE = ROOT / "configs" / "smoke.yaml"


def _load_or_refuse(tmp_path: Path, overrides: dict) -> None:
    path = tmp_path / "fuzzed.yaml"
    try:
        text = yaml.safe_dump(as_yaml_mapping(overrides), allow_unicode=True)
    except yaml.YAMLError:
        return  # not something a YAML file can hold
    path.write_text(f"extends: {SMOKE}\n{text}")
    try:
        config = load_run_config(path)
    except ConfigError as error:
        message = str(error)
        assert message.startswith(str(path)), message
        assert "Input should be" not in message and "validation error" not in message, message
        return
    assert load_run_config(_dumped(tmp_path, config)) == config


def _dumped(tmp_path: Path, config) -> Path:
    path = tmp_path / "dumped.yaml"
    path.write_text(dump_run_config(config))
    return path


@settings(SUITE, max_examples=150)
@given(overrides=hostile_overrides())
def test_anything_at_any_key_is_refused_with_a_config_error_or_accepted(tmp_path, overrides):
    _load_or_refuse(tmp_path, overrides)


@pytest.mark.slow
@settings(FUZZ, max_examples=5000)
@given(overrides=hostile_overrides())
def test_anything_at_any_key_deep(tmp_path, overrides):
    _load_or_refuse(tmp_path, overrides)
