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

import networkx as nx
import numpy as np
from numpy.typing import NDArray

from modcad import naming
from modcad.configuration.connection import Connection
from modcad.configuration.shapes import COMPILED_STATES, ShapeTable
from modcad.configuration.union_find import UnionFind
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


@dataclass(frozen=True)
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


class Kinematics:
    """Spanning tree and batched kinematics of one configuration."""

    def __init__(self, config: Configuration) -> None:
        self.config = config
        types = config.module_types
        self.max_links = max(len(t.link_names) for t in types)
        # Connections are taken in order: one that joins two modules already
        # joined (directly or not) closes a loop; the rest form the spanning tree.
        tree = nx.Graph()
        tree.add_nodes_from(range(config.module_count))
        closing: list[Connection] = []
        groups = UnionFind(range(config.module_count))
        for c in config.connections:
            a, b = self._module(c.face_a), self._module(c.face_b)
            if groups.union(a, b):
                tree.add_edge(a, b, connection=c)
            else:
                closing.append(c)
        root = config.module_index[config.root]
        self.tree_edges = tuple(
            self._edge(tree.edges[parent, child]["connection"], parent) for parent, child in nx.bfs_edges(tree, root)
        )
        self.loop_edges = tuple(self._edge(c, self._module(c.face_a)) for c in closing)
        self.shapes = ShapeTable.build(types)
        self._type_groups: list[tuple[int, list[int]]] = []
        for t in dict.fromkeys(types):
            self._type_groups.append((types.index(t), [i for i, u in enumerate(types) if u is t]))

    def _module(self, face_path: str) -> int:
        return self.config.module_index[naming.owner(face_path)]

    def _edge(self, connection: Connection, parent: int) -> _Edge:
        config = self.config
        a, b = connection.face_a, connection.face_b
        if self._module(a) != parent:
            a, b = b, a
        parent_module, parent_face = naming.split(a)
        child_module, child_face = naming.split(b)
        pt, ct = config.module_type_of(parent_module), config.module_type_of(child_module)
        pf, cf = pt.face(parent_face), ct.face(child_face)
        return _Edge(
            parent=config.module_index[parent_module],
            parent_link=pt.link_names.index(pf.link),
            parent_face=pt.face_frames[parent_face],
            child=config.module_index[child_module],
            child_link=ct.link_names.index(cf.link),
            child_face_inverse=ct.face_frame_inverses[child_face],
            joining=_joining(connection.offset_deg),
            connection=connection,
        )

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
        if not self.tree_edges:
            return np.broadcast_to(np.eye(4), (n, count, 4, 4)).copy()
        # Each edge's transform, parent body → child body, for all edges at once ...
        e = self._edge_arrays
        parent_face = local[:, e.parent, e.parent_link] @ e.parent_face_joined
        child_face_inverse = e.child_face_inverse @ rigid_inverse(local[:, e.child, e.child_link])
        step = np.ascontiguousarray((parent_face @ child_face_inverse).transpose(1, 0, 2, 3))
        # ... then down the tree, one contiguous (N, 4, 4) product per edge.
        poses = np.empty((count, n, 4, 4))
        poses[e.root] = np.eye(4)
        for index, (parent, child) in enumerate(zip(e.parent, e.child, strict=True)):
            np.matmul(poses[parent], step[index], out=poses[child])
        return poses.transpose(1, 0, 2, 3)

    @cached_property
    def _edge_arrays(self) -> _EdgeArrays:
        edges = self.tree_edges
        return _EdgeArrays(
            root=self.config.module_index[self.config.root],
            parent=np.array([e.parent for e in edges]),
            parent_link=np.array([e.parent_link for e in edges]),
            child=np.array([e.child for e in edges]),
            child_link=np.array([e.child_link for e in edges]),
            parent_face_joined=np.array([e.parent_face @ e.joining for e in edges]),
            child_face_inverse=np.array([e.child_face_inverse for e in edges]),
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
        edges = len(self.tree_edges)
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
        edges = self.loop_edges
        return (
            np.array([e.parent_face @ e.joining for e in edges]).reshape(-1, 4, 4),
            np.array([rigid_inverse(e.child_face_inverse) for e in edges]).reshape(-1, 4, 4),
        )

    @cached_property
    def face_table(self) -> tuple[NDArray[np.int64], NDArray[np.int64], Array]:
        """For every face of :attr:`Configuration.faces`: module index, link index, local frame."""
        modules, links, frames = [], [], []
        for m, t in enumerate(self.config.module_types):
            for face in t.spec.faces:
                modules.append(m)
                links.append(t.link_names.index(face.link))
                frames.append(t.face_frames[face.name])
        return np.array(modules), np.array(links), np.array(frames)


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

    def shape_frames(self, rows: NDArray[np.int64]) -> tuple[Array, Array]:
        """:meth:`ShapeTable.world_frames` of the shapes ``rows``: only their links' world poses are computed
        (unless all are at hand already), the same products as :attr:`link_poses`."""
        table = self.kinematics.shapes
        if "link_poses" in self.__dict__:
            return table.world_frames(self.link_poses, rows)
        module, link = table.module[rows], table.link[rows]
        return table.frames_from(self.module_poses[:, module] @ self.local[:, module, link], rows)

    @cached_property
    def face_poses(self) -> Array:
        """World face frames ``(N, F, 4, 4)`` in :attr:`Configuration.faces` order."""
        modules, links, frames = self.kinematics.face_table
        return self.link_poses[:, modules, links] @ frames

    @cached_property
    def loop_closures(self) -> tuple[LoopClosure, ...]:
        edges = self.kinematics.loop_edges
        if not edges:
            return ()
        # All loop connections at once: (N, E, 4, 4) poses of the links each joins.
        parent, parent_link = [e.parent for e in edges], [e.parent_link for e in edges]
        child, child_link = [e.child for e in edges], [e.child_link for e in edges]
        joined, face = self.kinematics._loop_frames
        n = len(self.module_poses)
        if n >= COMPILED_STATES and "link_poses" not in self.__dict__:  # the same comparison, compiled
            from modcad.configuration.kernels import loop_closure_kernel

            position, angle = np.empty((n, len(edges))), np.empty((n, len(edges)))
            index = np.array([parent, parent_link, child, child_link], dtype=np.int64)
            loop_closure_kernel(
                self.module_poses, self.local, index[0], index[1], index[2], index[3], joined, face, position, angle
            )
            return tuple(
                LoopClosure(connection=e.connection, position_error=position[:, k], angle_error=angle[:, k])
                for k, e in enumerate(edges)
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
            LoopClosure(connection=e.connection, position_error=position[:, k], angle_error=angle[:, k])
            for k, e in enumerate(edges)
        )
