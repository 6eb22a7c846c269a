"""The impaired leg: per-episode impairment values (weakness, spasticity, reduced range).

Pure numpy. An :class:`ImpairmentSample` is drawn once per episode from
:class:`exo_rl.config.env.ImpairmentConfig` with the environment's generator; the model builder uses
its strengths (the wearer's actuators' peak torque) and the environment's step turns its
spasticity and range-of-motion values into joint torques at every control step
(:func:`exo_rl.envs.wearer_control.resistance_torque`, compiled).

- Weakness: strength s ∈ [0, 1] scales the wearer's torque and its peak (s · healthy peak).
- Spasticity (Lance 1980: a velocity-dependent increase in tonic stretch reflexes): above a
  stretch-velocity threshold v0 the joint resists with τ = -k (|ω| - v0) sign(ω).
- Reduced range of motion: outside [lo, hi] a stiff contracture pushes back,
  τ = -K_ROM · (distance beyond the bound); a stiff knee is a knee range such as (0°, 30°).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from exo_rl.config.impairment import ImpairmentConfig, JointImpairmentConfig
from exo_rl.config.section import Drawn, drawn_bounds
from exo_rl.names import SIDES, JointName, Side

FloatArray = NDArray[np.float64]

# Stiffness of a contracture beyond the reduced range of motion, N·m/rad: 5° beyond the bound
# costs about 26 N·m, the order of the passive joint moments reported near the ends of the
# normal ranges (Riener & Edrich 1999, J. Biomech. 32:539-544); a modelling assumption.
ROM_STIFFNESS_NM_PER_RAD = 300.0


@dataclass(frozen=True)
class JointImpairment:
    """Impairment of one joint for one episode (SI units).

    Attributes:
        strength: fraction of healthy strength, 0-1.
        spasticity_nm_s_per_rad: resistance gain above the threshold, N·m·s/rad.
        spasticity_threshold_rad_s: stretch velocity threshold, rad/s.
        rom_rad: reduced range of motion (clinical), rad, or None.
        spasticity_direction: +1 resists flexion only (spastic extensors), -1 extension only
            (spastic flexors), 0 both.
    """

    strength: float = 1.0
    spasticity_nm_s_per_rad: float = 0.0
    spasticity_threshold_rad_s: float = 0.0
    rom_rad: tuple[float, float] | None = None
    spasticity_direction: int = 0


@dataclass(frozen=True)
class ImpairmentSample:
    """The impairment of one episode: which leg, and each of its joints.

    Attributes:
        side: the impaired leg.
        hip: its hip.
        knee: its knee.
        ankle: its ankle.
    """

    side: Side
    hip: JointImpairment
    knee: JointImpairment
    ankle: JointImpairment

    def joint(self, side: Side, joint: JointName) -> JointImpairment:
        """The impairment of ``joint`` on ``side`` (healthy on the other leg)."""
        if side != self.side:
            return HEALTHY_JOINT
        impairment: JointImpairment = getattr(self, joint)
        return impairment

    def strength(self, side: Side, joint: JointName) -> float:
        """Fraction of healthy strength of one joint."""
        return self.joint(side, joint).strength


HEALTHY_JOINT = JointImpairment()


def healthy(side: Side = "left") -> ImpairmentSample:
    """No impairment on either leg (``side`` is nominal)."""
    return ImpairmentSample(side, HEALTHY_JOINT, HEALTHY_JOINT, HEALTHY_JOINT)


# Sign of the joint velocity that stretches the spastic muscles (0: either sign).
_DIRECTIONS = {"both": 0, "flexion": 1, "extension": -1}


def _uniform(rng: np.random.Generator, value: Drawn) -> float:
    """A number as it is; a range's draw (a range [x, x], and a number, draw nothing)."""
    lo, hi = drawn_bounds(value)
    return lo if lo == hi else float(rng.uniform(lo, hi))


def _sample_joint(cfg: JointImpairmentConfig, rng: np.random.Generator) -> JointImpairment:
    rom = (
        None
        if cfg.rom_deg is None
        else (
            math.radians(_uniform(rng, cfg.rom_deg[0])),
            math.radians(_uniform(rng, cfg.rom_deg[1])),
        )
    )
    return JointImpairment(
        strength=_uniform(rng, cfg.strength),
        spasticity_nm_s_per_rad=_uniform(rng, cfg.spasticity_nm_s_per_rad),
        spasticity_threshold_rad_s=math.radians(cfg.spasticity_threshold_deg_s),
        rom_rad=rom,
        spasticity_direction=_DIRECTIONS[cfg.spasticity_direction],
    )


def sample_impairment(cfg: ImpairmentConfig, rng: np.random.Generator) -> ImpairmentSample:
    """Draws one episode's impairment (side first, then hip, knee, ankle, in that order)."""
    side: Side = cfg.side if cfg.side != "random" else SIDES[int(rng.integers(2))]
    return ImpairmentSample(
        side=side,
        hip=_sample_joint(cfg.hip, rng),
        knee=_sample_joint(cfg.knee, rng),
        ankle=_sample_joint(cfg.ankle, rng),
    )
