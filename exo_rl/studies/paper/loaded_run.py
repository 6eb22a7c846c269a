"""The paper's loaded Adams run (section 3.2.2, Figs. 14-19) in MuJoCo: the numbers of section 6.

The paper's wearer (75.16 kg, 1.80 m) on the exoskeleton, the waist held upright with its
translation free (exo_rl's overground mode), the feet on the floor, no harness, from a left heel
strike for 2.5 s. Three computations (module docstrings say why):

* the walk of the wearer model (:mod:`exo_rl.studies.walking`) with foot-floor contact, which
gives the
  paper's figures: joint torques with their spikes, centre-of-mass excursions, velocities and
  accelerations, the phase between the legs;
* the torque of the loaded legs by inverse dynamics with a quasi-static ground reaction
  (:mod:`exo_rl.studies.loaded`), free of contact transients, which motor sizing uses;
* the kinematic drive of :mod:`exo_rl.studies.driven` (the Adams method itself), whose loaded
  torques do not converge as it stiffens: the reason for the other two.

:mod:`exo_rl.studies.paper.loaded_report` lays the numbers out beside the paper's and draws the
figures.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np
from numpy.typing import NDArray

from exo_rl.config.env import EnvConfig, GaitConfig, NeuralConfig, SupportConfig
from exo_rl.evaluation.cycles import contact_edges, debounced_contact
from exo_rl.evaluation.metrics import phase_lag_cycles
from exo_rl.gait.refit import IK_FILE
from exo_rl.gait.storage import clinical_from_opensim, read_storage
from exo_rl.names import SEGMENTS, SIDES
from exo_rl.sim.plan import reference_gait
from exo_rl.studies.driven.model import DriveSettings
from exo_rl.studies.driven.run import DrivenCase, DrivenRun, drive
from exo_rl.studies.loaded import LoadedCycle
from exo_rl.studies.paper.analysis import ID_FILE
from exo_rl.studies.paper.simulation import PAPER_WEARER_CONFIG
from exo_rl.studies.walking import record_walk

FloatArray = NDArray[np.float64]

# The paper's numbers (section 3.2.2): spike times (s), run length (s); its COM excursions are
# evaluation.metrics.PAPER_COM_EXCURSION_MM.
PAPER_RUN_S = 2.5
PAPER_CONTACT_SPIKE_S = 0.58  # right foot strikes the floor
PAPER_TOE_OFF_SPIKE_S = 0.73  # stance to swing
# Statistics leave out the start-up transient (the paper names a spike at the start too).
SETTLE_S = 0.3
# A spike is the largest |τ| within this time after a heel strike or a toe-off.
SPIKE_WINDOW_S = 0.05
# Contact runs and gaps shorter than about this merge (foot rolling over heel and toe).
DEBOUNCE_S = 0.04
# The wearer servos' bandwidth in the walks (env.neural.natural_frequency_hz), Hz: the default
# and two others, to show how much the contact walk's torques depend on it.
BANDWIDTHS_HZ = (4.0, 3.0, 6.0)
KINEMATIC_STIFFNESS = (3e4, 1e5, 1e6)  # N·m/rad, the Adams-style drive of the legs
M_TO_MM = 1000.0
HIP, KNEE = 0, 1


def loaded_config(preset: str, bandwidth_hz: float = BANDWIDTHS_HZ[0]) -> EnvConfig:
    """The paper's loaded run: its wearer, waist upright and free to translate, no harness."""
    return EnvConfig(
        wearer=PAPER_WEARER_CONFIG,
        support=SupportConfig(mode="overground", body_weight_support=0.0),
        gait=GaitConfig(preset=preset),
        neural=NeuralConfig(natural_frequency_hz=bandwidth_hz),
    )


@dataclass(frozen=True)
class TorqueFigures:
    """Swing peaks and stance ranges of hip and knee over both legs, N·m.

    Attributes:
        swing_peak_nm: max |τ| in swing, (hip, knee).
        stance_range_nm: (min, max) in stance, (2, 2) [joint, (min, max)].
    """

    swing_peak_nm: tuple[float, float]
    stance_range_nm: FloatArray


def _torque_figures(torque: FloatArray, stance: NDArray[np.bool_]) -> TorqueFigures:
    """Torque (N, 2, 2) [sample, side, joint], stance (N, 2)."""
    swing = [np.abs(torque[~stance[:, s], s]).max(axis=0) for s in range(2)]
    lo = [torque[stance[:, s], s].min(axis=0) for s in range(2)]
    hi = [torque[stance[:, s], s].max(axis=0) for s in range(2)]
    peak = np.max(swing, axis=0)
    rng = np.stack([np.min(lo, axis=0), np.max(hi, axis=0)], axis=-1)
    return TorqueFigures((float(peak[0]), float(peak[1])), rng)


@dataclass(frozen=True)
class WalkSummary:
    """The paper's figures and numbers from one contact walk.

    Attributes:
        gait: gait preset.
        bandwidth_hz: the wearer servos' bandwidth.
        torques: swing peaks and stance ranges (stance from the debounced foot contact).
        contact_spike_nm: max |τ| of (hip, knee) within SPIKE_WINDOW_S after a heel strike.
        toe_off_spike_nm: the same after a toe-off.
        first_contact_s: time of the first heel strike of the right foot since the start, s.
        first_toe_off_s: time of the first toe-off of the left foot since the start, s.
        com_excursion_mm: vertical range of thigh, shank and foot COM, mean of the legs, mm.
        phase_lag_cycles: left behind right, hip angle and hip torque, fraction of a cycle.
        tracking_rms_deg: RMS of q - q_ref of (hip, knee) over both legs, deg.
        peak_speed_deg_s: max |q̇| of (hip, knee) over both legs, deg/s.
        peak_acceleration_deg_s2: max |q̈| of (hip, knee) over both legs, deg/s².
        swing_contact_fraction: share of the reference's swing time a foot spends on the floor.
        run: the walk.
    """

    gait: str
    bandwidth_hz: float
    torques: TorqueFigures
    contact_spike_nm: tuple[float, float]
    toe_off_spike_nm: tuple[float, float]
    first_contact_s: float
    first_toe_off_s: float
    com_excursion_mm: dict[str, float]
    phase_lag_cycles: tuple[float, float]
    tracking_rms_deg: tuple[float, float]
    peak_speed_deg_s: tuple[float, float]
    peak_acceleration_deg_s2: tuple[float, float]
    swing_contact_fraction: float
    run: DrivenRun


def _spike(run: DrivenRun, times: list[FloatArray], side_of: list[int]) -> tuple[float, float]:
    peak = np.zeros(2)
    for events, side in zip(times, side_of, strict=True):
        for t in events:
            inside = (run.time_s >= t) & (run.time_s < t + SPIKE_WINDOW_S)
            if inside.any():
                peak = np.maximum(peak, np.abs(run.torque_nm[inside, side]).max(axis=0))
    return float(peak[0]), float(peak[1])


def summarize_walk(run: DrivenRun, gait: str, bandwidth_hz: float) -> WalkSummary:
    """The paper's numbers of one walk (statistics after SETTLE_S)."""
    dt = float(run.time_s[1] - run.time_s[0])
    t0 = float(run.time_s[0])
    half = round(DEBOUNCE_S / dt)
    stance = np.stack(
        [debounced_contact(run.in_contact[:, s].astype(float), half) for s in range(2)], -1
    )
    edges = [contact_edges(stance[:, s], run.time_s, dt) for s in range(2)]
    strikes, toe_offs = [e[0] for e in edges], [e[1] for e in edges]
    steady = run.time_s >= t0 + SETTLE_S
    torque = run.torque_nm[steady]
    right, left = SIDES.index("right"), SIDES.index("left")
    late = [e[e >= t0 + SETTLE_S] for e in strikes]
    late_off = [e[e >= t0 + SETTLE_S] for e in toe_offs]
    z = run.com_m[steady, :, :, 1]
    excursion: dict[str, float] = {
        seg: float(M_TO_MM * np.mean(z[:, :, k].max(axis=0) - z[:, :, k].min(axis=0)))
        for k, seg in enumerate(SEGMENTS)
    }
    lags = tuple(
        phase_lag_cycles(x[:, left], x[:, right], dt, run.period_s)
        for x in (run.q[steady, :, HIP], run.torque_nm[steady, :, HIP])
    )
    err = np.rad2deg(run.q[steady, :, :2] - run.q_ref[steady, :, :2])
    rms = np.sqrt(np.mean(err**2, axis=(0, 1)))
    first_strike = strikes[right][strikes[right] >= t0 + SETTLE_S]
    first_off = toe_offs[left][toe_offs[left] >= t0 + SETTLE_S]
    ref_stance = _reference_stance(run)
    swing_contact = float(np.mean(run.in_contact[steady][~ref_stance[steady]]))
    return WalkSummary(
        gait=gait,
        bandwidth_hz=bandwidth_hz,
        torques=_torque_figures(torque, stance[steady]),
        contact_spike_nm=_spike(run, list(late), [0, 1]),
        toe_off_spike_nm=_spike(run, list(late_off), [0, 1]),
        first_contact_s=float(first_strike[0] - t0) if first_strike.size else float("nan"),
        first_toe_off_s=float(first_off[0] - t0) if first_off.size else float("nan"),
        com_excursion_mm=excursion,
        phase_lag_cycles=(float(lags[0]), float(lags[1])),
        tracking_rms_deg=(float(rms[0]), float(rms[1])),
        peak_speed_deg_s=peak_deg(run.qd[steady]),
        peak_acceleration_deg_s2=peak_deg(run.qdd[steady]),
        swing_contact_fraction=swing_contact,
        run=run,
    )


def peak_deg(x: FloatArray) -> tuple[float, float]:
    """Largest |x| of hip and knee over samples and legs, in degrees, from (N, 2, 3) radians."""
    top = np.rad2deg(np.abs(x[:, :, :2]).max(axis=(0, 1)))
    return float(top[0]), float(top[1])


def _reference_stance(run: DrivenRun) -> NDArray[np.bool_]:
    """Stance of each leg by the reference's clock (toe-off of the gait), (N, 2)."""
    phase = np.mod(run.time_s / run.period_s, 1.0)
    lags = {"left": 0.5, "right": 0.0}
    return np.stack([np.mod(phase - lags[s], 1.0) < run.toe_off_phase for s in SIDES], -1)


def walk(preset: str, bandwidth_hz: float = BANDWIDTHS_HZ[0]) -> WalkSummary:
    """The contact walk of the paper's loaded run, from a left heel strike for 2.5 s."""
    cfg = loaded_config(preset, bandwidth_hz)
    start = 0.5 * reference_gait(cfg).period_s  # left heel strike on the gait clock
    return summarize_walk(record_walk(cfg, start, PAPER_RUN_S), preset, bandwidth_hz)


def kinematic_drive_figures(preset: str, stiffness: float) -> TorqueFigures:
    """The Adams-style kinematic drive of both loaded legs (ankles along the gait)."""
    cfg = loaded_config(preset)
    start = 0.5 * reference_gait(cfg).period_s
    case = DrivenCase(cfg, DriveSettings(stiffness_nm_per_rad=stiffness, ankle="gait"), start,
                      PAPER_RUN_S)  # fmt: skip
    run = drive(case)
    steady = run.time_s >= start + SETTLE_S
    stance = np.stack([run.in_contact[steady, s] for s in range(2)], -1)
    return _torque_figures(run.torque_nm[steady], stance)


def loaded_figures(cycle: LoadedCycle) -> TorqueFigures:
    """Swing peaks and stance ranges of the inverse dynamics with the ground reaction."""
    return _torque_figures(cycle.torque_nm[:, :, :2], cycle.stance)


def trial_figures(data_dir: Path | None) -> TorqueFigures | None:
    """The OpenSim trial's own inverse dynamics (right leg, its measured ground reaction)."""
    if data_dir is None:
        return None
    from exo_rl.gait.reference import load_refit_data

    events = load_refit_data()["gait_events"]
    ik = read_storage(data_dir / IK_FILE)
    osim = read_storage(data_dir / ID_FILE)
    tau = clinical_from_opensim(
        osim.column("hip_flexion_r_moment"), osim.column("knee_angle_r_moment")
    )
    t = ik.time
    stance = (t >= events["right_heel_strike_s"]) & (t <= events["right_toe_off_s"])
    both = np.stack([tau, tau], axis=1)  # one leg measured: use it for both
    return _torque_figures(both, np.stack([stance, stance], -1))
