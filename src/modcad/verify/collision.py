"""Self-collision with the module type's exact shapes, for one state or a whole behavior.

Shapes are the module type's collision shapes (for SMORES: the round body
about the axle, the wheel discs, the back plate and the tilting front
plate). Each is eroded by :data:`TOUCH` before the exact overlap test, so
shapes that touch, or overlap by less than 2 × :data:`TOUCH`, are not a
collision: modules one pitch apart only touch. Two joined modules are never
reported: they meet at their shared face by construction.

Broad phase: a bounding sphere per module, then per shape; narrow phase: a
certified clearance lower bound, then Minkowski portal refinement
(:mod:`~modcad.verify.convex`) for the pairs it cannot clear.

Between samples: two modules whose path moves only joints turning about parallel axes move in
parallel planes: their extents along that axis never change, so when those are apart the pair
can never collide and needs no check (legs side by side, swinging in their own planes). For every
other pair the distance between two shapes can shrink at most as much as the joints on the
kinematic path between them turn them:
``clearance(t) ≥ clearance(t_k) − D · Σ_j |θ_j(t) − θ_j(t_k)|``, where ``θ_j`` is how far joint j
has turned since the start, both ways counted (exact for the run's piecewise linear motion), and
``D`` bounds how far any point of the pair is from any joint axis on the path. A joint at rest
therefore moves nothing: while a walker's legs step, its arm's pairs are not looked at. An
interval whose two ends have clearance enough for that is free of contact; every other interval
is halved until it is shorter than the stated minimum duration, so no collision lasting at least
that long can be missed.

At the samples themselves the same bound saves work: every :data:`GRID`-th sample is evaluated,
and a pair only looked at between two of those where the bound from them cannot clear it (see
:func:`_sample_pass`): the work grows with how long parts spend close while moving, not with the
number of samples.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from modcad.configuration.configuration import Configuration
from modcad.configuration.shapes import ShapeTable
from modcad.configuration.tables import distinct_types
from modcad.modules.module_type import ModuleType, ModuleTypeSpec
from modcad.transforms import rotation
from modcad.verify.checks import chunks
from modcad.verify.convex import Shapes, clearance_lower_bound, intersect
from modcad.verify.report import Finding

Array = NDArray[np.float64]
TOUCH = 0.25e-3  # m: each shape is eroded by this much; overlaps under 0.5 mm count as touching
_ALL_PAIRS_LIMIT = 40_000_000  # sample × module-pair entries above which the broad phase uses a k-d tree
_ALL_PAIRS_MODULES = 400  # modules above which it does too (all pairs grow as the square of the count)


@dataclass(frozen=True)
class PairResult:
    """Per module pair (rows of :attr:`CollisionModel.pairs`) and sample: overlap and clearance."""

    hit: NDArray[np.bool_]  # (N, P)
    clearance: Array  # (N, P) certified lower bound on the distance of the eroded shapes (0 if unknown)
    shapes: NDArray[np.int64]  # (N, P, 2) the shape rows that overlap, where hit


class CollisionModel:
    """What the collision check needs of one configuration, computed once."""

    def __init__(self, config: Configuration) -> None:
        self.config = config
        self.table = config.kinematics.shapes
        table = self.table
        count = config.module_count
        self.shape_start = np.searchsorted(table.module, np.arange(count))
        self.shape_stop = np.searchsorted(table.module, np.arange(count), side="right")
        self.shape_radius = table.bounding_radius()
        # A module's bounding sphere about its body origin, computed once per module type.
        types, self._type_code = distinct_types(config.module_types)  # each module's number among the types
        self.module_radius = np.array([_module_radius(t) for t in types])[self._type_code]
        # Each shape eroded by TOUCH once (shapes do not change size; the narrow phase tests eroded shapes).
        self._eroded_size = Shapes(table.kind, table.centre, table.frame, table.size).shrunk(TOUCH).size
        self._paths: dict[tuple[int, int], tuple[list[int], int]] = {}
        joins = config.face_table.module[config.connection_faces]  # the modules each connection joins
        ends = np.sort(joins.reshape(-1, 2), axis=1)  # i < j
        self.joined = set(map(tuple, ends.tolist()))
        # The joined pairs (i < j) as sorted keys i·count + j, to filter many pairs at once.
        self._joined_keys = np.unique(ends[:, 0] * count + ends[:, 1])

    def _unjoined(self, i: NDArray[np.int64], j: NDArray[np.int64]) -> NDArray[np.bool_]:
        """Which module pairs (i < j) are not joined."""
        return ~np.isin(i * self.config.module_count + j, self._joined_keys, assume_unique=False)

    @cached_property
    def pairs(self) -> NDArray[np.int64]:
        """Every pair of modules that are not joined (P, 2); only for modest module counts."""
        count = self.config.module_count
        i, j = np.triu_indices(count, k=1)
        keep = self._unjoined(i, j)
        return np.stack([i[keep], j[keep]], axis=1) if keep.size else np.zeros((0, 2), dtype=np.int64)

    # --- broad phase -------------------------------------------------------
    def candidates(self, module_centres: Array) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
        """(sample, module i, module j) of unjoined module pairs whose bounding spheres meet."""
        n, count = module_centres.shape[:2]
        if count <= _ALL_PAIRS_MODULES and n * count * (count - 1) // 2 <= _ALL_PAIRS_LIMIT:
            pairs = self.pairs
            gaps = np.linalg.norm(module_centres[:, pairs[:, 0]] - module_centres[:, pairs[:, 1]], axis=2)
            near = gaps < (self.module_radius[pairs[:, 0]] + self.module_radius[pairs[:, 1]])[None, :]
            sample, which = np.nonzero(near)
            return sample, pairs[which, 0], pairs[which, 1]
        from scipy.spatial import cKDTree

        samples, first, second = [], [], []
        reach = 2.0 * float(self.module_radius.max(initial=0.0))
        for s in range(n):
            found = cKDTree(module_centres[s]).query_pairs(reach, output_type="ndarray")
            if len(found) == 0:
                continue
            a, b = found[:, 0], found[:, 1]
            gaps = np.linalg.norm(module_centres[s, a] - module_centres[s, b], axis=1)
            keep = gaps < self.module_radius[a] + self.module_radius[b]
            keep &= self._unjoined(np.minimum(a, b), np.maximum(a, b))
            samples.append(np.full(int(keep.sum()), s))
            first.append(np.minimum(a, b)[keep])
            second.append(np.maximum(a, b)[keep])
        if not samples:
            empty = np.zeros(0, dtype=np.int64)
            return empty, empty, empty
        return np.concatenate(samples), np.concatenate(first), np.concatenate(second)

    # --- narrow phase ------------------------------------------------------
    def shape_pairs(self, sample: NDArray[np.int64], i: NDArray[np.int64], j: NDArray[np.int64]) -> tuple[NDArray[np.int64], ...]:
        """Expand (sample, module i, module j) to (candidate index, sample, shape a, shape b)."""
        counts_i = self.shape_stop[i] - self.shape_start[i]
        counts_j = self.shape_stop[j] - self.shape_start[j]
        combos = counts_i * counts_j
        owner = np.repeat(np.arange(len(i)), combos)
        local = np.arange(combos.sum()) - np.repeat(np.cumsum(combos) - combos, combos)
        a = self.shape_start[i][owner] + local // counts_j[owner]
        b = self.shape_start[j][owner] + local % counts_j[owner]
        return owner, sample[owner], a, b

    def evaluate(
        self,
        centres: Array,
        rotations: Array,
        sample: NDArray[np.int64],
        i: NDArray[np.int64],
        j: NDArray[np.int64],
        *,
        verdicts_only: bool = False,
    ) -> tuple[NDArray[np.bool_], Array, NDArray[np.int64]]:
        """For candidate module pairs: overlap, clearance lower bound, and an overlapping shape pair.

        ``verdicts_only``: only the overlaps are wanted (one state's check): a shape pair's clearance
        bound stops improving once it is positive (see :func:`~modcad.verify.convex.clearance_lower_bound`),
        so the clearances are weaker lower bounds; the overlaps and shape pairs are the same."""
        owner, s, a, b = self.shape_pairs(sample, i, j)
        gap = np.linalg.norm(centres[s, a] - centres[s, b], axis=1) - (self.shape_radius[a] + self.shape_radius[b])
        clearance = np.maximum(gap + 2 * TOUCH, 0.0)
        hit = np.zeros(len(owner), dtype=bool)
        close = np.flatnonzero(gap + 2 * TOUCH <= 0.0)
        if close.size:
            sa = self._shapes(centres, rotations, s[close], a[close])
            sb = self._shapes(centres, rotations, s[close], b[close])
            bound = clearance_lower_bound(sa, sb, until_apart=verdicts_only)
            clearance[close] = bound
            unclear = close[bound <= 0.0]
            if unclear.size:
                keep = bound <= 0.0
                sa_u = sa.subset(keep)
                sb_u = sb.subset(keep)
                hit[unclear] = intersect(sa_u, sb_u)
        best_clearance = np.full(len(i), np.inf)
        np.minimum.at(best_clearance, owner, clearance)
        any_hit = np.zeros(len(i), dtype=bool)
        np.logical_or.at(any_hit, owner, hit)
        culprit = np.full((len(i), 2), -1, dtype=np.int64)
        hits = np.flatnonzero(hit)
        culprit[owner[hits[::-1]]] = np.stack([a[hits[::-1]], b[hits[::-1]]], axis=1)
        return any_hit, best_clearance, culprit

    def _shapes(self, centres: Array, rotations: Array, s: NDArray[np.int64], rows: NDArray[np.int64]) -> Shapes:
        """The shapes ``rows`` posed at samples ``s``, eroded by :data:`TOUCH`."""
        return Shapes(self.table.kind[rows], centres[s, rows], rotations[s, rows], self._eroded_size[rows])

    # --- whole batches of states -----------------------------------------
    def check_states(
        self, states: Array, pairs: NDArray[np.int64] | None = None, *, verdicts_only: bool = False
    ) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], NDArray[np.bool_], Array, NDArray[np.int64]]:
        """Every candidate (sample, i, j) of a batch of states with its verdict; only ``pairs`` (P, 2) of
        modules (i < j) if given.

        ``verdicts_only``: only the overlaps are wanted (a state's check). Candidates in the same pose
        (:meth:`_same_poses`) are then evaluated once, as :meth:`evaluate` with ``verdicts_only``, and
        share that evaluation's clearance, a weaker lower bound."""
        solution = self.config.kinematics.solve(states, placement="root")
        module_centres = solution.module_poses[:, :, :3, 3]
        if pairs is None:
            sample, i, j = self.candidates(module_centres)
        else:
            sample = np.repeat(np.arange(len(states)), len(pairs))
            i, j = np.tile(pairs[:, 0], len(states)), np.tile(pairs[:, 1], len(states))
        if len(sample) == 0:
            empty = np.zeros(0, dtype=np.int64)
            return empty, empty, empty, np.zeros(0, dtype=bool), np.zeros(0), np.zeros((0, 2), dtype=np.int64)
        if not verdicts_only:
            centres, rotations = solution.shape_frames()
            hit, clearance, culprit = self.evaluate(centres, rotations, sample, i, j)
            return sample, i, j, hit, clearance, culprit
        first, of = self._same_poses(states, solution.module_poses, sample, i, j)
        # The shapes' world frames only of the modules evaluated (the other rows are never read).
        modules = np.unique(np.concatenate([i[first], j[first]]))
        rows = np.flatnonzero(np.isin(self.table.module, modules))
        centres = np.empty((len(states), self.table.count, 3))
        rotations = np.empty((len(states), self.table.count, 3, 3))
        centres[:, rows], rotations[:, rows] = solution.shape_frames(rows)
        hit, clearance, culprit = self.evaluate(centres, rotations, sample[first], i[first], j[first], verdicts_only=True)
        # Each candidate's overlapping shapes are its own modules' rows at the places of its class's.
        shift = np.stack(
            [self.shape_start[i] - self.shape_start[i[first]][of], self.shape_start[j] - self.shape_start[j[first]][of]], axis=1
        )
        culprit = np.where(culprit[of] >= 0, culprit[of] + shift, -1)
        return sample, i, j, hit[of], clearance[of], culprit

    def _same_poses(
        self, states: Array, module_poses: Array, sample: NDArray[np.int64], i: NDArray[np.int64], j: NDArray[np.int64]
    ) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """The candidates (sample, i, j) in classes of the same pose: the first candidate of each class,
        and the class of every candidate.

        Two modules' shapes overlap or not by their types, their joints' angles and the pose of one in
        the other's frame alone; in a lattice thousands of pairs (the modules across each diagonal)
        share those, and one evaluation answers for all. Poses and angles are told apart to 1e-12 (m,
        rad), as :func:`_evaluate_distinct` tells samples apart.
        """
        near, far = module_poses[sample, i], module_poses[sample, j]
        back = np.swapaxes(near[:, :3, :3], 1, 2)  # the world in module i's frame
        turn = (back @ far[:, :3, :3]).reshape(-1, 9)
        offset = np.einsum("kab,kb->ka", back, far[:, :3, 3] - near[:, :3, 3])
        module, place, most = self._angle_slots
        angles = np.zeros((len(states), self.config.module_count, most))  # (N, M, most joints of a type)
        angles[:, module, place] = states
        types = self._type_code
        key = np.concatenate([types[i, None], types[j, None], angles[sample, i], angles[sample, j], turn, offset], axis=1)
        key = np.round(key, 12)
        # The classes of equal keys (a stable sort of the rows, then the places where a row differs from the
        # one before): several times faster than np.unique(axis=0), which sorts the rows as records.
        order = np.lexsort(key.T[::-1])
        ordered = key[order]
        new = np.ones(len(key), dtype=bool)
        new[1:] = (ordered[1:] != ordered[:-1]).any(axis=1)
        of = np.empty(len(key), dtype=np.int64)
        of[order] = np.cumsum(new) - 1
        return order[new], of

    @cached_property
    def _angle_slots(self) -> tuple[NDArray[np.int64], NDArray[np.int64], int]:
        """Where each joint of the state vector goes in a table of angles by module: its module, its place
        among the module's joints, and the most joints a module has."""
        counts = np.array([t.joint_count for t in self.config.module_types], dtype=np.int64)
        module = np.repeat(np.arange(len(counts)), counts)
        place = np.arange(len(module)) - np.repeat(np.cumsum(counts) - counts, counts)
        return module, place, int(counts.max(initial=0))

    # --- kinematic paths, for the motion bound between samples ------------
    @cached_property
    def _tree(self) -> tuple[NDArray[np.int64], list[tuple[int, int] | None], NDArray[np.int64]]:
        """Parent module, (parent link, own link) of the joining edge, and depth, of every module."""
        count, kinematics, table = self.config.module_count, self.config.kinematics, self.config.face_table
        parent = np.full(count, -1)
        links: list[tuple[int, int] | None] = [None] * count
        depth = np.zeros(count, dtype=np.int64)
        _, parent_faces, child_faces = kinematics.edge_faces  # the tree's edges first, parents before children
        tree = slice(0, kinematics.tree_edge_count)
        parents, children = parent_faces[tree], child_faces[tree]
        for p, c, pl, cl in zip(
            table.module[parents].tolist(),
            table.module[children].tolist(),
            table.link[parents].tolist(),
            table.link[children].tolist(),
            strict=True,
        ):
            parent[c] = p
            links[c] = (pl, cl)
            depth[c] = depth[p] + 1
        return parent, links, depth

    def path(self, i: int, j: int) -> tuple[list[int], int]:
        """Joint indices (state vector) that can move module j's shapes relative to module i's, and hops."""
        key = (i, j)
        if key not in self._paths:
            self._paths[key] = self._path(i, j)
        return self._paths[key]

    def _path(self, i: int, j: int) -> tuple[list[int], int]:
        parent, links, depth = self._tree
        ports: dict[int, set[int]] = {}
        a, b, hops = i, j, 0
        while a != b:
            if depth[a] >= depth[b]:
                child, a = a, int(parent[a])
            else:
                child, b = b, int(parent[b])
            hops += 1
            edge = links[child]
            assert edge is not None
            ports.setdefault(child, set()).add(edge[1])
            ports.setdefault(int(parent[child]), set()).add(edge[0])
        joints: list[int] = []
        for module, module_ports in ports.items():
            if module in (i, j):
                start, stop = self.shape_start[module], self.shape_stop[module]
                module_ports = module_ports | set(self.table.link[start:stop].tolist())
            joints += self._joints_between(module, module_ports)
        if i == j:
            joints += self._joints_between(i, set(self.table.link[self.shape_start[i] : self.shape_stop[i]].tolist()))
        return sorted(set(joints)), hops

    def lever(self, i: int, j: int) -> float:
        """How far (m) any point of modules i and j can be from the axes of the joints on their path: the
        module pitch per hop, plus a module's radius. A turn of those joints by a total angle θ (rad)
        brings the two modules' shapes at most ``lever · θ`` closer."""
        _, hops = self.path(i, j)
        pitch = max(t.pitch for t in self.config.module_types)
        return pitch * (hops + 1) + float(self.module_radius[[i, j]].max())

    @cached_property
    def _joint_links(self) -> tuple[NDArray[np.int64], NDArray[np.int64], Array]:
        """For every joint of the state vector: its module, the link it turns, and its axis in that link."""
        modules, links, axes = [], [], []
        for m, module_type in enumerate(self.config.module_types):
            for name in module_type.joint_names:
                index, spec = next((k, spec) for k, spec in enumerate(module_type.spec.links) if spec.joint == name)
                modules.append(m)
                links.append(index)
                axes.append(spec.axis or (1.0, 0.0, 0.0))
        return np.array(modules, dtype=np.int64), np.array(links, dtype=np.int64), np.array(axes, dtype=float).reshape(-1, 3)

    def apart_in_plane(self, link_poses: Array, joint_speeds: Array) -> set[tuple[int, int]]:
        """Module pairs that can never collide in a run, because they move in parallel planes.

        When every joint that moves on the path between two modules turns about axes parallel to one
        direction n (at the run's start; turning about n keeps them so), each module's shapes only
        turn about n and slide across it relative to the other: their extents along n never change.
        Pairs whose extents along n are apart (touching allowed) are certified for the whole run:
        legs side by side, swinging in their own planes, need no samples between their faces.
        ``link_poses`` are the poses of the run's first sample, (M, L, 4, 4).
        """
        modules, links, axes = self._joint_links
        world_axes = np.einsum("jab,jb->ja", link_poses[modules, links, :3, :3], axes)
        centres, rotations = self.table.world_frames(link_poses[None])
        table = self.table
        out: set[tuple[int, int]] = set()
        for a, b in self.pairs.tolist():
            joints, _ = self.path(a, b)
            moving = [j for j in joints if joint_speeds[j] > 0.0]
            if not moving:
                continue  # rigid relative to each other: the samples decide
            n = world_axes[moving[0]]
            if np.any(np.abs(np.abs(world_axes[moving] @ n) - 1.0) > 1e-9):
                continue
            low_a, high_a = _extent(table, centres[0], rotations[0], range(self.shape_start[a], self.shape_stop[a]), n)
            low_b, high_b = _extent(table, centres[0], rotations[0], range(self.shape_start[b], self.shape_stop[b]), n)
            if high_a <= low_b + 2 * TOUCH or high_b <= low_a + 2 * TOUCH:
                out.add((a, b))
        return out

    def _joints_between(self, module: int, link_set: set[int]) -> list[int]:
        module_type = self.config.module_types[module]
        names = module_type.link_names
        chains = [set(module_type.link_chain(names[link])) for link in link_set]
        union = set().union(*chains) if chains else set()
        common = set.intersection(*chains) if chains else set()
        moving = union - common  # links between the ports: each turns with its joint
        offset = self.config.joint_slices[module].start
        return [offset + module_type.joint_names.index(spec.joint) for spec in moving if spec.joint is not None]


def _extent(table: ShapeTable, centres: Array, rotations: Array, rows: range, n: Array) -> tuple[float, float]:
    """The interval a module's shapes (rows of the table, posed) cover along the unit direction ``n``."""
    index = np.arange(rows.start, rows.stop)
    if index.size == 0:
        return np.inf, -np.inf
    reach = table.reach(index, np.einsum("kji,j->ki", rotations[index], n))  # n in each shape's frame
    along = centres[index] @ n
    return float((along - reach).min()), float((along + reach).max())


_RADII: dict[ModuleTypeSpec, float] = {}  # by the type's data: equal data, equal radius


def _module_radius(module_type: ModuleType) -> float:
    """:func:`_module_radius_of`, computed once per module type (by its content)."""
    if module_type.spec not in _RADII:
        _RADII[module_type.spec] = _module_radius_of(module_type)
    return _RADII[module_type.spec]


def _module_radius_of(module_type: ModuleType) -> float:
    """How far any point of a module's shapes can be from its body origin, at any joint angles.

    Points: each shape's outline (its kind's: box corners, points around cylinder rims), over a grid
    of the angles of the (at most two) joints on the way to each shape; the grid's step and the
    outline's slack add their worst case (step × lever per joint, the slack), so the result is an
    upper bound. Joints
    that only turn a shape about its own axis were already folded away (see ShapeTable).
    """
    table = ShapeTable.build((module_type,))
    links = module_type.link_names
    step = np.deg2rad(2.0)
    best = 0.0
    for row in range(table.count):
        chain = [spec for spec in module_type.link_chain(links[table.link[row]])]
        points, slack = table.outline(row)
        moving = [spec for spec in chain if spec.joint is not None]
        if len(moving) > 2:  # too many joints for a grid: the triangle inequality along the chain
            reach = sum(float(np.linalg.norm(spec.origin)) for spec in chain)
            best = max(best, reach + float(np.max(np.linalg.norm(points, axis=1))) + slack)
            continue
        grid = np.meshgrid(*[np.arange(-np.pi, np.pi, step)] * len(moving), indexing="ij")
        angles = np.stack([g.ravel() for g in grid], axis=1) if moving else np.zeros((1, 0))
        poses = np.broadcast_to(np.eye(4), (len(angles), 4, 4)).copy()
        k = 0
        for spec in chain:
            if spec.joint is not None:
                local = rotation(spec.axis or (1.0, 0.0, 0.0), angles[:, k])
                k += 1
            else:
                local = np.broadcast_to(np.eye(4), (len(angles), 4, 4)).copy()
            local[:, :3, 3] = spec.origin
            poses = poses @ local
        world = np.einsum("nij,pj->npi", poses[:, :3, :3], points) + poses[:, None, :3, 3]
        lever = float(np.max(np.linalg.norm(world, axis=2)))
        best = max(best, lever * (1 + step * len(moving)) + slack)
    return best


def collision_findings_for_state(model: CollisionModel, state: Array) -> list[Finding]:
    """Self-collisions of one state."""
    sample, i, j, hit, _, culprit = model.check_states(np.atleast_2d(state), verdicts_only=True)
    config, labels = model.config, model.table.labels
    out = []
    for k in np.flatnonzero(hit):
        a, b = int(i[k]), int(j[k])
        sa, sb = culprit[k]
        out.append(
            Finding(
                "collision",
                "error",
                f"modules {config.modules[a]} and {config.modules[b]} overlap ({labels[sa]} of {config.modules[a]} "
                f"and {labels[sb]} of {config.modules[b]}); move them apart: change a joint angle between them "
                "or the faces they are joined at",
                modules=(config.modules[a], config.modules[b]),
            )
        )
    return out


@dataclass(frozen=True)
class SweepResult:
    findings: list[Finding]
    samples: int
    refined_samples: int
    min_interval: float


def collision_findings_for_run(
    model: CollisionModel,
    sample_states: Callable[[Array], Array],
    times: Array,
    joint_speeds: Array,
    min_duration: float,
    module_centres: Array | None = None,
    travel: Callable[[Array], Array] | None = None,
) -> SweepResult:
    """Self-collisions over a behavior: at ``times``, then between them as the motion bound requires.

    ``joint_speeds``: each joint's largest speed in the run (rad/s). ``travel``, if given, is how far each
    joint has turned since the start at given times ((K,) → (K, joints), both directions counted, as
    :meth:`~modcad.behavior.schedule.Run.travel`); the motion bound then counts how far the joints on a
    pair's path really turn between two times instead of their largest speed times the time (a joint
    at rest moves nothing). ``module_centres`` (N, M, 3), the modules' body origins at ``times`` with the
    root at the origin, may be passed when the caller has solved the kinematics already; otherwise the
    kinematics are solved only at the samples the sample pass (:func:`_sample_pass`) needs.

    Refinement runs in rounds over all pairs at once: each round halves every interval that some
    pair cannot clear and solves the kinematics once for all the new times.
    """
    config = model.config
    states = _Sampled(sample_states, times)
    start = config.kinematics.solve(states[:1], placement="root")
    certified = model.apart_in_plane(start.link_poses[0], joint_speeds)
    # Every unjoined pair but those that moving in parallel planes keeps apart (they need no check at all).
    pairs = np.array([p for p in model.pairs.tolist() if tuple(p) not in certified], dtype=np.int64).reshape(-1, 2)
    motion = _Motion(model, pairs, travel or (lambda t: np.asarray(t)[..., None] * joint_speeds))
    watched = _sample_pass(model, states, times, pairs, motion, module_centres)
    timelines: dict[tuple[int, int], dict[float, tuple[bool, float, tuple[int, int], float]]] = {}
    pending: dict[tuple[int, int], list[tuple[float, float]]] = {}
    column: dict[tuple[int, int], int] = {}
    for p, (intervals, samples, hit, clear, culprits, closer) in watched.items():
        pair = (int(pairs[p, 0]), int(pairs[p, 1]))
        # Intervals between samples the motion bound cannot clear (or where a collision starts or ends) are
        # refined, unless shorter than the minimum duration or inside a collision.
        first, second = intervals[:, 2], intervals[:, 3]
        begin, end = times[intervals[:, 0]], times[intervals[:, 1]]
        unclear = (clear[first] + clear[second] - _moved(closer[first], closer[second]) <= 0.0) | (hit[first] != hit[second])
        todo = np.flatnonzero((end - begin > min_duration * (1 + 1e-9)) & unclear & ~(hit[first] & hit[second]))
        if todo.size:
            pending[pair] = [(float(begin[k]), float(end[k])) for k in todo]
        if todo.size or hit.any():  # the pair's timeline is needed: to refine, or to report
            timelines[pair] = {
                float(t): (bool(h), float(c), (int(x), int(y)), float(w))
                for t, h, c, (x, y), w in zip(times[samples].tolist(), hit, clear, culprits, closer, strict=True)
            }
        column[pair] = p
    refined = 0
    while pending:
        mids = sorted({(t0 + t1) / 2 for intervals in pending.values() for t0, t1 in intervals})
        refined += len(mids)
        index_of = {t: k for k, t in enumerate(mids)}
        mid_solution = config.kinematics.solve(sample_states(np.array(mids)), placement="root")
        mid_centres, mid_rotations = mid_solution.shape_frames()
        requests = [(pair, t0, t1) for pair, intervals in pending.items() for t0, t1 in intervals]
        r_sample = np.array([index_of[(t0 + t1) / 2] for _, t0, t1 in requests])
        r_i = np.array([pair[0] for pair, _, _ in requests])
        r_j = np.array([pair[1] for pair, _, _ in requests])
        r_hit, r_clearance, r_culprit = model.evaluate(mid_centres, mid_rotations, r_sample, r_i, r_j)
        r_closer = motion.rows(np.array(mids)[r_sample], np.array([column[pair] for pair, _, _ in requests]))
        next_round: dict[tuple[int, int], list[tuple[float, float]]] = {}
        for k, (pair, t0, t1) in enumerate(requests):
            timeline, t = timelines[pair], (t0 + t1) / 2
            culprit = (int(r_culprit[k, 0]), int(r_culprit[k, 1]))
            timeline[t] = (bool(r_hit[k]), float(r_clearance[k]), culprit, float(r_closer[k]))
            for u0, u1 in ((t0, t), (t, t1)):
                s0, s1 = timeline[u0], timeline[u1]
                if u1 - u0 <= min_duration * (1 + 1e-9) or (s0[0] and s1[0]):
                    continue
                if s0[0] or s1[0] or s0[1] + s1[1] - max(s1[3] - s0[3], 0.0) <= 0.0:  # _moved, of floats
                    next_round.setdefault(pair, []).append((u0, u1))
        pending = next_round
    return SweepResult(_collision_intervals(config, model, timelines), len(times), refined, min_duration)


class _Sampled:
    """A run's states at ``times``, sampled when asked (``[index]``): a sweep needs only some of them."""

    def __init__(self, sample_states: Callable[[Array], Array], times: Array) -> None:
        self.sample_states, self.times = sample_states, times

    def __getitem__(self, index: NDArray[np.int64] | slice) -> Array:
        return self.sample_states(self.times[index])


States = Array | _Sampled  # the states of a sweep's samples: all at hand, or sampled when asked


class _Motion:
    """The motion bound of module pairs: ``closer(t)`` (m), nondecreasing, such that between two times the
    clearance of a pair shrinks by at most the difference of its ``closer``: the lever of the pair
    (:meth:`CollisionModel.lever`) times how far the joints on its path turn in between."""

    def __init__(self, model: CollisionModel, pairs: NDArray[np.int64], travel: Callable[[Array], Array]) -> None:
        self.weights = np.zeros((model.config.joint_count, len(pairs)))  # (joints, pairs): the lever on the path
        for p, (a, b) in enumerate(pairs.tolist()):
            joints, _ = model.path(a, b)
            self.weights[joints, p] = model.lever(a, b)
        self.travel = travel

    def at(self, times: Array) -> Array:
        """``closer`` of every pair at ``times``, (K, P)."""
        return self.travel(times) @ self.weights

    def rows(self, times: Array, pairs: NDArray[np.int64]) -> Array:
        """``closer`` of pair ``pairs[k]`` at ``times[k]``, (K,)."""
        out = np.empty(len(times))
        for c in chunks(len(times), 8192):
            out[c] = np.einsum("kj,jk->k", self.travel(times[c]), self.weights[:, pairs[c]])
        return out


def _moved(earlier: Array, later: Array) -> Array:
    """How much closer a pair can have come between two times, from its ``closer`` at both (:class:`_Motion`):
    never negative (``closer`` cannot decrease; the rounding of two ways of computing it can)."""
    return np.maximum(later - earlier, 0.0)


GRID = 32  # the sample pass evaluates every GRID-th sample; those between only where the motion bound cannot clear them

# What the sample pass leaves for one pair: its intervals between consecutive samples that the motion
# bound from the grid cannot clear, (K, 4) as (sample, next sample, and the positions of both in the
# arrays that follow); the samples it looked at (sorted); at each, overlap, clearance (a certified lower
# bound), an overlapping shape pair (-1 where none) and the pair's ``closer`` (:class:`_Motion`).
Watched = tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.bool_], Array, NDArray[np.int64], Array]


def _sample_pass(
    model: CollisionModel,
    states: States,
    times: Array,
    pairs: NDArray[np.int64],
    motion: _Motion,
    module_centres: Array | None,
) -> dict[int, Watched]:
    """Overlap and clearance of the module ``pairs`` (P, 2) at the samples, looked at only where needed.

    Every :data:`GRID`-th sample (and the last) is a grid sample: there, each pair's bounding spheres are
    compared, and the pairs whose spheres meet are evaluated exactly. A stretch between two grid samples
    is certified free for a pair when their clearances add up to more than the motion bound lets the
    pair come closer in between: no sample inside it can overlap, and no interval inside it needs
    refinement (the bound from its ends holds throughout). Inside the other stretches each sample
    gets the better of the two ends' bounds; only where that is not positive are the sample's spheres
    compared and, where they meet, its shapes evaluated exactly. So the work grows with how long pairs
    spend near each other while moving, not with the number of samples; and every clearance is a lower
    bound, so the refinement between samples keeps its guarantee.

    Returns, for the pairs (by row of ``pairs``) with a stretch that was not certified, a :data:`Watched`.
    """
    n = len(times)
    if n == 0 or len(pairs) == 0:
        return {}
    grid = np.unique(np.append(np.arange(0, n, GRID), n - 1))
    per_chunk = max(1, 400_000 // len(pairs))
    gap = np.concatenate([_sphere_gaps(model, states, grid[c], pairs, module_centres) for c in chunks(len(grid), per_chunk)])
    g_closer = motion.at(times[grid])  # (G, P)
    g_hit = np.zeros(gap.shape, dtype=bool)
    g_clear = np.maximum(gap, 0.0)
    g_culprit = np.full(gap.shape + (2,), -1, dtype=np.int64)
    # A pair's shapes are evaluated at a grid sample where its spheres are nearer than it can move in a
    # stretch beside it (further apart, the spheres alone certify those stretches): a shape's clearance is
    # far above its module's spheres' gap, and spares looking inside.
    moves = _moved(g_closer[:-1], g_closer[1:])
    beside = np.zeros(gap.shape)
    beside[1:] = moves
    beside[:-1] = np.maximum(beside[:-1], moves)
    gs, gp = np.nonzero(gap < beside)
    if gs.size:
        g_hit[gs, gp], g_clear[gs, gp], g_culprit[gs, gp] = _evaluate_distinct(
            model, states, grid[gs], pairs[gp, 0], pairs[gp, 1]
        )
    need = g_hit[:-1] | g_hit[1:] | (g_clear[:-1] + g_clear[1:] - moves <= 0.0)
    stretch, p_of = np.nonzero(need)  # (grid interval, pair) rows, by interval then pair
    if len(grid) == 1:  # one sample, no stretch: the pairs that overlap there
        none = np.zeros((0, 4), dtype=np.int64)
        return {
            int(p): (none, grid, g_hit[:, p], g_clear[:, p], g_culprit[:, p], g_closer[:, p]) for p in np.flatnonzero(g_hit[0])
        }
    if stretch.size == 0:
        return {}
    # Every sample inside those stretches, with the bound from the stretch's two ends.
    low, high = grid[stretch], grid[stretch + 1]
    inside = high - low - 1
    owner = np.repeat(np.arange(stretch.size), inside)
    sample = np.arange(int(inside.sum())) - np.repeat(np.cumsum(inside) - inside, inside) + low[owner] + 1
    pair = p_of[owner]
    closer = motion.rows(times[sample], pair)
    bound = np.maximum(
        g_clear[stretch, p_of][owner] - _moved(g_closer[stretch, p_of][owner], closer),
        g_clear[stretch + 1, p_of][owner] - _moved(closer, g_closer[stretch + 1, p_of][owner]),
    )
    hit = np.zeros(sample.size, dtype=bool)
    clear = bound.copy()
    culprit = np.full((sample.size, 2), -1, dtype=np.int64)
    look = np.flatnonzero(bound <= 0.0)
    if look.size:
        sphere = _pair_gaps(model, states, sample[look], pairs[pair[look]], module_centres)
        clear[look] = np.maximum(sphere, 0.0)
        close = look[sphere < 0.0]
        if close.size:
            hit[close], clear[close], culprit[close] = _evaluate_distinct(
                model, states, sample[close], pairs[pair[close], 0], pairs[pair[close], 1]
            )
    # Per pair: the grid samples ending its stretches and the samples inside them, in sample order.
    ends = np.concatenate([stretch, stretch + 1])
    ends_pair = np.concatenate([p_of, p_of])
    all_pair = np.concatenate([ends_pair, pair])
    all_sample = np.concatenate([grid[ends], sample])
    all_hit = np.concatenate([g_hit[ends, ends_pair], hit])
    all_clear = np.concatenate([g_clear[ends, ends_pair], clear])
    all_culprit = np.concatenate([g_culprit[ends, ends_pair], culprit])
    all_closer = np.concatenate([g_closer[ends, ends_pair], closer])
    order = np.lexsort((all_sample, all_pair))
    key = all_pair[order] * n + all_sample[order]
    order = order[np.r_[True, key[1:] != key[:-1]]]  # a grid sample shared by two stretches once
    out: dict[int, Watched] = {}
    for rows in np.split(order, np.flatnonzero(np.diff(all_pair[order])) + 1):
        p = int(all_pair[rows[0]])
        samples = all_sample[rows]
        # The intervals between consecutive samples inside its stretches (a certified stretch between two
        # watched ones is no interval to refine).
        stretch_of = np.minimum(np.searchsorted(grid, samples[:-1], side="right") - 1, len(grid) - 2)
        k = np.flatnonzero((samples[1:] == samples[:-1] + 1) & need[stretch_of, p])
        intervals = np.stack([samples[k], samples[k + 1], k, k + 1], axis=1)
        out[p] = (intervals, samples, all_hit[rows], all_clear[rows], all_culprit[rows], all_closer[rows])
    return out


def _module_centres(model: CollisionModel, states: States, samples: NDArray[np.int64], given: Array | None) -> Array:
    """The modules' body origins (root at the origin) at ``samples``, (K, M, 3): from ``given`` if passed,
    else solved at the distinct samples."""
    if given is not None:
        return given[samples]
    needed, at = np.unique(samples, return_inverse=True)
    kinematics = model.config.kinematics
    solved = np.concatenate(
        [kinematics.solve(states[needed[c]], placement="root").module_poses[:, :, :3, 3] for c in chunks(len(needed))]
    )
    return solved[at.reshape(-1)]


def _sphere_gaps(
    model: CollisionModel, states: States, samples: NDArray[np.int64], pairs: NDArray[np.int64], given: Array | None
) -> Array:
    """How far apart the bounding spheres of every pair are at each of ``samples``, (K, P); negative: they meet."""
    centres = _module_centres(model, states, samples, given)
    distance = np.linalg.norm(centres[:, pairs[:, 0]] - centres[:, pairs[:, 1]], axis=2)
    return distance - (model.module_radius[pairs[:, 0]] + model.module_radius[pairs[:, 1]])[None, :]


def _pair_gaps(
    model: CollisionModel, states: States, samples: NDArray[np.int64], pairs: NDArray[np.int64], given: Array | None
) -> Array:
    """:func:`_sphere_gaps` of one pair per sample: ``pairs[k]`` at ``samples[k]``, (K,)."""
    needed, at = np.unique(samples, return_inverse=True)
    at = at.reshape(-1)
    centres = _module_centres(model, states, needed, given)
    distance = np.linalg.norm(centres[at, pairs[:, 0]] - centres[at, pairs[:, 1]], axis=1)
    return distance - (model.module_radius[pairs[:, 0]] + model.module_radius[pairs[:, 1]])


def _evaluate_distinct(
    model: CollisionModel,
    states: States,
    sample: NDArray[np.int64],
    i: NDArray[np.int64],
    j: NDArray[np.int64],
) -> tuple[NDArray[np.bool_], Array, NDArray[np.int64]]:
    """:meth:`CollisionModel.evaluate`, once per distinct relative pose of each module pair.

    Two modules' shapes move relative to each other only through the joints on the kinematic path
    between them; samples where those joints have the same angles give the same answer, so most of
    a behavior (a leg stepping while the body and the torso stay put) is evaluated once: a pair is
    evaluated again only when one of those joints has moved since its previous candidate sample. The shapes'
    world frames are computed only at the samples that are evaluated.
    """
    count = len(sample)
    if count == 0:
        return np.zeros(0, dtype=bool), np.zeros(0), np.zeros((0, 2), dtype=np.int64)
    pair_key = i.astype(np.int64) * model.config.module_count + j
    order = np.argsort(pair_key, kind="stable")
    owner = np.empty(count, dtype=np.int64)  # the row whose answer each row takes
    angles = states[sample]  # each row's state, sampled once
    for rows in np.split(order, np.flatnonzero(np.diff(pair_key[order])) + 1):
        joints, _ = model.path(int(i[rows[0]]), int(j[rows[0]]))
        # Rows are in sample order within a pair: a row whose path joints have the angles of the pair's
        # previous candidate row takes that row's answer (as many as distinct poses, and far cheaper).
        keys = np.round(angles[rows][:, joints], 12) if joints else np.zeros((len(rows), 1))
        new = np.ones(len(rows), dtype=bool)
        new[1:] = (keys[1:] != keys[:-1]).any(axis=1)
        owner[rows] = rows[np.maximum.accumulate(np.where(new, np.arange(len(rows)), 0))]
    representative = np.unique(owner)
    needed, at = np.unique(sample[representative], return_inverse=True)
    frames = [model.config.kinematics.solve(states[needed[c]], placement="root").shape_frames() for c in chunks(len(needed))]
    centres = np.concatenate([f[0] for f in frames])
    rotations = np.concatenate([f[1] for f in frames])
    r_hit, r_clearance, r_culprit = model.evaluate(centres, rotations, at.reshape(-1), i[representative], j[representative])
    position = np.empty(count, dtype=np.int64)
    position[representative] = np.arange(len(representative))
    return r_hit[position[owner]], r_clearance[position[owner]], r_culprit[position[owner]]


def _collision_intervals(
    config: Configuration,
    model: CollisionModel,
    events: dict[tuple[int, int], dict[float, tuple[bool, float, tuple[int, int], float]]],
) -> list[Finding]:
    labels = model.table.labels
    out = []
    for (a, b), timeline in sorted(events.items()):
        times = sorted(timeline)
        hits = [timeline[t][0] for t in times] + [False]  # a sentinel closes a collision at the end
        start: float | None = None
        culprit = (-1, -1)
        for index, hit in enumerate(hits):
            if hit and start is None:
                start, culprit = times[index], timeline[times[index]][2]
            if not hit and start is not None:
                end = times[index - 1]
                sa, sb = culprit
                what = f" ({labels[sa]} of {config.modules[a]} and {labels[sb]} of {config.modules[b]})" if sa >= 0 else ""
                out.append(
                    Finding(
                        "collision",
                        "error",
                        f"modules {config.modules[a]} and {config.modules[b]} collide from {start:.3f} s to {end:.3f} s"
                        f"{what}; change the behavior so they do not move into each other then "
                        "(smaller joint angles, or move them one after the other)",
                        t_start=start,
                        t_end=end,
                        modules=(config.modules[a], config.modules[b]),
                    )
                )
                start = None
    return out
