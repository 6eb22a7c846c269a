"""The wearer's body: stature, mass and sex scaled to leg segments by a public table (numpy).

Segment parameters of thigh, shank and foot are scaled to a wearer's stature H (m) and body
mass M (kg) from one of three public tables (:data:`TABLES`):

* ``"de_leva_1996"`` (default): de Leva P., *Adjustments to Zatsiorsky-Seluyanov's segment
  inertia parameters*, J. Biomech. 29(9):1223-1230, 1996, Table 4, male (default) or female.
  Endpoints: thigh = hip joint centre → knee joint centre; shank = knee joint centre → lateral
  malleolus (taken as the ankle joint centre); foot = heel (pternion) → tip of the longest toe.
  Lengths are de Leva's mean segment lengths (mm) divided by his reference stature (male
  1741 mm, female 1735 mm). Radii of gyration: the "sagittal" column, as named in the table
  (de Leva does not say which axis it means; the "transverse" column differs by 0 % (thigh),
  2 % (shank) and 5 % (foot)).
* ``"winter_2009"``: Winter D.A., *Biomechanics and Motor Control of Human Movement*, 4th ed.,
  2009, Table 4.1 (Dempster's data), lengths from Fig. 4.1 (Drillis & Contini): thigh 0.245 H,
  leg 0.246 H. Winter's foot segment runs lateral malleolus → head of metatarsal II.
  Sex-independent.
* ``"opensim_gait2354"``: the generic OpenSim Gait2354 model (Delp et al., CC BY 3.0; see
  ``OPENSIM_*`` below), masses scaled by M / 75.1646 kg, lengths by H / 1.80 m, inertias by both.
  Sex-independent.

GB/T 17245-2004 (the Chinese standard the paper cites for its loaded run) is not public and its
regression coefficients are not reproduced here (NOTES.md item 11).

Planar conventions: the leg in its neutral posture (thigh and shank vertical, sole horizontal);
a body on a link is placed in the link frame (:class:`PlanarBody`: x along the link from its
proximal joint, distal positive; y perpendicular, anterior positive). Inertias are sagittal
moments (about the mediolateral axis), kg·m².

The body is built from the config by :func:`wearer_body`; the exoskeleton that it wears is
:mod:`exo_rl.body.exo`, the two of them as a two-link swing leg :mod:`exo_rl.robot.legs`.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import get_args

import numpy as np

from exo_rl.body.planar import PlanarBody, composite
from exo_rl.config.env import (
    HEIGHT_RANGE_M,
    LENGTH_SCALE_RANGE,
    MASS_RANGE_KG,
    Sex,
    Table,
    WearerConfig,
)
from exo_rl.config.section import fixed_choice, fixed_number

# The choices and defaults are the config's (WearerConfig's fields).
SEXES: tuple[str, ...] = get_args(Sex)
TABLES: tuple[str, ...] = get_args(Table)
DEFAULT_TABLE: str = fixed_choice(WearerConfig().table, "wearer.table")
DEFAULT_SEX: str = fixed_choice(WearerConfig().sex, "wearer.sex")
SLENDER_ROD_RG = 1.0 / math.sqrt(12.0)  # radius of gyration / length of a uniform slender rod
_Point = tuple[float, float]  # planar (x, y), m


@dataclass(frozen=True)
class SegmentFractions:
    """One row of a proportional segment table.

    Attributes:
        mass: segment mass / body mass.
        com: distance of the COM from the proximal endpoint / segment length.
        rg: sagittal radius of gyration about the COM / segment length.
        length: segment length / stature.
    """

    mass: float
    com: float
    rg: float
    length: float


# de Leva 1996, Table 4: mass %, CM position % (from the proximal endpoint), sagittal radius of
# gyration %, mean segment length mm; the length fraction is that length / reference stature mm.
_DE_LEVA_STATURE_MM = {"male": 1741.0, "female": 1735.0}
_DE_LEVA_ROWS = {  # (mass, com, r_sagittal, length_mm)
    "male": {
        "thigh": (0.1416, 0.4095, 0.329, 422.2),
        "shank": (0.0433, 0.4459, 0.255, 434.0),
        "foot": (0.0137, 0.4415, 0.257, 258.1),
    },
    "female": {
        "thigh": (0.1478, 0.3612, 0.369, 368.5),
        "shank": (0.0481, 0.4416, 0.271, 432.3),
        "foot": (0.0129, 0.4014, 0.299, 228.3),
    },
}
DE_LEVA_1996: dict[str, dict[str, SegmentFractions]] = {
    sex: {
        seg: SegmentFractions(m, c, r, length_mm / _DE_LEVA_STATURE_MM[sex])
        for seg, (m, c, r, length_mm) in rows.items()
    }
    for sex, rows in _DE_LEVA_ROWS.items()
}

# Gait2354 (opensim-org/opensim-models, gait2354_simbody.osim; Delp S.L. et al., CC BY 3.0),
# read off the XML; frames x forward, y up, z right; all joints at their default coordinate 0
# (knee at full extension), where every joint rotation is the identity. Sagittal inertia = Izz.
OPENSIM_STATURE_M = 1.80  # the file states no stature; 1.80 m assumed (the paper's wearer)
OPENSIM_TOTAL_MASS_KG = 75.1646  # sum of all 12 <mass> entries (pelvis ... torso)
OPENSIM_BODIES = {  # name: (<mass> kg, <mass_center> (x, y) m in the body frame, Izz kg·m²)
    "femur_r": (9.3014, (0.0, -0.17), 0.1412),
    "tibia_r": (3.7075, (0.0, -0.1867), 0.0511),
    "talus_r": (0.1, (0.0, 0.0), 0.001),
    "calcn_r": (1.25, (0.1, 0.03), 0.0041),
    "toes_r": (0.2166, (0.0346, 0.006), 0.0001),
}
# knee_r translation1/translation2 SimmSplines (knots as in the file) evaluated at
# knee_angle_r = 0 with SimmSpline's cubic (Forsythe-Malcolm-Moler end conditions); the knee
# centre moves with flexion, this is its place at full extension, in the femur (= hip) frame.
OPENSIM_KNEE_IN_FEMUR_M = (-0.0044998565, -0.3958206964)
OPENSIM_ANKLE_IN_TIBIA_M = (0.0, -0.43)  # ankle_r parent offset frame translation
OPENSIM_HEEL_IN_TALUS_M = (-0.04877, -0.04195)  # subtalar_r parent offset = calcn_r origin
OPENSIM_MTP_IN_CALCN_M = (0.1788, -0.002)  # mtp_r parent offset = toes_r origin
# Heel = calcn_r origin (posterior-inferior calcaneus, Delp 1990); ankle = talus_r origin.
OPENSIM_BONY_ANKLE_HEIGHT_M = -OPENSIM_HEEL_IN_TALUS_M[1]  # ankle → bony heel (no pad or sole)


def _osim_length_scale(height_m: float) -> float:
    return height_m / OPENSIM_STATURE_M


# Winter 2009, Table 4.1: mass fraction, COM / segment length from proximal, r_g about COM;
# lengths from Fig. 4.1. Winter gives no length for the malleolus → metatarsal II head foot
# segment: we take it (assumption) from Gait2354's ankle → MTP joint distance, scaled by stature.
_ANKLE_TO_MTP_M = (
    OPENSIM_HEEL_IN_TALUS_M[0] + OPENSIM_MTP_IN_CALCN_M[0],
    OPENSIM_HEEL_IN_TALUS_M[1] + OPENSIM_MTP_IN_CALCN_M[1],
)
WINTER_2009: dict[str, SegmentFractions] = {
    "thigh": SegmentFractions(0.100, 0.433, 0.323, 0.245),
    "shank": SegmentFractions(0.0465, 0.433, 0.302, 0.246),
    "foot": SegmentFractions(0.0145, 0.50, 0.475, math.hypot(*_ANKLE_TO_MTP_M) / OPENSIM_STATURE_M),
}
WINTER_ANKLE_HEIGHT_FRACTION = 0.039  # Winter Fig. 4.1: ankle height (foot height) / H
WINTER_FOOT_LENGTH_FRACTION = 0.152  # Fig. 4.1 heel-to-toe length / H; for reference only:
# Winter's r_g 0.475 refers to the shorter malleolus → MT II segment (0.475·0.152 H = 4× I).
WINTER_HIP_WIDTH_FRACTION = 0.191  # Winter Fig. 4.1: hip width / H


def check_number(owner: str, name: str, value: object, bounds: tuple[float, float]) -> None:
    """Raise ValueError unless ``value`` is a finite real number within ``bounds``."""
    number = math.nan  # anything that is not a real number (bool included) fails below
    if isinstance(value, int | float | np.floating | np.integer) and not isinstance(value, bool):
        number = float(value)
    if not (math.isfinite(number) and bounds[0] <= number <= bounds[1]):
        unit = {"m": " m", "kg": " kg"}.get(name.rsplit("_", 1)[-1], "")
        raise ValueError(
            f"{owner}.{name} must be a finite number in [{bounds[0]}, {bounds[1]}]{unit}, "
            f"got {value!r}"
        )


def check_choice(owner: str, name: str, value: object, choices: Sequence[str]) -> None:
    """Raise ValueError unless ``value`` is one of ``choices``, suggesting the closest one."""
    if value in choices:
        return
    close = difflib.get_close_matches(str(value), choices, n=1, cutoff=0.4)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise ValueError(f"{owner}.{name} must be one of {list(choices)}, got {value!r}{hint}")


@dataclass(frozen=True)
class WearerBody:
    """The person wearing the exoskeleton.

    Attributes:
        height_m: stature H, m, in :data:`HEIGHT_RANGE_M`.
        mass_kg: body mass M, kg, in :data:`MASS_RANGE_KG`.
        sex: ``"male"`` or ``"female"``; only de Leva's table depends on it.
        table: name of the segment table, one of :data:`TABLES`.
        thigh_length_scale, shank_length_scale: the thigh's and the shank's length over the
            table's at this stature (1: the table's proportions), in :data:`LENGTH_SCALE_RANGE`.
    """

    height_m: float
    mass_kg: float
    sex: str = DEFAULT_SEX
    table: str = DEFAULT_TABLE
    thigh_length_scale: float = 1.0
    shank_length_scale: float = 1.0

    def __post_init__(self) -> None:
        check_number("WearerBody", "height_m", self.height_m, HEIGHT_RANGE_M)
        check_number("WearerBody", "mass_kg", self.mass_kg, MASS_RANGE_KG)
        check_choice("WearerBody", "sex", self.sex, SEXES)
        check_choice("WearerBody", "table", self.table, TABLES)
        for name in ("thigh_length_scale", "shank_length_scale"):
            check_number("WearerBody", name, getattr(self, name), LENGTH_SCALE_RANGE)


# The paper's wearer (NOTES item 11): the generic Gait2354 model. Its own table is used because
# at 1.80 m de Leva's (449 mm) and Winter's (443 mm) shanks exceed Table 1's 434 mm maximum.
PAPER_WEARER = WearerBody(height_m=1.80, mass_kg=75.16, sex="male", table="opensim_gait2354")


@dataclass(frozen=True)
class SegmentParams:
    """Inertial parameters of one body segment (sagittal plane, SI units).

    Attributes:
        name: ``"thigh"``, ``"shank"`` or ``"foot"``.
        length_m: proximal → distal endpoint distance, m (endpoints as defined by the table).
        mass_kg: segment mass, kg.
        com_from_proximal_m: COM position along the proximal → distal line, m.
        inertia_com_kgm2: sagittal moment of inertia about the COM, kg·m².
        com_offset_m: COM distance off that line, m (anterior for thigh/shank, superior for
            the foot); nonzero only for the OpenSim table.
    """

    name: str
    length_m: float
    mass_kg: float
    com_from_proximal_m: float
    inertia_com_kgm2: float
    com_offset_m: float = 0.0


@dataclass(frozen=True)
class LegSegments:
    """The wearer's leg, scaled from one table.

    Attributes:
        table: name of the table the segments were scaled from.
        sex: the wearer's sex (used by de Leva's table only).
        thigh: hip joint centre → knee joint centre (at full extension for OpenSim).
        shank: knee joint centre → ankle joint centre (de Leva: lateral malleolus; Winter:
            femoral condyles → medial malleolus; OpenSim: knee → ankle_r joint).
        foot: de Leva heel → toe tip; Winter ankle → metatarsal II head; OpenSim heel → MTP
            joint (the model defines no toe tip). COM and inertia cover the whole foot.
        ankle_height_m: ankle joint centre → sole, m. Winter's 0.039 H for every table: de Leva
            gives none, and Gait2354's ankle sits only 42 mm·H/1.80 m above its bony heel (no
            heel pad or sole), which is not the skin-to-floor height the exoskeleton adjusts.
        hip_width_m: Winter's 0.191 H for every table (neither de Leva nor Gait2354 gives an
            external hip breadth; Gait2354's hip centres are 167 mm apart).
        foot_com_forward_m, foot_com_below_ankle_m: foot COM relative to the ankle joint centre
            in the neutral posture, m.
    """

    table: str
    sex: str
    thigh: SegmentParams
    shank: SegmentParams
    foot: SegmentParams
    ankle_height_m: float
    hip_width_m: float
    foot_com_forward_m: float
    foot_com_below_ankle_m: float


def _from_fractions(name: str, f: SegmentFractions, wearer: WearerBody) -> SegmentParams:
    length = f.length * wearer.height_m
    mass = f.mass * wearer.mass_kg
    return SegmentParams(name, length, mass, f.com * length, mass * (f.rg * length) ** 2)


def _fraction_segments(wearer: WearerBody) -> tuple[SegmentParams, SegmentParams, SegmentParams]:
    if wearer.table == "winter_2009":
        rows = WINTER_2009
    else:
        rows = DE_LEVA_1996[wearer.sex]
    thigh, shank, foot = (_from_fractions(n, rows[n], wearer) for n in ("thigh", "shank", "foot"))
    return thigh, shank, foot


def _fraction_foot_com(wearer: WearerBody, foot: SegmentParams) -> tuple[float, float]:
    """Foot COM (forward, below) from the ankle for the proportional tables, m.

    Landmark positions come from Gait2354's foot skeleton scaled to the stature (assumption):
    de Leva's heel → toe line runs horizontally through Gait2354's heel point; Winter's foot
    segment runs from the ankle to Gait2354's MTP joint centre.
    """
    s = _osim_length_scale(wearer.height_m)
    if wearer.table == "winter_2009":
        frac = foot.com_from_proximal_m / foot.length_m
        return frac * _ANKLE_TO_MTP_M[0] * s, -frac * _ANKLE_TO_MTP_M[1] * s
    heel_x, heel_y = (s * v for v in OPENSIM_HEEL_IN_TALUS_M)
    return heel_x + foot.com_from_proximal_m, -heel_y


def _axis_coordinates(point: _Point, start: _Point, end: _Point) -> _Point:
    """(along, across) of ``point`` w.r.t. the line start → end; across is 90° ccw of along."""
    ux, uy = end[0] - start[0], end[1] - start[1]
    norm = math.hypot(ux, uy)
    dx, dy = point[0] - start[0], point[1] - start[1]
    return (dx * ux + dy * uy) / norm, (-dx * uy + dy * ux) / norm


def _opensim_foot() -> PlanarBody:
    """Talus + calcaneus + toes of Gait2354 as one body in the talus frame (x fwd, y up), m."""
    heel, mtp = OPENSIM_HEEL_IN_TALUS_M, _ANKLE_TO_MTP_M
    origins = {"talus_r": (0.0, 0.0), "calcn_r": heel, "toes_r": mtp}
    parts = []
    for name, (ox, oy) in origins.items():
        mass, (cx, cy), izz = OPENSIM_BODIES[name]
        parts.append(PlanarBody(mass, ox + cx, oy + cy, izz))
    return composite(parts)


def _opensim_segment(
    name: str, body: PlanarBody, start: _Point, end: _Point, wearer: WearerBody
) -> SegmentParams:
    """Scale one Gait2354 body whose endpoints are ``start`` → ``end`` in its frame."""
    s = _osim_length_scale(wearer.height_m)
    k = wearer.mass_kg / OPENSIM_TOTAL_MASS_KG
    along, across = _axis_coordinates((body.x_m, body.y_m), start, end)
    return SegmentParams(
        name=name,
        length_m=s * math.dist(start, end),
        mass_kg=k * body.mass_kg,
        com_from_proximal_m=s * along,
        inertia_com_kgm2=k * s * s * body.inertia_com_kgm2,
        com_offset_m=s * across,
    )


def _opensim_body(name: str) -> PlanarBody:
    mass, (cx, cy), izz = OPENSIM_BODIES[name]
    return PlanarBody(mass, cx, cy, izz)


def _opensim_segments(wearer: WearerBody) -> LegSegments:
    joint = (0.0, 0.0)  # the hip is the femur frame's origin, the knee the tibia frame's
    foot = _opensim_foot()
    s = _osim_length_scale(wearer.height_m)
    femur, tibia = _opensim_body("femur_r"), _opensim_body("tibia_r")
    return LegSegments(
        table=wearer.table,
        sex=wearer.sex,
        thigh=_opensim_segment("thigh", femur, joint, OPENSIM_KNEE_IN_FEMUR_M, wearer),
        shank=_opensim_segment("shank", tibia, joint, OPENSIM_ANKLE_IN_TIBIA_M, wearer),
        foot=_opensim_segment("foot", foot, OPENSIM_HEEL_IN_TALUS_M, _ANKLE_TO_MTP_M, wearer),
        ankle_height_m=WINTER_ANKLE_HEIGHT_FRACTION * wearer.height_m,
        hip_width_m=WINTER_HIP_WIDTH_FRACTION * wearer.height_m,
        foot_com_forward_m=s * foot.x_m,
        foot_com_below_ankle_m=-s * foot.y_m,
    )


def _lengthened(segment: SegmentParams, scale: float) -> SegmentParams:
    """``segment`` ``scale`` times as long, of the same mass.

    Its COM and radius of gyration stay the same fractions of its length (a uniform stretch).
    """
    if scale == 1.0:
        return segment
    return SegmentParams(
        name=segment.name,
        length_m=scale * segment.length_m,
        mass_kg=segment.mass_kg,
        com_from_proximal_m=scale * segment.com_from_proximal_m,
        inertia_com_kgm2=scale * scale * segment.inertia_com_kgm2,
        com_offset_m=scale * segment.com_offset_m,
    )


def segment_parameters(wearer: WearerBody) -> LegSegments:
    """Scale the wearer's thigh, shank and foot from the wearer's table.

    The thigh and the shank are then lengthened by the wearer's length scales (each segment's
    mass as the table gives it, its COM and radius of gyration the same fractions of its
    length); the foot, the ankle height and the hip width stay the table's.

    Args:
        wearer: stature, mass, sex, table and the thigh's and shank's length scales.

    Returns:
        The three segments, ankle height, hip width and the foot COM relative to the ankle.
    """
    table = _table_segments(wearer)
    return dataclasses.replace(
        table,
        thigh=_lengthened(table.thigh, wearer.thigh_length_scale),
        shank=_lengthened(table.shank, wearer.shank_length_scale),
    )


def _table_segments(wearer: WearerBody) -> LegSegments:
    """The segments of the wearer's table at its stature and mass (scales of 1)."""
    if wearer.table == "opensim_gait2354":
        return _opensim_segments(wearer)
    thigh, shank, foot = _fraction_segments(wearer)
    forward, below = _fraction_foot_com(wearer, foot)
    return LegSegments(
        table=wearer.table,
        sex=wearer.sex,
        thigh=thigh,
        shank=shank,
        foot=foot,
        ankle_height_m=WINTER_ANKLE_HEIGHT_FRACTION * wearer.height_m,
        hip_width_m=WINTER_HIP_WIDTH_FRACTION * wearer.height_m,
        foot_com_forward_m=forward,
        foot_com_below_ankle_m=below,
    )


def wearer_body(cfg: WearerConfig) -> WearerBody:
    """The body of one episode's wearer (validates height and mass ranges).

    Raises:
        ValueError: if ``cfg`` still draws (a range, choices, a mass by body-mass index:
            :func:`exo_rl.config.draw.draw_env` gives an episode's).
    """
    return WearerBody(
        fixed_number(cfg.height_m, "wearer.height_m"),
        fixed_number(cfg.mass_kg, "wearer.mass_kg"),
        fixed_choice(cfg.sex, "wearer.sex"),
        fixed_choice(cfg.table, "wearer.table"),
        fixed_number(cfg.thigh_length_scale, "wearer.thigh_length_scale"),
        fixed_number(cfg.shank_length_scale, "wearer.shank_length_scale"),
    )
