"""Rigid bodies in the sagittal plane and their composition (parallel-axis theorem)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass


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
