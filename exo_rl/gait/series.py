"""Truncated Fourier series with exact analytic derivatives.

y(t) = a0 + Σ_{n=1..N} [a_n cos(n ω t) + b_n sin(n ω t)]

This is MATLAB's ``fourierN`` model, the form of the paper's eqs. 21-22.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class FourierSeries:
    """A truncated Fourier series y(t) = a0 + Σ a_n cos(nωt) + b_n sin(nωt).

    Attributes:
        a0: constant term, in the unit of y.
        a: cosine coefficients a_1..a_N, shape (N,), unit of y.
        b: sine coefficients b_1..b_N, shape (N,), unit of y.
        omega: fundamental angular frequency ω, rad/s (period 2π/ω s).
    """

    a0: float
    a: tuple[float, ...]
    b: tuple[float, ...]
    omega: float

    def __post_init__(self) -> None:
        if len(self.a) != len(self.b):
            raise ValueError(
                f"FourierSeries needs as many cosine as sine coefficients, got "
                f"{len(self.a)} and {len(self.b)}"
            )
        values = (self.a0, *self.a, *self.b, self.omega)
        if not all(np.isfinite(values)):
            raise ValueError(f"FourierSeries coefficients must be finite, got {values}")
        if self.omega <= 0.0:
            raise ValueError(f"FourierSeries omega must be > 0 rad/s, got {self.omega}")

    @classmethod
    def from_arrays(cls, a0: float, a: ArrayLike, b: ArrayLike, omega: float) -> FourierSeries:
        """Builds a series from array-like coefficients."""
        return cls(
            float(a0),
            tuple(float(v) for v in np.ravel(a)),
            tuple(float(v) for v in np.ravel(b)),
            float(omega),
        )

    @property
    def order(self) -> int:
        """Number of harmonics N."""
        return len(self.a)

    @property
    def period(self) -> float:
        """Period 2π/ω, in s."""
        return 2.0 * np.pi / self.omega

    def __call__(self, t: ArrayLike) -> FloatArray:
        """Value y(t); ``t`` of any shape, in s."""
        return self.derivative(t, 0)

    def derivative(self, t: ArrayLike, order: int = 1) -> FloatArray:
        """Exact k-th time derivative d^k y / dt^k at ``t`` (any shape, s).

        Uses d/dt cos(nωt) = -nω sin(nωt) and d/dt sin(nωt) = nω cos(nωt), so the k-th
        derivative of a_n cos + b_n sin is (nω)^k [a_n cos(nωt + kπ/2) + b_n sin(nωt + kπ/2)].
        """
        if order < 0:
            raise ValueError(f"derivative order must be >= 0, got {order}")
        t_arr = np.asarray(t, dtype=np.float64)
        if not np.all(np.isfinite(t_arr)):
            raise ValueError("FourierSeries evaluated at a non-finite time")
        n = np.arange(1, self.order + 1, dtype=np.float64)
        phase = np.multiply.outer(t_arr, n * self.omega) + order * np.pi / 2.0
        gain = (n * self.omega) ** order
        out = (np.cos(phase) * (gain * np.asarray(self.a))).sum(axis=-1)
        out += (np.sin(phase) * (gain * np.asarray(self.b))).sum(axis=-1)
        if order == 0:
            out = out + self.a0
        return np.asarray(out, dtype=np.float64)

    def derivatives(self, t: ArrayLike, orders: tuple[int, ...]) -> tuple[FloatArray, ...]:
        """The derivatives of several ``orders`` at ``t``, from one evaluation of the harmonics.

        The k-th derivative of a_n cos(nωt) + b_n sin(nωt) is (nω)^k times a_n cos + b_n sin
        of nωt + kπ/2, i.e. the cosine and sine of nωt turned by k quarter turns: computed
        once for every order (:meth:`derivative` computes one order).
        """
        if any(k < 0 for k in orders):
            raise ValueError(f"derivative orders must be >= 0, got {orders}")
        t_arr = np.asarray(t, dtype=np.float64)
        if not np.all(np.isfinite(t_arr)):
            raise ValueError("FourierSeries evaluated at a non-finite time")
        n = np.arange(1, self.order + 1, dtype=np.float64)
        phase = np.multiply.outer(t_arr, n * self.omega)
        cos, sin = np.cos(phase), np.sin(phase)
        a, b = np.asarray(self.a), np.asarray(self.b)
        out = []
        for k in orders:
            gain = (n * self.omega) ** k
            # (cos, sin) of x + kπ/2: (c, s), (-s, c), (-c, -s), (s, -c) for k mod 4
            c, s = [(cos, sin), (-sin, cos), (-cos, -sin), (sin, -cos)][k % 4]
            y = (c * (gain * a)).sum(axis=-1) + (s * (gain * b)).sum(axis=-1)
            out.append(np.asarray(y + self.a0 if k == 0 else y, dtype=np.float64))
        return tuple(out)

    def cycle_derivatives(
        self, period_s: float, n_samples: int, start: float, orders: tuple[int, ...]
    ) -> tuple[FloatArray, ...]:
        """:meth:`derivatives` at t = (start + j / n_samples) · period_s, j = 0 .. n - 1.

        Over the phase p = t / period_s the series is a0 + Σ a_n cos(n Ω p) + b_n sin(n Ω p)
        with Ω = ω · period_s, and d^k/dt^k = period_s^-k d^k/dp^k: the phase-domain values
        are the same for every stride time of one gait (Ω stays 2π), so they are computed
        once per coefficients, Ω, grid and orders (:func:`_phase_derivatives`) and scaled.
        """
        turns = self.omega * period_s
        unit = _phase_derivatives(self.a0, self.a, self.b, turns, n_samples, start, orders)
        return tuple(y / period_s**k for y, k in zip(unit, orders, strict=True))

    def scaled(self, factor: float) -> FourierSeries:
        """The series with every coefficient multiplied by ``factor`` (e.g. a unit change)."""
        return FourierSeries(
            self.a0 * factor,
            tuple(v * factor for v in self.a),
            tuple(v * factor for v in self.b),
            self.omega,
        )

    def plus(self, other: FourierSeries) -> FourierSeries:
        """The sum of two series of the same ω and order."""
        if other.omega != self.omega or other.order != self.order:
            raise ValueError(
                f"can only add series of one ω and order, got ω {self.omega} / {other.omega} "
                f"and order {self.order} / {other.order}"
            )
        return FourierSeries.from_arrays(
            self.a0 + other.a0,
            np.add(self.a, other.a),
            np.add(self.b, other.b),
            self.omega,
        )

    def time_scaled(self, rate: float) -> FourierSeries:
        """The same shape traversed ``rate`` times faster: y'(t) = y(rate · t)."""
        if rate <= 0.0 or not np.isfinite(rate):
            raise ValueError(f"time-scaling rate must be a positive finite number, got {rate}")
        return FourierSeries(self.a0, self.a, self.b, self.omega * rate)

    def shifted(self, t0: float) -> FourierSeries:
        """The series re-expressed on a shifted clock: y'(t) = y(t + t0), same ω."""
        n = np.arange(1, self.order + 1) * self.omega * t0
        a = np.asarray(self.a)
        b = np.asarray(self.b)
        # a cos(n ω (t+t0)) + b sin(n ω (t+t0)), expanded with the angle-sum identities.
        a_new = a * np.cos(n) + b * np.sin(n)
        b_new = b * np.cos(n) - a * np.sin(n)
        return FourierSeries.from_arrays(self.a0, a_new, b_new, self.omega)


@functools.lru_cache(maxsize=256)
def _phase_derivatives(
    a0: float,
    a: tuple[float, ...],
    b: tuple[float, ...],
    turns: float,
    n_samples: int,
    start: float,
    orders: tuple[int, ...],
) -> tuple[FloatArray, ...]:
    """The phase-domain derivatives of :meth:`FourierSeries.cycle_derivatives`, kept.

    d^k y / dp^k of y(p) = a0 + Σ a_n cos(n Ω p) + b_n sin(n Ω p), Ω = ``turns``, at
    p = start + j / n_samples (j < n), for each k of ``orders`` (read-only arrays).
    """
    p = start + np.arange(n_samples) / n_samples
    series = FourierSeries(a0, a, b, turns)  # the series over the phase: ω = Ω, t = p
    out = series.derivatives(p, orders)
    for y in out:
        y.flags.writeable = False
    return out
