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

prints it for the tables and statures of the generalist's training ranges and of the held-out
suite's bodies (healthy walkers keep about 13 mm: Winter D.A., Phys. Ther. 72(1): 45-53, 1992).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from exo_rl.body.anthropometry import LegSegments, segment_parameters, wearer_body
from exo_rl.config.env import EnvConfig
from exo_rl.config.loader import load_run_config
from exo_rl.gait.reference import GaitReference
from exo_rl.names import FOOT_POINTS, HALF_CYCLE, SIDES, mid_swing_phases
from exo_rl.robot.kinematics import dh_from_clinical, joint_positions, sagittal_from_dh
from exo_rl.sim.plan import FootGeometry, foot_geometry, reference_gait
from exo_rl.sim.pose import reference_angles

FloatArray = NDArray[np.float64]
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


def main(argv: Sequence[str] | None = None) -> int:
    """Prints the reference's toe clearance of each body of :data:`BODIES` (a Markdown table)."""
    parser = argparse.ArgumentParser(prog="python -m exo_rl.studies.clearance")
    parser.add_argument("--config", default="configs/base.yaml", help="YAML run config")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args(argv)
    print(
        "| body table | stature (m) | thigh, shank over the table's "
        "| reference toe clearance in mid-swing (mm) |"
    )
    print("|---|---:|---:|---:|")
    for table, height, thigh, shank in BODIES:
        body = [f"env.wearer.table={table}", f"env.wearer.height_m={height}"]
        scales = [
            f"env.wearer.thigh_length_scale={thigh}",
            f"env.wearer.shank_length_scale={shank}",
        ]
        sets = [*args.set, *body, *scales, "env.wearer.mass_kg=70.0"]
        cfg = load_run_config(args.config, [*sets, "env.gait.stride_time_s=null"]).env
        left, right = 1000.0 * body_clearance_m(cfg)
        print(f"| {table} | {height:.2f} | {thigh:g}, {shank:g} | {min(left, right):.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
