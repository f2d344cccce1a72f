"""Mass properties of a module type's links, from their masses and shapes.

The data gives each link's mass and centre of mass; the inertia tensor is
estimated by spreading the mass uniformly over the link's collision shapes
(each kind of shape gives its own volume and inertia), or, for a link without shapes, over a small
sphere at its centre of mass. Used by the URDF and MJCF writers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from modcad.modules.module_type import LinkSpec

SHAPELESS_RADIUS = 0.02  # m, estimated size of a link that has no collision shape


@dataclass(frozen=True)
class MassProperties:
    mass: float
    centre_of_mass: NDArray[np.float64]
    inertia: NDArray[np.float64]  # 3×3 about the centre of mass, link axes


def link_mass_properties(link: LinkSpec) -> MassProperties:
    """Mass, centre of mass and inertia (about the centre of mass) of one link."""
    mass = link.mass.value
    com = np.asarray(link.centre_of_mass.value, dtype=float)
    if not link.shapes:
        return MassProperties(mass, com, np.eye(3) * 0.4 * mass * SHAPELESS_RADIUS**2)
    volumes = np.array([s.volume() for s in link.shapes])
    inertia = np.zeros((3, 3))
    for shape, volume in zip(link.shapes, volumes):
        m = mass * volume / volumes.sum()
        d = np.asarray(shape.centre) - com
        inertia += shape.inertia(m) + m * (d @ d * np.eye(3) - np.outer(d, d))
    return MassProperties(mass, com, inertia)
