"""Numbers of the paper analysis, computed (none typed in except the paper's own).

Each function returns plain data for the report's sections (:mod:`exo_rl.studies.paper.report`) to
print and plot.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import NDArray
from scipy.signal import butter, filtfilt, savgol_filter

from exo_rl.body.anthropometry import WearerBody
from exo_rl.body.exo import DEFAULT_EXO, ExoLinks
from exo_rl.gait.reference import GaitReference, gait_from_refit, load_gait, load_refit_data
from exo_rl.gait.refit import HIP_COLUMN, IK_FILE, KNEE_COLUMN, refit_opensim_trial
from exo_rl.gait.storage import clinical_from_opensim, read_storage
from exo_rl.robot.dynamics import Equations, GaitTorques, TwoLinkLeg, gait_torques, inverse_dynamics
from exo_rl.robot.kinematics import (
    clinical_from_dh,
    dh_from_clinical,
    forward_kinematics,
    inverse_kinematics,
    paper_forward_kinematics,
    paper_inverse_kinematics,
)
from exo_rl.robot.legs import combined_leg

FloatArray = NDArray[np.float64]

# The paper's motor sizing (abstract, section 3.2.2): swing-phase drive torque limits, N·m.
PAPER_SWING_LIMITS_NM = {"hip": 60.0, "knee": 40.0}
# The paper's loaded-run stance ranges (section 3.2.2), N·m.
PAPER_STANCE_RANGES_NM = {"hip": (-208.0, 295.0), "knee": (-95.0, 105.0)}
# Section 2.3 worked examples: l1, l2, l3 in m; FK θ; IK pose (x, y) m and foot angle.
EXAMPLE_LENGTHS_M = (0.517, 0.415, 0.063)
FK_EXAMPLE_THETA = (np.pi / 2, 0.0, np.pi / 6)
FK_EXAMPLE_PAPER = (-0.0315, 0.9866, np.deg2rad(120.0))
IK_EXAMPLE_POSE = (0.6867, 0.6725)
IK_EXAMPLE_PAPER_THETA = (np.pi / 6, np.pi / 6, 0.0)
IK_EXAMPLE_PAPER_PHI = np.pi / 2  # as printed; θ = (π/6, π/6, 0) needs π/3
SAMPLES_PER_CYCLE = 1000


def paper_model_leg(
    wearer: WearerBody, exo: ExoLinks | None = DEFAULT_EXO, check_fit: bool = True
) -> TwoLinkLeg:
    """The wearer's two-link leg as the paper models it: centres of mass on the link axes.

    Eqs. 19-20 have no centre-of-mass offsets; every comparison in this analysis uses this leg
    so that published and corrected equations see the same parameters.
    """
    return combined_leg(wearer, exo, check_fit=check_fit, com_offsets=False)


@dataclass(frozen=True)
class KinematicsExamples:
    """The worked examples of section 2.3, recomputed.

    Attributes:
        fk_pose: ^0T_3 of the FK example, (4, 4).
        fk_printed_eq2_y: y of the FK example by eq. 2 as printed, m.
        ik_theta: exo_rl's IK of the IK example with φ = π/3, positive knee branch, rad (3,).
        ik_eq6_printed_phi: eq. 6 as printed with the printed φ = π/2, rad (3,).
        ik_eq6_consistent_phi: eq. 6 as printed with φ = π/3, rad (3,).
    """

    fk_pose: FloatArray
    fk_printed_eq2_y: float
    ik_theta: FloatArray
    ik_eq6_printed_phi: FloatArray
    ik_eq6_consistent_phi: FloatArray


def kinematics_examples() -> KinematicsExamples:
    """Recomputes the FK and IK worked examples of the paper."""
    x, y = IK_EXAMPLE_POSE
    phi = float(np.sum(IK_EXAMPLE_PAPER_THETA))
    return KinematicsExamples(
        fk_pose=forward_kinematics(FK_EXAMPLE_THETA, EXAMPLE_LENGTHS_M),
        fk_printed_eq2_y=float(paper_forward_kinematics(FK_EXAMPLE_THETA, EXAMPLE_LENGTHS_M)[1, 3]),
        ik_theta=inverse_kinematics(x, y, phi, EXAMPLE_LENGTHS_M, knee="positive"),
        ik_eq6_printed_phi=paper_inverse_kinematics(x, y, IK_EXAMPLE_PAPER_PHI, EXAMPLE_LENGTHS_M),
        ik_eq6_consistent_phi=paper_inverse_kinematics(x, y, phi, EXAMPLE_LENGTHS_M),
    )


@dataclass(frozen=True)
class GaitFitRow:
    """How well a gait preset reproduces the OpenSim trial.

    Attributes:
        preset: gait preset name.
        rms_error_deg: RMS error against the trial, (hip, knee), deg.
        range_deg: (min, max) of hip and knee flexion over one cycle, deg, shape (2, 2).
        periods_s: periods of the hip and knee series, s.
    """

    preset: str
    rms_error_deg: tuple[float, float]
    range_deg: FloatArray
    periods_s: tuple[float, float]


@dataclass(frozen=True)
class TrialCurves:
    """The trial's right hip and knee flexion on the gait clock (clinical signs, deg)."""

    time_s: FloatArray
    hip_deg: FloatArray
    knee_deg: FloatArray


def read_trial(data_dir: Path, heel_strike_s: float) -> TrialCurves:
    """Reads the trial's right hip and knee, as clinical angles against time since heel strike."""
    ik = read_storage(data_dir / IK_FILE)
    clinical = clinical_from_opensim(ik.column(HIP_COLUMN), ik.column(KNEE_COLUMN))
    return TrialCurves(
        time_s=ik.time - heel_strike_s, hip_deg=clinical[:, 0], knee_deg=clinical[:, 1]
    )


def gait_fit_rows(trial: TrialCurves | None) -> list[GaitFitRow]:
    """RMS error against the trial, ranges and periods of each gait preset."""
    rows = []
    for name in ("paper", "opensim_refit"):
        gait = load_gait(name)
        cycle = np.rad2deg(gait.state_at_phase(np.arange(SAMPLES_PER_CYCLE) / SAMPLES_PER_CYCLE).q)
        rms = (float("nan"), float("nan"))
        if trial is not None:
            q = np.rad2deg(gait.state(trial.time_s).q)
            err = q - np.stack([trial.hip_deg, trial.knee_deg], axis=-1)
            rms = (float(np.sqrt(np.mean(err[:, 0] ** 2))), float(np.sqrt(np.mean(err[:, 1] ** 2))))
        rows.append(
            GaitFitRow(
                preset=name,
                rms_error_deg=rms,
                range_deg=np.stack([cycle.min(axis=0), cycle.max(axis=0)], axis=-1),
                periods_s=(gait.hip.period, gait.knee.period),
            )
        )
    return rows


Load = Literal["human", "human+exo"]


@dataclass(frozen=True)
class TorqueRow:
    """Peak swing and stance torques of the two-link leg along a gait.

    Attributes:
        gait: gait preset.
        equations: "paper" (eqs. 19-20 as printed) or "corrected".
        load: "human" (segments alone) or "human+exo".
        swing_peak_nm: max |τ| in swing, (hip, knee), N·m.
        stance_peak_nm: max |τ| in stance, (hip, knee), N·m (free-leg model, no ground force).
        curves: the torques over the cycle.
    """

    gait: str
    equations: Equations
    load: Load
    swing_peak_nm: tuple[float, float]
    stance_peak_nm: tuple[float, float]
    curves: GaitTorques

    @property
    def within_limits(self) -> bool:
        """True if both swing peaks are under the paper's 60 / 40 N·m."""
        hip, knee = self.swing_peak_nm
        return hip <= PAPER_SWING_LIMITS_NM["hip"] and knee <= PAPER_SWING_LIMITS_NM["knee"]


def torque_rows(
    wearer: WearerBody, gaits: tuple[GaitReference, ...] | None = None
) -> list[TorqueRow]:
    """Swing and stance peaks for every gait × equations × load combination."""
    gaits = gaits or (load_gait("paper"), load_gait("opensim_refit"))
    legs: dict[Load, TwoLinkLeg] = {
        "human": paper_model_leg(wearer, None),
        "human+exo": paper_model_leg(wearer),
    }
    equation_sets: tuple[Equations, ...] = ("paper", "corrected")
    rows = []
    for gait in gaits:
        for load, leg in legs.items():
            for equations in equation_sets:
                curves = gait_torques(leg, gait, SAMPLES_PER_CYCLE, equations=equations)
                swing, stance = curves.peak_abs("swing"), curves.peak_abs("stance")
                rows.append(
                    TorqueRow(
                        gait=gait.name,
                        equations=equations,
                        load=load,
                        swing_peak_nm=(float(swing[0]), float(swing[1])),
                        stance_peak_nm=(float(stance[0]), float(stance[1])),
                        curves=curves,
                    )
                )
    return rows


@dataclass(frozen=True)
class OrderRow:
    """Swing peaks of the wearer + exoskeleton along a shared-ω refit of a given order.

    Attributes:
        order: number of harmonics of the refit.
        rmse_deg: RMSE of the refit, (hip, knee), deg.
        swing_peak_nm: max |τ| in swing, corrected equations, (hip, knee), N·m.
    """

    order: int
    rmse_deg: tuple[float, float]
    swing_peak_nm: tuple[float, float]


def order_rows(data_dir: Path, wearer: WearerBody, orders: tuple[int, ...]) -> list[OrderRow]:
    """How the torque peaks depend on the order of the gait fit.

    Accelerations weigh harmonic n by n² ω², so the upper harmonics of a fit (which carry the
    trial's sub-degree noise) move the torque more than the angle.
    """
    leg = paper_model_leg(wearer)
    rows = []
    for order in orders:
        data = refit_opensim_trial(data_dir, order)
        peaks = gait_torques(leg, gait_from_refit(data), SAMPLES_PER_CYCLE).peak_abs("swing")
        stats = data["fit"]
        rows.append(
            OrderRow(
                order=order,
                rmse_deg=(stats[HIP_COLUMN]["rmse_deg"], stats[KNEE_COLUMN]["rmse_deg"]),
                swing_peak_nm=(float(peaks[0]), float(peaks[1])),
            )
        )
    return rows


ID_FILE = "subject01_walk1_inverse_dynamics.sto"
# Savitzky-Golay differentiation of the 60 Hz trial: 9 samples (0.13 s), quartic, so that a
# 2 Hz gait harmonic passes almost unchanged while sample-to-sample noise is not amplified.
SG_WINDOW = 9
SG_POLYORDER = 4
# Low-pass cut-offs tried before differentiating (zero-lag 4th-order Butterworth), Hz; 6 Hz is
# the customary cut-off for gait inverse dynamics.
LOWPASS_HZ = (6.0, 4.0)
LOWPASS_ORDER = 4


@dataclass(frozen=True)
class TrialIdRow:
    """Swing-phase hip and knee torque of the trial's right leg by one method.

    Attributes:
        label: the method.
        swing_peak_nm: max |τ| over the trial's swing samples, (hip, knee) flexor torques, N·m.
        rms_vs_opensim_nm: RMS difference from OpenSim's inverse dynamics there, N·m, or None.
    """

    label: str
    swing_peak_nm: tuple[float, float]
    rms_vs_opensim_nm: tuple[float, float] | None


def _smoothed(x: FloatArray, dt: float, cutoff_hz: float | None) -> tuple[FloatArray, ...]:
    if cutoff_hz is not None:
        b, a = butter(LOWPASS_ORDER, cutoff_hz / (0.5 / dt))
        x = filtfilt(b, a, x)
    return tuple(
        np.asarray(savgol_filter(x, SG_WINDOW, SG_POLYORDER, deriv=k, delta=dt), np.float64)
        for k in range(3)
    )


def _moving_pelvis_torques(data_dir: Path, leg: TwoLinkLeg, cutoff_hz: float | None) -> FloatArray:
    """Two-link torques with the trial's pelvis tilt and translation (clinical flexor torques).

    θ1 = pelvis_tilt + hip_flexion (both turn about the same axis in Gait2354, so their sum is
    the thigh's angle from the vertical); the hip's acceleration is taken as the pelvis
    origin's (the 0.1 m lever to the hip centre under a few degrees of tilt is neglected).
    """
    ik = read_storage(data_dir / IK_FILE)
    dt = float(np.median(np.diff(ik.time)))
    thigh_deg = ik.column("pelvis_tilt") + ik.column(HIP_COLUMN)
    clinical = np.deg2rad(clinical_from_opensim(thigh_deg, ik.column(KNEE_COLUMN)))
    theta = dh_from_clinical(clinical[:, 0], clinical[:, 1])[:, :2]
    hip, knee = (_smoothed(theta[:, j], dt, cutoff_hz) for j in range(2))
    x_acc = _smoothed(ik.column("pelvis_tx"), dt, cutoff_hz)[2]
    z_acc = _smoothed(ik.column("pelvis_ty"), dt, cutoff_hz)[2]
    q, qd, qdd = (np.stack([hip[k], knee[k]], axis=-1) for k in range(3))
    tau = inverse_dynamics(leg, q, qd, qdd, hip_acceleration=np.stack([x_acc, z_acc], axis=-1))
    return clinical_from_dh(tau)


def trial_id_rows(data_dir: Path, wearer: WearerBody) -> list[TrialIdRow]:
    """Swing torques of the trial by OpenSim's inverse dynamics and by exo_rl's models."""
    events = load_refit_data()["gait_events"]
    ik = read_storage(data_dir / IK_FILE)
    osim = read_storage(data_dir / ID_FILE)
    if osim.time.shape != ik.time.shape or np.abs(osim.time - ik.time).max() > 1e-3:
        raise ValueError(f"{ID_FILE} and {IK_FILE} do not share their sample times")
    t = ik.time
    swing = (t < events["right_heel_strike_s"]) | (t > events["right_toe_off_s"])
    # OpenSim's generalised forces share their coordinates' signs.
    reference = clinical_from_opensim(
        osim.column("hip_flexion_r_moment"), osim.column("knee_angle_r_moment")
    )
    leg = paper_model_leg(wearer, None)
    gait = load_gait()
    ref = gait.state(t - events["right_heel_strike_s"])
    q, qd, qdd = (dh_from_clinical(x[:, 0], x[:, 1])[:, :2] for x in (ref.q, ref.qd, ref.qdd))
    fixed = clinical_from_dh(inverse_dynamics(leg, q, qd, qdd))
    methods: list[tuple[str, FloatArray]] = [
        ("two-link, hip fixed, pelvis upright, refit gait (the paper's model)", fixed),
        (
            "two-link + the trial's pelvis tilt and translation, raw coordinates",
            _moving_pelvis_torques(data_dir, leg, None),
        ),
    ]
    methods += [
        (
            f"the same, coordinates low-passed at {fc:g} Hz",
            _moving_pelvis_torques(data_dir, leg, fc),
        )
        for fc in LOWPASS_HZ
    ]

    def peak(tau: FloatArray) -> tuple[float, float]:
        top = np.abs(tau[swing]).max(axis=0)
        return float(top[0]), float(top[1])

    rows = [TrialIdRow(f"OpenSim inverse dynamics (`{ID_FILE}`)", peak(reference), None)]
    for label, tau in methods:
        rms = np.sqrt(np.mean((tau[swing] - reference[swing]) ** 2, axis=0))
        rows.append(TrialIdRow(label, peak(tau), (float(rms[0]), float(rms[1]))))
    return rows
