"""D-H kinematics of the exoskeleton leg (paper section 2), with the misprints corrected.

Frames. The base frame {0} sits at the hip joint centre with x0 along the downward vertical
(the standing leg), y0 pointing anterior (the walking direction) and z0 = x0 × y0 normal to the
sagittal plane; positive rotations turn x0 towards y0. The chain is the planar three-link arm of
Table 3 (all twists α_i = 0, all offsets d_i = 0): link 1 thigh l1 (hip → knee), link 2 shank l2
(knee → ankle), link 3 the ankle height l3 (ankle → sole point O3), which lies along the shank
when the ankle is neutral. θ1 is measured from x0, θ2 and θ3 from the previous link.

Clinical angles (flexion positive) map onto these D-H angles through :func:`dh_from_clinical`:
θ1 = hip flexion, θ2 = -knee flexion (a positive θ2 turns the shank forward relative to the
thigh, i.e. extends the knee, as OpenSim's ``knee_angle`` and the paper's dynamics do),
θ3 = ankle dorsiflexion. Table 3's ranges (θ1 -30°..120°, θ2 0°..120°, θ3 -20°..45°) are the
clinical ranges of Table 1 read as magnitudes; in these frames an anatomical knee has θ2 <= 0.

Departures from the printed paper (NOTES.md items 1-3):
- eq. 2's y entry reads ``s123 + l2 s12 + l1 s1``; :func:`forward_kinematics` uses
  ``l3 s123 + l2 s12 + l1 s1`` (the worked FK example only comes out right with it);
  :func:`paper_forward_kinematics` keeps the printed form for comparison;
- the IK example's printed rotation block [[0.5, 0.866], [0.866, 0.5]] is not a rotation:
  :func:`pose_to_planar` rejects it; the consistent 60° block is [[0.5, -0.866], [0.866, 0.5]],
  and the example's solution θ = (π/6, π/6, 0) needs φ = π/3 (the paper writes φ = π/2);
- eq. 6 measures θ1 from another axis (π/2 - arctan(y3/x3)) and does not invert eq. 2;
  :func:`inverse_kinematics` inverts :func:`forward_kinematics` exactly on both knee branches;
  :func:`paper_inverse_kinematics` keeps eq. 6 as printed for comparison.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]
KneeBranch = Literal["negative", "positive"]

# Tolerance on |cos θ2| beyond 1 accepted as rounding at full extension or full fold (unitless).
_REACH_ROUNDING = 1e-12
# Tolerance of the orthonormality check of a pose's rotation block (unitless); admits a rotation
# printed to four decimals (0.866 for √3/2 leaves |RᵀR - I| ≈ 4e-5), rejects a misprint such as
# the IK example's symmetric block (|RᵀR - I| ≈ 0.87).
_ROTATION_TOLERANCE = 1e-3


def _as_lengths(lengths: ArrayLike) -> FloatArray:
    arr = np.asarray(lengths, dtype=np.float64)
    if arr.shape != (3,):
        raise ValueError(f"lengths must be (l1, l2, l3) in m, shape (3,), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0.0):
        raise ValueError(f"lengths must be finite and > 0 m, got {arr.tolist()}")
    return arr


def _as_angles(theta: ArrayLike, name: str = "theta") -> FloatArray:
    arr = np.asarray(theta, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[-1] != 3:
        raise ValueError(f"{name} must have shape (3,) or (N, 3) in rad, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    return arr


def dh_transform(theta: ArrayLike, a: float, alpha: float = 0.0, d: float = 0.0) -> FloatArray:
    """Standard D-H transform ^{i-1}T_i of eq. 1.

    Args:
        theta: joint angle θ_i, rad, any shape S.
        a: link length l_i, m.
        alpha: link twist α_i, rad.
        d: link offset d_i, m.

    Returns:
        Homogeneous transforms, shape S + (4, 4).
    """
    th = np.asarray(theta, dtype=np.float64)
    ct, st = np.cos(th), np.sin(th)
    ca, sa = np.cos(alpha), np.sin(alpha)
    out = np.zeros((*th.shape, 4, 4))
    out[..., 0, :] = np.stack([ct, -st * ca, st * sa, a * ct], axis=-1)
    out[..., 1, :] = np.stack([st, ct * ca, -ct * sa, a * st], axis=-1)
    out[..., 2, 1] = sa
    out[..., 2, 2] = ca
    out[..., 2, 3] = d
    out[..., 3, 3] = 1.0
    return out


def forward_kinematics(theta: ArrayLike, lengths: ArrayLike) -> FloatArray:
    """Pose of the sole frame {3} in the hip frame {0}, ^0T_3 = ^0T_1 ^1T_2 ^2T_3 (eq. 2 corrected).

    Args:
        theta: D-H angles (θ1, θ2, θ3), rad, shape (3,) or (N, 3).
        lengths: (l1, l2, l3), m.

    Returns:
        ^0T_3, shape (4, 4) or (N, 4, 4).

    Raises:
        ValueError: on a wrong shape, a non-finite angle or a non-positive length.
    """
    th = _as_angles(theta)
    lens = _as_lengths(lengths)
    out = dh_transform(th[..., 0], lens[0])
    for i in (1, 2):
        out = out @ dh_transform(th[..., i], lens[i])
    return out


def joint_positions(theta: ArrayLike, lengths: ArrayLike) -> FloatArray:
    """Positions of hip, knee, ankle and sole point O0..O3 in the hip frame (x0 down, y0 forward).

    Args:
        theta: D-H angles, rad, shape (3,) or (N, 3).
        lengths: (l1, l2, l3), m.

    Returns:
        Points (x, y) in m, shape (4, 2) or (N, 4, 2), ordered hip, knee, ankle, sole.
    """
    th = _as_angles(theta)
    lens = _as_lengths(lengths)
    cumulative = np.cumsum(th, axis=-1)
    steps = lens * np.stack([np.cos(cumulative), np.sin(cumulative)], axis=-1).swapaxes(-1, -2)
    points = np.cumsum(steps, axis=-1).swapaxes(-1, -2)
    origin = np.zeros((*th.shape[:-1], 1, 2))
    return np.concatenate([origin, points], axis=-2)


def sagittal_from_dh(points: ArrayLike) -> FloatArray:
    """Maps hip-frame points (x0 down, y0 forward) to sagittal (anterior, superior) ones, m."""
    p = np.asarray(points, dtype=np.float64)
    return np.stack([p[..., 1], -p[..., 0]], axis=-1)


def paper_forward_kinematics(theta: ArrayLike, lengths: ArrayLike) -> FloatArray:
    """Eq. 2 exactly as printed (y entry missing its l3 factor), for comparison only."""
    out = forward_kinematics(theta, lengths)
    th = _as_angles(theta)
    lens = _as_lengths(lengths)
    c = np.cumsum(th, axis=-1)
    out[..., 1, 3] = np.sin(c[..., 2]) + lens[1] * np.sin(c[..., 1]) + lens[0] * np.sin(c[..., 0])
    return out


def pose_to_planar(pose: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Reads (x, y, φ) off a planar pose matrix after checking that it is one.

    Args:
        pose: homogeneous transform(s) ^0T_3, shape (4, 4) or (N, 4, 4).

    Returns:
        x, y (m) and foot orientation φ = θ1 + θ2 + θ3 (rad), each of shape () or (N,).

    Raises:
        ValueError: if the rotation block is not a proper rotation about z0, or the matrix is
            not a planar homogeneous transform.
    """
    t = np.asarray(pose, dtype=np.float64)
    if t.shape[-2:] != (4, 4) or t.ndim not in (2, 3) or not np.all(np.isfinite(t)):
        raise ValueError(f"pose must be a finite (4, 4) or (N, 4, 4) array, got shape {t.shape}")
    rot = t[..., :3, :3]
    gram_error = np.abs(np.swapaxes(rot, -1, -2) @ rot - np.eye(3)).max(axis=(-2, -1))
    det = np.linalg.det(rot)
    planar = np.abs(rot[..., 2, :] - [0.0, 0.0, 1.0]).max(axis=-1) + np.abs(t[..., 2, 3])
    bottom = np.abs(t[..., 3, :] - [0.0, 0.0, 0.0, 1.0]).max(axis=-1)
    bad = (gram_error > _ROTATION_TOLERANCE) | (det < 0.0)
    if np.any(bad):
        worst = float(np.max(gram_error))
        raise ValueError(
            "pose rotation block is not a rotation: |RᵀR - I| reaches "
            f"{worst:.3g} (tolerance {_ROTATION_TOLERANCE}), det(R) = {np.min(det):.4g}; "
            "a planar foot at angle φ has R = [[cos φ, -sin φ], [sin φ, cos φ]]"
        )
    if np.any(planar > _ROTATION_TOLERANCE) or np.any(bottom > _ROTATION_TOLERANCE):
        raise ValueError("pose is not a planar transform about z0 with last row (0, 0, 0, 1)")
    return t[..., 0, 3], t[..., 1, 3], np.arctan2(rot[..., 1, 0], rot[..., 0, 0])


def inverse_kinematics(
    x: ArrayLike,
    y: ArrayLike,
    phi: ArrayLike,
    lengths: ArrayLike,
    knee: KneeBranch = "negative",
) -> FloatArray:
    """Exact inverse of :func:`forward_kinematics`.

    The ankle point is (x - l3 cos φ, y - l3 sin φ); the law of cosines in the hip-knee-ankle
    triangle gives |θ2|, the branch gives its sign, and θ3 = φ - θ1 - θ2.

    Args:
        x: sole point x in the hip frame, m (broadcasts with y and phi).
        y: sole point y in the hip frame, m.
        phi: foot orientation θ1 + θ2 + θ3, rad.
        lengths: (l1, l2, l3), m.
        knee: ``"negative"`` for θ2 <= 0 (anatomical knee flexion in the clinical mapping),
            ``"positive"`` for θ2 >= 0 (the branch of the paper's IK example).

    Returns:
        θ = (θ1, θ2, θ3), rad, each wrapped to (-π, π]; shape (3,) or broadcast shape + (3,).

    Raises:
        ValueError: if the ankle point lies outside the annulus |l1 - l2| <= r <= l1 + l2 the
            thigh and shank can reach, on a non-finite input, or on an unknown branch.
    """
    if knee not in ("negative", "positive"):
        raise ValueError(f"knee must be 'negative' or 'positive', got {knee!r}")
    lens = _as_lengths(lengths)
    xb, yb, pb = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (x, y, phi)))
    if not (np.all(np.isfinite(xb)) and np.all(np.isfinite(yb)) and np.all(np.isfinite(pb))):
        raise ValueError("inverse_kinematics needs finite x, y (m) and phi (rad)")
    l1, l2, l3 = lens
    xa = xb - l3 * np.cos(pb)
    ya = yb - l3 * np.sin(pb)
    r2 = xa**2 + ya**2
    cos2 = (r2 - l1**2 - l2**2) / (2.0 * l1 * l2)
    out_of_reach = np.abs(cos2) > 1.0 + _REACH_ROUNDING
    if np.any(out_of_reach):
        r = float(np.sqrt(r2[out_of_reach].flat[0]))
        raise ValueError(
            f"pose unreachable: hip-to-ankle distance {r:.6g} m lies outside the reach "
            f"[{abs(l1 - l2):.6g}, {l1 + l2:.6g}] m of thigh l1={l1:.6g} m and shank l2={l2:.6g} m"
        )
    cos2 = np.clip(cos2, -1.0, 1.0)
    sin2 = np.sqrt(1.0 - cos2**2) * (1.0 if knee == "positive" else -1.0)
    theta2 = np.arctan2(sin2, cos2)
    theta1 = np.arctan2(ya, xa) - np.arctan2(l2 * sin2, l1 + l2 * cos2)
    theta3 = pb - theta1 - theta2
    theta = np.stack([theta1, theta2, theta3], axis=-1)
    return np.asarray(np.angle(np.exp(1j * theta)), dtype=np.float64)


def inverse_kinematics_from_pose(
    pose: ArrayLike, lengths: ArrayLike, knee: KneeBranch = "negative"
) -> FloatArray:
    """:func:`inverse_kinematics` of a pose matrix, after :func:`pose_to_planar` validated it."""
    x, y, phi = pose_to_planar(pose)
    return inverse_kinematics(x, y, phi, lengths, knee=knee)


def paper_inverse_kinematics(x: float, y: float, phi: float, lengths: ArrayLike) -> FloatArray:
    """Eq. 6 exactly as printed, for comparison only (it does not invert eq. 2).

    Returns:
        (θ1, θ2, θ3) in rad, shape (3,); NaN where the printed arccos leaves [-1, 1].
    """
    l1, l2, l3 = _as_lengths(lengths)
    x3 = x - l3 * np.cos(phi)
    y3 = y - l3 * np.sin(phi)
    r2 = x3**2 + y3**2
    with np.errstate(invalid="ignore"):
        beta = np.arccos((r2 + l1**2 - l2**2) / (2.0 * l1 * np.sqrt(r2)))
        gamma = np.arccos((-r2 + l1**2 + l2**2) / (2.0 * l1 * l2))
    alpha = np.arctan(y3 / x3)
    theta1 = np.pi / 2.0 - alpha + beta
    theta2 = np.pi - gamma
    theta3 = np.pi + alpha - beta - gamma - phi
    return np.array([theta1, theta2, theta3], dtype=np.float64)


def dh_from_clinical(
    hip_flexion: ArrayLike, knee_flexion: ArrayLike, ankle_dorsiflexion: ArrayLike = 0.0
) -> FloatArray:
    """The one mapping from clinical joint angles (flexion positive) to the D-H angles.

    θ1 = hip flexion, θ2 = -knee flexion, θ3 = ankle dorsiflexion (all rad). The paper's
    dynamics coordinates (θ1, θ2) of section 3.1 are the first two entries.

    Returns:
        θ, shape broadcast(inputs) + (3,), rad.
    """
    hip, knee, ankle = np.broadcast_arrays(
        *(np.asarray(v, dtype=np.float64) for v in (hip_flexion, knee_flexion, ankle_dorsiflexion))
    )
    return np.stack([hip, -knee, ankle], axis=-1)


def clinical_from_dh(theta: ArrayLike) -> FloatArray:
    """Inverse of :func:`dh_from_clinical`: (hip flexion, knee flexion, ankle dorsiflexion), rad.

    The same sign flip maps D-H joint velocities, accelerations and torques to their clinical
    counterparts (a torque is conjugate to its angle): knee flexor torque = -τ2. Accepts two
    (hip, knee) or three entries in the last axis.
    """
    th = np.asarray(theta, dtype=np.float64)
    if th.ndim == 0 or th.shape[-1] not in (2, 3):
        raise ValueError(f"theta must end in 2 or 3 D-H angles, got shape {th.shape}")
    out = th.copy()
    out[..., 1] = -th[..., 1]
    return out
