"""Section 6 of the paper report: the loaded run's table, prose and figures.

The numbers come from :mod:`exo_rl.studies.paper.loaded_run`; this module lays them out beside the
paper's (Figs. 14-19, section 3.2.2) and draws the figures.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from numpy.typing import NDArray

from exo_rl.evaluation.document import Table
from exo_rl.evaluation.metrics import PAPER_COM_EXCURSION_MM
from exo_rl.gait.reference import PRESETS
from exo_rl.names import SEGMENTS, SIDES
from exo_rl.sim.plan import reference_gait
from exo_rl.studies.loaded import LoadedCycle, loaded_cycle
from exo_rl.studies.paper.analysis import ID_FILE, PAPER_STANCE_RANGES_NM, PAPER_SWING_LIMITS_NM
from exo_rl.studies.paper.loaded_run import (
    BANDWIDTHS_HZ,
    DEBOUNCE_S,
    HIP,
    KINEMATIC_STIFFNESS,
    KNEE,
    M_TO_MM,
    PAPER_CONTACT_SPIKE_S,
    PAPER_RUN_S,
    PAPER_TOE_OFF_SPIKE_S,
    SETTLE_S,
    SPIKE_WINDOW_S,
    WalkSummary,
    kinematic_drive_figures,
    loaded_config,
    loaded_figures,
    peak_deg,
    trial_figures,
    walk,
)
from exo_rl.studies.paper.simulation import PAPER_WEARER_CONFIG

FloatArray = NDArray[np.float64]
FIGURE_DPI = 110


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
            _pair(peak_deg(cycles[ref].qd)),
            _pair(walks[ref].peak_speed_deg_s),
            _pair(peak_deg(cycles[pub].qd)),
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
    table = Table.of(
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
        markup="markdown",
    ).markdown()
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
    method = Table.of(
        ["method (refit gait)", "swing peak hip / knee", "stance hip", "stance knee", "RMS (°)"],
        method_rows,
        markup="markdown",
    ).markdown()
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
            "- **Contact walk** (`exo_rl.studies.walking`): the environment's wearer walks the "
            "gait, "
            "its servos tracking the reference at every physics step with the support synergy "
            "that carries the body weight, healthy and without a torque cap, exoskeleton "
            "motors off; its hip and knee torque is the whole torque of the walk. It gives the "
            "paper's figures.",
            "- **Inverse dynamics + GRF** (`exo_rl.studies.loaded`): MuJoCo's `mj_inverse` along "
            "the "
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
            "the contact turns the mismatch into forces that do not converge as the drive "
            "stiffens. "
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
