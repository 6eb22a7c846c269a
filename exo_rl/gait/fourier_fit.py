"""The Fourier least squares of the Table 4 fits: the frequency ω found globally, shared.

The Fourier fit is global in ω by variable projection: at fixed ω the coefficients are exact
linear least squares, so the SSE is a function of ω alone (:func:`projected_sse`), scanned on a
dense grid whose best minima are polished by a bounded scalar minimiser (:func:`omega_grid`
gives the range and why the global minimum lies in it). The paper's gait data have a second,
worse minimum (hip: ω ≈ 3.19 against 5.05 rad/s) that traps a local optimiser started from a
poor ω. Several signals sampled at the same times may share one ω, the one of their smallest
summed SSE (:func:`fourier_series_fits`).

The fits with their statistics: :mod:`exo_rl.gait.fitting`.
"""

from __future__ import annotations

from typing import Final

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize_scalar

from exo_rl.gait.series import FourierSeries

FloatArray = NDArray[np.float64]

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


def fourier_series_fits(
    t: FloatArray, ys: FloatArray, order: int, omega: float | None = None
) -> list[FourierSeries]:
    """Least-squares Fourier series of the columns of ``ys``, all with one ω.

    Args:
        t: sample times, shape (n,), s, strictly increasing (checked by the caller).
        ys: the signals as columns, shape (n, k), any unit (one per column).
        order: N >= 1, number of harmonics.
        omega: the shared ω, rad/s; None: the global optimum of the summed SSE.

    Returns:
        One series per column, in order, on the raw clock of ``t`` (y in the column's unit).
    """
    t_mid = 0.5 * (t[0] + t[-1])
    tc = t - t_mid
    if omega is None:
        omega = _global_omega(tc, ys, order, omega_grid(t, order))
    coef = _linear_fourier(tc, ys, omega, order)[0]
    fits = []
    for j in range(ys.shape[1]):
        centred = FourierSeries.from_arrays(
            coef[0, j], coef[1 : order + 1, j], coef[order + 1 :, j], omega
        )
        # Back from the centred clock (t - t_mid) to the raw times the caller gave.
        fits.append(centred.shifted(-t_mid))
    return fits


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
