"""Mass properties of a module type's links, from their masses and shapes.

The data gives each link's mass and centre of mass; the inertia tensor is
estimated by spreading the mass uniformly over the link's collision shapes
(solid cylinders and boxes), or, for a link without shapes, over a small
sphere at its centre of mass. Used by the URDF and MJCF writers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from modcad.modules.module_type import LinkSpec, ShapeSpec

_AXIS = {"x": 0, "y": 1, "z": 2}
SHAPELESS_RADIUS = 0.02  # m, estimated size of a link that has no collision shape


@dataclass(frozen=True)
class MassProperties:
    mass: float
    centre_of_mass: NDArray[np.float64]
    inertia: NDArray[np.float64]  # 3×3 about the centre of mass, link axes


def _volume(shape: ShapeSpec) -> float:
    if shape.kind == "cylinder":
        return float(np.pi * (shape.radius or 0) ** 2 * 2 * (shape.half_length or 0))
    return float(8 * np.prod(shape.half_extents or (0, 0, 0)))


def _own_inertia(shape: ShapeSpec, mass: float) -> NDArray[np.float64]:
    if shape.kind == "cylinder":
        r, h = shape.radius or 0.0, 2 * (shape.half_length or 0.0)
        along, across = mass * r**2 / 2, mass * (3 * r**2 + h**2) / 12
        diagonal = np.full(3, across)
        diagonal[_AXIS[shape.axis or "x"]] = along
        return np.diag(diagonal)
    a, b, c = (2 * np.asarray(shape.half_extents or (0, 0, 0))) ** 2
    return np.diag([mass * (b + c) / 12, mass * (a + c) / 12, mass * (a + b) / 12])


def link_mass_properties(link: LinkSpec) -> MassProperties:
    """Mass, centre of mass and inertia (about the centre of mass) of one link."""
    mass = link.mass.value
    com = np.asarray(link.centre_of_mass.value, dtype=float)
    if not link.shapes:
        return MassProperties(mass, com, np.eye(3) * 0.4 * mass * SHAPELESS_RADIUS**2)
    volumes = np.array([_volume(s) for s in link.shapes])
    inertia = np.zeros((3, 3))
    for shape, volume in zip(link.shapes, volumes):
        m = mass * volume / volumes.sum()
        d = np.asarray(shape.centre) - com
        inertia += _own_inertia(shape, m) + m * (d @ d * np.eye(3) - np.outer(d, d))
    return MassProperties(mass, com, inertia)
