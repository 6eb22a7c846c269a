"""The two-link swing legs of the dynamics: the wearer's leg with or without the exoskeleton.

Combined leg (:func:`combined_leg`): link 1 = human thigh + exo thigh link + knee motor (its
housing rides on the thigh link, a point mass at the knee); the hip motor is fixed to the waist
frame and is not part of the swing leg. Link 2 = human shank + human foot (COM ahead of and
below the ankle) + exo shank link + foot plate, one rigid body. Its COM lies off the shank axis
(2-4°); :class:`~exo_rl.robot.dynamics.TwoLinkLeg` cannot represent that, so COMs are projected
onto the link axes with the inertia about the proximal joint kept exact, and the true bodies
are available from :func:`leg_link_bodies`.
"""

from __future__ import annotations

import math

from exo_rl.body.anthropometry import LegSegments, WearerBody, segment_parameters
from exo_rl.body.exo import (
    DEFAULT_EXO,
    ExoLengths,
    ExoLinks,
    check_fits_exoskeleton,
    exo_dimensions,
    exo_link_parts,
)
from exo_rl.body.planar import PlanarBody, composite
from exo_rl.robot.dynamics import STANDARD_GRAVITY, TwoLinkLeg


def _human_parts(seg: LegSegments) -> tuple[list[PlanarBody], list[PlanarBody]]:
    """Human bodies of link 1 (thigh) and link 2 (shank, foot) in the link frames."""
    thigh, shank, foot = seg.thigh, seg.shank, seg.foot
    link1 = [
        PlanarBody(
            thigh.mass_kg, thigh.com_from_proximal_m, thigh.com_offset_m, thigh.inertia_com_kgm2
        )
    ]
    link2 = [
        PlanarBody(
            shank.mass_kg, shank.com_from_proximal_m, shank.com_offset_m, shank.inertia_com_kgm2
        ),
        PlanarBody(
            foot.mass_kg,
            shank.length_m + seg.foot_com_below_ankle_m,
            seg.foot_com_forward_m,
            foot.inertia_com_kgm2,
        ),
    ]
    return link1, link2


def leg_link_bodies(
    wearer: WearerBody, exo: ExoLinks | None = DEFAULT_EXO, check_fit: bool = True
) -> tuple[PlanarBody, PlanarBody]:
    """The two swing-leg links as rigid bodies with their COMs where they really are.

    Link 1 = human thigh + exo thigh link + knee motor (at the knee). Link 2 = human shank +
    human foot (neutral posture) + exo shank link + foot plate, one rigid body.

    Args:
        wearer: the wearer (scaled with its table).
        exo: exoskeleton links, or None for the human leg alone.
        check_fit: check the wearer against Table 1 first.

    Returns:
        (link 1 in the hip frame, link 2 in the knee frame); y_m is the COM's offset off the
        link axis and offset_angle_rad its angle.

    Raises:
        ExoskeletonFitError: if ``check_fit`` and the wearer does not fit Table 1.
    """
    if check_fit:
        check_fits_exoskeleton(wearer)
    seg = segment_parameters(wearer)
    link1, link2 = _human_parts(seg)
    if exo is not None:
        exo1, exo2 = exo_link_parts(exo, seg.thigh.length_m, seg.shank.length_m, seg.ankle_height_m)
        link1, link2 = link1 + exo1, link2 + exo2
    return composite(link1), composite(link2)


def _two_link(
    link1: PlanarBody, link2: PlanarBody, l1: float, g: float, com_offsets: bool
) -> TwoLinkLeg:
    """The TwoLinkLeg of two rigid links.

    With ``com_offsets`` the centres of mass stay where they are (distance lc and offset angle
    δ off the link axis): exact. Without, each is projected onto its link axis (the paper's
    model, whose eqs. 19-20 have no offsets): lc = x_m and i = I_com + m·y_m² keep the inertia
    about the joint exact and neglect only the first moment m·y_m.
    """
    if com_offsets:
        return TwoLinkLeg(
            m1=link1.mass_kg,
            l1=l1,
            lc1=math.hypot(link1.x_m, link1.y_m),
            i1=link1.inertia_com_kgm2,
            m2=link2.mass_kg,
            lc2=math.hypot(link2.x_m, link2.y_m),
            i2=link2.inertia_com_kgm2,
            g=g,
            delta1=link1.offset_angle_rad,
            delta2=link2.offset_angle_rad,
        )
    return TwoLinkLeg(
        m1=link1.mass_kg,
        l1=l1,
        lc1=link1.x_m,
        i1=link1.inertia_com_kgm2 + link1.mass_kg * link1.y_m**2,
        m2=link2.mass_kg,
        lc2=link2.x_m,
        i2=link2.inertia_com_kgm2 + link2.mass_kg * link2.y_m**2,
        g=g,
    )


def combined_leg(
    wearer: WearerBody,
    exo: ExoLinks | None = DEFAULT_EXO,
    g: float = STANDARD_GRAVITY,
    check_fit: bool = True,
    com_offsets: bool = True,
) -> TwoLinkLeg:
    """Two-link swing leg of the wearer plus exoskeleton (see :func:`leg_link_bodies`).

    Args:
        wearer: the wearer (scaled with its table).
        exo: exoskeleton links, or None for the human leg alone.
        g: gravitational acceleration, m/s².
        check_fit: check the wearer against Table 1 first.
        com_offsets: keep the centres of mass off the link axes (exact; default) or project
            them onto the axes (the paper's model, required by ``paper_inverse_dynamics``).

    Returns:
        TwoLinkLeg with l1 = the wearer's thigh length.

    Raises:
        ExoskeletonFitError: if ``check_fit`` and the wearer does not fit Table 1.
    """
    link1, link2 = leg_link_bodies(wearer, exo, check_fit)
    thigh_m = segment_parameters(wearer).thigh.length_m
    return _two_link(link1, link2, thigh_m, g, com_offsets)


def human_leg(
    wearer: WearerBody,
    g: float = STANDARD_GRAVITY,
    check_fit: bool = True,
    com_offsets: bool = True,
) -> TwoLinkLeg:
    """Two-link swing leg of the wearer alone: ``combined_leg(wearer, exo=None)``.

    Args:
        wearer: the wearer (scaled with its table).
        g: gravitational acceleration, m/s².
        check_fit: check the wearer against Table 1 first.
        com_offsets: as in :func:`combined_leg`.

    Returns:
        TwoLinkLeg of the human thigh and shank+foot.
    """
    return combined_leg(wearer, exo=None, g=g, check_fit=check_fit, com_offsets=com_offsets)


def exo_only_leg(
    wearer_or_lengths: WearerBody | LegSegments | ExoLengths,
    exo: ExoLinks = DEFAULT_EXO,
    g: float = STANDARD_GRAVITY,
    check_fit: bool = True,
    com_offsets: bool = True,
) -> TwoLinkLeg:
    """Two-link leg of the exoskeleton links alone (the paper's unloaded run).

    Args:
        wearer_or_lengths: a wearer or its segments (lengths set to the wearer's), or lengths.
        exo: exoskeleton links.
        g: gravitational acceleration, m/s².
        check_fit: check the lengths against Table 1 first.
        com_offsets: as in :func:`combined_leg`.

    Returns:
        TwoLinkLeg of exo thigh link + knee motor, and exo shank link + foot plate.

    Raises:
        ExoskeletonFitError: if ``check_fit`` and a length is outside Table 1.
    """
    dims = exo_dimensions(wearer_or_lengths)
    if check_fit:
        check_fits_exoskeleton(wearer_or_lengths)
    thigh_m, shank_m = dims["thigh length"], dims["shank length"]
    exo1, exo2 = exo_link_parts(exo, thigh_m, shank_m, dims["ankle height"])
    return _two_link(composite(exo1), composite(exo2), thigh_m, g, com_offsets)
