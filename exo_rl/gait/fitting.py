"""Curve fits of the paper's Table 4: MATLAB's ``fourierN``, ``gaussN`` and ``sinN`` models.

t in s; y in any unit, which the coefficients a keep:

- ``fourier``: y = a0 + Σ_{n=1..N} a_n cos(nωt) + b_n sin(nωt), 2N + 2 parameters (ω in rad/s).
- ``gauss``: y = Σ_{i=1..N} a_i exp(-((t - b_i)/c_i)²), 3N parameters (b_i, c_i in s).
- ``sin``: y = Σ_{i=1..N} a_i sin(b_i t + c_i), 3N parameters (b_i in rad/s, c_i in rad).

Statistics as MATLAB's goodness of fit: SSE, SST = Σ(y - ȳ)², R² = 1 - SSE/SST,
dfe = n - parameters, adjusted R² = 1 - (SSE/dfe)/(SST/(n - 1)), RMSE = sqrt(SSE/dfe).

The Fourier fit is global in ω by variable projection: at fixed ω the coefficients are exact
linear least squares, so the SSE is a function of ω alone, scanned on a dense grid whose best
minima are polished by a bounded scalar minimiser (:func:`omega_grid` gives the range and why
the global minimum lies in it). The paper's gait data have a second, worse minimum (hip:
ω ≈ 3.19 against 5.05 rad/s) that traps a local optimiser started from a poor ω. The Gaussian
and sine fits are variable-projection nonlinear least squares from several deterministic
starts: good, not provably global.
"""

from __future__ import annotations

import difflib
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import least_squares, minimize_scalar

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

# Longest period scanned, in record lengths. Beyond a few record lengths the N harmonics are
# nearly polynomial over the record (degree-2N limit as ω → 0): ω is no longer identifiable and
# the fit stops being a periodic model of the data.
MAX_PERIOD_OVER_SPAN: Final = 4.0
# Grid points per 2π/(N·span): changing ω by that much adds one full cycle of the highest
# harmonic across the record, the scale on which the SSE(ω) landscape changes (basins of the
# gait data are wider still); 16 points per scale put several grid points in every basin.
GRID_OVERSAMPLING: Final = 16
# Grid minima polished by the scalar minimiser: a grid value misses its basin's minimum by a
# little, so near-tied basins are all polished and the best polished one is kept.
N_REFINE: Final = 3
# Absolute part of the polish tolerance on ω, rad/s; the minimiser adds sqrt(machine eps)·|ω|,
# the resolution of any method that compares SSE values (~1e-8 relative, far below need).
OMEGA_XATOL: Final = 1e-10
# Widest Gaussian allowed, in record lengths: wider bumps are indistinguishable from a constant.
GAUSS_MAX_WIDTH_OVER_SPAN: Final = 4.0
# Starting Gaussian widths, in units of the centre spacing span/N (narrow, touching, overlapping).
GAUSS_START_WIDTHS: Final = (0.5, 1.0, 2.0)
# Gaussian centres may lie this many record lengths outside the record (tails act as trends).
GAUSS_CENTRE_MARGIN: Final = 1.0
# Evaluations each nonlinear start gets before the best one is run to convergence: enough to
# rank the starts (the good ones converge in ~50-500), bounding the cost of the poor ones.
SCREEN_NFEV: Final = 200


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
        return _model_value(self.kind, t_arr.ravel(), terms).reshape(t_arr.shape)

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
        return _fit_nonlinear("gauss", t_arr, ys[:, 0], _gauss_starts(t_arr, order))
    omega = _fourier_fits(t_arr, ys, order)[0].params["w"]
    return _fit_nonlinear("sin", t_arr, ys[:, 0], _sin_starts(t_arr, order, omega))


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


def omega_grid(t: FloatArray, order: int) -> FloatArray:
    """The ω grid scanned by the Fourier fit, rad/s, uniform and ascending.

    Range: from ω_min = 2π/(MAX_PERIOD_OVER_SPAN · span) (longer periods degenerate into
    polynomials, see the constant) up to ω_max = π/(N · dt), dt the median sample spacing: there
    the highest harmonic reaches the Nyquist frequency, and above it harmonics alias onto lower
    frequencies, so the samples cannot tell those fits from lower-ω ones (for uniform sampling
    the SSE is even exactly symmetric about ω = π/dt). Any meaningful global minimum therefore
    lies in [ω_min, ω_max]. Spacing: 2π/(N · span · GRID_OVERSAMPLING), see that constant.

    Args:
        t: sample times, shape (n,), s, strictly increasing.
        order: N, number of harmonics.

    Returns:
        The grid, shape (m,), rad/s.
    """
    span = float(t[-1] - t[0])
    w_min = 2.0 * np.pi / (MAX_PERIOD_OVER_SPAN * span)
    w_max = np.pi / (order * float(np.median(np.diff(t))))
    if w_max <= w_min:
        raise ValueError(
            f"too few samples for a fourier{order} fit: the Nyquist limit {w_max:.4g} rad/s is "
            f"below the lowest scanned frequency {w_min:.4g} rad/s"
        )
    step = 2.0 * np.pi / (order * span * GRID_OVERSAMPLING)
    return np.linspace(w_min, w_max, int(np.ceil((w_max - w_min) / step)) + 1)


def projected_sse(t: FloatArray, ys: FloatArray, omega: float, order: int) -> float:
    """Summed SSE of the best Fourier coefficients at a fixed ω (variable projection).

    Args:
        t: sample times, shape (n,), s.
        ys: signals, shape (n,) or (n, k), unit of y.
        omega: fundamental frequency, rad/s.
        order: N, number of harmonics.

    Returns:
        Σ over signals and samples of the squared residual, unit of y squared.
    """
    tc = t - 0.5 * (t[0] + t[-1])
    return _linear_fourier(tc, ys.reshape(t.size, -1), omega, order)[1]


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


def _linear_fourier(
    tc: FloatArray, ys: FloatArray, omega: float, order: int
) -> tuple[FloatArray, float]:
    """Exact least-squares coefficients (2N+1, k) at fixed ω on centred time, and summed SSE."""
    phase = np.outer(tc, omega * np.arange(1, order + 1))
    basis = np.column_stack([np.ones_like(tc), np.cos(phase), np.sin(phase)])
    coef = np.linalg.lstsq(basis, ys, rcond=None)[0]
    return coef, float(np.sum((ys - basis @ coef) ** 2))


def _global_omega(tc: FloatArray, ys: FloatArray, order: int, grid: FloatArray) -> float:
    """ω of the smallest summed SSE: dense grid scan, then bounded polish of the best minima."""
    sse = np.array([_linear_fourier(tc, ys, float(w), order)[1] for w in grid])
    padded = np.concatenate(([np.inf], sse, [np.inf]))
    is_min = (sse <= padded[:-2]) & (sse <= padded[2:])
    candidates = np.flatnonzero(is_min)[np.argsort(sse[is_min], kind="stable")][:N_REFINE]
    best_w, best_sse = float(grid[candidates[0]]), float(sse[candidates[0]])
    for i in candidates:
        lo, hi = float(grid[max(i - 1, 0)]), float(grid[min(i + 1, grid.size - 1)])
        res = minimize_scalar(
            lambda w: _linear_fourier(tc, ys, float(w), order)[1],
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": OMEGA_XATOL},
        )
        if float(res.fun) < best_sse:
            best_w, best_sse = float(res.x), float(res.fun)
    return best_w


def _fourier_fits(
    t: FloatArray, ys: FloatArray, order: int, omega: float | None = None
) -> list[FitResult]:
    """Fourier fits of the columns of ``ys`` (n, k), one shared ω: the global optimum, or given."""
    t_mid = 0.5 * (t[0] + t[-1])
    tc = t - t_mid
    if omega is None:
        omega = _global_omega(tc, ys, order, omega_grid(t, order))
    coef = _linear_fourier(tc, ys, omega, order)[0]
    results = []
    for j in range(ys.shape[1]):
        centred = FourierSeries.from_arrays(
            coef[0, j], coef[1 : order + 1, j], coef[order + 1 :, j], omega
        )
        # Back from the centred clock (t - t_mid) to the raw times the caller gave.
        series = centred.shifted(-t_mid)
        params = {"a0": series.a0}
        for i, (a, b) in enumerate(zip(series.a, series.b, strict=True), start=1):
            params[f"a{i}"], params[f"b{i}"] = a, b
        params["w"] = series.omega
        results.append(_result("fourier", order, params, ys[:, j], series(t), 2 * order + 2))
    return results


def _model_value(kind: str, t: FloatArray, terms: FloatArray) -> FloatArray:
    """Gauss or sin model value (n,) for terms (N, 3), rows (a_i, b_i, c_i)."""
    a, b, c = terms[:, 0], terms[:, 1], terms[:, 2]
    if kind == "gauss":
        return np.asarray(np.exp(-(((t[:, None] - b) / c) ** 2)) @ a, dtype=np.float64)
    return np.asarray(np.sin(np.outer(t, b) + c) @ a, dtype=np.float64)


def _design(kind: str, tc: FloatArray, theta: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Linear basis Φ (n, m) and its derivative ∂Φ/∂θ (n, m, p) at the nonlinear parameters θ.

    gauss: θ = (b_1..b_N, c_1..c_N), Φ_i = exp(-((t - b_i)/c_i)²). sin: θ = (b_1..b_N) and
    Φ = (sin(b_i t), cos(b_i t)), since a sin(bt + c) = p sin(bt) + q cos(bt) is linear in (p, q).
    """
    n_terms = theta.size // 2 if kind == "gauss" else theta.size
    idx = np.arange(n_terms)
    if kind == "gauss":
        u = (tc[:, None] - theta[:n_terms]) / theta[n_terms:]
        phi = np.exp(-(u**2))
        dphi = np.zeros((tc.size, n_terms, 2 * n_terms))
        dphi[:, idx, idx] = phi * 2.0 * u / theta[n_terms:]
        dphi[:, idx, n_terms + idx] = phi * 2.0 * u**2 / theta[n_terms:]
        return phi, dphi
    arg = np.outer(tc, theta)
    dphi = np.zeros((tc.size, 2 * n_terms, n_terms))
    dphi[:, idx, idx] = tc[:, None] * np.cos(arg)
    dphi[:, n_terms + idx, idx] = -tc[:, None] * np.sin(arg)
    return np.hstack([np.sin(arg), np.cos(arg)]), dphi


def _projection(
    kind: str, tc: FloatArray, y: FloatArray, theta: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Variable projection at θ: linear coefficients, residual Φc - y and Kaufman's Jacobian."""
    phi, dphi = _design(kind, tc, theta)
    u, s, vt = np.linalg.svd(phi, full_matrices=False)
    # Same rank cut as numpy's lstsq default: collinear bumps/terms must not blow up c.
    keep = s > s[0] * max(phi.shape) * np.finfo(np.float64).eps
    uk = u[:, keep]
    coef = vt[keep].T @ ((uk.T @ y) / s[keep])
    d = np.einsum("nmp,m->np", dphi, coef)
    # Kaufman's approximation: the residual's Jacobian is the part of (∂Φ/∂θ) c orthogonal to Φ.
    return coef, phi @ coef - y, d - uk @ (uk.T @ d)


def _fit_nonlinear(kind: str, t: FloatArray, y: FloatArray, starts: list[FloatArray]) -> FitResult:
    """Variable-projection least squares from each start θ0 (centred time); keeps the best.

    Every start gets SCREEN_NFEV evaluations; only the best one is then run to convergence.
    """
    t_mid = 0.5 * (t[0] + t[-1])
    tc = t - t_mid
    order = starts[0].size // 2 if kind == "gauss" else starts[0].size
    lower, upper = _bounds(kind, tc, order)
    screened = [_solve(kind, tc, y, np.clip(th, lower, upper), SCREEN_NFEV) for th in starts]
    best_theta = min(screened, key=lambda r: r[1])[0]
    best_theta = _solve(kind, tc, y, best_theta, None)[0]
    terms = _terms(kind, best_theta, _projection(kind, tc, y, best_theta)[0])
    # Back to raw time: gauss centres shift by t_mid, sine phases absorb -b·t_mid.
    if kind == "gauss":
        terms[:, 1] += t_mid
    else:
        terms[:, 2] -= terms[:, 1] * t_mid
    params = {f"{p}{i + 1}": float(terms[i, k]) for i in range(order) for k, p in enumerate("abc")}
    return _result(kind, order, params, y, _model_value(kind, t, terms), 3 * order)


def _solve(
    kind: str, tc: FloatArray, y: FloatArray, theta0: FloatArray, max_nfev: int | None
) -> tuple[FloatArray, float]:
    """Bounded trust-region least squares over θ from θ0; returns θ and the SSE."""
    cache: dict[bytes, tuple[FloatArray, FloatArray, FloatArray]] = {}

    def projection(theta: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        # The residual and the Jacobian are asked for at the same θ: project once.
        key = theta.tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = _projection(kind, tc, y, theta)
        return cache[key]

    def residual(theta: FloatArray) -> FloatArray:
        return projection(theta)[1]

    def jacobian(theta: FloatArray) -> FloatArray:
        return projection(theta)[2]

    bounds = _bounds(kind, tc, theta0.size // 2 if kind == "gauss" else theta0.size)
    res = least_squares(
        residual, theta0, jac=jacobian, bounds=bounds, x_scale="jac", max_nfev=max_nfev
    )
    return np.asarray(res.x, dtype=np.float64), 2.0 * float(res.cost)


def _terms(kind: str, theta: FloatArray, coef: FloatArray) -> FloatArray:
    """MATLAB-style terms (N, 3), rows (a_i, b_i, c_i), from θ and the linear coefficients."""
    if kind == "gauss":
        n_terms = theta.size // 2
        return np.column_stack([coef, theta[:n_terms], theta[n_terms:]])
    p, q = coef[: theta.size], coef[theta.size :]
    # p sin(bt) + q cos(bt) = hypot(p, q) sin(bt + atan2(q, p)).
    return np.column_stack([np.hypot(p, q), theta, np.arctan2(q, p)])


def _bounds(kind: str, tc: FloatArray, order: int) -> tuple[FloatArray, FloatArray]:
    """Bounds of θ for centred time ``tc`` (gauss: centres then widths; sin: frequencies)."""
    span = float(tc[-1] - tc[0])
    dt = float(np.median(np.diff(tc)))
    if kind == "gauss":
        reach = (0.5 + GAUSS_CENTRE_MARGIN) * span
        # A bump narrower than the sample spacing would fit single samples, not the curve.
        lower = np.concatenate([np.full(order, -reach), np.full(order, dt)])
        upper = np.concatenate(
            [np.full(order, reach), np.full(order, GAUSS_MAX_WIDTH_OVER_SPAN * span)]
        )
        return lower, upper
    # Frequencies above the sampling's Nyquist limit π/dt alias onto lower ones.
    return np.zeros(order), np.full(order, np.pi / dt)


def _gauss_starts(t: FloatArray, order: int) -> list[FloatArray]:
    """Starts θ0: centres (centred time, s) evenly over the record, at several widths (s)."""
    span = float(t[-1] - t[0])
    spacing = span / order
    centres = -0.5 * span + (np.arange(order) + 0.5) * spacing
    return [np.concatenate([centres, np.full(order, f * spacing)]) for f in GAUSS_START_WIDTHS]


def _sin_starts(t: FloatArray, order: int, omega: float) -> list[FloatArray]:
    """Starts θ0 (rad/s): harmonics 1..N of ω, and a slow offset term plus harmonics 1..N-1.

    MATLAB's sinN has no constant term; the slow term (the lowest scanned Fourier frequency,
    a quarter cycle over the record) lets one sine play the offset a0 of the Fourier fit.
    """
    slow = float(omega_grid(t, order)[0])
    harmonics = omega * np.arange(1, order + 1)
    return [harmonics, np.concatenate(([slow], harmonics[:-1]))]
