"""The exoskeleton the wearer wears: link masses, adjustable lengths (paper Table 1), the fit.

Exoskeleton defaults (:class:`ExoLinks`, assumptions grounded in published devices): complete
hip-knee exoskeletons with four motors weigh about 12 kg (Indego) to about 23 kg (ReWalk,
Ekso; manufacturers' figures, quoted from memory, not rechecked), a large share of it in the
waist frame, battery and electronics, leaving roughly 4-7 kg per leg. Defaults: thigh link
1.5 kg + knee motor 1.0 kg (2.5 kg on the thigh), shank link 1.5 kg + foot plate 0.5 kg
(2.0 kg on the shank), hip motor 1.2 kg on the waist: 5.7 kg per leg, within NOTES item 9's
2-3 kg per segment. Motor masses are typical of 40-60 N·m-peak actuators of this class
(frameless motor + harmonic or planetary reduction); links are uniform slender rods with the
COM at mid-length. Rotor inertia reflected through the gearbox is not modelled.

The links are built from the config by :func:`exo_links`; their defaults are the config's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from exo_rl.body.anthropometry import (
    DEFAULT_SEX,
    DEFAULT_TABLE,
    OPENSIM_STATURE_M,
    SLENDER_ROD_RG,
    LegSegments,
    WearerBody,
    check_number,
    segment_parameters,
    wearer_body,
)
from exo_rl.body.planar import PlanarBody
from exo_rl.config.draw import draw_env
from exo_rl.config.env import HEIGHT_RANGE_M, EnvConfig, WearerConfig
from exo_rl.config.exo import ExoConfig

_FIT_TOLERANCE_M = 1e-9  # so that heights at the fitting_height_range endpoints fit
_CONFIG_DEFAULTS = ExoConfig()  # the link masses' defaults are the config's

# Paper Table 1: the exoskeleton's adjustable ranges, m.
TABLE1_RANGES_M: dict[str, tuple[float, float]] = {
    "thigh length": (0.375, 0.537),
    "shank length": (0.297, 0.434),
    "ankle height": (0.061, 0.075),
    "hip width": (0.281, 0.382),
}


class ExoskeletonFitError(ValueError):
    """A wearer's dimension lies outside the exoskeleton's adjustable range (paper Table 1)."""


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

    thigh_link_kg: float = _CONFIG_DEFAULTS.thigh_link_kg
    thigh_com_fraction: float = 0.5
    thigh_rg_fraction: float = SLENDER_ROD_RG
    shank_link_kg: float = _CONFIG_DEFAULTS.shank_link_kg
    shank_com_fraction: float = 0.5
    shank_rg_fraction: float = SLENDER_ROD_RG
    foot_kg: float = _CONFIG_DEFAULTS.foot_kg
    foot_com_below_ankle_fraction: float = 0.8
    foot_com_forward_m: float = 0.05
    foot_plate_length_m: float = 0.25
    foot_rg_fraction: float = SLENDER_ROD_RG
    hip_motor_kg: float = _CONFIG_DEFAULTS.hip_motor_kg
    knee_motor_kg: float = _CONFIG_DEFAULTS.knee_motor_kg

    def __post_init__(self) -> None:
        for name in ("thigh_link_kg", "shank_link_kg", "foot_kg", "hip_motor_kg", "knee_motor_kg"):
            check_number("ExoLinks", name, getattr(self, name), _EXO_PART_MASS_RANGE_KG)
        for name in ("thigh_com_fraction", "shank_com_fraction", "foot_com_below_ankle_fraction"):
            check_number("ExoLinks", name, getattr(self, name), (0.0, 1.0))
        for name in ("thigh_rg_fraction", "shank_rg_fraction", "foot_rg_fraction"):
            check_number("ExoLinks", name, getattr(self, name), (0.0, 1.0))
        check_number(
            "ExoLinks", "foot_com_forward_m", self.foot_com_forward_m, _FOOT_COM_FORWARD_RANGE_M
        )
        check_number(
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
            check_number("ExoLengths", name, getattr(self, name), (1e-3, 2.0))
        if self.hip_width_m is not None:
            check_number("ExoLengths", "hip_width_m", self.hip_width_m, (1e-3, 2.0))


def exo_dimensions(item: WearerBody | LegSegments | ExoLengths) -> dict[str, float]:
    """Table 1 dimensions of a wearer, a scaled leg or a set of exoskeleton lengths, m."""
    if isinstance(item, WearerBody):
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


def check_fits_exoskeleton(segments_or_wearer: WearerBody | LegSegments | ExoLengths) -> None:
    """Check the dimensions against the exoskeleton's adjustable ranges (paper Table 1).

    Args:
        segments_or_wearer: a wearer (scaled with its table), its segments, or exo lengths.

    Raises:
        ExoskeletonFitError: naming every dimension out of range, its value and the range, mm.
    """
    problems = []
    for name, value in exo_dimensions(segments_or_wearer).items():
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


def _describe(item: WearerBody | LegSegments | ExoLengths) -> str:
    if isinstance(item, WearerBody):
        scales = (item.thigh_length_scale, item.shank_length_scale)
        shape = "" if scales == (1.0, 1.0) else ", thigh x {:g}, shank x {:g}".format(*scales)
        return f"wearer of {item.height_m:.3f} m ({item.table}, {item.sex}{shape})"
    if isinstance(item, LegSegments):
        return f"leg ({item.table}, {item.sex})"
    return "exoskeleton lengths"


def dimensions_per_metre(
    table: str, sex: str, thigh_length_scale: float = 1.0, shank_length_scale: float = 1.0
) -> dict[str, float]:
    """Each Table 1 dimension of a wearer per metre of stature (all are proportional to it)."""
    probe = WearerBody(OPENSIM_STATURE_M, 75.0, sex, table, thigh_length_scale, shank_length_scale)
    return {name: v / OPENSIM_STATURE_M for name, v in exo_dimensions(probe).items()}


def fitting_height_range(
    table: str = DEFAULT_TABLE,
    sex: str = DEFAULT_SEX,
    thigh_length_scale: float = 1.0,
    shank_length_scale: float = 1.0,
) -> tuple[float, float]:
    """Statures whose thigh, shank, ankle height and hip width all fit Table 1.

    Every dimension is proportional to stature in all tables, so each one bounds the stature
    from both sides; the result is also clipped to :data:`HEIGHT_RANGE_M`. Body mass plays no
    part.

    Args:
        table: one of :data:`TABLES`.
        sex: ``"male"`` or ``"female"``.
        thigh_length_scale: the thigh's length over the table's (:class:`WearerBody`).
        shank_length_scale: the shank's, likewise.

    Returns:
        (min_m, max_m), the inclusive range of fitting statures, m.

    Raises:
        ExoskeletonFitError: if no stature fits (e.g. de Leva female: her thigh needs
            H ≥ 1.77 m, her shank H ≤ 1.74 m).
    """
    low_m, high_m = HEIGHT_RANGE_M
    low_by = high_by = "WearerBody height range"  # which bound binds, for the error message
    per_metres = dimensions_per_metre(table, sex, thigh_length_scale, shank_length_scale)
    for name, per_metre in per_metres.items():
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


def fitting_fraction(
    table: str,
    sex: str,
    height_m: tuple[float, float],
    thigh_length_scale: tuple[float, float],
    shank_length_scale: tuple[float, float],
    points: int = 60,
) -> float:
    """The fraction of wearers drawn uniformly from these ranges whom the exoskeleton fits.

    Each Table 1 dimension is the table's fraction of stature times the segment's scale (1
    for the ankle height and the hip width), so the fraction is counted on a grid of
    ``points`` midpoints per range (a fixed value counts once).
    """
    per_metre = dimensions_per_metre(table, sex)

    def grid(bounds: tuple[float, float]) -> np.ndarray:
        lo, hi = bounds
        return np.array([lo]) if lo == hi else lo + (np.arange(points) + 0.5) * (hi - lo) / points

    h, st, ss = np.meshgrid(
        grid(height_m), grid(thigh_length_scale), grid(shank_length_scale), indexing="ij"
    )
    scale = {"thigh length": st, "shank length": ss}
    fits = np.ones(h.shape, dtype=bool)
    for name, fraction in per_metre.items():
        low, high = TABLE1_RANGES_M[name]
        value = fraction * h * scale.get(name, 1.0)
        fits &= (value >= low - _FIT_TOLERANCE_M) & (value <= high + _FIT_TOLERANCE_M)
    return float(fits.mean())


def fits_exoskeleton(wearer: WearerConfig) -> bool:
    """Whether the exoskeleton fits one episode's wearer (:func:`check_fits_exoskeleton`)."""
    try:
        check_fits_exoskeleton(wearer_body(wearer))
    except ExoskeletonFitError:
        return False
    return True


# Draws of a wearer the exoskeleton may reject before an episode gives up: the config's checks
# (exo_rl.sim.checks.fit_problems) let through only draws of which at least half fit.
FIT_DRAWS = 200


def draw_fitted_env(cfg: EnvConfig, rng: np.random.Generator, actuator: bool = True) -> EnvConfig:
    """One episode's config (:func:`exo_rl.config.draw.draw_env`) among the wearers who fit.

    A drawn wearer whose segments fall outside the exoskeleton's adjustable ranges (paper
    Table 1: a clinic would not fit them with this device) is drawn again, with all of the
    episode's other draws, from the same generator: a config whose every draw fits (each
    config that fixes the segments' length scales) draws what :func:`draw_env` draws.

    Raises:
        ExoskeletonFitError: if none of :data:`FIT_DRAWS` draws fits.
    """
    for _ in range(FIT_DRAWS):
        episode = draw_env(cfg, rng, actuator=actuator)
        if fits_exoskeleton(episode.wearer):
            return episode
    raise ExoskeletonFitError(
        f"none of {FIT_DRAWS} wearers drawn from env.wearer fits the exoskeleton (paper "
        "Table 1): narrow env.wearer.height_m, thigh_length_scale or shank_length_scale"
    )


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


def exo_links(cfg: ExoConfig) -> ExoLinks:
    """The config's link masses as :class:`ExoLinks` (the other fields default)."""
    return ExoLinks(
        thigh_link_kg=cfg.thigh_link_kg,
        shank_link_kg=cfg.shank_link_kg,
        foot_kg=cfg.foot_kg,
        hip_motor_kg=cfg.hip_motor_kg,
        knee_motor_kg=cfg.knee_motor_kg,
    )
