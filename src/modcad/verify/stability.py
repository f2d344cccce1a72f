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
RIM_POINTS = 12
FLAT_DISC = float(np.cos(np.radians(1.0)))  # |axis·z| from which a cylinder stands on an end disc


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
    masses, local = _mass_table(config)
    poses = solution.link_poses  # (N, M, L, 4, 4)
    n = poses.shape[0]
    total = np.zeros((n, 3))
    for m, (module_masses, module_com) in enumerate(zip(masses, local)):
        rotation = poses[:, m, : len(module_masses), :3, :3]
        origin = poses[:, m, : len(module_masses), :3, 3]
        world = np.einsum("nlij,lj->nli", rotation, module_com) + origin
        total += np.einsum("l,nli->ni", module_masses, world)
    if payload is None:
        return total / config.mass
    total += np.einsum("nm,nmi->ni", payload, solution.module_poses[..., :3, 3])
    return total / (config.mass + payload.sum(axis=1))[:, None]


def _mass_table(config: Configuration) -> tuple[list[Array], list[Array]]:
    masses, coms = [], []
    for module_type in config.module_types:
        masses.append(np.array([link.mass.value for link in module_type.spec.links]))
        coms.append(np.array([link.centre_of_mass.value for link in module_type.spec.links]))
    return masses, coms


def contact_points(
    config: Configuration, solution: Solution, rows: NDArray[np.int64] | None = None
) -> tuple[Array, NDArray[np.int64]]:
    """Candidate contact points of the shapes ``rows`` (default all), (N, C, 3), and the shape row of each."""
    table = config.kinematics.shapes
    rows = np.arange(table.count) if rows is None else rows
    poses = solution.link_poses[:, table.module[rows], table.link[rows]]
    rotations = poses[..., :3, :3]
    centres = np.einsum("nsij,sj->nsi", rotations, table.centre[rows]) + poses[..., :3, 3]
    n = centres.shape[0]
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    angles = np.linspace(0, 2 * np.pi, RIM_POINTS, endpoint=False)
    points, owners = [], []
    kind = table.kind[rows]
    boxes = np.flatnonzero(kind == 1)
    if boxes.size:
        local = corners[None, :, :] * table.half_extents[rows[boxes]][:, None, :]  # (B, 8, 3)
        world = np.einsum("nbij,bkj->nbki", rotations[:, boxes], local) + centres[:, boxes, None, :]
        points.append(world.reshape(n, -1, 3))
        owners.append(np.repeat(rows[boxes], 8))
    cylinders = np.flatnonzero(kind == 0)
    if cylinders.size:
        shape = rows[cylinders]
        count = len(cylinders)
        index = np.arange(count)
        axis, across_u, across_v = np.zeros((count, 3)), np.zeros((count, 3)), np.zeros((count, 3))
        axis[index, table.axis[shape]] = 1.0
        across_u[index, (table.axis[shape] + 1) % 3] = 1.0
        across_v[index, (table.axis[shape] + 2) % 3] = 1.0
        radius = table.radius[shape][:, None, None]
        half = table.half_length[shape][:, None, None]
        ring = radius * (np.cos(angles)[None, :, None] * across_u[:, None] + np.sin(angles)[None, :, None] * across_v[:, None])
        rims = np.concatenate([ring + half * axis[:, None], ring - half * axis[:, None]], axis=1)  # (C, 2R, 3)
        world = np.einsum("ncij,ckj->ncki", rotations[:, cylinders], rims) + centres[:, cylinders, None, :]
        # The exact lowest point of each end disc's rim (the ring points may straddle it).
        down = -rotations[:, cylinders, 2, :]  # world -z in each shape's frame
        down_across = down - np.einsum("nci,ci->nc", down, axis)[..., None] * axis[None]
        norm = np.linalg.norm(down_across, axis=2, keepdims=True)
        low = np.where(norm > 1e-9, down_across / np.maximum(norm, 1e-12), 0.0) * radius[None, :, :, 0]
        exact = np.stack([low + half[None, :, :, 0] * axis[None], low - half[None, :, :, 0] * axis[None]], axis=2)
        exact_world = np.einsum("ncij,nckj->ncki", rotations[:, cylinders], exact) + centres[:, cylinders, None, :]
        # A cylinder on its side touches along the line of its two exact lowest points: points around its
        # rims near the bottom are not support (they would widen it by up to √(2·r·tolerance)). Only an end
        # disc lying flat stands on its whole rim.
        flat = np.abs(np.einsum("ncj,cj->nc", rotations[:, cylinders, 2, :], axis)) >= FLAT_DISC
        ends = np.repeat(exact_world, RIM_POINTS, axis=2)  # each end's exact point in place of its rim points
        world = np.where(flat[..., None, None], world, ends)
        points.append(np.concatenate([world, exact_world], axis=2).reshape(n, -1, 3))
        owners.append(np.repeat(shape, 2 * RIM_POINTS + 2))
    return np.concatenate(points, axis=1), np.concatenate(owners)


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


def support_margin(contacts: Array, point: Array) -> tuple[float, str, Array]:
    """Signed distance from ``point`` to the boundary of the convex hull of ``contacts`` (2-D)."""
    unique = np.unique(np.round(contacts, 9), axis=0)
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
