"""How far the reference gait lifts a wearer's toes over the floor in mid-swing.

The wearer's servos follow the reference's joint angles whatever the body's proportions, so the
clearance the reference leaves a swing toe depends on the body: on its thigh and shank lengths,
its ankle height and its foot. This computes it from the analytic sagittal kinematics
(:func:`exo_rl.robot.kinematics.joint_positions`, the D-H chain hip → knee → ankle → sole) and
the model's foot landmarks (:class:`exo_rl.sim.plan.FootGeometry`): both legs on the reference,
the lowest point of the four foot contact spheres on the floor (as a reset puts the wearer,
:func:`exo_rl.sim.pose.reference_pose`), and each swing toe's lowest point over the middle of its
swing (:data:`exo_rl.names.MID_SWING`, the window the reward's ``toe_clearance_l1`` and the
clinical toe clearance use).

    python -m exo_rl.studies.clearance [--config configs/base.yaml] [--set KEY=VALUE ...]
        [--draws N [--seed S] [--below MM]]

prints it for the tables and statures of the generalist's training ranges and of the held-out
suite's bodies (healthy walkers keep about 13 mm: Winter D.A., Phys. Ther. 72(1): 45-53, 1992);
with ``--draws`` also its distribution over N wearers drawn from the config's ranges as a
run's episodes draw them: how many of a run's wearers the reference leaves as little room as
a body it is evaluated on.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from exo_rl.body.anthropometry import LegSegments, segment_parameters, wearer_body
from exo_rl.body.exo import ExoskeletonFitError, draw_fitted_env
from exo_rl.config.env import EnvConfig
from exo_rl.config.loader import ConfigError, load_run_config
from exo_rl.gait.reference import GaitReference
from exo_rl.names import FOOT_POINTS, HALF_CYCLE, SIDES, mid_swing_phases
from exo_rl.robot.kinematics import dh_from_clinical, joint_positions, sagittal_from_dh
from exo_rl.sim.plan import FootGeometry, foot_geometry, reference_gait
from exo_rl.sim.pose import reference_angles

FloatArray = NDArray[np.float64]
EXIT_BAD_INPUT = 2  # as argparse uses for usage errors
ANKLE, SUPERIOR = 2, 1  # joint_positions' ankle row; the sagittal point's height axis
# Bodies the study prints (table, stature m, thigh and shank length scales): the generalist's
# tables at the ends of its stature range (1.60-1.74 m, configs/base.yaml), the held-out
# suite's (configs/eval/heldout.yaml), and de Leva's segments with the OpenSim body's
# proportions at its stature (its thigh 0.2199 H over de Leva's 0.2425 H, its shank 0.2389 H
# over 0.2493 H: configs/teacher_proportions.yaml draws them).
BODIES: tuple[tuple[str, float, float, float], ...] = (
    ("de_leva_1996", 1.60, 1.0, 1.0),
    ("de_leva_1996", 1.74, 1.0, 1.0),
    ("winter_2009", 1.60, 1.0, 1.0),
    ("winter_2009", 1.74, 1.0, 1.0),
    ("de_leva_1996", 1.57, 1.0, 1.0),
    ("de_leva_1996", 1.70, 1.0, 1.0),
    ("winter_2009", 1.76, 1.0, 1.0),
    ("opensim_gait2354", 1.72, 1.0, 1.0),
    ("de_leva_1996", 1.72, 0.907, 0.958),
)


def foot_points_m(q: FloatArray, seg: LegSegments, feet: FootGeometry) -> FloatArray:
    """The lowest point of each foot's heel and toe sphere relative to the hips, m.

    Args:
        q: clinical angles (hip, knee, ankle) of both legs, rad, shape (2, 3) [side, joint].
        seg: the wearer's segments (thigh, shank, ankle height: the D-H link lengths).
        feet: the foot landmarks (sphere centres relative to the ankle at neutral).

    Returns:
        (anterior, superior) of each point, shape (2, 2, 2) [side, (heel, toe), axis]; the
        hips at the origin (the sagittal plane: their width does not matter).
    """
    lengths = (seg.thigh.length_m, seg.shank.length_m, seg.ankle_height_m)
    out = np.empty((len(SIDES), len(FOOT_POINTS), 2))
    r = feet.contact_radius_m
    for side in range(len(SIDES)):
        theta = dh_from_clinical(*q[side])
        ankle = joint_positions(theta, lengths)[ANKLE]  # hip frame: x0 down, y0 forward
        c = float(np.sum(theta))  # the foot's rotation: down (x0) at neutral
        down, forward = np.array([np.cos(c), np.sin(c)]), np.array([-np.sin(c), np.cos(c)])
        for k, point in enumerate(FOOT_POINTS):
            x, z = feet.sphere_centre(point)  # anterior, superior of the ankle at neutral
            centre = sagittal_from_dh(ankle + (-z) * down + x * forward)
            out[side, k] = centre[0], centre[1] - r
    return out


def reference_clearance_m(
    gait: GaitReference, seg: LegSegments, feet: FootGeometry, samples: int = 400
) -> FloatArray:
    """The lowest toe height over each leg's mid-swing of the reference, m, shape (2,).

    At each of ``samples`` times of a cycle the wearer stands on the reference with its lowest
    foot point on the floor; a leg's mid-swing is ``MID_SWING`` of the time from its toe-off
    (``gait.toe_off_phase``) to its heel strike, the left half a cycle after the right.
    """
    lo, hi = mid_swing_phases(gait.toe_off_phase)
    lowest = np.full(len(SIDES), np.inf)
    for phase in np.arange(samples) / samples:
        points = foot_points_m(reference_angles(gait, phase * gait.period_s)[0], seg, feet)
        height = points[..., SUPERIOR] - np.min(points[..., SUPERIOR])
        for side in range(len(SIDES)):
            own = (phase - (HALF_CYCLE if SIDES[side] == "left" else 0.0)) % 1.0
            if lo <= own < hi:
                lowest[side] = min(lowest[side], float(height[side, FOOT_POINTS.index("toe")]))
    return lowest


def body_clearance_m(cfg: EnvConfig) -> FloatArray:
    """:func:`reference_clearance_m` of a config's (fixed) wearer and gait, m, shape (2,)."""
    wearer = wearer_body(cfg.wearer)
    seg = segment_parameters(wearer)
    return reference_clearance_m(reference_gait(cfg), seg, foot_geometry(seg, wearer.height_m))


def drawn_clearances_m(cfg: EnvConfig, draws: int, seed: int = 0) -> FloatArray:
    """:func:`body_clearance_m` (the lower leg's) of ``draws`` wearers drawn from ``cfg``, m.

    The wearers are drawn as a run's episodes draw them (:func:`draw_fitted_env`: one the
    exoskeleton does not fit is drawn again), from a generator seeded ``seed``.
    """
    rng = np.random.default_rng(seed)
    return np.array(
        [float(np.min(body_clearance_m(draw_fitted_env(cfg, rng)))) for _ in range(draws)]
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Prints the reference's toe clearance of each body of :data:`BODIES` (a Markdown table)."""
    parser = argparse.ArgumentParser(prog="python -m exo_rl.studies.clearance")
    parser.add_argument("--config", default="configs/base.yaml", help="YAML run config")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument(
        "--draws", type=int, default=0, help="also the clearance of N wearers drawn from --config"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the draws")
    parser.add_argument(
        "--below", type=float, default=4.5, help="with --draws: the share below this, mm"
    )
    args = parser.parse_args(argv)
    if args.draws < 0:
        parser.error(f"--draws must be >= 0, got {args.draws}")
    try:
        drawn_from = load_run_config(args.config, args.set).env
        rows = []
        for table, height, thigh, shank in BODIES:
            body = [f"env.wearer.table={table}", f"env.wearer.height_m={height}"]
            scales = [
                f"env.wearer.thigh_length_scale={thigh}",
                f"env.wearer.shank_length_scale={shank}",
            ]
            sets = [*args.set, *body, *scales, "env.wearer.mass_kg=70.0"]
            cfg = load_run_config(args.config, [*sets, "env.gait.stride_time_s=null"]).env
            rows.append(
                (table, height, thigh, shank, 1000.0 * float(np.min(body_clearance_m(cfg))))
            )
    except ConfigError as error:
        print(f"{parser.prog}: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(
        "| body table | stature (m) | thigh, shank over the table's "
        "| reference toe clearance in mid-swing (mm) |"
    )
    print("|---|---:|---:|---:|")
    for table, height, thigh, shank, lowest in rows:
        print(f"| {table} | {height:.2f} | {thigh:g}, {shank:g} | {lowest:.1f} |")
    if args.draws:
        try:
            drawn = 1000.0 * drawn_clearances_m(drawn_from, args.draws, args.seed)
        except ExoskeletonFitError as error:
            print(f"{parser.prog}: error: {args.config}: {error}", file=sys.stderr)
            return EXIT_BAD_INPUT
        quantiles = ", ".join(f"{q:.1f}" for q in np.percentile(drawn, [5, 25, 50, 75, 95]))
        print(
            f"\nOver {args.draws} wearers drawn from {args.config} (seed {args.seed}): the "
            f"reference toe clearance's 5th, 25th, 50th, 75th and 95th percentiles {quantiles} "
            f"mm; {100.0 * np.mean(drawn < args.below):.1f} % below {args.below:g} mm"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
