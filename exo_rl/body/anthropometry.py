"""Wearer's leg segments, exoskeleton links, and the combined two-link swing leg (pure numpy).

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

Combined leg (:func:`combined_leg`): link 1 = human thigh + exo thigh link + knee motor (its
housing rides on the thigh link, a point mass at the knee); the hip motor is fixed to the waist
frame and is not part of the swing leg. Link 2 = human shank + human foot (COM ahead of and
below the ankle) + exo shank link + foot plate, one rigid body. Its COM lies off the shank axis
(2-4°); :class:`~exo_rl.robot.dynamics.TwoLinkLeg` cannot represent that, so COMs are projected
onto the link axes with the inertia about the proximal joint kept exact, and the true bodies
are available from :func:`leg_link_bodies`.

Exoskeleton defaults (:class:`ExoLinks`, assumptions grounded in published devices): complete
hip-knee exoskeletons with four motors weigh about 12 kg (Indego) to about 23 kg (ReWalk,
Ekso; manufacturers' figures, quoted from memory, not rechecked), a large share of it in the
waist frame, battery and electronics, leaving roughly 4-7 kg per leg. Defaults: thigh link
1.5 kg + knee motor 1.0 kg (2.5 kg on the thigh), shank link 1.5 kg + foot plate 0.5 kg
(2.0 kg on the shank), hip motor 1.2 kg on the waist: 5.7 kg per leg, within NOTES item 9's
2-3 kg per segment. Motor masses are typical of 40-60 N·m-peak actuators of this class
(frameless motor + harmonic or planetary reduction); links are uniform slender rods with the
COM at mid-length. Rotor inertia reflected through the gearbox is not modelled.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from exo_rl.robot.dynamics import STANDARD_GRAVITY, TwoLinkLeg

HEIGHT_RANGE_M = (1.2, 2.2)  # plausible adult statures accepted by Wearer
MASS_RANGE_KG = (30.0, 200.0)  # plausible adult body masses accepted by Wearer
SEXES = ("male", "female")
TABLES = ("de_leva_1996", "winter_2009", "opensim_gait2354")
DEFAULT_TABLE = "de_leva_1996"
DEFAULT_SEX = "male"
SLENDER_ROD_RG = 1.0 / math.sqrt(12.0)  # radius of gyration / length of a uniform slender rod
_Point = tuple[float, float]  # planar (x, y), m
_FIT_TOLERANCE_M = 1e-9  # so that heights at the fitting_height_range endpoints fit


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

# Paper Table 1: the exoskeleton's adjustable ranges, m.
TABLE1_RANGES_M: dict[str, tuple[float, float]] = {
    "thigh length": (0.375, 0.537),
    "shank length": (0.297, 0.434),
    "ankle height": (0.061, 0.075),
    "hip width": (0.281, 0.382),
}


class ExoskeletonFitError(ValueError):
    """A wearer's dimension lies outside the exoskeleton's adjustable range (paper Table 1)."""


def _check_number(owner: str, name: str, value: object, bounds: tuple[float, float]) -> None:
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


def _check_choice(owner: str, name: str, value: object, choices: Sequence[str]) -> None:
    """Raise ValueError unless ``value`` is one of ``choices``, suggesting the closest one."""
    if value in choices:
        return
    close = difflib.get_close_matches(str(value), choices, n=1, cutoff=0.4)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise ValueError(f"{owner}.{name} must be one of {list(choices)}, got {value!r}{hint}")


@dataclass(frozen=True)
class Wearer:
    """The person wearing the exoskeleton.

    Attributes:
        height_m: stature H, m, in :data:`HEIGHT_RANGE_M`.
        mass_kg: body mass M, kg, in :data:`MASS_RANGE_KG`.
        sex: ``"male"`` or ``"female"``; only de Leva's table depends on it.
        table: name of the segment table, one of :data:`TABLES`.
    """

    height_m: float
    mass_kg: float
    sex: str = DEFAULT_SEX
    table: str = DEFAULT_TABLE

    def __post_init__(self) -> None:
        _check_number("Wearer", "height_m", self.height_m, HEIGHT_RANGE_M)
        _check_number("Wearer", "mass_kg", self.mass_kg, MASS_RANGE_KG)
        _check_choice("Wearer", "sex", self.sex, SEXES)
        _check_choice("Wearer", "table", self.table, TABLES)


# The paper's wearer (NOTES item 11): the generic Gait2354 model. Its own table is used because
# at 1.80 m de Leva's (449 mm) and Winter's (443 mm) shanks exceed Table 1's 434 mm maximum.
PAPER_WEARER = Wearer(height_m=1.80, mass_kg=75.16, sex="male", table="opensim_gait2354")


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


def _from_fractions(name: str, f: SegmentFractions, wearer: Wearer) -> SegmentParams:
    length = f.length * wearer.height_m
    mass = f.mass * wearer.mass_kg
    return SegmentParams(name, length, mass, f.com * length, mass * (f.rg * length) ** 2)


def _fraction_segments(wearer: Wearer) -> tuple[SegmentParams, SegmentParams, SegmentParams]:
    if wearer.table == "winter_2009":
        rows = WINTER_2009
    else:
        rows = DE_LEVA_1996[wearer.sex]
    thigh, shank, foot = (_from_fractions(n, rows[n], wearer) for n in ("thigh", "shank", "foot"))
    return thigh, shank, foot


def _fraction_foot_com(wearer: Wearer, foot: SegmentParams) -> tuple[float, float]:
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
    name: str, body: PlanarBody, start: _Point, end: _Point, wearer: Wearer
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


def _opensim_segments(wearer: Wearer) -> LegSegments:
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


def segment_parameters(wearer: Wearer) -> LegSegments:
    """Scale the wearer's thigh, shank and foot from the wearer's table.

    Args:
        wearer: stature, mass, sex and table.

    Returns:
        The three segments, ankle height, hip width and the foot COM relative to the ankle.
    """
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


# Plausibility bounds of ExoLinks fields (reject typos such as grams for kilograms): any one
# part of a wearable leg up to 50 kg; a foot COM within a foot length of the ankle; a plate
# no longer than 0.5 m.
_EXO_PART_MASS_RANGE_KG = (0.0, 50.0)
_FOOT_COM_FORWARD_RANGE_M = (-0.3, 0.3)
_FOOT_PLATE_RANGE_M = (0.0, 0.5)


@dataclass(frozen=True)
class ExoLinks:
    """Masses and mass distribution of one exoskeleton leg (defaults: see the module docstring).

    Link lengths are not stored: they are set to the wearer's (adjustable exoskeleton). COM
    fractions are measured from the proximal joint along the link; a radius of gyration
    fraction ``rg`` gives the link's inertia about its COM as ``mass·(rg·length)²``.

    Attributes:
        thigh_link_kg: aluminium thigh link with cuff, straps and length adjuster, kg.
        thigh_com_fraction: its COM / thigh length, from the hip.
        thigh_rg_fraction: its radius of gyration / thigh length (slender rod by default).
        shank_link_kg: shank link with cuff and coronal worm-gear adjuster, kg.
        shank_com_fraction: its COM / shank length, from the knee.
        shank_rg_fraction: its radius of gyration / shank length.
        foot_kg: foot plate plus ankle-height strut, kg.
        foot_com_below_ankle_fraction: its COM depth below the ankle / ankle height (0.8: most
            of the mass is the plate at the sole, the strut hangs between ankle and plate).
        foot_com_forward_m: its COM ahead of the ankle, m (0.05: a 0.25 m plate reaching from
            the heel to the forefoot, weighted with the strut below the ankle).
        foot_plate_length_m: plate length, m; inertia = foot_kg·(foot_rg_fraction·length)².
        foot_rg_fraction: radius of gyration / plate length.
        hip_motor_kg: hip actuator, kg; its housing is fixed to the waist frame, so it is not
            part of the swing leg (at the hip it would not change τ anyway).
        knee_motor_kg: knee actuator, kg; housing on the thigh link, a point mass at the knee.
    """

    thigh_link_kg: float = 1.5
    thigh_com_fraction: float = 0.5
    thigh_rg_fraction: float = SLENDER_ROD_RG
    shank_link_kg: float = 1.5
    shank_com_fraction: float = 0.5
    shank_rg_fraction: float = SLENDER_ROD_RG
    foot_kg: float = 0.5
    foot_com_below_ankle_fraction: float = 0.8
    foot_com_forward_m: float = 0.05
    foot_plate_length_m: float = 0.25
    foot_rg_fraction: float = SLENDER_ROD_RG
    hip_motor_kg: float = 1.2
    knee_motor_kg: float = 1.0

    def __post_init__(self) -> None:
        for name in ("thigh_link_kg", "shank_link_kg", "foot_kg", "hip_motor_kg", "knee_motor_kg"):
            _check_number("ExoLinks", name, getattr(self, name), _EXO_PART_MASS_RANGE_KG)
        for name in ("thigh_com_fraction", "shank_com_fraction", "foot_com_below_ankle_fraction"):
            _check_number("ExoLinks", name, getattr(self, name), (0.0, 1.0))
        for name in ("thigh_rg_fraction", "shank_rg_fraction", "foot_rg_fraction"):
            _check_number("ExoLinks", name, getattr(self, name), (0.0, 1.0))
        _check_number(
            "ExoLinks", "foot_com_forward_m", self.foot_com_forward_m, _FOOT_COM_FORWARD_RANGE_M
        )
        _check_number(
            "ExoLinks", "foot_plate_length_m", self.foot_plate_length_m, _FOOT_PLATE_RANGE_M
        )

    @property
    def leg_mass_kg(self) -> float:
        """Mass of one exoskeleton leg including the hip motor, kg."""
        return (
            self.thigh_link_kg
            + self.shank_link_kg
            + self.foot_kg
            + self.hip_motor_kg
            + self.knee_motor_kg
        )


DEFAULT_EXO = ExoLinks()


@dataclass(frozen=True)
class ExoLengths:
    """Link lengths of the exoskeleton alone (for :func:`exo_only_leg`), m.

    Attributes:
        thigh_m: hip → knee joint axes, m.
        shank_m: knee → ankle joint axes, m.
        ankle_height_m: ankle axis → foot plate sole, m.
        hip_width_m: waist width, m, or None when not set (not checked then).
    """

    thigh_m: float
    shank_m: float
    ankle_height_m: float
    hip_width_m: float | None = None

    def __post_init__(self) -> None:
        for name in ("thigh_m", "shank_m", "ankle_height_m"):
            _check_number("ExoLengths", name, getattr(self, name), (1e-3, 2.0))
        if self.hip_width_m is not None:
            _check_number("ExoLengths", "hip_width_m", self.hip_width_m, (1e-3, 2.0))


def _dimensions(item: Wearer | LegSegments | ExoLengths) -> dict[str, float]:
    """Table 1 dimensions of a wearer, a scaled leg or a set of exoskeleton lengths, m."""
    if isinstance(item, Wearer):
        item = segment_parameters(item)
    if isinstance(item, ExoLengths):
        dims = {
            "thigh length": item.thigh_m,
            "shank length": item.shank_m,
            "ankle height": item.ankle_height_m,
        }
        if item.hip_width_m is not None:
            dims["hip width"] = item.hip_width_m
        return dims
    return {
        "thigh length": item.thigh.length_m,
        "shank length": item.shank.length_m,
        "ankle height": item.ankle_height_m,
        "hip width": item.hip_width_m,
    }


def check_fits_exoskeleton(segments_or_wearer: Wearer | LegSegments | ExoLengths) -> None:
    """Check the dimensions against the exoskeleton's adjustable ranges (paper Table 1).

    Args:
        segments_or_wearer: a wearer (scaled with its table), its segments, or exo lengths.

    Raises:
        ExoskeletonFitError: naming every dimension out of range, its value and the range, mm.
    """
    problems = []
    for name, value in _dimensions(segments_or_wearer).items():
        low, high = TABLE1_RANGES_M[name]
        if not low - _FIT_TOLERANCE_M <= value <= high + _FIT_TOLERANCE_M:
            problems.append(
                f"{name} {value * 1e3:.1f} mm outside {low * 1e3:.0f}-{high * 1e3:.0f} mm"
            )
    if problems:
        raise ExoskeletonFitError(
            f"{_describe(segments_or_wearer)} does not fit the exoskeleton (paper Table 1): "
            + "; ".join(problems)
            + " (pass check_fit=False to skip this check)"
        )


def _describe(item: Wearer | LegSegments | ExoLengths) -> str:
    if isinstance(item, Wearer):
        return f"wearer of {item.height_m:.3f} m ({item.table}, {item.sex})"
    if isinstance(item, LegSegments):
        return f"leg ({item.table}, {item.sex})"
    return "exoskeleton lengths"


def fitting_height_range(table: str = DEFAULT_TABLE, sex: str = DEFAULT_SEX) -> tuple[float, float]:
    """Statures whose thigh, shank, ankle height and hip width all fit Table 1.

    Every dimension is proportional to stature in all tables, so each one bounds the stature
    from both sides; the result is also clipped to :data:`HEIGHT_RANGE_M`. Body mass plays no
    part.

    Args:
        table: one of :data:`TABLES`.
        sex: ``"male"`` or ``"female"``.

    Returns:
        (min_m, max_m), the inclusive range of fitting statures, m.

    Raises:
        ExoskeletonFitError: if no stature fits (e.g. de Leva female: her thigh needs
            H ≥ 1.77 m, her shank H ≤ 1.74 m).
    """
    reference_m = OPENSIM_STATURE_M
    probe = Wearer(height_m=reference_m, mass_kg=75.0, sex=sex, table=table)
    low_m, high_m = HEIGHT_RANGE_M
    low_by = high_by = "Wearer height range"  # which bound binds, for the error message
    for name, value in _dimensions(probe).items():
        per_metre = value / reference_m
        low, high = TABLE1_RANGES_M[name]
        if low / per_metre > low_m:
            low_m, low_by = low / per_metre, name
        if high / per_metre < high_m:
            high_m, high_by = high / per_metre, name
    if low_m > high_m:
        raise ExoskeletonFitError(
            f"no stature fits the exoskeleton with table {table!r} ({sex}): the {low_by} needs "
            f"H >= {low_m:.3f} m, the {high_by} H <= {high_m:.3f} m"
        )
    return low_m, high_m


@dataclass(frozen=True)
class PlanarBody:
    """A rigid body in a plane: mass, COM position (x, y) and inertia about its COM.

    For a link the frame has its origin at the proximal joint, x along the link (distal
    positive) and y perpendicular (anterior positive).

    Attributes:
        mass_kg: mass, kg.
        x_m: COM x coordinate, m.
        y_m: COM y coordinate, m.
        inertia_com_kgm2: moment of inertia about the COM (axis normal to the plane), kg·m².
    """

    mass_kg: float
    x_m: float
    y_m: float
    inertia_com_kgm2: float

    @property
    def offset_angle_rad(self) -> float:
        """Angle of the COM off the x axis seen from the origin, rad (+ towards +y)."""
        return math.atan2(self.y_m, self.x_m)


def composite(parts: Sequence[PlanarBody]) -> PlanarBody:
    """Combine rigidly attached bodies into one (parallel-axis theorem).

    Args:
        parts: bodies in one common frame; total mass must be > 0.

    Returns:
        The composite body: total mass, mass-weighted COM, inertia about that COM.
    """
    mass = sum(p.mass_kg for p in parts)
    if not mass > 0.0:
        raise ValueError("composite: the parts' total mass must be > 0")
    x = sum(p.mass_kg * p.x_m for p in parts) / mass
    y = sum(p.mass_kg * p.y_m for p in parts) / mass
    inertia = sum(
        p.inertia_com_kgm2 + p.mass_kg * ((p.x_m - x) ** 2 + (p.y_m - y) ** 2) for p in parts
    )
    return PlanarBody(mass, x, y, inertia)


def exo_link_parts(
    exo: ExoLinks, thigh_m: float, shank_m: float, ankle_height_m: float
) -> tuple[list[PlanarBody], list[PlanarBody]]:
    """Exoskeleton bodies of link 1 (thigh) and link 2 (shank + foot) in the link frames."""
    link1 = [
        PlanarBody(
            exo.thigh_link_kg,
            exo.thigh_com_fraction * thigh_m,
            0.0,
            exo.thigh_link_kg * (exo.thigh_rg_fraction * thigh_m) ** 2,
        ),
        PlanarBody(exo.knee_motor_kg, thigh_m, 0.0, 0.0),  # housing on the thigh, at the knee
    ]
    link2 = [
        PlanarBody(
            exo.shank_link_kg,
            exo.shank_com_fraction * shank_m,
            0.0,
            exo.shank_link_kg * (exo.shank_rg_fraction * shank_m) ** 2,
        ),
    ]
    plate = exo_foot_plate(exo, ankle_height_m)
    link2.append(PlanarBody(plate.mass_kg, shank_m + plate.x_m, plate.y_m, plate.inertia_com_kgm2))
    return link1, link2


def exo_foot_plate(exo: ExoLinks, ankle_height_m: float) -> PlanarBody:
    """The exoskeleton's foot plate with its ankle-height strut, in the ankle frame."""
    return PlanarBody(
        exo.foot_kg,
        exo.foot_com_below_ankle_fraction * ankle_height_m,
        exo.foot_com_forward_m,
        exo.foot_kg * (exo.foot_rg_fraction * exo.foot_plate_length_m) ** 2,
    )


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
    wearer: Wearer, exo: ExoLinks | None = DEFAULT_EXO, check_fit: bool = True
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
    wearer: Wearer,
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
    wearer: Wearer, g: float = STANDARD_GRAVITY, check_fit: bool = True, com_offsets: bool = True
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
    wearer_or_lengths: Wearer | LegSegments | ExoLengths,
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
    dims = _dimensions(wearer_or_lengths)
    if check_fit:
        check_fits_exoskeleton(wearer_or_lengths)
    thigh_m, shank_m = dims["thigh length"], dims["shank length"]
    exo1, exo2 = exo_link_parts(exo, thigh_m, shank_m, dims["ankle height"])
    return _two_link(composite(exo1), composite(exo2), thigh_m, g, com_offsets)
