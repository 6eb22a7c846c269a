"""Tests of ``python -m exo_rl.gait fit``: the printed table and clean errors."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from exo_rl.gait.__main__ import format_table, main
from exo_rl.gait.table4 import TableRow

REPO = Path(__file__).resolve().parents[2]


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "exo_rl.gait", *args],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=120,
        check=False,
    )


def _row_of(stdout: str, column: str, kind: str) -> list[str]:
    for line in stdout.splitlines():
        fields = line.split()
        if fields[:2] == [column, kind]:
            return fields
    raise AssertionError(f"no row {column} {kind} in:\n{stdout}")


def test_cli_fits_the_trial(opensim_dir: Path) -> None:
    proc = _run(
        "fit",
        str(opensim_dir / "subject01_walk1_ik.mot"),
        "--columns",
        "hip_flexion_r",
        "knee_angle_r",
        "--shared-omega",
    )
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    assert len(proc.stdout.splitlines()) == 1 + 2 * 3
    hip = _row_of(proc.stdout, "hip_flexion_r", "fourier")
    knee = _row_of(proc.stdout, "knee_angle_r", "fourier")
    # column kind N adjR2 RMSE unit omega period paperR2 paperRMSE
    assert hip[5] == "deg" and float(hip[3]) >= 0.9999 and float(hip[4]) <= 0.15
    assert hip[6] == knee[6] and float(hip[7]) == pytest.approx(1.235, abs=0.002)
    assert hip[-2:] == ["0.9999", "0.1342"] and knee[-2:] == ["0.9999", "0.1598"]
    gauss = _row_of(proc.stdout, "hip_flexion_r", "gauss")
    assert gauss[-2:] == ["0.6277", "11.4372"] and len(gauss) == 8


def test_cli_malformed_file_exits_2_with_one_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.mot"
    bad.write_text("name\nnRows=2\nendheader\ntime\tx\n0.0\t1.0\n0.1\toops\n")
    proc = _run("fit", str(bad), "--columns", "x")
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "bad.mot: line 6" in lines[0] and "'oops'" in lines[0]
    assert proc.stdout == ""


@pytest.mark.parametrize(
    ("make", "phrase"),
    [
        (lambda d: str(d / "missing.mot"), "No such file"),
        (lambda d: _good(d, "a.mot"), "did you mean 'hip_flexion_r'"),
        (lambda d: _good(d, "a.txt"), "unsupported file type"),
    ],
)
def test_main_bad_input_returns_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], make: object, phrase: str
) -> None:
    path = make(tmp_path)  # type: ignore[operator]
    status = main(["fit", path, "--columns", "hip_flexion_rr", "--kinds", "fourier"])
    err = capsys.readouterr().err
    assert status == 2
    assert phrase in err and len(err.strip().splitlines()) == 1


def _good(folder: Path, name: str) -> str:
    path = folder / name
    rows = "\n".join(f"{0.1 * i:.1f}\t{(i * 7) % 5}.0" for i in range(30))
    path.write_text(f"t\ninDegrees=yes\nendheader\ntime\thip_flexion_r\n{rows}\n")
    return str(path)


def test_main_prints_table_for_csv(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "gait.csv"
    rows = "\n".join(f"{0.05 * i},{(i * 7) % 5}" for i in range(40))
    path.write_text(f"time,hip_flexion_r\n{rows}\n")
    assert main(["fit", str(path), "--columns", "hip_flexion_r", "--kinds", "fourier"]) == 0
    out = capsys.readouterr().out.splitlines()
    # CSV has no unit; order 8 on hip_flexion_r still matches the paper's row.
    assert len(out) == 2 and out[1].split()[-2:] == ["0.9999", "0.1342"]


def test_format_table_layout() -> None:
    rows = [
        TableRow("hip_flexion_r", "fourier", 8, 0.99991234, 0.141, "deg", 5.0874, (0.9999, 0.1342)),
        TableRow("ankle_angle_r", "sin", 4, 0.5, 2.0, "rad", None, None),
    ]
    lines = format_table(rows).splitlines()
    assert lines[0].split()[:2] == ["column", "kind"]
    assert lines[1].split() == [
        "hip_flexion_r",
        "fourier",
        "8",
        "0.999912",
        "0.1410",
        "deg",
        "5.0874",
        "1.2350",
        "0.9999",
        "0.1342",
    ]
    assert lines[2].split() == ["ankle_angle_r", "sin", "4", "0.500000", "2.0000", "rad"]
