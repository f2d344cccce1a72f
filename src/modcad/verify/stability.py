"""Gravitational stability: does the centre of mass project inside the support polygon?

Contacts are the lowest points of the collision shapes that lie within
:data:`CONTACT_TOLERANCE` of the lowest point of all (the design is placed
on the ground, so that is z = 0). A box contributes its corners, a cylinder
points around the rims of its two end discs. The support polygon is the
convex hull of the contacts on the ground plane; the margin is the signed
distance from the centre of mass's projection to its boundary (positive
inside). The design is stable when the margin is positive. A support that
is a line (one wheel axle, say) or a point is degenerate: never stable, its
margin is minus the distance to the line or point (0 when exactly over it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import ConvexHull, QhullError

from modcad.configuration.configuration import Configuration
from modcad.configuration.kinematics import Solution

Array = NDArray[np.float64]
# m: a point this close to the lowest one is in contact (numerical slack, not a stance: a plate 2.5 mm
# above the wheels is not support; the design rolls onto it, see modcad.verify.rest).
CONTACT_TOLERANCE = 1e-3


@dataclass(frozen=True)
class Support:
    """Stability of N states."""

    margin: Array  # (N,) metres, positive inside
    kind: NDArray[np.str_]  # (N,) "polygon", "line" or "point"
    centre_of_mass: Array  # (N, 3)
    polygons: list[Array]  # per state: hull vertices (K, 2) in order (2 points for a line, 1 for a point)


def centre_of_mass(config: Configuration, solution: Solution, payload: Array | None = None) -> Array:
    """The design's centre of mass in the world for each state, (N, 3).

    ``payload`` (N, modules), kg: masses the modules hold at their centres (a carried box), counted too.
    """
    tables = config.tables
    poses = solution.link_poses  # (N, M, L, 4, 4)
    n = poses.shape[0]
    total = np.zeros((n, 3))
    for m in range(config.module_count):
        module_masses, module_com = tables.module_link_masses(m), tables.module_link_centres(m)
        rotation = poses[:, m, : len(module_masses), :3, :3]
        origin = poses[:, m, : len(module_masses), :3, 3]
        world = np.einsum("nlij,lj->nli", rotation, module_com) + origin
        total += np.einsum("l,nli->ni", module_masses, world)
    if payload is None:
        return total / config.mass
    total += np.einsum("nm,nmi->ni", payload, solution.module_poses[..., :3, 3])
    return total / (config.mass + payload.sum(axis=1))[:, None]


def contact_points(
    config: Configuration, solution: Solution, rows: NDArray[np.int64] | None = None
) -> tuple[Array, NDArray[np.int64]]:
    """Candidate contact points of the shapes ``rows`` (default all), (N, C, 3), and the shape row of each."""
    table = config.kinematics.shapes
    rows = np.arange(table.count) if rows is None else rows
    centres, rotations = table.world_frames(solution.link_poses, rows)
    return table.ground_points(rotations, centres, rows)


@dataclass(frozen=True)
class Contacts:
    """The ground contacts of N ground-placed states: candidate points, their shapes, which touch."""

    points: Array  # (N, C, 3)
    owners: NDArray[np.int64]  # (C,) shape rows
    touching: NDArray[np.bool_]  # (N, C)


def contacts(config: Configuration, solution: Solution, tolerance: float = CONTACT_TOLERANCE) -> Contacts:
    """Contact points, computed only for shapes whose lowest point comes near the ground in some state."""
    lowest = config.kinematics.shapes.lowest_z(solution.module_poses, solution.local)  # (N, S)
    near = np.flatnonzero((lowest <= lowest.min(axis=1, keepdims=True) + tolerance + 1e-9).any(axis=0))
    points, owners = contact_points(config, solution, near)
    low = points[..., 2].min(axis=1, keepdims=True)
    return Contacts(points, owners, points[..., 2] <= low + tolerance)


def support(
    config: Configuration,
    solution: Solution,
    tolerance: float = CONTACT_TOLERANCE,
    found: Contacts | None = None,
    payload: Array | None = None,
) -> Support:
    """Support polygons and stability margins of a batch of (ground-placed) states, where they stand.

    This judges the states as placed; :func:`~modcad.verify.rest.come_to_rest` first lets a design on
    round wheels roll to where it rests.
    """
    found = contacts(config, solution, tolerance) if found is None else found
    points, touching = found.points, found.touching
    com = centre_of_mass(config, solution, payload)
    margins = np.empty(len(points))
    kinds = np.empty(len(points), dtype="<U7")
    polygons: list[Array] = []
    for k in range(len(points)):
        margin, kind, polygon = support_margin(points[k][touching[k], :2], com[k, :2])
        margins[k], kinds[k] = margin, kind
        polygons.append(polygon)
    return Support(margins, kinds, com, polygons)


def _unique_rows(points: Array) -> Array:
    """The distinct rows of (K, 2) points, sorted as ``np.unique(points, axis=0)`` sorts them (several times
    faster for the few points of one support)."""
    ordered = points[np.lexsort((points[:, 1], points[:, 0]))]
    keep = np.ones(len(ordered), dtype=bool)
    keep[1:] = np.any(ordered[1:] != ordered[:-1], axis=1)
    return ordered[keep]


def support_margin(contacts: Array, point: Array) -> tuple[float, str, Array]:
    """Signed distance from ``point`` to the boundary of the convex hull of ``contacts`` (2-D)."""
    unique = _unique_rows(np.round(contacts, 9))
    if len(unique) == 1:
        return -float(np.linalg.norm(point - unique[0])), "point", unique
    spread = unique - unique.mean(axis=0)
    _, singular, vt = np.linalg.svd(spread, full_matrices=False)
    if len(unique) == 2 or singular[1] < 1e-9 * max(singular[0], 1e-12):
        direction = vt[0]
        t = spread @ direction
        ends = unique.mean(axis=0) + np.array([t.min(), t.max()])[:, None] * direction
        return -_distance_to_segment(point, ends[0], ends[1]), "line", ends
    try:
        hull = ConvexHull(unique)
    except QhullError:
        return -float(np.min(np.linalg.norm(unique - point, axis=1))), "line", unique[:2]
    vertices = unique[hull.vertices]
    # Hull equations: n·x + c <= 0 inside, with |n| = 1.
    signed = hull.equations[:, :2] @ point + hull.equations[:, 2]
    if np.all(signed <= 0):
        return float(-signed.max()), "polygon", vertices
    closed = np.vstack([vertices, vertices[:1]])
    outside = min(_distance_to_segment(point, closed[i], closed[i + 1]) for i in range(len(vertices)))
    return -outside, "polygon", vertices


def _distance_to_segment(p: Array, a: Array, b: Array) -> float:
    d = b - a
    t = 0.0 if d @ d == 0 else float(np.clip((p - a) @ d / (d @ d), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + t * d)))
