"""The paper's loaded Adams run (section 3.2.2, Figs. 14-19) in MuJoCo: the report's section 6.

The paper's wearer (75.16 kg, 1.80 m) on the exoskeleton, the waist held upright with its
translation free (exo_rl's overground mode), the feet on the floor, no harness, from a left heel
strike for 2.5 s. Three computations (module docstrings say why):

* the walk of the wearer model (:mod:`exo_rl.walking`) with foot-floor contact, which gives the
  paper's figures: joint torques with their spikes, centre-of-mass excursions, velocities and
  accelerations, the phase between the legs;
* the torque of the loaded legs by inverse dynamics with a quasi-static ground reaction
  (:mod:`exo_rl.loaded`), free of contact transients, which motor sizing uses;
* the kinematic drive of :mod:`exo_rl.driven` (the Adams method itself), whose loaded torques
  grow with its stiffness: the reason for the other two.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from numpy.typing import NDArray

from exo_rl.config import EnvConfig, GaitConfig, NeuralConfig, SupportConfig
from exo_rl.driven import DrivenCase, DrivenRun, DriveSettings, drive
from exo_rl.evaluation.metrics import contact_edges, debounced_contact, phase_lag_cycles
from exo_rl.gait.reference import PRESETS
from exo_rl.gait.refit import IK_FILE
from exo_rl.gait.storage import read_storage
from exo_rl.kinematics import clinical_from_opensim
from exo_rl.loaded import LoadedCycle, loaded_cycle
from exo_rl.markdown import md_table
from exo_rl.model_parts import reference_gait
from exo_rl.names import SEGMENTS, SIDES
from exo_rl.paper.analysis import ID_FILE, PAPER_STANCE_RANGES_NM, PAPER_SWING_LIMITS_NM
from exo_rl.paper.simulation import PAPER_WEARER_CONFIG
from exo_rl.walking import record_walk

FloatArray = NDArray[np.float64]

# The paper's numbers (section 3.2.2): COM excursions (mm), spike times (s), run length (s).
PAPER_COM_EXCURSION_MM = {"thigh": 41.1, "shank": 116.9, "foot": 213.6}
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
FIGURE_DPI = 110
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
        peak_speed_deg_s=_peak_deg(run.qd[steady]),
        peak_acceleration_deg_s2=_peak_deg(run.qdd[steady]),
        swing_contact_fraction=swing_contact,
        run=run,
    )


def _peak_deg(x: FloatArray) -> tuple[float, float]:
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


def _range(r: FloatArray) -> str:
    return f"{r[0]:.0f}..{r[1]:.0f}"


def _plot_walk(summary: WalkSummary, cycle: LoadedCycle, path: Path) -> None:
    run = summary.run
    t = run.time_s - run.time_s[0]
    fig, axes = plt.subplots(3, 2, figsize=(12, 10), sharex=True)
    colours = {"left": "tab:blue", "right": "tab:red"}
    id_t = np.mod(run.time_s[:, None] - cycle.time_s[None, :1], cycle.period_s)
    for s, side in enumerate(SIDES):
        c = colours[side]
        for j, (ax, joint) in enumerate(((axes[0, 0], "hip"), (axes[0, 1], "knee"))):
            ax.plot(t, run.torque_nm[:, s, j], color=c, lw=1.0, label=f"{side}, contact walk")
            ref = np.interp(
                id_t[:, 0], cycle.time_s, cycle.torque_nm[:, s, j], period=cycle.period_s
            )
            ax.plot(t, ref, "--", color=c, lw=1.2, label=f"{side}, inverse dynamics + GRF")
            limit = PAPER_SWING_LIMITS_NM[joint]
            for sign in (-1.0, 1.0):
                ax.axhline(sign * limit, color="k", lw=0.7, ls=":")
            ax.set(title=f"{joint} torque (paper Fig. {14 + j})", ylabel="flexor torque (N·m)")
        for k, seg in enumerate(SEGMENTS):
            z = M_TO_MM * (run.com_m[:, s, k, 1] - run.com_m[:, s, k, 1].min())
            axes[1, 0].plot(t, z, color=c, lw=1.0, ls=("-", "--", ":")[k],
                            label=f"{side} {seg}")  # fmt: skip
        for j, joint in enumerate(("hip", "knee")):
            ls = ("-", "--")[j]
            axes[1, 1].plot(t, np.rad2deg(run.qd[:, s, j]), color=c, lw=1.0, ls=ls,
                            label=f"{side} {joint}")  # fmt: skip
            axes[2, 0].plot(t, np.rad2deg(run.qdd[:, s, j]) / 1e3, color=c, lw=0.8, ls=ls,
                            label=f"{side} {joint}")  # fmt: skip
        foot = run.com_m[:, s, SEGMENTS.index("foot")]
        dt = float(t[1] - t[0])
        for k, (axis_name, ls) in enumerate((("anterior", "-"), ("vertical", "--"))):
            axes[2, 1].plot(t, np.gradient(foot[:, k], dt), color=c, ls=ls, lw=1.0,
                            label=f"{side} foot, {axis_name}")  # fmt: skip
    axes[1, 0].set(title="COM height above its lowest (paper Fig. 16)", ylabel="mm")
    axes[1, 1].set(title="joint velocity (paper Fig. 17)", ylabel="deg/s")
    axes[2, 0].set(title="joint acceleration (paper Fig. 18)", ylabel="10³ deg/s²")
    axes[2, 1].set(title="foot COM velocity (paper Fig. 19)", ylabel="m/s")
    for ax in axes.ravel():
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6, ncol=2)
    for ax in axes[2]:
        ax.set_xlabel("time since the left heel strike (s)")
    fig.suptitle(
        f"Loaded run, paper's wearer, {summary.gait} gait: the contact walk (solid) and the "
        "inverse dynamics with the ground reaction (dashed); dotted: 60 / 40 N·m",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=FIGURE_DPI)
    plt.close(fig)


def _kilo(values: tuple[float, float]) -> str:
    return f"{values[0] / 1e3:.1f} / {values[1] / 1e3:.1f}"


def _reference_acceleration(preset: str) -> tuple[float, float]:
    """Largest |q̈| of the model's reference (hip, knee) over a cycle, deg/s²."""
    gait = reference_gait(loaded_config(preset))
    qdd = gait.state_at_phase(np.linspace(0.0, 1.0, 1000, endpoint=False)).qdd
    top = np.rad2deg(np.abs(qdd).max(axis=0))
    return float(top[0]), float(top[1])


def _pair(values: tuple[float, float], digits: int = 0) -> str:
    return f"{values[0]:.{digits}f} / {values[1]:.{digits}f}"


def _excursion(summary: WalkSummary) -> str:
    return " / ".join(f"{summary.com_excursion_mm[s]:.1f}" for s in SEGMENTS)


def loaded_section(figures: Path, data_dir: Path | None) -> str:
    """Section 6: the loaded run beside the paper's Figs. 14-19 and numbers."""
    walks = {preset: walk(preset) for preset in PRESETS}
    cycles = {preset: loaded_cycle(loaded_config(preset)) for preset in PRESETS}
    ids = {preset: loaded_figures(cycle) for preset, cycle in cycles.items()}
    trial = trial_figures(data_dir)
    for preset in PRESETS:
        _plot_walk(walks[preset], cycles[preset], figures / f"loaded_run_{preset}.png")
    sensitivity = [walks["opensim_refit"]]
    sensitivity += [walk("opensim_refit", hz) for hz in BANDWIDTHS_HZ[1:]]
    drives = [(k, kinematic_drive_figures("opensim_refit", k)) for k in KINEMATIC_STIFFNESS]

    ref, pub = "opensim_refit", "paper"
    hip_lim, knee_lim = PAPER_SWING_LIMITS_NM["hip"], PAPER_SWING_LIMITS_NM["knee"]
    hip_st, knee_st = PAPER_STANCE_RANGES_NM["hip"], PAPER_STANCE_RANGES_NM["knee"]
    na = "n/a"

    def col_id(p: str, j: int) -> str:
        return f"{ids[p].swing_peak_nm[j]:.1f}"

    stance_rows: list[list[object]] = [
        [
            f"stance range, {name} (N·m)",
            _range(np.array(paper_range)),
            _range(ids[ref].stance_range_nm[j]),
            _range(walks[ref].torques.stance_range_nm[j]),
            _range(ids[pub].stance_range_nm[j]),
            _range(walks[pub].torques.stance_range_nm[j]),
            _range(trial.stance_range_nm[j]) if trial else na,
        ]
        for j, name, paper_range in ((HIP, "hip", hip_st), (KNEE, "knee", knee_st))
    ]
    rows: list[list[object]] = [
        [
            "swing peak, hip / knee (N·m)",
            f"≤ {hip_lim:g} / ≤ {knee_lim:g}",
            f"{col_id(ref, HIP)} / {col_id(ref, KNEE)}",
            _pair(walks[ref].torques.swing_peak_nm),
            f"{col_id(pub, HIP)} / {col_id(pub, KNEE)}",
            _pair(walks[pub].torques.swing_peak_nm),
            _pair(trial.swing_peak_nm) if trial else na,
        ],
        *stance_rows,
        [
            f"spike within {SPIKE_WINDOW_S * 1e3:.0f} ms of heel strike, hip / knee (N·m)",
            f"at {PAPER_CONTACT_SPIKE_S} s",
            "none",
            f"{_pair(walks[ref].contact_spike_nm)}; first at {walks[ref].first_contact_s:.2f} s",
            "none",
            f"{_pair(walks[pub].contact_spike_nm)}; first at {walks[pub].first_contact_s:.2f} s",
            na,
        ],
        [
            f"spike within {SPIKE_WINDOW_S * 1e3:.0f} ms of toe-off, hip / knee (N·m)",
            f"at {PAPER_TOE_OFF_SPIKE_S} s",
            "none",
            f"{_pair(walks[ref].toe_off_spike_nm)}; first at {walks[ref].first_toe_off_s:.2f} s",
            "none",
            f"{_pair(walks[pub].toe_off_spike_nm)}; first at {walks[pub].first_toe_off_s:.2f} s",
            na,
        ],
        [
            "COM vertical excursion, thigh / shank / foot (mm)",
            " / ".join(f"{PAPER_COM_EXCURSION_MM[s]:g}" for s in SEGMENTS),
            na,
            _excursion(walks[ref]),
            na,
            _excursion(walks[pub]),
            na,
        ],
        [
            "left behind right, hip angle / hip torque (cycles)",
            "half a cycle",
            "0.5 (by construction)",
            _pair(walks[ref].phase_lag_cycles, 3),
            "0.5 (by construction)",
            _pair(walks[pub].phase_lag_cycles, 3),
            na,
        ],
        [
            "peak joint speed, hip / knee (°/s)",
            "Fig. 17 (curves)",
            _pair(_peak_deg(cycles[ref].qd)),
            _pair(walks[ref].peak_speed_deg_s),
            _pair(_peak_deg(cycles[pub].qd)),
            _pair(walks[pub].peak_speed_deg_s),
            na,
        ],
        [
            "peak joint acceleration, hip / knee (10³ °/s²)",
            "Fig. 18 (curves)",
            _kilo(_reference_acceleration(ref)),
            _kilo(walks[ref].peak_acceleration_deg_s2),
            _kilo(_reference_acceleration(pub)),
            _kilo(walks[pub].peak_acceleration_deg_s2),
            na,
        ],
        [
            "tracking RMS, hip / knee (°)",
            "0 (motion constraint)",
            "0 (the reference)",
            _pair(walks[ref].tracking_rms_deg, 1),
            "0 (the reference)",
            _pair(walks[pub].tracking_rms_deg, 1),
            na,
        ],
    ]
    table = md_table(
        [
            "",
            "paper (Adams)",
            "inverse dynamics + GRF, refit",
            "contact walk, refit",
            "inverse dynamics + GRF, published",
            "contact walk, published",
            "OpenSim trial (measured GRF)",
        ],
        rows,
    )
    method_rows: list[list[object]] = [
        [
            f"contact walk, wearer servos at {s.bandwidth_hz:g} Hz",
            _pair(s.torques.swing_peak_nm),
            _range(s.torques.stance_range_nm[HIP]),
            _range(s.torques.stance_range_nm[KNEE]),
            _pair(s.tracking_rms_deg, 1),
        ]
        for s in sensitivity
    ]
    method_rows += [
        [
            f"kinematic drive (Adams-like), {k:.0e} N·m/rad",
            _pair(f.swing_peak_nm),
            _range(f.stance_range_nm[HIP]),
            _range(f.stance_range_nm[KNEE]),
            "< 1",
        ]
        for k, f in drives
    ]
    method = md_table(
        ["method (refit gait)", "swing peak hip / knee", "stance hip", "stance knee", "RMS (°)"],
        method_rows,
    )
    walk_hips = [s.torques.stance_range_nm[HIP] for s in sensitivity]
    drive_hips = [f.stance_range_nm[HIP] for _, f in drives]
    w_ref = walks[ref]
    return "\n\n".join(
        [
            "## 6. MuJoCo: the loaded run (section 3.2.2, Figs. 14-19)",
            f"The paper's wearer ({PAPER_WEARER_CONFIG.mass_kg} kg, "
            f"{PAPER_WEARER_CONFIG.height_m} m, `{PAPER_WEARER_CONFIG.table}` segments) on the "
            "exoskeleton; the waist held upright and, in the contact walk, free to translate "
            "(overground), the feet "
            f"on the floor, no harness; {PAPER_RUN_S} s from a left heel strike, as in the "
            f"paper. Figures leave out the first {SETTLE_S} s (the start-up transient; the "
            "paper names a spike there too). Stance and swing of the walks come from the foot "
            f"contact (runs shorter than {DEBOUNCE_S * 1e3:.0f} ms merged), of the inverse "
            "dynamics from the ground reaction's stance.",
            "- **Contact walk** (`exo_rl.walking`): the environment's wearer walks the gait, "
            "its servos tracking the reference at every physics step with the support synergy "
            "that carries the body weight, healthy and without a torque cap, exoskeleton "
            "motors off; its hip and knee torque is the whole torque of the walk. It gives the "
            "paper's figures.",
            "- **Inverse dynamics + GRF** (`exo_rl.loaded`): MuJoCo's `mj_inverse` along the "
            "reference with a quasi-static ground reaction (the supported weight shared over "
            "double support, the centre of pressure rolling from heel to toe, the force "
            "pointing at the hip), the waist held still (the paper's waist constraint without "
            "its translation); no contact transients. Motor sizing uses it.",
            "- **OpenSim trial**: the trial's own inverse dynamics (`"
            f"{ID_FILE}`, its measured ground reaction), right leg.",
            table,
            "**Why a kinematic drive is not used for the loaded run.** Driving both legs of a "
            "floating model against foot-floor contact, as Adams does, is over-constrained in "
            "double support: the two legs' prescribed angles put the pelvis in two places, and "
            "the contact turns the mismatch into forces that grow with the drive's stiffness. "
            "The contact walk is compliant, and its torques depend on that compliance too "
            f"(stance hip {_range(walk_hips[1])} to {_range(walk_hips[2])} N·m between "
            f"{BANDWIDTHS_HZ[1]:g} and {BANDWIDTHS_HZ[2]:g} Hz; the kinematic drive "
            f"{_range(drive_hips[0])} to {_range(drive_hips[-1])} N·m from "
            f"{KINEMATIC_STIFFNESS[0]:.0e} to {KINEMATIC_STIFFNESS[-1]:.0e} N·m/rad):",
            method,
            "**Where and why the numbers differ from the paper's.**",
            "- *Swing.* With no ground reaction in swing and the waist held, the inverse "
            "dynamics' swing peaks are the free leg's along the model's reference (the trial's "
            "pelvis tilt folded into the hip, the centres of mass where they are; section 3's "
            "paper model, hip flexion alone and COMs on the link axes, gives more): "
            f"{_pair(ids[ref].swing_peak_nm, 1)} N·m along the refit gait, inside "
            f"{hip_lim:g} / {knee_lim:g} N·m with little headroom, and "
            f"{_pair(ids[pub].swing_peak_nm)} N·m along the published curves (misprint 9: "
            "they are not the trial's gait). The contact walk's swing peaks, "
            f"{_pair(w_ref.torques.swing_peak_nm)} N·m, carry the spikes of its own foot "
            "contacts (heel strike before the reference's, the pelvis's fore-aft jolt), which "
            "the paper leaves out of its sizing too.",
            "- *Stance.* The paper's -208..295 / -95..105 N·m come from its contact model with "
            "the waist held by the ground; the contact walk's ranges move with the walk's "
            "compliance (table above) and the trial's measured inverse dynamics "
            + (
                f"({_range(trial.stance_range_nm[HIP])} / {_range(trial.stance_range_nm[KNEE])} "
                "N·m) "
                if trial
                else ""
            )
            + "is far smaller: in walking the ground reaction points near the body's centre "
            "of mass, above the hips, so that its levers about hip and knee are short, which "
            "a rigid model whose trunk the ground holds need not reproduce. The stance figures "
            "of such a model are a property of its contact, not of the gait; the inverse "
            "dynamics with the ground reaction pointing at the hip comes closest to the trial "
            "at the hip.",
            "- *Centres of mass.* The walk's thigh, shank and foot COM rise and fall "
            f"{_excursion(w_ref)} mm (refit) against the paper's 41.1 / 116.9 / 213.6 mm; the "
            "foot's excursion is the swing foot's lift above the floor plus the body's bob, "
            "and depends on where the foot's COM lies (here: the OpenSim foot with the "
            "exoskeleton's plate).",
            "- *Phase.* The legs run half a cycle apart in the walk as in the paper "
            f"({_pair(w_ref.phase_lag_cycles, 3)} cycles by hip angle / hip torque, refit).",
            "- *The published curves* cannot be walked as printed: the contact walk tracks "
            f"them to {_pair(walks[pub].tracking_rms_deg, 1)}° RMS only, and a foot is on the "
            f"floor {100 * walks[pub].swing_contact_fraction:.0f} % of the time the curves "
            f"give to swing ({100 * w_ref.swing_contact_fraction:.0f} % along the refit): "
            "their hip and knee drift apart (misprint 6) and their hip range is not the "
            "trial's (misprint 8).",
            "![loaded run, refit gait](figures/loaded_run_opensim_refit.png)",
            "![loaded run, published curves](figures/loaded_run_paper.png)",
        ]
    )
