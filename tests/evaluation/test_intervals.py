"""exo_rl.evaluation.intervals.ratio_interval: a ratio of means over paired episodes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from exo_rl.evaluation.intervals import ratio_interval


def test_the_ratio_is_of_the_means_and_its_interval_holds_it():
    rng = np.random.default_rng(1)
    b = rng.uniform(0.5, 1.0, 16)
    a = b * rng.normal(1.2, 0.1, 16)
    ratio, low, high = ratio_interval(a, b)
    assert ratio == pytest.approx(a.mean() / b.mean())
    assert low < ratio < high
    assert ratio_interval(a, b) == (ratio, low, high)  # reproducible from its seed


def test_one_stumble_among_eight_episodes_leaves_the_ratio_undecided():
    b = np.linspace(0.55, 0.75, 8)
    a = b * 1.02
    a[0] = 7.0  # one episode's stumble sets the mean
    ratio, low, high = ratio_interval(a, b)
    assert ratio > 2.0 and low < 1.3 < high
    # the same pairs four times over: the interval narrows
    _, low4, high4 = ratio_interval(np.tile(a, 4), np.tile(b, 4))
    assert high4 - low4 < high - low


def test_pairs_with_a_missing_value_are_left_out_and_degenerate_cases_named():
    a, b = [2.0, math.nan, 4.0, 6.0], [1.0, 5.0, 2.0, 3.0]
    assert ratio_interval(a, b) == (2.0, 2.0, 2.0)  # every kept pair at 2: no spread
    ratio, low, high = ratio_interval([1.0], [2.0])
    assert ratio == 0.5 and math.isnan(low) and math.isnan(high)
    assert all(math.isnan(v) for v in ratio_interval([], []))
    with pytest.raises(ValueError, match="pairs expected"):
        ratio_interval([1.0, 2.0], [1.0])


def test_the_interval_covers_the_true_ratio_about_as_often_as_it_says():
    rng = np.random.default_rng(7)
    covered = 0
    trials = 200
    for _ in range(trials):
        b = rng.lognormal(0.0, 0.3, 32)
        a = 1.1 * b * rng.lognormal(0.0, 0.2, 32) / math.exp(0.02)  # E[a] / E[b] = 1.1
        _, low, high = ratio_interval(a, b)
        covered += low <= 1.1 <= high
    assert 0.88 <= covered / trials <= 0.99
