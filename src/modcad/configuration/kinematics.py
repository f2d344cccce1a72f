"""Forward kinematics of a configuration, batched over states.

Conventions (DESIGN.md section 2): a joined child's face frame is the
parent's face frame turned by the offset about its normal and flipped to
face it, ``F_child = F_parent · Rz(offset) · Rx(π)``; the child's body frame
is ``F_child · K_child(X, face)⁻¹``. World poses follow a spanning tree of
the connection graph rooted at the configuration's root module. Connections
that close a loop are checked against the tree's poses and reported as data
(:class:`LoopClosure`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from modcad.configuration.connection import Connection
from modcad.configuration.shapes import COMPILED_STATES, ShapeTable
from modcad.configuration.tables import distinct_types
from modcad.configuration.union_find import join_in_order
from modcad.modules.kinematics import link_poses
from modcad.transforms import joining_transform, rigid_inverse, rotation, rotation_angle

if TYPE_CHECKING:
    from modcad.configuration.configuration import Configuration

Array = NDArray[np.float64]


@dataclass(frozen=True)
class LoopClosure:
    """How far a loop-closing connection is from agreeing with the tree's poses.

    ``position_error`` (metres) and ``angle_error`` (radians) have one entry
    per state.
    """

    connection: Connection
    position_error: Array
    angle_error: Array

    def agrees(self, position_tolerance: float = 1e-3, angle_tolerance: float = np.deg2rad(1.0)) -> NDArray[np.bool_]:
        return (self.position_error <= position_tolerance) & (self.angle_error <= angle_tolerance)


@dataclass(frozen=True, slots=True)  # slots: one is made per connection
class _Edge:
    parent: int
    parent_link: int
    parent_face: Array
    child: int
    child_link: int
    child_face_inverse: Array
    joining: Array
    connection: Connection


@dataclass(frozen=True)
class _EdgeArrays:
    """The spanning tree's edges as arrays, for computing all edge transforms at once."""

    root: int
    parent: NDArray[np.int64]
    parent_link: NDArray[np.int64]
    child: NDArray[np.int64]
    child_link: NDArray[np.int64]
    parent_face_joined: Array
    child_face_inverse: Array
    levels: tuple[tuple[int, int], ...]  # [start, stop) of the edges of each depth in the tree, in order


class Kinematics:
    """Spanning tree and batched kinematics of one configuration."""

    def __init__(self, config: Configuration) -> None:
        self.config = config
        types = config.module_types
        distinct, numbers = distinct_types(types)
        self.max_links = max(len(t.link_names) for t in distinct)
        # Each connection's two face rows (Configuration.faces) and the modules they are on.
        table = config.face_table
        self._faces = config.connection_faces
        ends = table.module[self._faces]
        # Connections are taken in order: one that joins two modules already
        # joined (directly or not) closes a loop; the rest form the spanning tree.
        joined = np.array(join_in_order(config.module_count, ends.tolist())[0], dtype=bool)
        tree, self._loop_rows = np.flatnonzero(joined), np.flatnonzero(~joined)
        order, parents, depths = _breadth_first(config.module_count, ends[tree].tolist(), config.module_index[config.root])
        self._tree_rows = tree[order]  # connection of each tree edge, parents before children
        self._tree_parents = np.array(parents, dtype=np.int64).reshape(-1)
        self._tree_depths = np.array(depths, dtype=np.int64).reshape(-1)  # of each edge's child, nondecreasing
        self.shapes = ShapeTable.build(types)
        self._type_groups: list[tuple[int, list[int]]] = [
            (int(np.argmax(numbers == k)), np.flatnonzero(numbers == k).tolist()) for k in range(len(distinct))
        ]

    def _oriented(self, rows: NDArray[np.int64], parents: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """The face rows of connections ``rows`` joined from ``parents``: the parent's face and the child's."""
        faces = self._faces[rows].reshape(-1, 2)
        swap = self.config.face_table.module[faces[:, 0]] != parents
        return np.where(swap, faces[:, 1], faces[:, 0]), np.where(swap, faces[:, 0], faces[:, 1])

    @cached_property
    def _tree_faces(self) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        return self._oriented(self._tree_rows, self._tree_parents)

    @cached_property
    def _loop_faces(self) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """A loop connection joined from its first face's module."""
        rows = self._loop_rows
        return self._oriented(rows, self.config.face_table.module[self._faces[rows, 0]])

    @cached_property
    def edge_faces(self) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
        """The tree edges, then the loop edges (the order of ``tree_edges + loop_edges``), as arrays: each
        one's connection (an index into ``config.connections``), its parent's face and its child's face
        (rows of ``config.face_table``)."""
        (tree_parent, tree_child), (loop_parent, loop_child) = self._tree_faces, self._loop_faces
        return (
            np.concatenate([self._tree_rows, self._loop_rows]),
            np.concatenate([tree_parent, loop_parent]),
            np.concatenate([tree_child, loop_child]),
        )

    @property
    def tree_edge_count(self) -> int:
        """How many edges the spanning tree has (``len(tree_edges)``, without making them)."""
        return len(self._tree_rows)

    @cached_property
    def tree_edges(self) -> tuple[_Edge, ...]:
        """The spanning tree's edges, breadth first from the root (each module's connections in order)."""
        return self._edges(self._tree_rows, *self._tree_faces)

    @cached_property
    def loop_edges(self) -> tuple[_Edge, ...]:
        """The connections that close loops, in connection order, each from its first face's module."""
        return self._edges(self._loop_rows, *self._loop_faces)

    def _edges(
        self, rows: NDArray[np.int64], parent_faces: NDArray[np.int64], child_faces: NDArray[np.int64]
    ) -> tuple[_Edge, ...]:
        table, connections = self.config.face_table, self.config.connections
        module, link, kind = table.module.tolist(), table.link.tolist(), table.kind.tolist()
        return tuple(
            _Edge(
                parent=module[p],
                parent_link=link[p],
                parent_face=table.frames[kind[p]],
                child=module[c],
                child_link=link[c],
                child_face_inverse=table.frame_inverses[kind[c]],
                joining=_joining(connections[k].offset_deg),
                connection=connections[k],
            )
            for k, p, c in zip(rows.tolist(), parent_faces.tolist(), child_faces.tolist(), strict=True)
        )

    def _joined_frames(self, rows: NDArray[np.int64], faces: NDArray[np.int64]) -> Array:
        """``face frame · joining`` of the faces ``faces`` of connections ``rows``, (E, 4, 4): the same
        product as each edge's, made once per distinct face kind and offset."""
        table, connections = self.config.face_table, self.config.connections
        products: dict[tuple[int, float], int] = {}
        which = [
            products.setdefault((k, connections[r].offset_deg), len(products))
            for r, k in zip(rows.tolist(), table.kind[faces].tolist(), strict=True)
        ]
        made = np.array([table.frames[k] @ _joining(offset) for k, offset in products]).reshape(-1, 4, 4)
        return made[np.array(which, dtype=np.int64)]

    # --- local (module-frame) poses -----------------------------------
    def local_link_poses(self, states: Array) -> Array:
        """Each module's link poses in its own body frame: ``(N, M, L, 4, 4)``."""
        n, count = states.shape[0], self.config.module_count
        # Link-major storage: each link's poses of all modules and states are contiguous.
        storage = np.empty((self.max_links, n, count, 4, 4))
        out = storage.transpose(1, 2, 0, 3, 4)
        if len(self._type_groups) == 1:  # one module type: the state reshapes to (N·M, joints) without a copy
            module_type = self.config.module_types[0]
            flat = storage.reshape(self.max_links, n * count, 4, 4).transpose(1, 0, 2, 3)
            link_poses(module_type, states.reshape(n * count, module_type.joint_count), out=flat)
            return out
        out[...] = np.eye(4)
        slices = self.config.joint_slices
        for type_index, modules in self._type_groups:
            module_type = self.config.module_types[type_index]
            q = np.stack([states[:, slices[m]] for m in modules], axis=1)
            poses = link_poses(module_type, q.reshape(n * len(modules), module_type.joint_count))
            out[:, modules, : poses.shape[1]] = poses.reshape(n, len(modules), *poses.shape[1:])
        return out

    # --- world poses ----------------------------------------------------
    def rooted_module_poses(self, states: Array, local: Array | None = None) -> Array:
        """Body frames with the root module's body frame at the origin: ``(N, M, 4, 4)``."""
        local = self.local_link_poses(states) if local is None else local
        n, count = states.shape[0], self.config.module_count
        if not len(self._tree_rows):
            return np.broadcast_to(np.eye(4), (n, count, 4, 4)).copy()
        # Each edge's transform, parent body → child body, for all edges at once ...
        e = self._edge_arrays
        parent_face = local[:, e.parent, e.parent_link] @ e.parent_face_joined
        child_face_inverse = e.child_face_inverse @ rigid_inverse(local[:, e.child, e.child_link])
        step = np.ascontiguousarray((parent_face @ child_face_inverse).transpose(1, 0, 2, 3))
        # ... then down the tree a level at a time (breadth first, a level's edges are together): each
        # child's pose is its parent's times its edge's step, the same (N, 4, 4) product whether taken
        # alone (a level of one edge, as along a chain) or batched with the level's other edges.
        poses = np.empty((count, n, 4, 4))
        poses[e.root] = np.eye(4)
        for start, stop in e.levels:
            if stop - start == 1:
                np.matmul(poses[e.parent[start]], step[start], out=poses[e.child[start]])
            else:
                poses[e.child[start:stop]] = poses[e.parent[start:stop]] @ step[start:stop]
        return poses.transpose(1, 0, 2, 3)

    @cached_property
    def _edge_arrays(self) -> _EdgeArrays:
        table = self.config.face_table
        parent_faces, child_faces = self._tree_faces
        inverses = np.array(table.frame_inverses).reshape(-1, 4, 4)
        stops = np.append(np.flatnonzero(np.diff(self._tree_depths)) + 1, len(self._tree_depths))
        starts = np.concatenate([[0], stops[:-1]]).astype(np.int64)
        return _EdgeArrays(
            root=self.config.module_index[self.config.root],
            parent=table.module[parent_faces],
            parent_link=table.link[parent_faces],
            child=table.module[child_faces],
            child_link=table.link[child_faces],
            parent_face_joined=self._joined_frames(self._tree_rows, parent_faces),
            child_face_inverse=inverses[table.kind[child_faces]],
            levels=tuple(zip(starts.tolist(), stops.tolist(), strict=True)),
        )

    def solve(self, states: Array, placement: str = "ground") -> Solution:
        """Everything about the given states at once: module, link and face poses in the world.

        ``placement="root"`` keeps the root's body frame at the origin; ``"ground"`` then lifts the
        design so its lowest point is at z = 0 (:meth:`Solution.on_ground`).
        """
        if placement not in ("ground", "root"):
            raise ValueError(f"placement must be 'ground' or 'root', not {placement!r}")
        states = np.atleast_2d(np.asarray(states, dtype=float))
        if len(states) >= COMPILED_STATES:
            rooted = self._solve_compiled(states)
        else:
            local = self.local_link_poses(states)
            rooted = Solution(self, states, local, self.rooted_module_poses(states, local))
        return rooted.oriented().on_ground() if placement == "ground" else rooted

    def _solve_compiled(self, states: Array) -> Solution:
        """:meth:`solve` with the root at the origin, by :func:`~modcad.configuration.kernels.forward_kernel`:
        the same arithmetic, state by state (local link poses come C-contiguous)."""
        from modcad.configuration.kernels import forward_kernel

        t = self._forward_tables
        n, count = states.shape[0], self.config.module_count
        local = np.empty((n, count, self.max_links, 4, 4))
        poses = np.empty((n, count, 4, 4))
        forward_kernel(
            np.ascontiguousarray(states), t["parent"], t["joint"], t["axis"], t["principal"], t["origin"],
            t["edge_parent"], t["edge_parent_link"], t["edge_child"], t["edge_child_link"],
            t["edge_parent_face"], t["edge_child_face_inverse"], local, poses,
        )  # fmt: skip
        return Solution(self, states, local, poses)

    @cached_property
    def _forward_tables(self) -> dict[str, NDArray]:  # type: ignore[type-arg]
        """The design's link trees and spanning tree as the compiled kernel takes them."""
        count, links = self.config.module_count, self.max_links
        parent = np.full((count, links), -2, dtype=np.int64)
        joint = np.full((count, links), -1, dtype=np.int64)
        axis = np.zeros((count, links, 3))
        principal = np.full((count, links), -1, dtype=np.int64)
        origin = np.zeros((count, links, 3))
        for m, module_type in enumerate(self.config.module_types):
            index = {name: i for i, name in enumerate(module_type.link_names)}
            offset = self.config.joint_slices[m].start
            for li, link in enumerate(module_type.spec.links):
                parent[m, li] = -1 if li == 0 else index[link.parent or ""]
                origin[m, li] = link.origin
                if li > 0 and link.joint is not None and link.axis is not None:
                    joint[m, li] = offset + module_type.joint_names.index(link.joint)
                    axis[m, li] = link.axis
                    along = np.flatnonzero(np.abs(axis[m, li]) == 1.0)
                    principal[m, li] = int(along[0]) if along.size == 1 else -1
        e = self._edge_arrays
        edges = self.tree_edge_count
        return {
            "parent": parent,
            "joint": joint,
            "axis": axis,
            "principal": principal,
            "origin": origin,
            "edge_parent": e.parent.astype(np.int64).reshape(edges),
            "edge_parent_link": e.parent_link.astype(np.int64).reshape(edges),
            "edge_child": e.child.astype(np.int64).reshape(edges),
            "edge_child_link": e.child_link.astype(np.int64).reshape(edges),
            "edge_parent_face": np.ascontiguousarray(e.parent_face_joined, dtype=float).reshape(edges, 4, 4),
            "edge_child_face_inverse": np.ascontiguousarray(e.child_face_inverse, dtype=float).reshape(edges, 4, 4),
        }

    @cached_property
    def placement_rotation(self) -> Array:
        """How the design is turned from its root's frame when it is placed (4×4, a rotation).

        With no ``rest`` face, the identity: the root module stands upright. With one, the smallest
        rotation that points that face's outward normal straight down in the default state (so a
        PUMA stands on its base's back plate); it is kept through every state, as the root's
        attitude is without one.
        """
        rest = self.config.rest
        out = np.eye(4)
        if rest is None:
            return out
        rooted = self.solve(self.config.default_state, placement="root")
        normal = rooted.face_poses[0, self.config.faces.index(rest), :3, 2]
        down = np.array([0.0, 0.0, -1.0])
        axis = np.cross(normal, down)
        sine, cosine = float(np.linalg.norm(axis)), float(normal @ down)
        if sine < 1e-12:
            out[:3, :3] = np.eye(3) if cosine > 0 else np.diag([1.0, -1.0, -1.0])  # already down, or a half turn about x
            return out
        out[:3, :3] = rotation(axis / sine, np.arctan2(sine, cosine))[:3, :3]
        return out

    def module_poses(self, states: Array, placement: str = "ground") -> Array:
        return self.solve(states, placement).module_poses

    def face_poses(self, states: Array, placement: str = "ground") -> Array:
        return self.solve(states, placement).face_poses

    def loop_closures(self, states: Array) -> tuple[LoopClosure, ...]:
        return self.solve(states, "root").loop_closures

    @cached_property
    def _loop_frames(self) -> tuple[Array, Array]:
        """Per loop connection: its parent face · joining, and its child face (E, 4, 4) each."""
        table = self.config.face_table
        parent_faces, child_faces = self._loop_faces
        faces = np.array([rigid_inverse(inverse) for inverse in table.frame_inverses]).reshape(-1, 4, 4)
        return self._joined_frames(self._loop_rows, parent_faces), faces[table.kind[child_faces]]

    @cached_property
    def _loop_links(self) -> NDArray[np.int64]:
        """Per loop connection: parent module, its link, child module, its link (4, E)."""
        table = self.config.face_table
        parent_faces, child_faces = self._loop_faces
        return np.array(
            [table.module[parent_faces], table.link[parent_faces], table.module[child_faces], table.link[child_faces]],
            dtype=np.int64,
        ).reshape(4, -1)

    @cached_property
    def face_links(self) -> tuple[NDArray[np.int64], NDArray[np.int64], Array]:
        """For every face of :attr:`Configuration.faces`: module index, link index, local frame."""
        table = self.config.face_table
        frames = np.array(table.frames).reshape(-1, 4, 4)
        return table.module, table.link, frames[table.kind]


def _breadth_first(count: int, edges: list[list[int]], root: int) -> tuple[list[int], list[int], list[int]]:
    """The tree ``edges`` (module pairs) breadth first from ``root``: each edge's position, the module it
    is reached from and the depth of the module it reaches. A module's neighbours come in the order of
    its edges, as networkx's ``bfs_edges`` gives them for a graph built edge by edge."""
    neighbours: list[list[tuple[int, int]]] = [[] for _ in range(count)]
    for edge, (a, b) in enumerate(edges):
        neighbours[a].append((b, edge))
        neighbours[b].append((a, edge))
    depth = [-1] * count
    depth[root] = 0
    queue, order, parents, depths = [root], [], [], []
    for parent in queue:  # the queue grows while it is read
        for child, edge in neighbours[parent]:
            if depth[child] < 0:
                depth[child] = depth[parent] + 1
                queue.append(child)
                order.append(edge)
                parents.append(parent)
                depths.append(depth[child])
    return order, parents, depths


@functools.cache
def _joining(offset_deg: float) -> Array:
    """The joining transform of an offset, made once (read-only: every connection with it shares it)."""
    out = joining_transform(np.deg2rad(offset_deg))
    out.setflags(write=False)
    return out


class Solution:
    """Poses of one batch of states: computed once, read many times."""

    def __init__(self, kinematics: Kinematics, states: Array, local: Array, module_poses: Array) -> None:
        self.kinematics = kinematics
        self.states = states
        self.local = local
        self.module_poses = module_poses

    def oriented(self) -> Solution:
        """The same states turned as the design is placed (:attr:`Kinematics.placement_rotation`), not yet lifted."""
        turn = self.kinematics.placement_rotation
        if np.array_equal(turn, np.eye(4)):
            return self
        if len(self.module_poses) >= COMPILED_STATES:  # the same product, pose by pose, compiled
            from modcad.configuration.kernels import turned_kernel

            turned = np.empty(self.module_poses.shape)  # C-contiguous, as the kernel was compiled for
            turned_kernel(turn, np.ascontiguousarray(self.module_poses), turned)
            return Solution(self.kinematics, self.states, self.local, turned)
        return Solution(self.kinematics, self.states, self.local, turn @ self.module_poses)

    def moved(self, transforms: Array) -> Solution:
        """The same states with the whole design moved rigidly: ``transforms`` (N, 4, 4) in the world."""
        return Solution(self.kinematics, self.states, self.local, transforms[:, None] @ self.module_poses)

    def on_ground(self, shape_lowest: Array | None = None) -> Solution:
        """The same states, the design lifted so that its lowest point is at z = 0 (its attitude kept).

        ``shape_lowest``: each shape's lowest z in these poses, when the caller has it already.
        """
        if shape_lowest is None:
            shape_lowest = self.kinematics.shapes.lowest_z(self.module_poses, self.local)
        lowest = shape_lowest.min(axis=1)
        lifted = self.module_poses.copy()
        lifted[..., 2, 3] -= lowest[:, None]
        return Solution(self.kinematics, self.states, self.local, lifted)

    @cached_property
    def link_poses(self) -> Array:
        """World link poses ``(N, M, L, 4, 4)``."""
        return self.module_poses[:, :, None] @ self.local

    def shape_frames(self, rows: NDArray[np.int64] | None = None) -> tuple[Array, Array]:
        """:meth:`ShapeTable.world_frames` of the shapes ``rows`` (default all): only their links' world poses are computed
        (unless all are at hand already), the same products as :attr:`link_poses` (to rounding)."""
        table = self.kinematics.shapes
        rows = np.arange(table.count) if rows is None else rows
        if "link_poses" in self.__dict__:
            return table.world_frames(self.link_poses, rows)
        module, link = table.module[rows], table.link[rows]
        n = len(self.module_poses)
        if n >= COMPILED_STATES:  # the same products, shape by shape, compiled
            from modcad.configuration.kernels import shape_frames_kernel

            centres, rotations = np.empty((n, len(rows), 3)), np.empty((n, len(rows), 3, 3))
            shape_frames_kernel(
                np.ascontiguousarray(self.module_poses), np.ascontiguousarray(self.local), module, link,
                table.centre[rows], table.frame[rows], centres, rotations,
            )  # fmt: skip
            return centres, rotations
        return table.frames_from(self.module_poses[:, module] @ self.local[:, module, link], rows)

    @cached_property
    def face_poses(self) -> Array:
        """World face frames ``(N, F, 4, 4)`` in :attr:`Configuration.faces` order."""
        modules, links, frames = self.kinematics.face_links
        return self.link_poses[:, modules, links] @ frames

    @cached_property
    def loop_closures(self) -> tuple[LoopClosure, ...]:
        kinematics = self.kinematics
        if not len(kinematics._loop_rows):
            return ()
        connections = [kinematics.config.connections[k] for k in kinematics._loop_rows.tolist()]
        # All loop connections at once: (N, E, 4, 4) poses of the links each joins.
        index = kinematics._loop_links
        parent, parent_link, child, child_link = index
        joined, face = kinematics._loop_frames
        n = len(self.module_poses)
        if n >= COMPILED_STATES and "link_poses" not in self.__dict__:  # the same comparison, compiled
            from modcad.configuration.kernels import loop_closure_kernel

            position, angle = np.empty((n, len(connections))), np.empty((n, len(connections)))
            loop_closure_kernel(
                self.module_poses, self.local, index[0], index[1], index[2], index[3], joined, face, position, angle
            )
            return tuple(
                LoopClosure(connection=c, position_error=position[:, k], angle_error=angle[:, k])
                for k, c in enumerate(connections)
            )
        if "link_poses" in self.__dict__:
            near, far = self.link_poses[:, parent, parent_link], self.link_poses[:, child, child_link]
        else:
            near = self.module_poses[:, parent] @ self.local[:, parent, parent_link]
            far = self.module_poses[:, child] @ self.local[:, child, child_link]
        difference = rigid_inverse(near @ joined) @ (far @ face)
        position = np.linalg.norm(difference[..., :3, 3], axis=-1)  # (N, E)
        angle = rotation_angle(difference)
        return tuple(
            LoopClosure(connection=c, position_error=position[:, k], angle_error=angle[:, k]) for k, c in enumerate(connections)
        )
