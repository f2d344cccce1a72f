"""Where a design comes to rest: wheels are round, so a design on held wheels rolls; a design rocks.

A design is placed with its lowest point on the ground (its root upright, or its ``rest`` face
down). When its centre of mass is not over the support polygon there, it moves, as a rigid body,
about the edge of the support it leans over:

- If that edge is the contact line of round shapes turning about one common axis along it (a pair of
  wheels on an axle, held still), it rolls: the rotation about the axle is matched by a translation
  of ``radius × angle`` (no slip). It goes on until another shape touches the ground (a SMORES
  module on its wheels rolls about 3° onto its front plate) or its centre of mass comes under the
  axle (it hangs balanced on its wheels, stable in the rolling direction, judged along the axle).
  Rolling :data:`ROLL_LIMIT` without either is rolling over (the simulation calls that turn a fall).
- Any other edge (a plate's corner, a foot) it can only tip over. A tip of at most
  :data:`ROCK_LIMIT` that brings another part down (a plate turned a few degrees digs its corner in;
  the design rocks back onto the rest of its support) is where it rests; a bigger one is falling
  over, and the support polygon's verdict (unstable) stands.

It is then judged where it rests. The search for each moving state is a scan of the angle in
:data:`ROLL_STEP` steps, all at once, then a bisection to :data:`ROLL_PRECISION`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from modcad.configuration.configuration import Configuration
from modcad.configuration.kinematics import Solution
from modcad.transforms import rotation, translation
from modcad.verify.stability import (
    CONTACT_TOLERANCE,
    Contacts,
    Support,
    centre_of_mass,
    contacts,
    judge_below_floor,
    support,
)

Array = NDArray[np.float64]
ROLL_LIMIT = math.radians(30.0)  # as far as a design may roll and still be standing (the simulation's fall angle)
ROCK_LIMIT = math.radians(2.0)  # as far as a design may tip over a non-round edge and still be said to rock
ROLL_STEP = math.radians(0.25)
ROLL_PRECISION = 1e-7  # rad
MAX_ROLLS = 4  # moves in a row (a roll or rock that lands on a shape the design then moves on again)
_ON_LINE = 1e-4  # m: how far a contact or an axle may be from the line it is taken to be on


@dataclass(frozen=True)
class Resting:
    """N states where they come to rest, with their contacts and support there."""

    solution: Solution  # the states moved to where they rest (as placed where they never do)
    contacts: Contacts
    support: Support  # kind "wheels": hanging balanced under a wheel axle, stable when the margin is positive
    rolled: Array  # (N,) radians each state rolled on its wheels to get there (0: it stands as placed)
    rolled_over: NDArray[np.bool_]  # (N,) rolled ROLL_LIMIT without coming to rest


def come_to_rest(
    config: Configuration,
    solution: Solution,
    payload: Array | None = None,
    tolerance: float = CONTACT_TOLERANCE,
    *,
    certify: bool = False,
    lowest: Array | None = None,
) -> Resting:
    """Let every ground-placed state roll on its wheels to where it rests; judge its support there.

    ``payload`` (N, modules), kg: what the modules hold, counted in the centre of mass. ``certify``:
    the states are a behavior's, in time order; a state the bound of :mod:`~modcad.verify.stability`
    proves standing is not judged (its margin is the bound, never below the smallest one judged).
    ``lowest``: each shape's lowest z in these states, if known (see :func:`~modcad.verify.stability.contacts`).
    """
    found = contacts(config, solution, tolerance, lowest)
    stable = support(config, solution, tolerance, found, payload, certify=certify)
    n = len(stable.margin)
    rolled = np.zeros(n)
    over = np.zeros(n, dtype=bool)
    moves = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
    balanced: dict[int, float] = {}
    candidates = np.flatnonzero((stable.kind != "polygon") | (stable.margin <= 0))
    for k in candidates.tolist():
        one = _state(solution, k)
        move, angle, outcome, margin = _roll(config, one, _payload_row(payload, k), tolerance)
        moves[k], rolled[k] = move, angle
        over[k] = outcome == "rolled over"
        if outcome == "balanced":
            balanced[k] = margin
    still = np.all(moves == np.eye(4), axis=(1, 2))
    if still.all():
        return Resting(solution, found, stable, rolled, over)
    moved = solution.moved(moves)
    found = contacts(config, moved, tolerance)
    rows = np.flatnonzero(~still)  # only the states that moved are judged again
    stable = stable.with_rows(rows, support(config, moved, tolerance, found, payload, rows=rows))
    for row, margin in balanced.items():
        stable.margin[row], stable.kind[row] = margin, "wheels"
    # Rolling changed some margins; keep every bound at or above the smallest margin judged.
    stable = judge_below_floor(stable, lambda low: support(config, moved, tolerance, found, payload, rows=low))
    return Resting(moved, found, stable, rolled, over)


def _state(solution: Solution, k: int) -> Solution:
    return Solution(solution.kinematics, solution.states[k : k + 1], solution.local[k : k + 1], solution.module_poses[k : k + 1])


def _payload_row(payload: Array | None, k: int) -> Array | None:
    return None if payload is None else payload[k : k + 1]


@dataclass(frozen=True)
class _Pivot:
    """What a design turns about: a horizontal axis through ``point``, and the shapes on it.

    ``radius`` > 0: round shapes rolling on the ground about their common axis (the rotation comes
    with a translation); 0: an edge of the support the design tips over.
    """

    axis: Array
    point: Array
    radius: float
    rows: NDArray[np.int64]

    @property
    def rolls(self) -> bool:
        return self.radius > 0


def _roll(config: Configuration, state: Solution, payload: Array | None, tolerance: float) -> tuple[Array, float, str, float]:
    """How one state moves to where it rests: (transform, angle rolled, outcome, margin if balanced).

    Outcomes: "rest" (it stands, after moving or not), "tips" (over an edge it cannot rock back from:
    the support polygon's verdict stands), "balanced" (hanging under its axle), "rolled over".
    """
    move, rolled, rocked = np.eye(4), 0.0, 0.0
    for _ in range(MAX_ROLLS):
        current = state.moved(move[None])
        found = contacts(config, current, tolerance)
        stable = support(config, current, tolerance, found, payload)
        if stable.kind[0] == "polygon" and stable.margin[0] > 0:
            return move, rolled, "rest", 0.0
        pivot = _pivot(config, current, found, stable)
        if pivot is None:
            return move, rolled, ("rest" if rolled + rocked > 0 else "tips"), 0.0
        com = stable.centre_of_mass[0]
        lean = float((com - pivot.point) @ np.cross(pivot.axis, [0.0, 0.0, 1.0]))
        if abs(lean) < 1e-12:
            return move, rolled, ("rest" if rolled + rocked > 0 else "tips"), 0.0
        axis = pivot.axis if lean > 0 else -pivot.axis  # turn the way gravity turns it
        limit = ROLL_LIMIT - rolled if pivot.rolls else ROCK_LIMIT - rocked
        step, (angle, event) = _first_event(config, current, payload, pivot, axis, limit)
        if event == "none":  # it does not come to rest: judged (and loaded) as placed
            return (move, rolled, "tips", 0.0) if not pivot.rolls else (np.eye(4), rolled + angle, "rolled over", 0.0)
        move = step @ move
        if pivot.rolls:
            rolled += angle
        else:
            rocked += angle
        if event == "balanced":
            com = centre_of_mass(config, state.moved(move[None]), payload)[0]
            return move, rolled, "balanced", _along_axle_margin(found, pivot, com)
    return move, rolled, "rest", 0.0


def _pivot(config: Configuration, state: Solution, found: Contacts, stable: Support) -> _Pivot | None:
    """The support edge the centre of mass is beyond: the wheels' common axis if round shapes along it
    share one, else the edge itself (at the ground)."""
    points = found.points[0][found.touching[0]]
    owners = found.owners[found.touching[0]]
    com = stable.centre_of_mass[0, :2]
    polygon = stable.polygons[0]
    if stable.kind[0] == "point" or len(polygon) < 2:
        return None
    if stable.kind[0] == "line":
        a, b = polygon[0], polygon[1]
    else:
        edges = [(polygon[i], polygon[(i + 1) % len(polygon)]) for i in range(len(polygon))]
        a, b = max(edges, key=lambda e: _outside(com, e[0], e[1], polygon))
    direction = np.append(b - a, 0.0)
    direction /= np.linalg.norm(direction)
    offset = points[:, :2] - a
    on_edge = np.abs(offset[:, 0] * direction[1] - offset[:, 1] * direction[0]) < _ON_LINE
    rows = np.unique(owners[on_edge])
    edge = _Pivot(direction, np.array([a[0], a[1], float(points[on_edge, 2].mean())]), 0.0, rows)
    if rows.size == 0:
        return edge
    table = config.kinematics.shapes
    centres, rotations = state.shape_frames(rows)
    radius = table.rolling_radius(rows, rotations[0], direction)
    if np.any(radius <= 0) or np.ptp(radius) > 1e-9:
        return edge
    point = centres[0, 0]
    across = centres[0] - point
    if np.any(np.linalg.norm(across - np.outer(across @ direction, direction), axis=1) > _ON_LINE):
        return edge
    return _Pivot(direction, point, float(radius[0]), rows)


def _outside(point: Array, a: Array, b: Array, polygon: Array) -> float:
    """Signed distance of ``point`` beyond the edge a–b of a convex polygon (positive outside)."""
    edge = b - a
    normal = np.array([edge[1], -edge[0]]) / np.linalg.norm(edge)
    if (polygon.mean(axis=0) - a) @ normal > 0:
        normal = -normal
    return float((point - a) @ normal)


def _rolling(axle: _Pivot, axis: Array, angles: Array) -> Array:
    """Rigid motions (A, 4, 4) of turning by ``angles`` about ``axis`` through the pivot, rolling on it without
    slipping when it is round."""
    ahead = np.cross(axis, [0.0, 0.0, 1.0])  # where the axle goes as the design turns about ``axis``
    turn = rotation(axis, angles)
    out = translation(axle.point)[None] @ turn @ translation(-axle.point)[None]
    out[:, :3, 3] += axle.radius * angles[:, None] * ahead
    return out


def _first_event(
    config: Configuration, state: Solution, payload: Array | None, axle: _Pivot, axis: Array, limit: float
) -> tuple[Array, tuple[float, str]]:
    """Turn until another shape touches the ground or the centre of mass comes under the axle.

    Rolling shapes stay on the ground and are left out; a shape on an edge the design tips over counts
    when it digs in (a plate turned about its own corner)."""
    table = config.kinematics.shapes
    others = np.setdiff1d(np.arange(table.count), axle.rows) if axle.rolls else np.arange(table.count)
    ground = float(table.lowest_z(state.module_poses, state.local)[0, axle.rows].min())
    slack = np.where(np.isin(others, axle.rows), 1e-6, 0.0)  # the edge's own shapes start on the ground
    ahead = np.cross(axis, [0.0, 0.0, 1.0])

    def events(angles: Array) -> tuple[Array, Array]:
        motions = _rolling(axle, axis, angles)
        moved = Solution(
            state.kinematics,
            np.repeat(state.states, len(angles), axis=0),
            np.broadcast_to(state.local, (len(angles),) + state.local.shape[1:]),
            motions[:, None] @ state.module_poses,
        )
        if others.size:
            lowest = (table.lowest_z(moved.module_poses, moved.local)[:, others] + slack).min(axis=1)
        else:
            lowest = np.full(len(angles), np.inf)
        com = centre_of_mass(config, moved, None if payload is None else np.repeat(payload, len(angles), axis=0))
        axle_at = motions[:, :3, :3] @ axle.point + motions[:, :3, 3]
        lean = np.einsum("ni,i->n", com - axle_at, ahead)
        return lowest - ground, lean

    grid = np.arange(1, int(math.ceil(limit / ROLL_STEP)) + 1) * ROLL_STEP
    grid = np.minimum(grid, limit)
    if grid.size == 0:
        return np.eye(4), (0.0, "none")
    gap, lean = events(grid)
    hit = np.flatnonzero((gap <= 0) | (lean <= 0))
    if hit.size == 0:
        return _rolling(axle, axis, np.array([limit]))[0], (limit, "none")
    high = float(grid[hit[0]])
    low = float(grid[hit[0] - 1]) if hit[0] > 0 else 0.0
    while high - low > ROLL_PRECISION:
        middle = 0.5 * (low + high)
        g, l_ = events(np.array([middle]))
        if g[0] <= 0 or l_[0] <= 0:
            high = middle
        else:
            low = middle
    g, l_ = events(np.array([high]))
    kind = "touch" if g[0] <= l_[0] else "balanced"
    return _rolling(axle, axis, np.array([high]))[0], (high, kind)


def _along_axle_margin(found: Contacts, axle: _Pivot, com: Array) -> float:
    """How far inside the wheels' contact span, along the axle, the centre of mass hangs."""
    points = found.points[0][found.touching[0]]
    along = (points - axle.point) @ axle.axis
    at = float((com - axle.point) @ axle.axis)
    return min(at - float(along.min()), float(along.max()) - at)
