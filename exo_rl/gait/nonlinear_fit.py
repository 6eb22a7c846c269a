"""The Gaussian and sine fits of Table 4: variable-projection nonlinear least squares.

``gauss``: y = Σ a_i exp(-((t - b_i)/c_i)²); ``sin``: y = Σ a_i sin(b_i t + c_i), terms
(a_i, b_i, c_i), i = 1..N. Each is linear in the a_i (and, for the sine, in the pair
a_i cos c_i, a_i sin c_i), so the fit runs over the remaining nonlinear parameters θ with the
linear ones projected out (Kaufman's Jacobian), bounded, from several deterministic starts:
good, not provably global. The fits with their statistics: :mod:`exo_rl.gait.fitting`.
"""

from __future__ import annotations

from typing import Final

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

from exo_rl.gait.fourier_fit import omega_grid

FloatArray = NDArray[np.float64]

# Widest Gaussian allowed, in record lengths: wider bumps are indistinguishable from a constant.
GAUSS_MAX_WIDTH_OVER_SPAN: Final = 4.0
# Starting Gaussian widths, in units of the centre spacing span/N (narrow, touching, overlapping).
GAUSS_START_WIDTHS: Final = (0.5, 1.0, 2.0)
# Gaussian centres may lie this many record lengths outside the record (tails act as trends).
GAUSS_CENTRE_MARGIN: Final = 1.0
# Evaluations each nonlinear start gets before the best one is run to convergence: enough to
# rank the starts (the good ones converge in ~50-500), bounding the cost of the poor ones.
SCREEN_NFEV: Final = 200


def model_value(kind: str, t: FloatArray, terms: FloatArray) -> FloatArray:
    """Value of a gauss or sin model.

    Args:
        kind: "gauss" or "sin".
        t: times, shape (n,), s.
        terms: the model's terms, shape (N, 3), rows (a_i, b_i, c_i) as in the module docstring.

    Returns:
        y, shape (n,), in the unit of the a_i.
    """
    a, b, c = terms[:, 0], terms[:, 1], terms[:, 2]
    if kind == "gauss":
        return np.asarray(np.exp(-(((t[:, None] - b) / c) ** 2)) @ a, dtype=np.float64)
    return np.asarray(np.sin(np.outer(t, b) + c) @ a, dtype=np.float64)


def gauss_terms(t: FloatArray, y: FloatArray, order: int) -> FloatArray:
    """Least-squares gaussN terms of y(t), from starts spread over the record.

    Args:
        t: sample times, shape (n,), s, strictly increasing (checked by the caller).
        y: samples, shape (n,), any unit.
        order: N >= 1, number of terms.

    Returns:
        The terms, shape (N, 3), rows (a_i, b_i, c_i) on the raw clock of ``t``.
    """
    return _fit_terms("gauss", t, y, _gauss_starts(t, order))


def sin_terms(t: FloatArray, y: FloatArray, order: int, omega: float) -> FloatArray:
    """Least-squares sinN terms of y(t), started from the harmonics of ω.

    Args:
        t: sample times, shape (n,), s, strictly increasing (checked by the caller).
        y: samples, shape (n,), any unit.
        order: N >= 1, number of terms.
        omega: the starting fundamental, rad/s (the Fourier fit's).

    Returns:
        The terms, shape (N, 3), rows (a_i, b_i, c_i) on the raw clock of ``t``.
    """
    return _fit_terms("sin", t, y, _sin_starts(t, order, omega))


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


def _fit_terms(kind: str, t: FloatArray, y: FloatArray, starts: list[FloatArray]) -> FloatArray:
    """Variable-projection least squares from each start θ0 (centred time): the best terms.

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
    return terms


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
