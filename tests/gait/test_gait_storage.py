"""Tests of the OpenSim Storage / CSV readers and of gait-event detection."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from exo_rl.gait.events import (
    LEFT_VERTICAL_FORCE,
    RIGHT_VERTICAL_FORCE,
    GaitEvents,
    detect_gait_events,
)
from exo_rl.gait.storage import StorageFormatError, read_csv, read_storage, read_table

GOOD_MOT = """\
Coordinates
version=1
nRows=3
nColumns=3
inDegrees=yes
free text about units
endheader
time\thip_flexion_r\tknee_angle_r
0.0\t10.0\t-5.0
0.5\t20.0\t-50.0
1.0\t30.0\t-60.0
"""


def _write(tmp_path: Path, text: str, name: str = "trial.mot") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _lines(text: str) -> list[str]:
    return text.splitlines(keepends=True)


def test_reads_small_storage(tmp_path: Path) -> None:
    s = read_storage(_write(tmp_path, GOOD_MOT))
    assert s.name == "Coordinates"
    assert s.header == {"version": "1", "nRows": "3", "nColumns": "3", "inDegrees": "yes"}
    assert s.in_degrees is True
    np.testing.assert_array_equal(s.time, [0.0, 0.5, 1.0])
    np.testing.assert_array_equal(s.column("knee_angle_r"), [-5.0, -50.0, -60.0])
    assert s.column_names == ("time", "hip_flexion_r", "knee_angle_r")
    np.testing.assert_allclose(s.column_rad("hip_flexion_r"), np.deg2rad([10.0, 20.0, 30.0]))
    with pytest.raises(ValueError, match="read-only"):
        s.columns["hip_flexion_r"][0] = 1.0


def _broken(line_index: int, replacement: str) -> str:
    lines = _lines(GOOD_MOT)
    lines[line_index] = replacement
    return "".join(lines)


# (file text, the 1-based line the error must name, a phrase the message must contain)
MALFORMED = {
    "missing endheader": (GOOD_MOT.replace("endheader\n", ""), 10, "endheader"),
    "ragged row": (_broken(8, "0.0\t10.0\n"), 9, "expected 3 values"),
    "non-numeric": (_broken(9, "0.5\tabc\t-50.0\n"), 10, "'abc'"),
    "nan value": (_broken(9, "0.5\tnan\t-50.0\n"), 10, "finite number"),
    "nRows mismatch": (_broken(2, "nRows=4\n"), 3, "nRows=4"),
    "nColumns mismatch": (_broken(3, "nColumns=2\n"), 4, "nColumns=2"),
    "bad nRows": (_broken(2, "nRows=many\n"), 3, "integer"),
    "bad inDegrees": (_broken(4, "inDegrees=maybe\n"), 5, "inDegrees=yes or"),
    "time not increasing": (_broken(10, "0.5\t30.0\t-60.0\n"), 11, "strictly increasing"),
    "time decreasing": (_broken(10, "0.2\t30.0\t-60.0\n"), 11, "strictly increasing"),
    "no time column": (_broken(7, "t\thip_flexion_r\tknee_angle_r\n"), 8, "'time'"),
    "duplicate names": (_broken(7, "time\thip\thip\n"), 8, "duplicate"),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_storage_names_file_and_line(tmp_path: Path, case: str) -> None:
    text, line, phrase = MALFORMED[case]
    path = _write(tmp_path, text)
    with pytest.raises(StorageFormatError) as info:
        read_storage(path)
    message = str(info.value)
    assert str(path) in message
    assert re.search(rf"\bline {line}\b", message), message
    assert phrase in message
    assert isinstance(info.value, ValueError)


def test_unknown_column_suggests(tmp_path: Path) -> None:
    s = read_storage(_write(tmp_path, GOOD_MOT))
    with pytest.raises(ValueError, match=r"did you mean 'knee_angle_r'\?"):
        s.column("knee_angel_r")
    with pytest.raises(ValueError, match=r"no column 'zzz'$"):
        s.column("zzz")


def test_column_rad_needs_known_unit(tmp_path: Path) -> None:
    no_unit = read_storage(_write(tmp_path, GOOD_MOT.replace("inDegrees=yes\n", "")))
    assert no_unit.in_degrees is None
    with pytest.raises(ValueError, match="inDegrees"):
        no_unit.column_rad("hip_flexion_r")
    radians = read_storage(_write(tmp_path, GOOD_MOT.replace("=yes", "=no")))
    np.testing.assert_array_equal(radians.column_rad("hip_flexion_r"), [10.0, 20.0, 30.0])


def test_read_csv_with_comments(tmp_path: Path) -> None:
    text = "# exported gait\ntime, hip\n\n0.0, 1.5\n# mid comment\n0.1, 2.5\n"
    s = read_csv(_write(tmp_path, text, "gait.csv"))
    assert s.name == "gait" and s.in_degrees is None and s.header == {}
    np.testing.assert_array_equal(s.column("hip"), [1.5, 2.5])
    np.testing.assert_array_equal(s.time, [0.0, 0.1])
    other = read_csv(_write(tmp_path, "sec,hip\n0,1\n1,2\n", "sec.csv"), time_column="sec")
    np.testing.assert_array_equal(other.time, [0.0, 1.0])


def test_read_csv_errors_name_line(tmp_path: Path) -> None:
    path = _write(tmp_path, "# c\ntime,hip\n0.0,1.0\n0.1,x\n", "bad.csv")
    with pytest.raises(StorageFormatError, match=r"bad\.csv: line 4: .*'x'"):
        read_csv(path)
    path = _write(tmp_path, "tme,hip\n0.0,1.0\n", "notime.csv")
    with pytest.raises(StorageFormatError, match=r"line 1: .*did you mean 'tme'"):
        read_csv(path)


def test_read_table_dispatches_on_suffix(tmp_path: Path) -> None:
    assert read_table(_write(tmp_path, GOOD_MOT, "a.sto")).name == "Coordinates"
    assert read_table(_write(tmp_path, "time,x\n0,1\n", "a.csv")).name == "a"
    with pytest.raises(StorageFormatError, match=r"a\.txt: unsupported file type '\.txt'"):
        read_table(_write(tmp_path, GOOD_MOT, "a.txt"))


def test_reads_real_trial_files(opensim_dir: Path) -> None:
    ik = read_table(opensim_dir / "subject01_walk1_ik.mot")
    assert (ik.name, ik.in_degrees, ik.time.size, len(ik.columns)) == ("Coordinates", True, 73, 24)
    assert ik.time[0] == pytest.approx(0.4) and ik.time[-1] == pytest.approx(1.6)
    assert ik.column("hip_flexion_r")[0] == pytest.approx(19.56730088)
    assert ik.column("knee_angle_r")[0] == pytest.approx(-55.24623342)
    grf = read_table(opensim_dir / "subject01_walk1_grf.mot")
    assert grf.name == "subject01_walk1_grf.mot" and grf.time.size == 1501
    assert {RIGHT_VERTICAL_FORCE, LEFT_VERTICAL_FORCE} <= set(grf.columns)
    inv = read_table(opensim_dir / "subject01_walk1_inverse_dynamics.sto")
    assert inv.in_degrees is False and inv.time.size == 73
    assert inv.column("hip_flexion_r_moment")[0] == pytest.approx(25.83422421)


def test_events_interpolate_crossings() -> None:
    t = np.arange(0.0, 3.01, 0.1)
    # Rectangular force pulses: contact (100 N) on [0.45, 1.25] and [1.65, 2.45] s.
    force = np.where(((t > 0.45) & (t < 1.25)) | ((t > 1.65) & (t < 2.45)), 100.0, 0.0)
    ev = detect_gait_events(t, force, threshold_n=20.0)
    # Crossing of 20 N between a 0 N and a 100 N sample lies 20 % of the way.
    np.testing.assert_allclose(ev.heel_strikes_s, [0.42, 1.62])
    np.testing.assert_allclose(ev.toe_offs_s, [1.28, 2.48])
    assert ev.stride_s == pytest.approx(1.2)
    assert ev.stance_fraction == pytest.approx(0.86 / 1.2)


def test_events_errors() -> None:
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(ValueError, match="1 heel strike"):
        detect_gait_events(t, np.where(t > 0.5, 100.0, 0.0))
    with pytest.raises(ValueError, match="equal shape"):
        detect_gait_events(t, np.zeros(3))
    with pytest.raises(ValueError, match="strictly increasing"):
        detect_gait_events(t[::-1], np.zeros(11))
    no_toe_off = GaitEvents(np.array([0.0, 1.0]), np.array([1.5]))
    with pytest.raises(ValueError, match="no complete stride"):
        _ = no_toe_off.stance_fraction


def test_events_of_the_trial(opensim_dir: Path) -> None:
    grf = read_table(opensim_dir / "subject01_walk1_grf.mot")
    right = detect_gait_events(grf.time, grf.column(RIGHT_VERTICAL_FORCE))
    # README: right heel strike ≈ 0.618 s, toe-off ≈ 1.410 s, next heel strike ≈ 1.853 s.
    np.testing.assert_allclose(right.heel_strikes_s, [0.618, 1.853], atol=2e-3)
    assert right.toe_offs_s[(right.toe_offs_s > 0.618)][0] == pytest.approx(1.410, abs=3e-3)
    assert right.stride_s == pytest.approx(1.235, abs=2e-3)
    assert right.stance_fraction == pytest.approx(0.64, abs=0.01)
    left = detect_gait_events(grf.time, grf.column(LEFT_VERTICAL_FORCE))
    # Half a cycle apart: left heel strike about half a stride after the right one.
    assert left.heel_strikes_s[0] - right.heel_strikes_s[0] == pytest.approx(0.6, abs=0.05)


def test_side_assignment_from_centre_of_pressure(opensim_dir: Path) -> None:
    grf = read_table(opensim_dir / "subject01_walk1_grf.mot")
    # OpenSim's ground z points to the subject's right: the right foot's COP has z > 0.
    for prefix, sign in (("", 1.0), ("1_", -1.0)):
        stance = grf.column(f"{prefix}ground_force_vy") > 20.0
        assert sign * np.mean(grf.column(f"{prefix}ground_force_pz")[stance]) > 0.03
