"""The motor-sizing grid: wearers x cadences x body-weight support x strength, per joint and phase.

Each (wearer, cadence, support) case is one gait cycle of
:func:`exo_rl.studies.loaded.loaded_cycle`: the hip and knee torque the walk takes. The impaired
leg's strength s then splits it: the wearer gives what it can, up to s x its healthy peak
(``env.neural``'s N·m per kg x body mass, the cap the environment's impairment puts on the wearer's
servos), and the exoskeleton the rest, ``τ_exo = τ - clip(τ, -s·peak, s·peak)``. At s = 0 the
exoskeleton drives the joint alone, as in the paper's motor sizing.

Per joint (hip, knee) and phase (swing, stance, from the ground reaction's own stance) the
exoskeleton's peak and RMS torque, the joint's peak speed over the samples where the
exoskeleton works, and the peak mechanical power |τ_exo · q̇|.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from exo_rl.body.exo import fitting_height_range
from exo_rl.config.env import EnvConfig
from exo_rl.config.section import fixed_choice, fixed_number
from exo_rl.config.sizing import SizingConfig
from exo_rl.names import MOTORISED_JOINTS, SIDES, JointName
from exo_rl.studies.loaded import LoadedCycle, loaded_cycle

FloatArray = NDArray[np.float64]
PHASES = ("swing", "stance")
SIZED_SIDE = "right"  # the legs are mirror images half a cycle apart; one is sized


@dataclass(frozen=True)
class Case:
    """One walk of the grid.

    Attributes:
        height_m: stature, m.
        mass_kg: body mass, kg.
        bmi_kg_m2: its body-mass index, kg/m².
        cadence_steps_per_min: cadence, steps/min.
        body_weight_support: fraction of body weight the harness lifts.
    """

    height_m: float
    mass_kg: float
    bmi_kg_m2: float
    cadence_steps_per_min: float
    body_weight_support: float

    def env_config(self, base: EnvConfig) -> EnvConfig:
        """``base`` with this case's wearer, cadence and support."""
        stride_s = 2.0 * 60.0 / self.cadence_steps_per_min
        return base.model_copy(
            update={
                "wearer": base.wearer.model_copy(
                    update={"height_m": self.height_m, "mass_kg": self.mass_kg}
                ),
                "gait": base.gait.model_copy(update={"stride_time_s": stride_s}),
                "support": base.support.model_copy(
                    update={"body_weight_support": self.body_weight_support}
                ),
            }
        )


def grid_cases(base: EnvConfig, sizing: SizingConfig) -> list[Case]:
    """Every case of the grid: statures over the fitting range of the wearer's proportions."""
    wearer = base.wearer
    low, high = fitting_height_range(
        fixed_choice(wearer.table, "wearer.table"),
        fixed_choice(wearer.sex, "wearer.sex"),
        fixed_number(wearer.thigh_length_scale, "wearer.thigh_length_scale"),
        fixed_number(wearer.shank_length_scale, "wearer.shank_length_scale"),
    )
    statures = np.linspace(low, high, sizing.statures)
    return [
        Case(float(h), float(bmi * h**2), bmi, cadence, bws)
        for h in statures
        for bmi in sizing.bmi_kg_m2
        for cadence in sizing.cadence_steps_per_min
        for bws in sizing.body_weight_support
    ]


@dataclass(frozen=True)
class JointDemand:
    """The exoskeleton's demand at one joint in one phase of one case at one strength.

    Attributes:
        peak_torque_nm: max |τ_exo|, N·m.
        rms_torque_nm: RMS of τ_exo over the phase, N·m.
        peak_speed_rad_s: max |q̇| where τ_exo ≠ 0, rad/s (0 if the exoskeleton is idle).
        peak_power_w: max |τ_exo q̇|, W.
    """

    peak_torque_nm: float
    rms_torque_nm: float
    peak_speed_rad_s: float
    peak_power_w: float


def exo_share(torque_nm: FloatArray, wearer_peak_nm: float, strength: float) -> FloatArray:
    """The part of ``torque_nm`` a wearer of this strength cannot give, N·m (same shape)."""
    cap = strength * wearer_peak_nm
    return np.asarray(torque_nm - np.clip(torque_nm, -cap, cap), np.float64)


def demand(tau_exo: FloatArray, speed: FloatArray) -> JointDemand:
    """Peak and RMS torque, peak speed and peak power of one joint over one phase's samples."""
    if tau_exo.size == 0:
        return JointDemand(0.0, 0.0, 0.0, 0.0)
    working = tau_exo != 0.0
    return JointDemand(
        peak_torque_nm=float(np.abs(tau_exo).max()),
        rms_torque_nm=float(np.sqrt(np.mean(tau_exo**2))),
        peak_speed_rad_s=float(np.abs(speed[working]).max()) if working.any() else 0.0,
        peak_power_w=float(np.abs(tau_exo * speed).max()),
    )


@dataclass(frozen=True)
class CaseResult:
    """One case: its cycle's torques and speeds, and the demand at each strength.

    Attributes:
        case: the case.
        torque_nm: the walk's hip and knee torque over the cycle, sized leg, N·m, (N, 2).
        speed_rad_s: the joints' speeds, rad/s, (N, 2).
        stance: the sized leg's stance, (N,).
        wearer_peak_nm: the wearer's healthy peak at hip and knee, N·m, (2,).
        demands: [strength][joint][phase] → JointDemand.
    """

    case: Case
    torque_nm: FloatArray
    speed_rad_s: FloatArray
    stance: NDArray[np.bool_]
    wearer_peak_nm: FloatArray
    demands: dict[float, dict[JointName, dict[str, JointDemand]]]

    def exo_torque_nm(self, strength: float) -> FloatArray:
        """The exoskeleton's hip and knee torque over the cycle at a strength, N·m, (N, 2)."""
        return np.stack(
            [exo_share(self.torque_nm[:, j], self.wearer_peak_nm[j], strength) for j in range(2)],
            axis=-1,
        )


def evaluate_case(base: EnvConfig, sizing: SizingConfig, case: Case) -> CaseResult:
    """Walks one case and computes its demand at every strength of the grid."""
    cfg = case.env_config(base)
    cycle: LoadedCycle = loaded_cycle(cfg, n_samples=sizing.samples_per_cycle)
    side = SIDES.index(SIZED_SIDE)
    n_joints = len(MOTORISED_JOINTS)
    torque = cycle.torque_nm[:, side, :n_joints]
    speed = cycle.qd[:, side, :n_joints]
    stance = cycle.stance[:, side]
    peaks = np.array(
        [getattr(cfg.neural, f"{j}_peak_nm_per_kg") * case.mass_kg for j in MOTORISED_JOINTS]
    )
    demands: dict[float, dict[JointName, dict[str, JointDemand]]] = {}
    for strength in sizing.strength:
        demands[strength] = {}
        for j, joint in enumerate(MOTORISED_JOINTS):
            tau_exo = exo_share(torque[:, j], float(peaks[j]), strength)
            demands[strength][joint] = {
                phase: demand(tau_exo[mask], speed[mask, j])
                for phase, mask in (("swing", ~stance), ("stance", stance))
            }
    return CaseResult(case, torque, speed, stance, peaks, demands)


def _evaluate(args: tuple[EnvConfig, SizingConfig, Case]) -> CaseResult:
    return evaluate_case(*args)


def run_grid(
    base: EnvConfig, sizing: SizingConfig, on_done: Callable[[int], None] | None = None
) -> list[CaseResult]:
    """Every case of the grid, in :func:`grid_cases` order, on ``sizing.workers`` processes.

    Args:
        base: the environment config the cases vary (wearer, cadence, support).
        sizing: the grid.
        on_done: called with 1 after each finished case (a progress bar).

    Raises:
        ExoskeletonFitError: if no stature of ``base.wearer``'s table and sex fits Table 1
            (de Leva's women: :func:`exo_rl.body.exo.fitting_height_range`).
    """
    jobs = [(base, sizing, case) for case in grid_cases(base, sizing)]
    out: list[CaseResult] = []
    with contextlib.ExitStack() as stack:
        if sizing.workers == 1:
            results: Iterator[CaseResult] = map(_evaluate, jobs)
        else:
            pool = stack.enter_context(ProcessPoolExecutor(max_workers=sizing.workers))
            chunk = max(1, math.ceil(len(jobs) / (4 * sizing.workers)))
            results = pool.map(_evaluate, jobs, chunksize=chunk)
        for result in results:
            out.append(result)
            if on_done is not None:
                on_done(1)
    return out
