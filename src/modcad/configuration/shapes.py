"""Collision shapes of a configuration as flat arrays, and their lowest points.

Shapes come from the module types, each of a kind that owns its geometry
(:mod:`modcad.modules.shape_kinds`), each on one link of one module. Gathering
them into arrays once lets placement, rendering and the checks work on every
shape of every state at once; whatever depends on the kind is asked of the
kind, a group of rows at a time.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from modcad.configuration.tables import distinct_types, module_by_module
from modcad.modules.module_type import ModuleType
from modcad.modules.shape_kinds import KINDS, Box, Cylinder, ShapeKind, ShapeSpec, Sphere, by_kind
from modcad.transforms import rotate

Array = NDArray[np.float64]
# From this many states at once (a behavior's samples), the batched computations of configuration/ and
# verify/ run in their compiled kernels, state by state; below it (one state, as the studio and a configuration
# check ask), in their NumPy statements, which need no compilation.
COMPILED_STATES = 64


def _invariant_carrier(module_type: ModuleType, link_index: int, shape: ShapeSpec) -> tuple[int, tuple[float, ...]]:
    """The link that can carry ``shape`` unchanged, and the shape's centre in that link's frame.

    A shape that looks the same turned about its link's joint axis, centred on that axis (a wheel
    about its axle), looks the same at every angle of the joint: it can ride on the parent link
    instead, which spares computing the joint's rotation. Applied up the tree while it holds.
    """
    centre = np.asarray(shape.centre, dtype=float)
    size, frame = np.asarray(shape.size()), shape.frame()
    while link_index > 0:
        link = module_type.spec.links[link_index]
        if (
            link.axis is None
            or np.linalg.norm(np.cross(centre, link.axis)) > 1e-12
            or not type(shape).symmetric_about(size, frame.T @ np.asarray(link.axis))
        ):
            break
        centre = centre + np.asarray(link.origin)
        link_index = module_type.link_names.index(link.parent or "")
    return link_index, tuple(centre)


@dataclass(frozen=True)
class ShapeTable:
    """One row a shape: which module and link carries it, its kind, centre, frame and size.

    ``kind`` is the kind's code (an index into :data:`~modcad.modules.shape_kinds.KINDS`);
    ``frame`` holds the shape's axes in its link's frame and ``size`` the kind's three numbers.
    Positions are in the frame of the carrying link ``link``.
    """

    module: NDArray[np.int64]
    link: NDArray[np.int64]
    kind: NDArray[np.int64]
    centre: Array
    frame: Array  # (S, 3, 3)
    size: Array  # (S, 3)
    per_module: int | None = None  # shapes per module when every module has the same type (rows module-major)
    labels: tuple[str, ...] = ()  # what each shape is, for messages: "front plate"
    looks: tuple[str, ...] = ()  # how each is drawn: "part", "shade" or "rubber"
    owner_link: NDArray[np.int64] | None = None  # the link a shape belongs to (``link`` may be an ancestor)

    @property
    def count(self) -> int:
        return int(self.module.shape[0])

    @cached_property
    def _built_in_kinds(self) -> bool:
        """Whether every shape is of a kind the compiled lowest points know (cylinder, box, sphere)."""
        return bool(np.isin(self.kind, [Cylinder.code, Box.code, Sphere.code]).all())

    @staticmethod
    def build(module_types: tuple[ModuleType, ...]) -> ShapeTable:
        types, numbers = distinct_types(module_types)
        per_type = [_rows_of(t) for t in types]
        rows = [row for type_rows in per_type for row in type_rows]  # the distinct types' shapes
        at = module_by_module(numbers, [len(type_rows) for type_rows in per_type])  # every module's, in turn
        counts = np.array([len(type_rows) for type_rows in per_type], dtype=np.int64)[numbers]
        labels = [tuple(row[5] for row in type_rows) for type_rows in per_type]
        looks = [tuple(row[6] for row in type_rows) for type_rows in per_type]
        return ShapeTable(
            per_module=len(at) // len(module_types) if len(types) == 1 and len(at) else None,
            labels=tuple(itertools.chain.from_iterable(labels[k] for k in numbers.tolist())),
            looks=tuple(itertools.chain.from_iterable(looks[k] for k in numbers.tolist())),
            owner_link=np.array([row[7] for row in rows], dtype=np.int64)[at],
            module=np.repeat(np.arange(len(module_types), dtype=np.int64), counts),
            link=np.array([row[0] for row in rows], dtype=np.int64)[at],
            kind=np.array([row[1] for row in rows], dtype=np.int64)[at],
            centre=np.array([row[2] for row in rows], dtype=float).reshape(-1, 3)[at],
            frame=np.array([row[3] for row in rows], dtype=float).reshape(-1, 3, 3)[at],
            size=np.array([row[4] for row in rows], dtype=float).reshape(-1, 3)[at],
        )

    def kinds(self, rows: NDArray[np.int64] | None = None) -> list[tuple[ShapeKind, NDArray[np.int64]]]:
        """Each kind among ``rows`` (default all) with the positions in ``rows`` that have it."""
        return list(by_kind(self.kind if rows is None else self.kind[rows]))

    def bounding_radius(self) -> Array:
        """How far any point of each shape is from its centre, (S,)."""
        out = np.empty(self.count)
        for kind, at in self.kinds():
            out[at] = kind.bounding_radius(self.size[at])
        return out

    def reach(self, rows: NDArray[np.int64], direction: Array) -> Array:
        """How far each shape of ``rows`` reaches from its centre along ``direction`` (…, R, 3),
        given in each shape's own frame."""
        out = np.empty(direction.shape[:-1])
        for kind, at in self.kinds(rows):
            out[..., at] = kind.reach(direction[..., at, :], self.size[rows[at]])
        return out

    def ground_points(self, rotations: Array, centres: Array, rows: NDArray[np.int64]) -> tuple[Array, NDArray[np.int64]]:
        """Candidate ground contact points (N, C, 3) of the shapes ``rows`` posed at world rotations
        (N, R, 3, 3) and centres (N, R, 3), and the shape row of each point."""
        n = centres.shape[0]
        points, owners = [], []
        for kind, at in self.kinds(rows):
            found = kind.ground_points(rotations[:, at], centres[:, at], self.size[rows[at]])
            points.append(found.reshape(n, -1, 3))
            owners.append(np.repeat(rows[at], found.shape[2]))
        if not points:
            return np.zeros((n, 0, 3)), np.zeros(0, dtype=np.int64)
        return np.concatenate(points, axis=1), np.concatenate(owners)

    def rolling_radius(self, rows: NDArray[np.int64], rotations: Array, direction: Array) -> Array:
        """The radius each shape of ``rows`` (world rotations (R, 3, 3)) rolls with about a line through
        its centre along ``direction``; 0 where it cannot roll."""
        out = np.zeros(len(rows))
        for kind, at in self.kinds(rows):
            out[at] = kind.rolling_radius(rotations[at], self.size[rows[at]], direction)
        return out

    def outline(self, row: int) -> tuple[Array, float]:
        """Points of one shape in its carrying link's frame, and the slack no point of it goes beyond
        (see :meth:`~modcad.modules.shape_kinds.Cylinder.outline`)."""
        points, slack = KINDS[int(self.kind[row])].outline(self.size[row])
        return self.centre[row] + points @ self.frame[row].T, slack

    def world_frames(self, link_poses: Array, rows: NDArray[np.int64] | None = None) -> tuple[Array, Array]:
        """Centres ``(N, S, 3)`` and rotations ``(N, S, 3, 3)`` (the shapes' axes) of every shape in the
        world, or of the shapes ``rows``."""
        if rows is None:
            return self.frames_from(link_poses[:, self.module, self.link], np.arange(self.count))
        return self.frames_from(link_poses[:, self.module[rows], self.link[rows]], rows)

    def frames_from(self, poses: Array, rows: NDArray[np.int64]) -> tuple[Array, Array]:
        """:meth:`world_frames` of the shapes ``rows`` from the world poses of their links, ``(N, K, 4, 4)``."""
        links = poses[..., :3, :3]
        centres = rotate(links, self.centre[rows]) + poses[..., :3, 3]
        return centres, links @ self.frame[rows]

    def lowest_z(self, module_poses: NDArray[np.float64], local: NDArray[np.float64]) -> NDArray[np.float64]:
        """The lowest z of every shape, ``(N, S)``, from world module poses ``(N, M, 4, 4)`` and
        local link poses ``(N, M, L, 4, 4)``.

        Only the z row of each shape's world frame is needed, so only that is computed,
        one link at a time over all modules.
        """
        n = module_poses.shape[0]
        if n >= COMPILED_STATES and self._built_in_kinds:
            from modcad.configuration.kernels import lowest_kernel

            out = np.empty((n, self.count))
            lowest_kernel(module_poses, local, self.module, self.link, self.kind, self.centre, self.frame, self.size, out)
            return out
        module_z = module_poses[:, :, 2, :]
        if self.per_module is not None:
            return self._lowest_z_uniform(module_z, local)
        out = np.empty((n, self.count))
        for link in np.unique(self.link):
            rows = np.flatnonzero(self.link == link)
            modules = self.module[rows]
            z = np.einsum("nsj,nsjk->nsk", module_z[:, modules], local[:, modules, link])
            axes_z = z[..., :3]  # z components of the link's axes in the world
            centre_z = np.einsum("nsi,si->ns", axes_z, self.centre[rows]) + z[..., 3]
            down = -np.einsum("nsi,sij->nsj", axes_z, self.frame[rows])  # world -z in each shape's frame
            out[:, rows] = centre_z - self.reach(rows, down)
        return out

    def _lowest_z_uniform(self, module_z: NDArray[np.float64], local: NDArray[np.float64]) -> NDArray[np.float64]:
        """:meth:`lowest_z` when all modules share one type: one pass per shape of the type."""
        n, count = module_z.shape[:2]
        per = self.per_module or 0
        out = np.empty((n, count, per))
        link_z: dict[int, NDArray[np.float64]] = {}
        for k in range(per):
            link = int(self.link[k])
            if link not in link_z:  # z row of the link frame in the world, (N, M, 4)
                link_z[link] = module_z if link == 0 else np.einsum("nmj,nmjk->nmk", module_z, local[:, :, link])
            z = link_z[link]
            centre_z = z[..., :3] @ self.centre[k] + z[..., 3]
            down = -(z[..., :3] @ self.frame[k])  # world -z in the shape's frame, (N, M, 3)
            out[:, :, k] = centre_z - KINDS[int(self.kind[k])].reach(down, self.size[k])
        return out.reshape(n, count * per)


_Row = tuple[int, int, tuple[float, ...], Array, tuple[float, ...], str, str, int]


def _rows_of(module_type: ModuleType) -> list[_Row]:
    """A module type's shapes as rows: carrying link, kind code, centre, frame, size, label, look, own link."""
    rows: list[_Row] = []
    for li, link in enumerate(module_type.spec.links):
        for shape in link.shapes:
            carrier, centre = _invariant_carrier(module_type, li, shape)
            label = shape.name or link.name.replace("_", " ")
            rows.append((carrier, type(shape).code, centre, shape.frame(), shape.size(), label, shape.look, li))
    return rows
