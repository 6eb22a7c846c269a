"""The reference gait in the compiled step: one row of series coefficients per leg joint.

:func:`gait_coefficients` lays the gait's Fourier series out as an array once per environment;
:func:`joint_reference` evaluates one joint's row inside the compiled step. It gives the values
of :meth:`exo_rl.gait.reference.GaitReference.state` and ``ankle_state`` to a few ulp
(``tests/envs/test_kernels.py``). The wearer walks it on its own gait clock (:func:`gait_clock`,
:func:`gait_time`, :func:`varied_reference`: stride-to-stride variability) with its knee kept
off the exoskeleton's stop (:func:`floored_reference`): :func:`wearer_reference`, what the
servo targets of :mod:`exo_rl.envs.wearer_control`, the observation's reference angles and
the tracking term all use.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from exo_rl.envs.compiled import compiled
from exo_rl.gait.reference import GaitReference
from exo_rl.gait.series import FourierSeries
from exo_rl.names import N_LEG, SIDES

FloatArray = NDArray[np.float64]


def gait_coefficients(gait: GaitReference) -> FloatArray:
    """The gait as one row per leg joint: [ω, lag, a0, a_1..a_N, b_1..b_N].

    Rows are flat side-major (left hip, knee, ankle, right ...); the joint's angle at time t
    is the row's series at t - lag (lag T/2 on the left, as ``GaitReference.state``). A gait
    without an ankle series gets a zero row (the neutral ankle).
    """
    series: list[tuple[FourierSeries | None, float]] = []
    for side in SIDES:
        lag = 0.5 * gait.period_s if side == "left" else 0.0
        series += [(gait.hip, lag), (gait.knee, lag), (gait.ankle, lag)]
    order = max(s.order for s, _ in series if s is not None)
    rows = np.zeros((N_LEG, 3 + 2 * order))
    for k, (s, lag) in enumerate(series):
        rows[k, 0], rows[k, 1] = (gait.hip.omega if s is None else s.omega), lag
        if s is not None:
            rows[k, 2] = s.a0
            rows[k, 3 : 3 + s.order] = s.a
            rows[k, 3 + order : 3 + order + s.order] = s.b
    return rows


@compiled
def joint_reference(gait: FloatArray, k: int, t: float) -> tuple[float, float]:
    """(angle, velocity) of leg joint ``k`` at time ``t`` from its row of ``gait``.

    The harmonics come from the angle-sum recurrence: one sine and one cosine per call.
    """
    omega = gait[k, 0]
    order = (gait.shape[1] - 3) // 2
    theta = omega * (t - gait[k, 1])
    c1, s1 = math.cos(theta), math.sin(theta)
    cn, sn = c1, s1
    q, qd = gait[k, 2], 0.0
    for n in range(1, order + 1):
        a, b = gait[k, 2 + n], gait[k, 2 + order + n]
        q += a * cn + b * sn
        qd += n * omega * (b * cn - a * sn)
        cn, sn = cn * c1 - sn * s1, sn * c1 + cn * s1
    return q, qd


# A stride's time and amplitude are drawn within this many standard deviations of nominal.
MAX_DEVIATIONS = 3.0


def gait_clock(
    period_s: float,
    until_s: float,
    stride_time_cv: float,
    amplitude_cv: float,
    rng: np.random.Generator,
) -> FloatArray:
    """The wearer's strides of one episode: rows [start, stride time, amplitude], (n, 3).

    Stride-to-stride variability: each stride (right heel strike to the next) has its own
    time, nominal × (1 + stride_time_cv · z), and amplitude of every joint's excursion about
    its mean, 1 + amplitude_cv · z' (z, z' standard normal within ±:data:`MAX_DEVIATIONS`):
    healthy adults walk with a stride-time coefficient of variation of about 1-3 %, more
    after a stroke or in older age (Hausdorff et al. 1997, J Appl Physiol 82:262). The first
    stride (from time 0, the reference heel strike before the episode's start) is nominal,
    as is the second's amplitude, so that the episode starts on the reference; the rows
    cover ``until_s``. No variability (both cv 0): no rows (:func:`gait_time` is then the
    identity).
    """
    if stride_time_cv == 0.0 and amplitude_cv == 0.0:
        return np.zeros((0, 3))
    rows = [(0.0, period_s, 1.0)]
    while rows[-1][0] + rows[-1][1] <= until_s:
        z = np.clip(rng.standard_normal(2), -MAX_DEVIATIONS, MAX_DEVIATIONS)
        start = rows[-1][0] + rows[-1][1]
        amplitude = 1.0 if len(rows) == 1 else 1.0 + amplitude_cv * float(z[1])
        rows.append((start, period_s * (1.0 + stride_time_cv * float(z[0])), amplitude))
    return np.array(rows, dtype=np.float64)


@compiled
def gait_time(clock: FloatArray, period_s: float, t: float) -> tuple[float, float, float, float]:
    """The wearer's gait clock at time ``t`` (s): (τ, dτ/dt, a, da/dt).

    τ, the gait time, s: i · T + T (t - S_i) / T_i in stride i (start S_i, time T_i, T the
    nominal stride), so that τ passes the reference's heel strikes at the wearer's own;
    a, the amplitude of the joints' excursions, from stride i's A_i at its start to the
    next stride's at its end, linearly. Without rows (no variability), (t, 1, 1, 0); beyond
    the last row, nominal strides.
    """
    n = clock.shape[0]
    if n == 0:
        return t, 1.0, 1.0, 0.0
    i = max(int(np.searchsorted(clock[:, 0], t, side="right")) - 1, 0)
    start, stride, amplitude = clock[i, 0], clock[i, 1], clock[i, 2]
    if t >= start + stride:  # past the rows: nominal strides
        end = start + stride
        return (i + 1) * period_s + (t - end), 1.0, clock[n - 1, 2], 0.0
    following = clock[i + 1, 2] if i + 1 < n else amplitude
    u = (t - start) / stride
    a_rate = (following - amplitude) / stride
    return period_s * (i + u), period_s / stride, amplitude + u * (following - amplitude), a_rate


@compiled
def varied_reference(
    gait: FloatArray, k: int, clock_at: tuple[float, float, float, float]
) -> tuple[float, float]:
    """(angle, velocity) of leg joint ``k`` on the wearer's gait clock ``clock_at``.

    ``clock_at`` is :func:`gait_time`'s (τ, dτ/dt, a, da/dt): the angle a0 + a (q(τ) - a0)
    about the joint's mean a0, its velocity by the chain rule. The nominal clock (1, 0 for
    the rates, a = 1) gives :func:`joint_reference` at τ itself.
    """
    tau, rate, a, a_rate = clock_at
    q, qd = joint_reference(gait, k, tau)
    if rate == 1.0 and a == 1.0 and a_rate == 0.0:
        return q, qd
    mean = gait[k, 2]
    return mean + a * (q - mean), a * qd * rate + a_rate * (q - mean)


@compiled
def floored_reference(q: float, qd: float, floor: float, width: float) -> tuple[float, float]:
    """A joint's reference (angle ``q``, velocity ``qd``) bent smoothly onto ``floor``, rad.

    q' = floor + w · softplus((q - floor) / w), q̇' = q̇ · sigmoid((q - floor) / w): q itself
    well above the floor, approaching the floor (never below it) with the velocity fading as
    q goes under, so that a servo following it decelerates the joint instead of driving it
    into the stop behind the floor. Used for the knee in terminal swing, which the hamstrings
    brake before full extension (Perry & Burnfield, *Gait Analysis*, 2nd ed., 2010, ch. 4;
    in the OpenSim trial the extending knee slows from about 300 to 130 deg/s over its last
    5 deg). A ``floor`` of -inf leaves the reference as it is.

    Args:
        q: reference angle, rad.
        qd: reference velocity, rad/s.
        floor: the least angle of the result, rad.
        width: w, rad (> 0): how gradually the reference bends onto the floor.
    """
    if floor == -math.inf:
        return q, qd
    z = (q - floor) / width
    if z > 0.0:
        softplus = z + math.log1p(math.exp(-z))
        sigmoid = 1.0 / (1.0 + math.exp(-z))
    else:
        softplus = math.log1p(math.exp(z))
        sigmoid = math.exp(z) / (1.0 + math.exp(z))
    return floor + width * softplus, qd * sigmoid


@compiled
def wearer_reference(
    gait: FloatArray,
    k: int,
    clock_at: tuple[float, float, float, float],
    floor: float,
    width: float,
) -> tuple[float, float]:
    """(angle, velocity) of leg joint ``k`` as the wearer aims at it.

    The reference on its gait clock (:func:`varied_reference`), bent onto the joint's
    ``floor`` (:func:`floored_reference`; -inf: none): what the servo targets, the
    observation's reference and the tracking term all use.
    """
    q, qd = varied_reference(gait, k, clock_at)
    return floored_reference(q, qd, floor, width)
