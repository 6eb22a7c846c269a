"""exo_rl's refit of the OpenSim Gait2354 walking trial: the default reference gait.

The trial (``subject01_walk1`` of OpenSim's Gait2354_Simbody example, Delp et al., Stanford
University, CC BY 3.0) stays outside the repository; this module derives from it the numbers
that ship in ``data/opensim_gait2354_refit.json``: an 8th-order Fourier fit of the right hip
and knee angles with one ω shared by both (NOTES.md items 6 and 8), re-expressed on a clock that
starts at the right heel strike, in radians and clinical signs, plus the gait events found in
the trial's ground reaction forces.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from exo_rl.gait.events import RIGHT_VERTICAL_FORCE, detect_gait_events
from exo_rl.gait.fitting import FitResult, fit_fourier_at, fit_fourier_shared
from exo_rl.gait.series import FourierSeries
from exo_rl.gait.storage import OPENSIM_HIP_SIGN, OPENSIM_KNEE_SIGN, read_storage

IK_FILE = "subject01_walk1_ik.mot"
GRF_FILE = "subject01_walk1_grf.mot"
HIP_COLUMN = "hip_flexion_r"
KNEE_COLUMN = "knee_angle_r"  # OpenSim sign: negative in flexion
ANKLE_COLUMN = "ankle_angle_r"  # OpenSim sign: dorsiflexion positive, as the clinical one
PELVIS_TILT_COLUMN = "pelvis_tilt"  # about the same axis as hip_flexion, same sense
REFIT_ORDER = 8  # the paper's fourier8
CREDIT = (
    "OpenSim Gait2354_Simbody example trial subject01_walk1 (opensim-org/opensim-models, "
    "Pipelines/Gait2354_Simbody). Credit: Delp S.L., Loan J.P., Hoy M.G., Zajac F.E., Topp E.L., "
    "Rosen J.M., Thelen D.G., Anderson F.C., Seth A.; OpenSim Gait2354 model and example data, "
    "Stanford University. Licence: CC BY 3.0."
)


DATA_ENV_VAR = "EXO_RL_OPENSIM_DIR"
# The trial lives beside the project checkout (``../shared/data/opensim_gait2354``), not in it.
_BESIDE_CHECKOUT = Path(__file__).resolve().parents[3] / "shared" / "data" / "opensim_gait2354"


def find_trial_dir(explicit: str | os.PathLike[str] | None = None) -> Path | None:
    """The trial folder: ``explicit``, then ``$EXO_RL_OPENSIM_DIR``, then beside the checkout.

    Returns:
        The first of those that holds the trial's IK and GRF files, or None when none does.
    """
    for candidate in (explicit, os.environ.get(DATA_ENV_VAR), _BESIDE_CHECKOUT):
        if candidate and all((Path(candidate) / name).is_file() for name in (IK_FILE, GRF_FILE)):
            return Path(candidate)
    return None


def _coefficients(series: FourierSeries) -> dict[str, Any]:
    return {"a0": series.a0, "a": list(series.a), "b": list(series.b)}


def _stats(result: FitResult) -> dict[str, float | int]:
    return {
        "adjusted_r2": result.adjusted_r2,
        "r2": result.r2,
        "rmse_deg": result.rmse,
        "sse_deg2": result.sse,
        "dfe": result.dfe,
        "n": result.n,
        "omega_rad_s": result.params["w"],
    }


def refit_opensim_trial(data_dir: str | Path, order: int = REFIT_ORDER) -> dict[str, Any]:
    """Fits the trial and returns the content of the shipped refit file.

    Args:
        data_dir: folder holding ``subject01_walk1_ik.mot`` and ``subject01_walk1_grf.mot``.
        order: number of harmonics.

    Returns:
        A JSON-serialisable dict (see ``data/opensim_gait2354_refit.json``).
    """
    folder = Path(data_dir)
    ik = read_storage(folder / IK_FILE)
    grf = read_storage(folder / GRF_FILE)
    events = detect_gait_events(grf.time, grf.column(RIGHT_VERTICAL_FORCE))
    hip_fit, knee_fit = fit_fourier_shared(
        ik.time, [ik.column(HIP_COLUMN), ik.column(KNEE_COLUMN)], order=order
    )
    # The ankle shares the hip and knee's ω, fitted at it (it does not move ω).
    omega = hip_fit.params["w"]
    ankle_fit = fit_fourier_at(ik.time, ik.column(ANKLE_COLUMN), omega, order)
    tilt_fit = fit_fourier_at(ik.time, ik.column(PELVIS_TILT_COLUMN), omega, order)
    inside = events.heel_strikes_s[events.heel_strikes_s >= ik.time[0]]
    t_strike = float(inside[0])
    toe_off = float(events.toe_offs_s[events.toe_offs_s > t_strike][0])
    deg = np.pi / 180.0
    hip = hip_fit.series.shifted(t_strike).scaled(OPENSIM_HIP_SIGN * deg)
    knee = knee_fit.series.shifted(t_strike).scaled(OPENSIM_KNEE_SIGN * deg)
    ankle = ankle_fit.series.shifted(t_strike).scaled(deg)
    tilt = tilt_fit.series.shifted(t_strike).scaled(deg)
    return {
        "name": "opensim_refit",
        "source": f"exo_rl shared-omega fourier{order} refit of {IK_FILE}",
        "credit": CREDIT,
        "generated_by": "python -m exo_rl.gait refit DATA_DIR",
        "clock": "t in s since the right heel strike (gait phase 0)",
        "unit": "rad",
        "sign": "clinical: hip and knee flexion positive (knee = -knee_angle_r), ankle "
        "dorsiflexion positive (= ankle_angle_r)",
        "order": order,
        "omega_rad_s": hip.omega,
        "period_s": hip.period,
        "hip_flexion_rad": _coefficients(hip),
        "knee_flexion_rad": _coefficients(knee),
        "ankle_dorsiflexion_rad": _coefficients(ankle),
        "pelvis_tilt_rad": _coefficients(tilt),
        "fit": {
            HIP_COLUMN: _stats(hip_fit),
            KNEE_COLUMN: _stats(knee_fit),
            ANKLE_COLUMN: _stats(ankle_fit),
            PELVIS_TILT_COLUMN: _stats(tilt_fit),
        },
        "gait_events": {
            "source": f"{GRF_FILE}, {RIGHT_VERTICAL_FORCE} threshold crossings",
            "right_heel_strike_s": t_strike,
            "right_toe_off_s": toe_off,
            "stride_s": events.stride_s,
            "toe_off_phase": events.stance_fraction,
        },
        "trial": {
            "file": IK_FILE,
            "columns": [HIP_COLUMN, KNEE_COLUMN, ANKLE_COLUMN, PELVIS_TILT_COLUMN],
            "time_range_s": [float(ik.time[0]), float(ik.time[-1])],
            "samples": int(ik.time.size),
            "unit": "deg",
        },
    }


def write_refit(data: dict[str, Any], path: str | Path) -> None:
    """Writes the refit as JSON (floats at full precision)."""
    Path(path).write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
