import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from exo_rl.body.anthropometry import PAPER_WEARER
from exo_rl.gait.reference import load_gait, load_refit_data
from exo_rl.gait.refit import refit_opensim_trial
from exo_rl.gait.storage import read_storage
from exo_rl.robot.dynamics import GaitTorques, gait_torques, inverse_dynamics
from exo_rl.robot.kinematics import dh_from_clinical
from exo_rl.robot.legs import combined_leg
from exo_rl.studies.paper.analysis import torque_rows, trial_id_rows
from exo_rl.studies.paper.report import write_paper_report

REPO = Path(__file__).resolve().parents[2]


def test_shipped_refit_equals_a_fresh_refit(opensim_dir):
    fresh = refit_opensim_trial(opensim_dir)
    shipped = load_refit_data()
    assert fresh["omega_rad_s"] == pytest.approx(shipped["omega_rad_s"], rel=1e-9)
    for joint in (
        "hip_flexion_rad",
        "knee_flexion_rad",
        "ankle_dorsiflexion_rad",
        "pelvis_tilt_rad",
    ):
        for key in ("a0", "a", "b"):
            np.testing.assert_allclose(fresh[joint][key], shipped[joint][key], atol=1e-9)
    for key in ("right_heel_strike_s", "right_toe_off_s", "stride_s", "toe_off_phase"):
        assert fresh["gait_events"][key] == pytest.approx(shipped["gait_events"][key], rel=1e-9)


def test_refit_meets_table4_quality(opensim_dir):
    stats = refit_opensim_trial(opensim_dir)["fit"]
    for column in ("hip_flexion_r", "knee_angle_r"):
        assert stats[column]["adjusted_r2"] >= 0.9999
        assert stats[column]["rmse_deg"] <= 0.15
        assert stats[column]["dfe"] == stats[column]["n"] - 18


def test_refit_reproduces_the_trial_in_clinical_signs(opensim_dir):
    ik = read_storage(opensim_dir / "subject01_walk1_ik.mot")
    gait = load_gait()
    t = ik.time - load_refit_data()["gait_events"]["right_heel_strike_s"]
    q = np.rad2deg(gait.state(t).q)
    assert np.sqrt(np.mean((q[:, 0] - ik.column("hip_flexion_r")) ** 2)) < 0.15
    assert np.sqrt(np.mean((q[:, 1] + ik.column("knee_angle_r")) ** 2)) < 0.15


def test_gait_torques_are_inverse_dynamics_along_the_reference():
    leg = combined_leg(PAPER_WEARER)  # exact centres of mass (off the link axes)
    gait = load_gait()
    curves = gait_torques(leg, gait, n_samples=64)
    ref = gait.state_at_phase(curves.phase)
    q, qd, qdd = (dh_from_clinical(x[:, 0], x[:, 1])[:, :2] for x in (ref.q, ref.qd, ref.qdd))
    tau = inverse_dynamics(leg, q, qd, qdd)
    np.testing.assert_allclose(curves.tau_nm[:, 0], tau[:, 0])
    np.testing.assert_allclose(curves.tau_nm[:, 1], -tau[:, 1])
    assert curves.stance.mean() == pytest.approx(gait.toe_off_phase, abs=1 / 64)


def test_peaks_split_swing_from_stance():
    phase = np.arange(10) / 10
    tau = np.stack([np.arange(10.0), -2.0 * np.arange(10.0)], axis=-1)
    curves = GaitTorques(phase, phase, tau, stance=phase < 0.6)
    np.testing.assert_array_equal(curves.peak_abs("stance"), [5.0, 10.0])
    np.testing.assert_array_equal(curves.peak_abs("swing"), [9.0, 18.0])
    np.testing.assert_array_equal(curves.peak_abs("cycle"), [9.0, 18.0])
    with pytest.raises(ValueError, match="swing"):
        curves.peak_abs("flight")  # type: ignore[arg-type]


def test_published_gait_exceeds_the_paper_limits_and_the_refit_human_leg_does_not():
    """NOTES item 9: the printed curves need ~100-117 N·m at the hip in swing."""
    rows = {(r.gait, r.equations, r.load): r for r in torque_rows(PAPER_WEARER)}
    paper = rows["paper", "corrected", "human"]
    refit = rows["opensim_refit", "corrected", "human"]
    swing = ~paper.curves.stance
    assert paper.swing_peak_nm[0] == np.abs(paper.curves.tau_nm[swing, 0]).max()
    assert 100.0 < paper.swing_peak_nm[0] < 120.0
    assert paper.swing_peak_nm[0] > paper.stance_peak_nm[0]
    assert refit.within_limits and not paper.within_limits


def test_the_paper_model_exceeds_opensim_and_pelvis_motion_closes_the_gap(opensim_dir):
    rows = trial_id_rows(opensim_dir, PAPER_WEARER)
    opensim, paper_model, moving = rows[0], rows[1], rows[2]
    assert opensim.rms_vs_opensim_nm is None
    assert paper_model.swing_peak_nm[0] > 1.5 * opensim.swing_peak_nm[0]
    assert moving.rms_vs_opensim_nm[0] < paper_model.rms_vs_opensim_nm[0]
    assert rows[-1].rms_vs_opensim_nm[0] < moving.rms_vs_opensim_nm[0]


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", *args],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=300,
        check=False,
    )


@pytest.mark.slow
def test_paper_command_writes_report_and_figures(tmp_path, opensim_dir):
    proc = _run("exo_rl.studies.paper", "--out", str(tmp_path), "--data", str(opensim_dir))
    assert proc.returncode == 0, proc.stderr
    report = (tmp_path / "report.md").read_text()
    for needle in ("0.9866", "Table 4", "shared ω", "swing hip", "refit order"):
        assert needle in report
    assert "## 5. MuJoCo: the unloaded run" in report and "## 6. MuJoCo: the loaded run" in report
    assert "| stance range, hip (N·m) | -208..295 |" in report
    assert "OpenSim trial (measured GRF)" in report
    assert "## 7. The wearer's own walk overground, beside the OpenSim trial" in report
    assert re.search(r"\| vertical peak, left \(BW\) \| ≤ 1.3 \| \d+\.\d+ \| 1\.\d+ \|", report)
    figures = (
        "gait_curves.png",
        "swing_leg_torques.png",
        "unloaded_run.png",
        "ground_reactions.png",
    )
    for figure in (*figures, "loaded_run_opensim_refit.png", "loaded_run_paper.png"):
        assert (tmp_path / "figures" / figure).stat().st_size > 10_000
    assert report in proc.stdout


def test_report_without_the_trial_says_so(tmp_path):
    report = write_paper_report(tmp_path, data_dir=None)
    assert "trial folder was not found" in report.markdown
    assert "| hip_flexion_r | fourier8" not in report.markdown  # no fits without the trial
    assert "swing hip" in report.markdown
    assert "## 6. MuJoCo: the loaded run" in report.markdown  # computed without the trial
    assert "measured inverse dynamics (" not in report.markdown
    assert "No OpenSim trial found: the comparison needs its ground reactions." in report.markdown
    assert report.path.read_text() == report.markdown


@pytest.mark.parametrize("layout", ["missing", "empty", "truncated"])
def test_paper_command_rejects_a_bad_data_folder(tmp_path, opensim_dir, layout):
    data = tmp_path / "data"
    if layout != "missing":
        data.mkdir()
    if layout == "truncated":
        for name in ("subject01_walk1_ik.mot", "subject01_walk1_grf.mot"):
            lines = (opensim_dir / name).read_text().splitlines()
            (data / name).write_text("\n".join([*lines[:-3], "0.9\t1.0"]) + "\n")
    proc = _run("exo_rl.studies.paper", "--out", str(tmp_path / "out"), "--data", str(data))
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert ("subject01_walk1" in proc.stderr) or ("holding" in proc.stderr)


def test_paper_command_rejects_an_unwritable_output(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    proc = _run("exo_rl.studies.paper", "--out", str(blocker / "out"))
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and "file" in proc.stderr


def test_refit_command_prints_the_shipped_numbers(opensim_dir, tmp_path):
    out = tmp_path / "refit.json"
    proc = _run("exo_rl.gait", "refit", str(opensim_dir), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert json.loads(out.read_text())["omega_rad_s"] == pytest.approx(
        load_refit_data()["omega_rad_s"], rel=1e-9
    )
