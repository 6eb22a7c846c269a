"""Motor sizing (exo_rl.studies.sizing): the grid, the wearer/exoskeleton split, what physics
orders, and the command's outputs and errors."""

from __future__ import annotations

import csv
import itertools
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import run_module

from exo_rl.body.anthropometry import wearer_body
from exo_rl.body.exo import check_fits_exoskeleton, fitting_height_range
from exo_rl.config.env import EnvConfig, WearerConfig
from exo_rl.config.sizing import SizingConfig
from exo_rl.names import MOTORISED_JOINTS
from exo_rl.studies.sizing.compute import PHASES, CaseResult, exo_share, grid_cases, run_grid
from exo_rl.studies.sizing.report import CSV_COLUMNS

ROOT = Path(__file__).resolve().parents[2]
SMALL = SizingConfig(
    statures=2,
    bmi_kg_m2=(20.0, 30.0),
    cadence_steps_per_min=(80.0, 120.0),
    body_weight_support=(0.0, 0.4),
    strength=(0.0, 0.5, 1.0),
    samples_per_cycle=120,
    workers=2,
)
SMALL_SET = [
    "sizing.statures=2",
    "sizing.bmi_kg_m2=[20, 30]",
    "sizing.cadence_steps_per_min=[80, 120]",
    "sizing.body_weight_support=[0.0, 0.4]",
    "sizing.strength=[0.0, 0.5, 1.0]",
    "sizing.samples_per_cycle=120",
]


@pytest.fixture(scope="module")
def grid() -> list[CaseResult]:
    return run_grid(EnvConfig(), SMALL)


def _find(results: list[CaseResult], **fields: float) -> CaseResult:
    (match,) = [r for r in results if all(getattr(r.case, k) == v for k, v in fields.items())]
    return match


def _peak(r: CaseResult, joint: str, phase: str, strength: float = 0.0) -> float:
    return r.demands[strength][joint][phase].peak_torque_nm  # type: ignore[index]


def test_the_grid_spans_the_statures_that_fit_and_masses_by_bmi() -> None:
    cases = grid_cases(EnvConfig(), SMALL)
    assert len(cases) == 2 * 2 * 2 * 2
    low, high = fitting_height_range("de_leva_1996", "male")
    assert sorted({c.height_m for c in cases}) == pytest.approx([low, high])
    for c in cases:
        assert c.mass_kg == pytest.approx(c.bmi_kg_m2 * c.height_m**2)


def test_the_grid_s_statures_fit_the_wearer_s_proportions() -> None:
    wearer = WearerConfig(thigh_length_scale=0.95, shank_length_scale=1.02)
    cases = grid_cases(EnvConfig(wearer=wearer), SMALL)
    low, high = fitting_height_range("de_leva_1996", "male", 0.95, 1.02)
    assert sorted({c.height_m for c in cases}) == pytest.approx([low, high])
    assert low > fitting_height_range("de_leva_1996", "male")[0]  # the shorter thigh binds
    for c in cases:
        scaled = wearer.model_copy(update={"height_m": c.height_m, "mass_kg": c.mass_kg})
        check_fits_exoskeleton(wearer_body(scaled))


def test_the_exoskeleton_gives_what_the_wearer_cannot() -> None:
    tau = np.array([-100.0, -30.0, 0.0, 20.0, 80.0])
    np.testing.assert_array_equal(exo_share(tau, 50.0, 0.0), tau)
    np.testing.assert_array_equal(exo_share(tau, 50.0, 1.0), [-50.0, 0.0, 0.0, 0.0, 30.0])
    np.testing.assert_array_equal(exo_share(tau, 200.0, 1.0), 0.0)


def test_a_heavier_wearer_needs_more_torque(grid: list[CaseResult]) -> None:
    for h in {r.case.height_m for r in grid}:
        light = _find(grid, height_m=h, bmi_kg_m2=20.0, cadence_steps_per_min=80.0,
                      body_weight_support=0.0)  # fmt: skip
        heavy = _find(grid, height_m=h, bmi_kg_m2=30.0, cadence_steps_per_min=80.0,
                      body_weight_support=0.0)  # fmt: skip
        for joint in MOTORISED_JOINTS:
            for phase in PHASES:
                assert _peak(heavy, joint, phase) > _peak(light, joint, phase)


def test_a_taller_wearer_of_the_same_bmi_needs_more_torque(grid: list[CaseResult]) -> None:
    short_h, tall_h = sorted({r.case.height_m for r in grid})
    for bmi in (20.0, 30.0):
        short = _find(grid, height_m=short_h, bmi_kg_m2=bmi, cadence_steps_per_min=120.0,
                      body_weight_support=0.0)  # fmt: skip
        tall = _find(grid, height_m=tall_h, bmi_kg_m2=bmi, cadence_steps_per_min=120.0,
                     body_weight_support=0.0)  # fmt: skip
        for joint in MOTORISED_JOINTS:
            assert _peak(tall, joint, "swing") > _peak(short, joint, "swing")


def test_more_support_needs_less_stance_torque_and_the_same_swing(
    grid: list[CaseResult],
) -> None:
    for r in (r for r in grid if r.case.body_weight_support == 0.0):
        supported = _find(grid, height_m=r.case.height_m, bmi_kg_m2=r.case.bmi_kg_m2,
                          cadence_steps_per_min=r.case.cadence_steps_per_min,
                          body_weight_support=0.4)  # fmt: skip
        assert _peak(supported, "knee", "stance") < _peak(r, "knee", "stance")
        # the ground reaction points at the hip: the hip's stance torque is the leg's own
        assert _peak(supported, "hip", "stance") == pytest.approx(_peak(r, "hip", "stance"))
        for joint in MOTORISED_JOINTS:
            assert _peak(supported, joint, "swing") == pytest.approx(_peak(r, joint, "swing"))


def test_a_faster_cadence_needs_more_swing_torque(grid: list[CaseResult]) -> None:
    for r in (r for r in grid if r.case.cadence_steps_per_min == 80.0):
        fast = _find(grid, height_m=r.case.height_m, bmi_kg_m2=r.case.bmi_kg_m2,
                     cadence_steps_per_min=120.0,
                     body_weight_support=r.case.body_weight_support)  # fmt: skip
        for joint in MOTORISED_JOINTS:
            assert _peak(fast, joint, "swing") > _peak(r, joint, "swing")
            swing_speed = fast.demands[0.0][joint]["swing"].peak_speed_rad_s
            assert swing_speed > r.demands[0.0][joint]["swing"].peak_speed_rad_s


def test_a_stronger_wearer_leaves_the_exoskeleton_less(grid: list[CaseResult]) -> None:
    for r in grid:
        for joint in MOTORISED_JOINTS:
            for phase in PHASES:
                peaks = [_peak(r, joint, phase, s) for s in SMALL.strength]
                assert peaks[0] > 0.0
                assert all(a >= b for a, b in itertools.pairwise(peaks))
            # a healthy wearer (1.8 / 2.0 N·m/kg) covers walking: nothing left for the motors
            assert _peak(r, joint, "swing", 1.0) == 0.0


def test_one_worker_and_two_give_the_same_grid(grid: list[CaseResult]) -> None:
    serial = run_grid(EnvConfig(), SMALL.model_copy(update={"workers": 1}))
    for a, b in zip(serial, grid, strict=True):
        assert a.case == b.case
        np.testing.assert_array_equal(a.torque_nm, b.torque_nm)


def _sizing(*args: str) -> subprocess.CompletedProcess[str]:
    return run_module("exo_rl.studies.sizing", *args)


def test_the_command_writes_the_table_the_report_and_the_figures(tmp_path: Path) -> None:
    out = tmp_path / "sizing"
    args = [f"--set={s}" for s in SMALL_SET]
    result = _sizing("--out", str(out), "--no-progress", *args)
    assert result.returncode == 0, result.stderr
    assert "Headline: the exoskeleton alone" in result.stdout
    with (out / "sizing.csv").open(encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert tuple(rows[0]) == CSV_COLUMNS
    assert len(rows) == 16 * 3 * 2 * 2  # cases x strengths x joints x phases
    assert {row["within_limit"] for row in rows} <= {"true", "false"}
    text = (out / "sizing.md").read_text(encoding="utf-8")
    for heading in ("## Headline", "## By strength", "## Where the design limits", "## Every"):
        assert heading in text
    for figure in ("torque_speed_envelopes.png", "peak_torque_over_wearers.png"):
        assert (out / "figures" / figure).stat().st_size > 10_000
        assert f"figures/{figure}" in text


def test_a_bad_grid_is_refused_with_its_key(tmp_path: Path) -> None:
    result = _sizing("--out", str(tmp_path), "--set", "sizing.statures=1")
    assert result.returncode == 2
    assert "sizing.statures: got 1; expected a number >= 2" in result.stderr
    assert "Traceback" not in result.stderr


def test_a_wearer_table_that_fits_nobody_is_refused(tmp_path: Path) -> None:
    result = _sizing("--out", str(tmp_path), "--set", "env.wearer.sex=female")
    assert result.returncode == 2
    assert "no stature fits the exoskeleton with table 'de_leva_1996' (female)" in result.stderr
    assert "Traceback" not in result.stderr


def test_an_unwritable_output_is_refused(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    args = [f"--set={s}" for s in SMALL_SET]
    result = _sizing("--out", str(blocker / "out"), "--no-progress", *args)
    assert result.returncode == 2
    assert str(blocker) in result.stderr and "Traceback" not in result.stderr


def test_a_repeated_grid_value_is_refused() -> None:
    with pytest.raises(ValueError, match=r"sizing\.bmi_kg_m2 lists a value more than once"):
        SizingConfig(bmi_kg_m2=(20.0, 20.0))


def test_a_missing_run_is_refused(tmp_path: Path) -> None:
    result = _sizing("--out", str(tmp_path), "--run", str(tmp_path / "nothing"))
    assert result.returncode == 2
    assert "nothing" in result.stderr and "Traceback" not in result.stderr
