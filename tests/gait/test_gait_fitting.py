"""Tests of the Table 4 fits: Fourier (global ω), Gaussian and sine models, MATLAB statistics."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import least_squares

from exo_rl.gait.fitting import PAPER_TABLE4, FitResult, fit, fit_fourier_shared
from exo_rl.gait.fourier_fit import omega_grid, projected_sse
from exo_rl.gait.series import FourierSeries
from exo_rl.gait.storage import read_storage

TRUE = FourierSeries(2.0, (-8.0, 3.0, 0.5, -0.2), (4.0, -1.0, 0.7, 0.1), omega=4.7)
T_SYN = np.linspace(0.4, 1.9, 91)


@pytest.fixture(scope="module")
def trial(opensim_dir: Path) -> dict[str, np.ndarray]:
    ik = read_storage(opensim_dir / "subject01_walk1_ik.mot")
    return {
        "t": ik.time,
        "hip": ik.column("hip_flexion_r"),
        "knee": ik.column("knee_angle_r"),
    }


def _matlab_stats(y: np.ndarray, yhat: np.ndarray, n_params: int) -> dict[str, float]:
    sse = float(np.sum((y - yhat) ** 2))
    sst = float(np.sum((y - y.mean()) ** 2))
    dfe = y.size - n_params
    return {
        "sse": sse,
        "r2": 1 - sse / sst,
        "adjusted_r2": 1 - (sse / dfe) / (sst / (y.size - 1)),
        "rmse": np.sqrt(sse / dfe),
        "dfe": dfe,
    }


def _assert_matlab_stats(r: FitResult, y: np.ndarray, t: np.ndarray, n_params: int) -> None:
    expected = _matlab_stats(y, r(t), n_params)
    assert r.dfe == expected["dfe"] and r.n == y.size
    for key in ("sse", "r2", "adjusted_r2", "rmse"):
        assert getattr(r, key) == pytest.approx(expected[key], rel=1e-12), key


def test_fourier_recovers_coefficients_and_omega() -> None:
    r = fit(T_SYN, TRUE(T_SYN), "fourier", order=4)
    # The bounded scalar minimiser resolves ω to about sqrt(machine eps), relative.
    assert r.params["w"] == pytest.approx(TRUE.omega, rel=1e-8)
    s = r.series
    np.testing.assert_allclose([s.a0, *s.a, *s.b], [TRUE.a0, *TRUE.a, *TRUE.b], atol=1e-6)
    assert list(r.params) == ["a0", "a1", "b1", "a2", "b2", "a3", "b3", "a4", "b4", "w"]
    assert r.sse < 1e-12
    np.testing.assert_allclose(r(T_SYN), TRUE(T_SYN), atol=1e-6)


def test_fourier_is_deterministic_and_shift_invariant() -> None:
    y = TRUE(T_SYN) + 0.05 * np.sin(37.0 * T_SYN)
    first, second = fit(T_SYN, y, order=4), fit(T_SYN, y, order=4)
    assert first.params == second.params
    # Same data on a clock offset by 100 s: same ω and the same curve.
    shifted = fit(T_SYN + 100.0, y, order=4)
    assert shifted.params["w"] == pytest.approx(first.params["w"], rel=1e-9)
    np.testing.assert_allclose(shifted(T_SYN + 100.0), first(T_SYN), atol=1e-8)


def test_global_omega_beats_local_refine_on_constructed_case() -> None:
    # Order-1 model of two tones: SSE(ω) has minima at both; 2 rad/s (amplitude 3) is global.
    t = np.arange(0.0, 10.0, 0.05)
    y = 3.0 * np.cos(2.0 * t) + 2.0 * np.sin(7.0 * t)
    r = fit(t, y, "fourier", order=1)
    assert r.params["w"] == pytest.approx(2.0, abs=0.02)
    local_omega, local_sse = _local_fourier_refine(t, y, order=1, omega0=6.5)
    assert local_omega == pytest.approx(7.0, abs=0.05)
    assert local_sse > 1.5 * r.sse


def _local_fourier_refine(
    t: np.ndarray, y: np.ndarray, order: int, omega0: float
) -> tuple[float, float]:
    """A plain local least-squares fit of all 2N+2 parameters from ω0; returns (ω, SSE)."""
    n = np.arange(1, order + 1)

    def residual(p: np.ndarray) -> np.ndarray:
        phase = np.outer(t, n * p[-1])
        model = p[0] + np.cos(phase) @ p[1 : order + 1] + np.sin(phase) @ p[order + 1 : -1]
        return np.asarray(model - y)

    phase0 = np.outer(t, n * omega0)
    basis = np.column_stack([np.ones_like(t), np.cos(phase0), np.sin(phase0)])
    coef = np.linalg.lstsq(basis, y, rcond=None)[0]
    res = least_squares(residual, np.append(coef, omega0))
    return float(res.x[-1]), 2.0 * float(res.cost)


def test_global_omega_on_trial_avoids_secondary_minimum(trial: dict[str, np.ndarray]) -> None:
    t, y = trial["t"], trial["hip"]
    r = fit(t, y)
    local_omega, local_sse = _local_fourier_refine(t, y, order=8, omega0=3.0)
    # The local refine sticks in the secondary basin at ω ≈ 3.19 rad/s, about twice the SSE.
    assert local_omega == pytest.approx(3.19, abs=0.02)
    assert local_sse > 1.5 * r.sse
    # No ω of a brute dense scan does better than the returned one; the scan is independent of
    # omega_grid and wider than it (periods 0.27-12.6 s against 0.27-4.8 s).
    brute = np.linspace(0.5, 23.5, 3001)
    brute_sse = np.array([projected_sse(t, y, w, 8) for w in brute])
    assert r.sse <= brute_sse.min() * (1 + 1e-9)
    assert r.params["w"] == pytest.approx(brute[np.argmin(brute_sse)], abs=2 * np.diff(brute)[0])


def test_omega_grid_range_and_spacing() -> None:
    t = np.arange(0.0, 1.2001, 1 / 60)
    g = omega_grid(t, 8)
    assert g[0] == pytest.approx(2 * np.pi / (4 * 1.2))  # periods up to 4 record lengths
    assert g[-1] == pytest.approx(np.pi / (8 / 60))  # 8th harmonic at the Nyquist frequency
    assert np.max(np.diff(g)) <= 2 * np.pi / (8 * 1.2 * 16) + 1e-12


@pytest.mark.parametrize(
    ("kind", "order", "n_params"), [("fourier", 3, 8), ("gauss", 2, 6), ("sin", 2, 6)]
)
def test_stats_follow_matlab_definitions(kind: str, order: int, n_params: int) -> None:
    t = np.linspace(0.0, 2.0, 41)
    y = np.exp(-(((t - 0.8) / 0.3) ** 2)) + 0.3 * np.sin(3.1 * t) + 0.02 * np.cos(29.0 * t)
    r = fit(t, y, kind, order)
    assert (r.kind, r.order) == (kind, order)
    _assert_matlab_stats(r, y, t, n_params)
    assert r.r2 > 0.9


def test_per_column_fourier_on_trial(trial: dict[str, np.ndarray]) -> None:
    for joint, omega in (("hip", 5.05), ("knee", 5.09)):
        r = fit(trial["t"], trial[joint], "fourier", 8)
        assert r.params["w"] == pytest.approx(omega, abs=0.01)
        assert r.adjusted_r2 >= 0.9999 and r.rmse <= 0.15
        _assert_matlab_stats(r, trial[joint], trial["t"], 18)


def test_shared_omega_refit_of_trial(trial: dict[str, np.ndarray]) -> None:
    t = trial["t"]
    hip, knee = fit_fourier_shared(t, [trial["hip"], trial["knee"]], order=8)
    assert hip.params["w"] == knee.params["w"]
    assert hip.series.period == pytest.approx(1.235, abs=0.002)
    for r, y in ((hip, trial["hip"]), (knee, trial["knee"])):
        assert r.adjusted_r2 >= 0.9999 and r.rmse <= 0.15
        _assert_matlab_stats(r, y, t, 2 * 8 + 2)
    # The shared ω minimises the summed SSE: nudging it either way makes it worse.
    both = np.column_stack([trial["hip"], trial["knee"]])
    w = hip.params["w"]
    best = projected_sse(t, both, w, 8)
    assert best == pytest.approx(hip.sse + knee.sse, rel=1e-9)
    assert best < projected_sse(t, both, w - 1e-4, 8)
    assert best < projected_sse(t, both, w + 1e-4, 8)


def test_gauss_and_sin_on_trial(trial: dict[str, np.ndarray]) -> None:
    t = trial["t"]
    for joint in ("hip", "knee"):
        for kind in ("gauss", "sin"):
            r = fit(t, trial[joint], kind, 8)
            assert np.isfinite([r.sse, r.r2, r.adjusted_r2, r.rmse]).all()
            _assert_matlab_stats(r, trial[joint], t, 24)
            assert list(r.params)[:3] == ["a1", "b1", "c1"] and len(r.params) == 24
            # Both beat the paper's Table 4 on these data (its Gauss-8 hip stuck at 0.6277).
            assert r.adjusted_r2 >= 0.9999
            if kind == "gauss":
                widths = [r.params[f"c{i}"] for i in range(1, 9)]
                assert min(widths) > 0.0


def test_non_fourier_has_no_series() -> None:
    t = np.linspace(0.0, 2.0, 41)
    r = fit(t, np.sin(3.0 * t) + 0.1 * t, "sin", 2)
    with pytest.raises(ValueError, match="no Fourier series"):
        _ = r.series
    assert r(np.zeros((2, 3))).shape == (2, 3)


@pytest.mark.parametrize(
    ("t", "y", "kwargs", "message"),
    [
        (np.arange(5.0), np.arange(5.0), {"order": 2}, "dfe <= 0"),
        (np.arange(9.0), np.arange(8.0), {}, "shapes differ"),
        (np.arange(30.0), np.r_[np.nan, np.ones(29)], {"order": 2}, "finite"),
        (np.r_[1.0, 0.0, np.arange(2.0, 30.0)], np.arange(30.0), {"order": 2}, "increasing"),
        (np.r_[0.0, 0.0, np.arange(2.0, 30.0)], np.arange(30.0), {"order": 2}, "duplicate"),
        (np.arange(30.0), np.arange(30.0), {"kind": "fourir"}, "did you mean 'fourier'"),
        (np.arange(30.0), np.arange(30.0), {"order": 0}, "order must be an integer >= 1"),
        (np.arange(30.0), np.ones(30), {"order": 2}, "constant"),
    ],
)
def test_fit_rejects_bad_input(
    t: np.ndarray, y: np.ndarray, kwargs: dict[str, object], message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        fit(t, y, **kwargs)  # type: ignore[arg-type]


def test_shared_rejects_no_signal_and_mismatch() -> None:
    t = np.linspace(0.0, 1.0, 30)
    with pytest.raises(ValueError, match="at least one"):
        fit_fourier_shared(t, [], order=2)
    with pytest.raises(ValueError, match="shapes differ"):
        fit_fourier_shared(t, [np.sin(t), np.sin(t[:-1])], order=2)


def test_paper_table4_constant() -> None:
    # Ning et al. 2025, Table 4 (adjusted R², RMSE in deg).
    assert PAPER_TABLE4[("hip_flexion_r", "gauss")] == (0.6277, 11.4372)
    assert PAPER_TABLE4[("knee_angle_r", "sin")] == (0.9999, 0.2791)
    assert len(PAPER_TABLE4) == 6
