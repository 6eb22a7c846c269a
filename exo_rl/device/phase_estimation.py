"""The gait phase estimated on the device, from the thighs' angles and the insoles.

A device has no simulator clock: it must infer where in the stride the wearer is. This is the
thigh's phase portrait of Quintero et al. 2018 ("Continuous-phase control of a powered
knee-ankle prosthesis: amputee experiments across speeds and inclines", IEEE Trans. Robotics
34(3):686-701; the portrait idea from Holgate, Bohler and Sugar 2008, IEEE BioRob): the thigh's
angle q and its integral Φ = ∫(q - q̄) dt (q̄ the mean angle over the last stride), each
centred and scaled by its range over the last stride, trace a loop once per stride, and the
polar angle of the point on it is the phase,

    θ = atan2((Φ - c_Φ) / r_Φ, (q - c_q) / r_q),   phase = map(θ - θ_strike)  (mod 1).

The integral, unlike the angle's rate, turns monotonically through the cycle (the rate's loop
turns back in terminal swing, when the hip retracts before heel strike) and needs no
differentiation of a quantised encoder. ``map`` undoes the loop's uneven pace: it is the
reference gait's own phase against its loop's polar angle, the reference run through the same
filters (without it the polar angle strays up to 7 % of a cycle from the phase on the reference
itself). θ_strike puts 0 at the leg's heel strike: at each heel strike the insole sees (a
contact that rises at least :data:`MIN_STRIDE_FRACTION` of a stride after the last, the foot
off the floor for :data:`MIN_SWING_FRACTION` of one before) it moves
toward the polar angle there. The integral leaks with time constant :data:`LEAK_STRIDES`
strides, so that a changed mean angle does not wind it up, and the first heel strike sets it
to the reference's value at a heel strike (it started from 0 at an unknown phase).

Each leg has its own loop (the impaired one's is distorted but calibrated the same way); the
right leg's phase is the circular mean of the right leg's and the left leg's plus half a cycle.
Until a leg has walked a stride its centres, ranges and θ_strike are the reference gait's (the
gait the device was set to: the reference of its model of the wearer,
:func:`exo_rl.device.fitting.device_env`, as the analytic baselines have it). The hip angle
is the thigh's angle here: the model's pelvis does not pitch.
:class:`DeviceReference` gives the reference a device shows at the phase it estimates.

Pure numpy, one update per control step (:meth:`PhasePortrait.update`), state in the object.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from exo_rl.gait.reference import GaitReference
from exo_rl.names import HALF_CYCLE, SIDES

FloatArray = NDArray[np.float64]
Readings = NDArray[np.floating[Any]]  # one sensor's values per leg (left, right)
TWO_PI = 2.0 * math.pi
MIN_STRIDE_FRACTION = 0.6  # a heel strike sooner than this after the last is a bounce
MIN_SWING_FRACTION = 0.2  # nor is one after the foot was off for less (a flicker at toe-off)
STRIKE_GAIN = 0.5  # how far each heel strike moves θ_strike toward its polar angle
LEAK_STRIDES = 0.25  # the integral's leak, in strides (longer: slower to settle)
SETTLE_CYCLES = 6  # reference cycles run through the filter before its loop is read
REFERENCE_SAMPLES = 2000  # phases of the device's reference table per cycle


def _wrap(angle: FloatArray | float) -> FloatArray:
    """Angles into (-π, π]."""
    return np.asarray(np.angle(np.exp(1j * np.asarray(angle, dtype=np.float64))))


def leaky_integral(
    phi: FloatArray, q: FloatArray, mean: FloatArray, dt: float, tau: float
) -> FloatArray:
    """One step of Φ̇ = (q - q̄) - Φ / τ (explicit Euler), per leg."""
    return phi + dt * ((q - mean) - phi / tau)


def _polar(q: FloatArray, phi: FloatArray, centre: FloatArray, half: FloatArray) -> FloatArray:
    """The loop's polar angle per leg; centre and half (legs, 2: angle, integral)."""
    return np.arctan2((phi - centre[:, 1]) / half[:, 1], (q - centre[:, 0]) / half[:, 0])


class PhasePortrait:
    """The streaming estimator of the right leg's gait phase (module docstring)."""

    def __init__(self, gait: GaitReference, dt_s: float) -> None:
        """An estimator for a wearer set to ``gait``, updated every ``dt_s`` seconds."""
        self.gait = gait  # the reference the device was set to
        self.reference = DeviceReference(gait)  # and what it shows at a phase
        self.dt_s, self.stride_s = float(dt_s), float(gait.period_s)
        self.tau_s = LEAK_STRIDES * self.stride_s
        n = 2 * max(round(self.stride_s / (2.0 * self.dt_s)), 4)  # even: a sample at 0.5
        step = self.stride_s / n  # about dt_s
        phases = np.arange(SETTLE_CYCLES * n) / n
        q = np.stack([gait.state_at_phase(phases, side).q[:, 0] for side in SIDES], axis=1)
        mean = q[-n:].mean(axis=0)
        phi = np.zeros((q.shape[0], len(SIDES)))
        for k in range(1, q.shape[0]):
            phi[k] = leaky_integral(phi[k - 1], q[k], mean, step, self.tau_s)
        q, phi = q[-n:], phi[-n:]  # the last cycle, settled
        top = np.stack([q.max(axis=0), phi.max(axis=0)], axis=1)
        bottom = np.stack([q.min(axis=0), phi.min(axis=0)], axis=1)
        centre, half = (top + bottom) / 2.0, (top - bottom) / 2.0
        polar = np.stack([_polar(q[k], phi[k], centre, half) for k in range(n)])
        strikes = (n // 2, 0)  # the samples of the left and right heel strikes
        strike = np.array([polar[k, s] for s, k in enumerate(strikes)])
        self._phi_strike = np.array([phi[k, s] for s, k in enumerate(strikes)])
        right = np.unwrap(polar[:, 1] - strike[1])  # the right leg's loop from its strike
        right -= right[0]
        if not np.all(np.diff(right) > 0.0):
            raise ValueError("the reference's thigh loop does not turn monotonically")
        phase = np.arange(n) / n
        self._map = (np.append(right, TWO_PI), np.append(phase, 1.0))
        self._prior = (mean, centre, half, strike)
        self.reset()

    def reset(self) -> None:
        """Back to the priors (a new episode, a new wearer)."""
        mean, centre, half, strike = self._prior
        self.mean, self.centre, self.half = mean.copy(), centre.copy(), half.copy()
        self.strike_angle = strike.copy()  # left, right
        self.phi = np.zeros(len(SIDES))
        self._sum = np.zeros(len(SIDES))
        self._count = np.zeros(len(SIDES), int)
        self._top = np.full((len(SIDES), 2), -np.inf)
        self._bottom = np.full((len(SIDES), 2), np.inf)
        self._since = np.full(len(SIDES), np.inf)
        self._contact = np.ones(len(SIDES), bool)  # no strike at the first sample
        self._off = np.zeros(len(SIDES))  # how long each foot has been off the floor, s
        self.strikes = np.zeros(len(SIDES), int)

    def update(self, hip_rad: Readings, contact: Readings) -> float:
        """The right leg's phase in [0, 1) after one control step's readings.

        Args:
            hip_rad: (left, right) hip (thigh) angles, rad.
            contact: (left, right) insole contact, 0 or 1.
        """
        q = np.asarray(hip_rad, dtype=np.float64)
        self.phi = leaky_integral(self.phi, q, self.mean, self.dt_s, self.tau_s)
        point = np.stack([q, self.phi], axis=1)
        self._top, self._bottom = np.maximum(self._top, point), np.minimum(self._bottom, point)
        self._sum += q
        self._count += 1
        self._since += self.dt_s
        polar = _polar(q, self.phi, self.centre, self.half)
        touching = np.asarray(contact) > 0.5
        for s in range(len(SIDES)):
            if touching[s] and not self._contact[s]:
                swung = self._off[s] >= MIN_SWING_FRACTION * self.stride_s
                if swung and self._since[s] >= MIN_STRIDE_FRACTION * self.stride_s:
                    self._strike(s, float(polar[s]))
        self._off = np.where(touching, 0.0, self._off + self.dt_s)
        self._contact = touching
        own = np.interp(_wrap(polar - self.strike_angle) % TWO_PI, *self._map)
        right = np.array([own[0] + HALF_CYCLE, own[1]])
        mean = math.atan2(float(np.sin(TWO_PI * right).sum()), float(np.cos(TWO_PI * right).sum()))
        return (mean / TWO_PI) % 1.0

    def _strike(self, s: int, polar: float) -> None:
        """Leg ``s`` struck the floor: θ_strike moves toward ``polar``, the loop is renewed."""
        if self.strikes[s] == 0:  # the integral started from 0 at an unknown phase:
            self.phi[s] = self._phi_strike[s]  # the reference's at a heel strike
        else:
            self.strike_angle[s] += STRIKE_GAIN * float(_wrap(polar - self.strike_angle[s]))
            top, bottom = self._top[s], self._bottom[s]
            if np.all(top > bottom):  # what the leg did since its last strike (a stride)
                self.centre[s], self.half[s] = (top + bottom) / 2.0, (top - bottom) / 2.0
                self.mean[s] = self._sum[s] / self._count[s]
        self._top[s], self._bottom[s] = -np.inf, np.inf
        self._sum[s], self._count[s] = 0.0, 0
        self._since[s] = 0.0
        self.strikes[s] += 1


class DeviceReference:
    """The reference a device shows at an estimated phase, from a table of its gait.

    ``gait``'s angles of the motors' joints (left hip, knee, right hip, knee) over the right
    leg's cycle at :data:`REFERENCE_SAMPLES` phases, interpolated linearly (the error is below
    1e-5 rad; evaluating the gait's series each step would cost 0.4 ms).
    """

    def __init__(self, gait: GaitReference) -> None:
        """The table of ``gait`` (the device's model of the wearer's)."""
        self.period_s = float(gait.period_s)
        phase = np.arange(REFERENCE_SAMPLES + 1) / REFERENCE_SAMPLES
        self._phase = phase
        self._q = np.concatenate([gait.state_at_phase(phase, side).q for side in SIDES], axis=1)

    def at(self, phase: float, lookahead_s: tuple[float, ...]) -> FloatArray:
        """The angles at the right leg's ``phase``, then at each look-ahead time after it, rad.

        Flat (4 × (1 + len(lookahead_s)),): the layout of ``reference_angle_rad``.
        """
        at = (phase + np.asarray((0.0, *lookahead_s)) / self.period_s) % 1.0
        rows = [np.interp(at, self._phase, self._q[:, m]) for m in range(self._q.shape[1])]
        return np.stack(rows, axis=1).ravel()
