"""Curve fits of the paper's Table 4: MATLAB's ``fourierN``, ``gaussN`` and ``sinN`` models.

t in s; y in any unit, which the coefficients a keep:

- ``fourier``: y = a0 + Σ_{n=1..N} a_n cos(nωt) + b_n sin(nωt), 2N + 2 parameters (ω in rad/s).
- ``gauss``: y = Σ_{i=1..N} a_i exp(-((t - b_i)/c_i)²), 3N parameters (b_i, c_i in s).
- ``sin``: y = Σ_{i=1..N} a_i sin(b_i t + c_i), 3N parameters (b_i in rad/s, c_i in rad).

Statistics as MATLAB's goodness of fit: SSE, SST = Σ(y - ȳ)², R² = 1 - SSE/SST,
dfe = n - parameters, adjusted R² = 1 - (SSE/dfe)/(SST/(n - 1)), RMSE = sqrt(SSE/dfe).

This module checks the samples, runs the solvers and gives each fit its statistics
(:class:`FitResult`). The solvers: :mod:`exo_rl.gait.fourier_fit`, global in ω (one ω may be
shared by several signals); :mod:`exo_rl.gait.nonlinear_fit`, the Gaussian and sine fits from
several deterministic starts (good, not provably global).
"""

from __future__ import annotations

import difflib
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

import numpy as np
from numpy.typing import ArrayLike, NDArray

from exo_rl.gait.fourier_fit import fourier_series_fits
from exo_rl.gait.nonlinear_fit import gauss_terms, model_value, sin_terms
from exo_rl.gait.series import FourierSeries

FloatArray = NDArray[np.float64]

KINDS: Final = ("fourier", "gauss", "sin")

# Paper Table 4 (Ning et al. 2025, J. Mech. Transmission 49(9): 93-101, section 2, fits of the
# OpenSim Gait2354 hip and knee curves, order 8): (column, kind) -> (adjusted R², RMSE in deg).
PAPER_TABLE4: Final[dict[tuple[str, str], tuple[float, float]]] = {
    ("hip_flexion_r", "fourier"): (0.9999, 0.1342),
    ("knee_angle_r", "fourier"): (0.9999, 0.1598),
    ("hip_flexion_r", "gauss"): (0.6277, 11.4372),
    ("knee_angle_r", "gauss"): (0.9997, 0.4602),
    ("hip_flexion_r", "sin"): (0.9999, 0.1474),
    ("knee_angle_r", "sin"): (0.9999, 0.2791),
}
PAPER_TABLE4_ORDER: Final = 8


@dataclass(frozen=True)
class FitResult:
    """A fitted model and its MATLAB-style goodness of fit.

    Calling the result evaluates the model: ``result(t)`` with ``t`` in s, any shape, returns
    y of the same shape in the unit of the fitted data.

    Attributes:
        kind: "fourier", "gauss" or "sin".
        order: N, number of harmonics / terms.
        params: MATLAB-like names -> values: fourier a0, a1, b1, ..., aN, bN, w (ω in rad/s);
            gauss and sin a1, b1, c1, ..., aN, bN, cN. Times are the raw times given to the fit.
        sse: sum of squared errors, unit of y squared.
        sst: total sum of squares Σ(y - ȳ)², unit of y squared.
        r2: R² = 1 - SSE/SST.
        adjusted_r2: 1 - (SSE/dfe)/(SST/(n - 1)).
        rmse: sqrt(SSE/dfe), unit of y.
        dfe: degrees of freedom of the error, n minus the number of parameters.
        n: number of samples.
    """

    kind: str
    order: int
    params: dict[str, float]
    sse: float
    sst: float
    r2: float
    adjusted_r2: float
    rmse: float
    dfe: int
    n: int

    def __call__(self, t: ArrayLike) -> FloatArray:
        """Model value at ``t`` (s, any shape), unit of y."""
        t_arr = np.asarray(t, dtype=np.float64)
        if self.kind == "fourier":
            return self.series(t_arr)
        terms = np.array(
            [[self.params[f"{p}{i}"] for p in "abc"] for i in range(1, self.order + 1)]
        )
        return model_value(self.kind, t_arr.ravel(), terms).reshape(t_arr.shape)

    @property
    def series(self) -> FourierSeries:
        """The fitted Fourier series (fourier fits only; ValueError for other kinds)."""
        if self.kind != "fourier":
            raise ValueError(f"a {self.kind!r} fit has no Fourier series; fit kind='fourier'")
        n = range(1, self.order + 1)
        return FourierSeries.from_arrays(
            self.params["a0"],
            [self.params[f"a{i}"] for i in n],
            [self.params[f"b{i}"] for i in n],
            self.params["w"],
        )


def fit(t: ArrayLike, y: ArrayLike, kind: str = "fourier", order: int = 8) -> FitResult:
    """Fits one of MATLAB's fourierN / gaussN / sinN models to samples y(t).

    Args:
        t: sample times, shape (n,), s, strictly increasing.
        y: samples, shape (n,), any unit (the fit keeps it).
        kind: "fourier" (global in ω), "gauss" or "sin" (multi-start local).
        order: N >= 1, number of harmonics / terms.

    Returns:
        The fit with its statistics.

    Raises:
        ValueError: bad shapes, non-finite or unsorted data, unknown kind, order < 1, or too few
            samples for the parameter count (dfe <= 0).
    """
    if kind not in KINDS:
        hint = difflib.get_close_matches(str(kind), KINDS, n=1)
        extra = f"; did you mean {hint[0]!r}?" if hint else ""
        raise ValueError(f"unknown fit kind {kind!r}, expected one of {KINDS}{extra}")
    n_params = 2 * order + 2 if kind == "fourier" else 3 * order
    t_arr, ys = _checked(t, [y], order, n_params)
    if kind == "fourier":
        return _fourier_fits(t_arr, ys, order)[0]
    if kind == "gauss":
        return _terms_result("gauss", t_arr, ys[:, 0], gauss_terms(t_arr, ys[:, 0], order))
    omega = _fourier_fits(t_arr, ys, order)[0].params["w"]
    return _terms_result("sin", t_arr, ys[:, 0], sin_terms(t_arr, ys[:, 0], order, omega))


def fit_fourier_shared(t: ArrayLike, ys: Sequence[ArrayLike], order: int = 8) -> list[FitResult]:
    """Fourier fits of several signals sampled at the same times, with one shared ω.

    ω minimises the summed SSE of all signals (each has its own a0, a_n, b_n). Each result's
    statistics use its own SSE and count 2N + 2 parameters, i.e. the shared ω is charged to
    every signal, as if each had been fitted alone: the statistics stay comparable with
    :func:`fit` and with MATLAB, and are conservative (no signal gets ω for free).

    Args:
        t: sample times, shape (n,), s, strictly increasing.
        ys: the signals, each shape (n,), any unit (one unit per signal).
        order: N >= 1, number of harmonics.

    Returns:
        One fourier FitResult per signal, in order, all with the same ``params["w"]``.

    Raises:
        ValueError: as :func:`fit`, or when ``ys`` is empty.
    """
    if len(ys) == 0:
        raise ValueError("fit_fourier_shared needs at least one signal")
    t_arr, y_mat = _checked(t, ys, order, 2 * order + 2)
    return _fourier_fits(t_arr, y_mat, order)


def fit_fourier_at(t: ArrayLike, y: ArrayLike, omega: float, order: int = 8) -> FitResult:
    """Fourier fit of y(t) at a given ω (rad/s): the coefficients by linear least squares.

    For a signal that must share the period of others already fitted (the ankle of a gait
    whose ω the hip and knee set). Its statistics count 2N + 1 parameters (ω is not fitted).

    Raises:
        ValueError: as :func:`fit`, or for a non-positive or non-finite ω.
    """
    if not (np.isfinite(omega) and omega > 0.0):
        raise ValueError(f"omega must be a positive number of rad/s, got {omega}")
    t_arr, ys = _checked(t, [y], order, 2 * order + 1)
    result = _fourier_fits(t_arr, ys, order, float(omega))[0]
    n_params = 2 * order + 1
    return _result("fourier", order, result.params, ys[:, 0], result(t_arr), n_params)


def _checked(
    t: ArrayLike, ys: Sequence[ArrayLike], order: int, n_params: int
) -> tuple[FloatArray, FloatArray]:
    """Validates inputs; returns t (n,) and the signals as columns (n, k)."""
    if isinstance(order, bool) or not isinstance(order, int | np.integer) or order < 1:
        raise ValueError(f"fit order must be an integer >= 1, got {order!r}")
    t_arr = np.asarray(t, dtype=np.float64)
    if t_arr.ndim != 1:
        raise ValueError(f"t must be one-dimensional, got shape {t_arr.shape}")
    cols = [np.asarray(y, dtype=np.float64) for y in ys]
    for y in cols:
        if y.shape != t_arr.shape:
            raise ValueError(f"t and y shapes differ: {t_arr.shape} vs {y.shape}")
    y_mat = np.column_stack(cols)
    if not (np.all(np.isfinite(t_arr)) and np.all(np.isfinite(y_mat))):
        raise ValueError("t and y must be finite (found NaN or inf)")
    if np.any(np.diff(t_arr) <= 0.0):
        raise ValueError("t must be strictly increasing (found unsorted or duplicate times)")
    if t_arr.size - n_params <= 0:
        raise ValueError(
            f"{t_arr.size} samples are too few for {n_params} parameters (dfe <= 0); "
            "lower the order or give more samples"
        )
    if np.any(np.ptp(y_mat, axis=0) == 0.0):
        raise ValueError("y is constant (SST = 0): R² is undefined")
    return t_arr, y_mat


def _result(
    kind: str, order: int, params: dict[str, float], y: FloatArray, yhat: FloatArray, n_params: int
) -> FitResult:
    """Computes MATLAB's goodness-of-fit statistics and wraps the fit."""
    n = y.size
    dfe = n - n_params
    sse = float(np.sum((y - yhat) ** 2))
    sst = float(np.sum((y - np.mean(y)) ** 2))
    adjusted_r2 = 1.0 - (sse / dfe) / (sst / (n - 1))
    rmse = float(np.sqrt(sse / dfe))
    return FitResult(kind, order, params, sse, sst, 1.0 - sse / sst, adjusted_r2, rmse, dfe, n)


def _fourier_fits(
    t: FloatArray, ys: FloatArray, order: int, omega: float | None = None
) -> list[FitResult]:
    """Fourier fits of the columns of ``ys`` (n, k), one shared ω: the global optimum, or given."""
    results = []
    for j, series in enumerate(fourier_series_fits(t, ys, order, omega)):
        params = {"a0": series.a0}
        for i, (a, b) in enumerate(zip(series.a, series.b, strict=True), start=1):
            params[f"a{i}"], params[f"b{i}"] = a, b
        params["w"] = series.omega
        results.append(_result("fourier", order, params, ys[:, j], series(t), 2 * order + 2))
    return results


def _terms_result(kind: str, t: FloatArray, y: FloatArray, terms: FloatArray) -> FitResult:
    """The gauss or sin fit of terms (N, 3), rows (a_i, b_i, c_i), with its statistics."""
    order = terms.shape[0]
    params = {f"{p}{i + 1}": float(terms[i, k]) for i in range(order) for k, p in enumerate("abc")}
    return _result(kind, order, params, y, model_value(kind, t, terms), 3 * order)
