"""The reference gait in the compiled step: one row of series coefficients per leg joint.

:func:`gait_coefficients` lays the gait's Fourier series out as an array once per environment;
:func:`joint_reference` evaluates one joint's row inside the compiled step (the servo targets
of :mod:`exo_rl.envs.wearer_control`, the observation's reference angles, the tracking term).
It gives the values of :meth:`exo_rl.gait.reference.GaitReference.state` and
``ankle_state`` to a few ulp (``tests/envs/test_kernels.py``).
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
