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

A behavior's states come in time order, and most of them need no hull: between two states whose
touching points are the same, the margin changes by at most how far the centre of mass and the
touching points moved (the support function of a hull of points moves no more than its points,
and the distance from a point inside to the boundary is the least of the support functions less
the point's reach). :func:`support` with ``certify=True`` judges every :data:`STRIDE`-th state, then
bisects only the intervals where that bound, from the judged states on either side, does not
keep the margin above :data:`MARGIN_FLOOR` and the smallest margin judged (the touching points
changing is such a place); every other state gets the bound, so the verdicts and the smallest
margin are exact (to the 1e-8 m the hull's points are rounded to).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import ConvexHull, QhullError

from modcad.configuration.configuration import Configuration
from modcad.configuration.kinematics import Solution
from modcad.configuration.shapes import COMPILED_STATES
from modcad.transforms import rotate

Array = NDArray[np.float64]
# m: a point this close to the lowest one is in contact (numerical slack, not a stance: a plate 2.5 mm
# above the wheels is not support; the design rolls onto it, see modcad.verify.rest).
CONTACT_TOLERANCE = 1e-3
# m: a state goes unjudged only while the bound keeps its margin above this (far above the rounding
# of the hull, far below any margin that matters: a support this wide is never taken for a line).
MARGIN_FLOOR = 1e-6
STRIDE = 32  # states: how far apart a certified support first judges states
_HULL_SLACK = 1e-8  # m: the hull is taken of points rounded to 1e-9 m (see support_margin); bounds allow for it
_KIND_NAMES = np.array(["polygon", "line", "point"])  # by the codes of modcad.verify.kernels.support_margins_kernel


@dataclass(frozen=True)
class Support:
    """Stability of N states."""

    margin: Array  # (N,) metres, positive inside
    kind: NDArray[np.str_]  # (N,) "polygon", "line" or "point"
    centre_of_mass: Array  # (N, 3)
    polygons: list[Array]  # per state: hull vertices (K, 2) in order (2 points for a line, 1 for a point; none if not judged)
    # (N,) False where ``margin`` is a certified lower bound (above MARGIN_FLOOR and above the smallest
    # margin judged) instead of the exact margin: a stable polygon whose hull was not computed.
    judged: NDArray[np.bool_]

    def with_rows(self, rows: NDArray[np.int64], other: Support) -> Support:
        """These states with ``rows`` taken from ``other`` (a support of the same N states, judged there)."""
        margin, kind, polygons = self.margin.copy(), self.kind.copy(), list(self.polygons)
        margin[rows], kind[rows] = other.margin[rows], other.kind[rows]
        for k in rows.tolist():
            polygons[k] = other.polygons[k]
        judged = self.judged.copy()
        judged[rows] = True
        centre = self.centre_of_mass.copy()
        centre[rows] = other.centre_of_mass[rows]
        return Support(margin, kind, centre, polygons, judged)


def centre_of_mass(config: Configuration, solution: Solution, payload: Array | None = None) -> Array:
    """The design's centre of mass in the world for each state, (N, 3).

    ``payload`` (N, modules), kg: masses the modules hold at their centres (a carried box), counted too.
    """
    # Each module's first moment of mass in its own body frame (its links' centres posed by the local
    # link poses), then turned and moved by the module's pose: no link's world pose is needed.
    tables = config.tables
    local = solution.local  # (N, M, L, 4, 4)
    counts = np.diff(tables.link_start)
    mass = np.zeros(local.shape[1:3])  # (M, L), zero past a module's own links
    centre = np.zeros(local.shape[1:3] + (3,))
    present = np.arange(local.shape[2])[None, :] < counts[:, None]
    mass[present], centre[present] = tables.link_mass, tables.link_centre_of_mass
    poses = solution.module_poses
    if len(poses) >= COMPILED_STATES:
        from modcad.verify.kernels import centre_of_mass_kernel

        out = np.empty((len(poses), 3))
        held = np.zeros(poses.shape[:2]) if payload is None else np.ascontiguousarray(payload, dtype=float)
        centre_of_mass_kernel(np.ascontiguousarray(poses), np.ascontiguousarray(local), mass, centre, held, out)
        return out
    body = np.einsum("ml,nmli->nmi", mass, rotate(local[..., :3, :3], centre) + local[..., :3, 3])  # (N, M, 3)
    module_mass = mass.sum(axis=1)
    total = (rotate(poses[..., :3, :3], body) + module_mass[None, :, None] * poses[..., :3, 3]).sum(axis=1)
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
    centres, rotations = solution.shape_frames(rows)
    return table.ground_points(rotations, centres, rows)


@dataclass(frozen=True)
class Contacts:
    """The ground contacts of N ground-placed states: candidate points, their shapes, which touch."""

    points: Array  # (N, C, 3)
    owners: NDArray[np.int64]  # (C,) shape rows
    touching: NDArray[np.bool_]  # (N, C)


def contacts(
    config: Configuration, solution: Solution, tolerance: float = CONTACT_TOLERANCE, lowest: Array | None = None
) -> Contacts:
    """Contact points, computed only for shapes whose lowest point comes near the ground in some state.

    ``lowest`` (N, S): each shape's lowest z in these states, or in the same states moved up or down
    (only heights relative to each state's lowest point are read), when the caller has it already.
    """
    if lowest is None:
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
    *,
    rows: NDArray[np.int64] | None = None,
    certify: bool = False,
) -> Support:
    """Support polygons and stability margins of a batch of (ground-placed) states, where they stand.

    This judges the states as placed; :func:`~modcad.verify.rest.come_to_rest` first lets a design on
    round wheels roll to where it rests. ``rows``: judge only these states (the others are left with
    margin NaN and ``judged`` False). ``certify``: the states are in time order; judge only those the
    bound of the module docstring cannot settle.
    """
    found = contacts(config, solution, tolerance) if found is None else found
    points, touching = found.points, found.touching
    com = centre_of_mass(config, solution, payload)
    n = len(points)
    margins = np.full(n, np.nan)
    kinds = np.full(n, "polygon", dtype="<U7")
    polygons: list[Array] = [np.empty((0, 2))] * n
    judged = np.zeros(n, dtype=bool)

    def judge(k: int) -> None:
        margins[k], kinds[k], polygons[k] = support_margin(points[k][touching[k], :2], com[k, :2])
        judged[k] = True

    def judge_all(states: NDArray[np.int64]) -> None:
        """:func:`judge` of each of ``states``: compiled for a behavior's many states, one at a time otherwise."""
        if n < COMPILED_STATES:
            for k in states.tolist():
                judge(k)
            return
        from modcad.verify.kernels import support_margins_kernel

        margin, code = np.empty(n), np.zeros(n, dtype=np.int64)
        vertices, count = np.empty(points.shape[:2] + (2,)), np.zeros(n, dtype=np.int64)
        support_margins_kernel(points, touching, com, states, margin, code, vertices, count)
        margins[states], kinds[states], judged[states] = margin[states], _KIND_NAMES[code[states]], True
        for k in states.tolist():
            polygons[k] = vertices[k, : count[k]].copy()

    def _bound(reference: NDArray[np.int64], at: NDArray[np.int64]) -> Array:
        """The lower bound on the margin at states ``at`` from the judged states ``reference`` (−inf where
        the touching points differ or the reference is not a stable polygon)."""
        if n >= COMPILED_STATES:  # the same arithmetic, compiled
            from modcad.verify.kernels import margin_bound_kernel

            out = np.empty(len(at))
            margin_bound_kernel(points, touching, com, margins, kinds == "polygon", MARGIN_FLOOR, _HULL_SLACK, reference, at, out)
            return out
        same = np.all(touching[at] == touching[reference], axis=1)
        feet = np.where(touching[reference], 1.0, 0.0)
        moved = np.linalg.norm(points[at, :, :2] - points[reference, :, :2], axis=2)
        reach = np.linalg.norm(com[at, :2] - com[reference, :2], axis=1) + (moved * feet).max(axis=1, initial=0.0)
        usable = same & (kinds[reference] == "polygon") & (margins[reference] > MARGIN_FLOOR)
        return np.where(usable, margins[reference] - reach - _HULL_SLACK, -np.inf)

    if not certify or n == 0:
        for k in range(n) if rows is None else rows.tolist():
            judge(k)
        return Support(margins, kinds, com, polygons, judged)
    # Judge every STRIDE-th state and the last; then, while some state's bound (from the judged state
    # before it or after it with the same touching points) is not above both MARGIN_FLOOR and the
    # smallest margin judged, judge the middle of its interval and check that interval's states again.
    # (A state once settled stays settled: judging more can only lower the smallest margin.)
    judge_all(np.array(sorted({*range(0, n, STRIDE), n - 1}), dtype=np.int64))
    check = np.flatnonzero(~judged)
    while check.size:
        floor = max(MARGIN_FLOOR, float(margins[judged].min()) - _HULL_SLACK)
        marks = np.flatnonzero(judged)
        place = np.searchsorted(marks, check)
        before, after = marks[place - 1], marks[place]
        bound = np.maximum(_bound(before, check), _bound(after, check))
        margins[check] = bound
        short = bound < floor
        if not short.any():
            break
        # The intervals, each once: ``check`` is sorted, so their ends come sorted and alike ones side by side.
        first, last = before[short], after[short]
        keep = np.r_[True, (first[1:] != first[:-1]) | (last[1:] != last[:-1])]
        ends = np.stack([first[keep], last[keep]], axis=1)
        judge_all((ends[:, 0] + ends[:, 1]) // 2)  # distinct intervals between judged states: distinct middles
        inside = np.zeros(n + 1, dtype=np.int64)  # the states strictly inside those intervals
        np.add.at(inside, ends[:, 0] + 1, 1)
        np.add.at(inside, ends[:, 1], -1)
        check = np.flatnonzero((np.cumsum(inside[:-1]) > 0) & ~judged)
    return Support(margins, kinds, com, polygons, judged)


def judge_below_floor(stable: Support, judge: Callable[[NDArray[np.int64]], Support]) -> Support:
    """Judge the states whose bound is below the smallest margin judged, until none is (the smallest
    margin is then exact, to the hull's rounding). ``judge(rows)`` gives the support of those states,
    judged."""
    while True:
        floor = stable.margin[stable.judged].min(initial=np.inf)
        low = np.flatnonzero(~stable.judged & (stable.margin < floor - _HULL_SLACK))
        if low.size == 0:
            return stable
        stable = stable.with_rows(low, judge(low))


def _unique_rows(points: Array) -> Array:
    """The distinct rows of (K, 2) points, sorted as ``np.unique(points, axis=0)`` sorts them (several times
    faster for the few points of one support)."""
    if len(points) > 1:  # runs of one point first (a cylinder on its side offers its lowest points many times)
        points = points[np.r_[True, np.any(points[1:] != points[:-1], axis=1)]]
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
