"""The study report's pieces that need no trials run: the seeds' confidence intervals."""

from __future__ import annotations

import optuna
from optuna.distributions import CategoricalDistribution

from exo_rl.sweeps.report import seed_summary


def _trial(seed: int, arch: str, value: float) -> optuna.trial.FrozenTrial:
    return optuna.trial.create_trial(
        params={"train.seed": seed, "ppo.net_arch": arch},
        distributions={
            "train.seed": CategoricalDistribution([0, 1, 2]),
            "ppo.net_arch": CategoricalDistribution(["[64, 64]", "[128, 128]"]),
        },
        value=value,
        user_attrs={"metric:episode.fell": 0.0},
    )


def test_the_seeds_interval_is_student_s_over_the_seeds_per_setting():
    trials = [_trial(s, "[64, 64]", v) for s, v in enumerate((1.0, 2.0, 3.0))]
    trials += [_trial(0, "[128, 128]", 5.0)]
    table = seed_summary(trials, ["train.seed", "ppo.net_arch"], ["episode.fell"])
    assert table is not None
    assert table.header == ("ppo.net_arch", "seeds", "objective", "episode.fell")
    rows = {row[0].text: [c.text for c in row] for row in table.rows}
    # mean 2, sd 1, n 3: half-width t(0.975, 2) / sqrt(3) = 4.3027 / 1.7321 = 2.484
    assert rows["[64, 64]"][1:3] == ["0, 1, 2", "2 ± 2.5 (n = 3)"]
    assert rows["[128, 128]"][2] == "5 (n = 1)"
    assert seed_summary(trials, ["ppo.net_arch"], []) is None  # no seeds in the space


def test_a_seed_run_twice_counts_once():
    trials = [_trial(0, "[64, 64]", 1.0), _trial(0, "[64, 64]", 3.0), _trial(1, "[64, 64]", 5.0)]
    for number, trial in enumerate(trials):
        trial.number = number
    table = seed_summary(trials, ["train.seed", "ppo.net_arch"], [])
    assert table is not None
    (row,) = table.rows
    assert row[1].text == "0, 1" and row[2].text.startswith("4 ± ")  # seeds 0 (latest: 3) and 1
