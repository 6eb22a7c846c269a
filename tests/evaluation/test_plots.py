"""Gait-cycle figures of real recordings (exo_rl.evaluation.plots)."""

import pytest
from synthetic_records import REAL_SECONDS, ConstantPolicy

from exo_rl.config.env import EnvConfig
from exo_rl.evaluation.plots import plot_gait_cycles
from exo_rl.evaluation.rollout import record_episodes


@pytest.fixture(scope="module")
def zero_records():
    cfg = EnvConfig(sim={"episode_duration_s": REAL_SECONDS})
    return record_episodes(cfg, None, [0, 1])


def test_plot_gait_cycles_writes_a_png(zero_records, tmp_path):
    cfg = EnvConfig(sim={"episode_duration_s": REAL_SECONDS})
    assisted = record_episodes(cfg, ConstantPolicy([0.1, 0.0, 0.1, 0.0]), [0])
    path = plot_gait_cycles(
        {"zero torque": zero_records, "constant hip 0.1": assisted},
        tmp_path / "figures" / "cycles.png",
        title="test",
    )
    assert path.exists() and path.stat().st_size > 20_000
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
