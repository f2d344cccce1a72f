"""Quasi-static loads under gravity on every connector and joint, without a physics engine.

For each connector (a connection of the spanning tree) and each joint, cut
the design there into two sides. The cut carries what holds the side away
from the root in equilibrium: its weight and the ground's support under it,
as a force and a moment about the cut. A connector is compared with the
module type's connector limits (pull-off force along the face normal, shear
across it, bending moment across it); a joint with its torque limit (the
moment about its axis). A side with no ground contact hangs from the cut.

How the ground shares the weight between several supports is statically
indeterminate. Each module that touches the ground first stands on its own
touching links (balancing its own weight and moments there, as far as they
can); the rest (parts off the ground, and the moments) is shared as
by a rigid body resting on springs, one per touching link: a correction
linear in position on the ground (a + b·x + c·y), the least-squares solution
of the balance of force and moments; links that this would pull down carry
nothing and the rest are solved again. (Without the first step a chain of
1,000 modules lying flat came out overloaded: a rigid body is the wrong
picture of something 100 m long.) A link within the contact tolerance but above the
lowest point is a softer spring, in proportion to how far it is inside the
tolerance, so a foot that comes down takes its load gradually. For a design standing on its feet this is what a
physics engine gives within a few percent. A cut inside a loop is statically
indeterminate too: the loads around loops are shared as the design's elastic parts would share
them (the least strain energy, joints soft about their axes), so the connectors of a walkbot's
ring of palms are checked like any other.

The link tree of the whole design is laid out in depth-first order once, so
each side's weight, support and their first moments are differences of
prefix sums: all cuts of all states at once, in time linear in the size of
the design.
"""

from __future__ import annotations

import operator
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any, overload

import numpy as np
import scipy.sparse
import scipy.sparse.csgraph
import scipy.sparse.linalg
from numpy.typing import NDArray

from modcad.configuration.configuration import Configuration
from modcad.configuration.kinematics import Solution
from modcad.configuration.shapes import COMPILED_STATES
from modcad.transforms import rotate
from modcad.verify.elastic import Plan

Array = NDArray[np.float64]
GRAVITY = 9.81
# How the loads around a loop are shared depends only on how stiff its parts are relative to each other:
# a joint is a servo about its axis (N·m/rad: the module types' servo gain, as the simulation's position
# servos are), a connector a weld a hundred times stiffer in rotation than the stiffest servo, and in
# translation as a block of the module's half pitch would be (LoadModel.stiffness).
CONNECTOR_TO_SERVO = 100.0
# Up to this many loops the loads around them are found for all states at once from the loop
# connections' redundant wrenches (a dense system of 6 unknowns a loop); past it (a lattice), from the
# links' small displacements (a sparse system of 6 unknowns a link on a loop, one state at a time).
DENSE_LOOPS = 12


def _on_cycles(
    parent: NDArray[np.int64],
    first: NDArray[np.int64],
    last: NDArray[np.int64],
    position: NDArray[np.int64],
    ends: NDArray[np.int64],
) -> NDArray[np.bool_]:
    """Which tree edges (each link to its parent) lie on a cycle closed by one of the extra edges ``ends``
    (E, 2): those with exactly one end of some extra edge below them. Exact and linear up to a log: each
    extra edge adds 1 at its two ends and −2 at their lowest common ancestor (found by binary lifting
    over the depth-first ranges ``[first, last)``); an edge is on a cycle where its subtree's sum is
    positive."""
    count = parent.size
    if ends.size == 0:
        return np.zeros(count, dtype=bool)
    up = [np.where(parent >= 0, parent, np.arange(count))]  # 2^k-th ancestors (the root its own)
    while len(up) < max(int(count).bit_length(), 1):
        up.append(up[-1][up[-1]])

    def contains(a: NDArray[np.int64], b: NDArray[np.int64]) -> NDArray[np.bool_]:  # is b in a's subtree?
        return (first[a] <= position[b]) & (position[b] < last[a])

    a, b = ends[:, 0].copy(), ends[:, 1]
    for step in reversed(up):  # climb from a while the ancestor does not hold b
        candidate = step[a]
        move = ~contains(candidate, b)
        a = np.where(move, candidate, a)
    common = np.where(contains(a, b), a, up[0][a])
    diff = np.zeros(count)
    np.add.at(diff, ends[:, 0], 1.0)
    np.add.at(diff, ends[:, 1], 1.0)
    np.add.at(diff, common, -2.0)
    order = np.argsort(position)  # links in depth-first order
    prefix = np.concatenate([[0.0], np.cumsum(diff[order])])
    below = prefix[last] - prefix[first]  # the sum over each link's subtree
    return (below > 0.5) & (parent >= 0)


def _skew(v: Array) -> Array:
    """Cross-product matrices of vectors (..., 3): ``_skew(a) @ b == a × b``."""
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


@dataclass(frozen=True)
class Cut:
    kind: str  # "connector" or "joint"
    name: str  # connection text or joint path
    modules: tuple[str, ...]
    joint: str | None
    first: int  # DFS range [first, last) of the side away from the root
    last: int
    link: int  # global link whose frame carries the cut (the face link or the moving link)
    face: int | None  # face index (Configuration.faces) for a connector, on the far side
    axis: Array | None  # joint axis in the moving link's frame


@dataclass(frozen=True)
class Loads:
    """Per cut (columns) and state (rows): the fraction of the limit used (0 where supported)."""

    cuts: Sequence[Cut]
    fraction: Array  # (N, cuts)
    # (N, cuts, 4): force along normal, shear, bending (connectors) or torque (joints), and the hanging
    # mass (0 when both sides stand on the ground)
    detail: Array


class Cuts(Sequence[Cut]):
    """A design's cuts (:class:`Cut`), in :class:`LoadModel`'s order, each made when first asked for: a
    lattice of 10,000 modules has 70,000, and a check names only the few that come near a limit.
    ``kinds`` (cuts,) says each one's kind without making it."""

    def __init__(
        self, config: Configuration, table: dict[str, NDArray[Any]], ends: tuple[NDArray[np.int64], NDArray[np.int64]]
    ) -> None:
        self._config, self._table, self._ends = config, table, ends
        self._made: dict[int, Cut] = {}
        self.kinds = np.where(table["connector"], "connector", "joint")

    def __len__(self) -> int:
        return int(self.kinds.size)

    @overload
    def __getitem__(self, k: int) -> Cut: ...

    @overload
    def __getitem__(self, k: slice) -> tuple[Cut, ...]: ...

    def __getitem__(self, k: int | slice) -> Cut | tuple[Cut, ...]:
        if isinstance(k, slice):
            return tuple(self[i] for i in range(*k.indices(len(self))))
        k = operator.index(k)
        if not -len(self) <= k < len(self):
            raise IndexError(f"cut {k} of {len(self)}")
        k %= len(self)
        if k not in self._made:
            self._made[k] = self._make(k)
        return self._made[k]

    def _make(self, k: int) -> Cut:
        t, config = self._table, self._config
        modules = config.modules
        first, last, link = int(t["first"][k]), int(t["last"][k]), int(t["link"][k])
        a, b = int(self._ends[0][k]), int(self._ends[1][k])
        if t["connector"][k]:
            name = str(config.connections[int(t["connection"][k])])
            return Cut("connector", name, (modules[a], modules[b]), None, first, last, link, int(t["face"][k]), None)
        joint = int(t["joint"][k])
        path = config.joints[joint] if joint >= 0 else None
        return Cut("joint", path or "", (modules[a],), path, first, last, link, None, t["axis"][k])


def _list_ranks(successor: NDArray[np.int64]) -> NDArray[np.int64]:
    """How many steps each element of linked lists (``successor``: the next element, −1 at an end) is from
    its list's end, by pointer jumping: each round adds the rank of the element as far ahead as the
    round's pointers reach and doubles that reach, so log₂ n NumPy steps instead of a walk of n."""
    count = successor.size
    ahead = np.append(np.where(successor >= 0, successor, count), count)  # the ends lead to a sentinel, itself
    rank = np.append(successor >= 0, False).astype(np.int64)
    for _ in range(max(count.bit_length(), 1)):
        rank += rank[ahead]
        ahead = ahead[ahead]
    return rank[:-1]


def _depth_first(
    count: int, edges: NDArray[np.int64], root: int
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """The depth-first layout of a tree of ``count`` nodes from ``root``, as a walk with a stack lays it out
    when each node pushes its unvisited neighbours in the order of the tree's ``edges`` (E, 2): each node's
    parent and the edge to it (−1 for the root), and its entry and exit positions ``first``, ``last`` (its
    subtree is ``[first, last)`` of the order).

    The stack pops the neighbour pushed last first, so a node's children are visited in the reverse of
    their edges' order. The walk is an Euler tour of the tree: the arc down to a node is followed by the
    arc down to its first child (from a leaf, by the arc back up), the arc up from a node by the arc down
    to its next sibling (from the last, by the arc up from their parent). Ranking that linked list of
    arcs (:func:`_list_ranks`) places every arc, and with them the nodes, in log₂ of the size NumPy steps.
    """
    graph = scipy.sparse.coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(count, count))
    _, predecessor = scipy.sparse.csgraph.breadth_first_order(graph, root, directed=False)
    parent = np.where(predecessor >= 0, predecessor, -1).astype(np.int64)  # in a tree, those of any walk
    child = np.where(parent[edges[:, 1]] == edges[:, 0], edges[:, 1], edges[:, 0])
    edge = np.full(count, -1)
    edge[child] = np.arange(len(edges))
    below = np.flatnonzero(parent >= 0)  # every node but the root
    siblings = below[np.lexsort((-edge[below], parent[below]))]  # each node's children, in visiting order
    same = parent[siblings[1:]] == parent[siblings[:-1]]
    next_sibling = np.full(count, -1)
    next_sibling[siblings[:-1][same]] = siblings[1:][same]
    eldest = np.ones(siblings.size, dtype=bool)
    eldest[1:] = ~same
    first_child = np.full(count, -1)
    first_child[parent[siblings[eldest]]] = siblings[eldest]
    successor = np.full(2 * count, -1)  # arc v: down to node v; arc count + v: up from it (the root's ends the tour)
    successor[:count] = np.where(first_child >= 0, first_child, count + np.arange(count))
    successor[count + below] = np.where(next_sibling[below] >= 0, next_sibling[below], count + parent[below])
    step = 2 * count - 1 - _list_ranks(successor)  # each arc's place in the tour
    entered = np.zeros(2 * count, dtype=np.int64)
    entered[step[:count]] = 1
    entered = np.cumsum(entered)  # the nodes entered up to each step of the tour
    return parent, edge, entered[step[:count]] - 1, entered[step[count:]]


@dataclass(frozen=True)
class _Joints:
    """Every joint of a design (a link and its parent link): each module's in its type's link order, the
    modules in order. All modules of a type share their links, so each type's are a table, repeated."""

    module: NDArray[np.int64]
    moving: NDArray[np.int64]  # the link the joint moves (global link index)
    above: NDArray[np.int64]  # its parent link
    joint: NDArray[np.int64]  # index into Configuration.joints (−1 for a link without a joint)
    axis: Array  # (joints, 3) in the moving link's frame

    @classmethod
    def of(cls, config: Configuration, offset: NDArray[np.int64]) -> _Joints:
        types = config.module_types
        distinct = list({id(t): t for t in types}.values())
        kind_of = {id(t): k for k, t in enumerate(distinct)}
        kind = np.array([kind_of[id(t)] for t in types], dtype=np.int64)
        rows = [
            [
                (li, t.link_names.index(link.parent), t.joint_names.index(link.joint) if link.joint else -1, link.axis)
                for li, link in enumerate(t.spec.links)
                if link.parent is not None
            ]
            for t in distinct
        ]
        table = np.zeros((len(distinct), max(len(r) for r in rows), 3), dtype=np.int64)  # link, parent, joint
        axes = np.zeros(table.shape)
        for k, r in enumerate(rows):
            for j, (*indices, axis) in enumerate(r):
                table[k, j] = indices
                axes[k, j] = np.asarray(axis, dtype=float)
        below = np.array([len(r) for r in rows], dtype=np.int64)[kind]  # each module's links below its body
        module = np.repeat(np.arange(len(types)), below)
        local = np.arange(module.size) - np.repeat(np.cumsum(below) - below, below)
        moving, above, joint = table[kind[module], local].T
        joint_count = np.array([t.joint_count for t in distinct], dtype=np.int64)[kind]
        joint_start = np.cumsum(joint_count) - joint_count  # where each module's joints begin
        joint = np.where(joint >= 0, joint_start[module] + joint, -1)
        return cls(module, offset[module] + moving, offset[module] + above, joint, axes[kind[module], local])


@dataclass(frozen=True)
class _Joined:
    """The kinematics' connections (its tree edges, then its loop edges) as arrays: the parent and child
    modules, their links (global link indices) and faces (indices into Configuration.faces), and the
    connection (an index into Configuration.connections)."""

    parent: NDArray[np.int64]
    child: NDArray[np.int64]
    parent_link: NDArray[np.int64]
    child_link: NDArray[np.int64]
    parent_face: NDArray[np.int64]
    child_face: NDArray[np.int64]
    connection: NDArray[np.int64]

    @classmethod
    def of(cls, config: Configuration, offset: NDArray[np.int64]) -> _Joined:
        connection, parent_face, child_face = config.kinematics.edge_faces
        table = config.face_table
        parent, child = table.module[parent_face], table.module[child_face]
        return cls(
            parent,
            child,
            offset[parent] + table.link[parent_face],
            offset[child] + table.link[child_face],
            parent_face,
            child_face,
            connection,
        )


class LoadModel:
    """The design's link tree in depth-first order, and its cuts."""

    def __init__(self, config: Configuration) -> None:
        self.config = config
        self.offset = np.concatenate([[0], np.cumsum([len(t.link_names) for t in config.module_types])]).astype(int)
        total = int(self.offset[-1])
        joints, joined = _Joints.of(config, self.offset), _Joined.of(config, self.offset)
        inside, spanning = joints.module.size, config.kinematics.tree_edge_count
        ends = np.stack([joined.parent_link, joined.child_link], axis=1)  # each connection's two links
        # The link tree's edges, in the order each link lists its neighbours (which decides the depth-first
        # order): every module's joints, then the connections of the spanning tree.
        edges = np.concatenate([np.stack([joints.above, joints.moving], axis=1), ends[:spanning]])
        root = int(self.offset[config.module_index[config.root]])
        parent_of, edge_of, first, last = _depth_first(total, edges, root)
        self.order = np.empty(total, dtype=np.int64)
        self.order[first] = np.arange(total)
        self.parent_of = parent_of  # each link's parent in the depth-first tree (-1 for the root)
        self.position = first
        # The tree cut above a link lies on a loop when some loop connection closes a cycle through it.
        looped = _on_cycles(parent_of, first, last, self.position, ends[spanning:])
        # Every link but the root is the far side of the cut at the edge to its parent: the tree cuts, in
        # link order. Then the connections that close loops, as cuts of their own: their load is the
        # redundant wrench the loop analysis finds, acting on the child's face (a tree cut carries it when
        # the cut separates the connection's two links; sign: the cut holds the far side against it).
        far = np.flatnonzero(edge_of >= 0)
        edge = edge_of[far]
        far_link = joined.child_link.copy()  # each connection's link on the far side (a loop's: the child's)
        far_of_edge = np.empty(len(edges), dtype=np.int64)
        far_of_edge[edge] = far
        far_link[:spanning] = far_of_edge[inside:]
        face = np.where(far_link == joined.child_link, joined.child_face, joined.parent_face)  # on the far side
        loop_count = len(joined.parent) - spanning
        self.on_loop = np.concatenate([looped[far], np.ones(loop_count, dtype=bool)])
        self.loops = tuple(zip(joined.parent_link[spanning:].tolist(), far_link[spanning:].tolist(), face[spanning:].tolist()))

        def column(per_joint: NDArray[Any], per_connection: NDArray[Any]) -> NDArray[Any]:  # in the cuts' order
            by_edge = np.concatenate([per_joint, per_connection[:spanning]])
            return np.concatenate([by_edge[edge], per_connection[spanning:]])

        connections = len(joined.parent)
        self._cut_table = {  # the cuts' fields as arrays, and each joint cut's joint, each connector's connection
            "first": np.concatenate([first[far], np.zeros(connections - spanning, dtype=np.int64)]),
            "last": np.concatenate([last[far], np.zeros(connections - spanning, dtype=np.int64)]),
            "connector": column(np.zeros(inside, dtype=bool), np.ones(connections, dtype=bool)),
            "face": column(np.zeros(inside, dtype=np.int64), face),
            "link": column(joints.moving, far_link),
            "axis": column(joints.axis, np.broadcast_to([0.0, 0.0, 1.0], (connections, 3))),
            "joint": column(joints.joint, np.full(connections, -1)),
            "connection": column(np.full(inside, -1), joined.connection),
        }
        # Each cut's module (a joint's), or its two (a connector's: the connection's parent and child).
        cut_modules = (column(joints.module, joined.parent), column(np.full(inside, -1), joined.child))
        self.cuts = Cuts(config, self._cut_table, cut_modules)

    @cached_property
    def loop_sign(self) -> Array:
        """(cuts, loops): how each cut carries each loop connection's redundant wrench (±1, 0 if not)."""
        tree_cuts = len(self.cuts) - len(self.loops)
        first = self._cut_table["first"][:tree_cuts, None]
        last = self._cut_table["last"][:tree_cuts, None]
        ends = np.array(self.loops, dtype=np.int64).reshape(-1, 3)
        a = self.position[ends[:, 0]][None, :]
        b = self.position[ends[:, 1]][None, :]
        sign = np.zeros((len(self.cuts), len(self.loops)))
        sign[:tree_cuts] = ((first <= a) & (a < last)).astype(float) - ((first <= b) & (b < last)).astype(float)
        sign[tree_cuts + np.arange(len(self.loops)), np.arange(len(self.loops))] = 1.0  # a loop connection's own
        return sign

    @cached_property
    def _mass(self) -> tuple[Array, Array]:
        tables = self.config.tables
        return tables.link_mass, tables.link_centre_of_mass

    def loads(
        self,
        solution: Solution,
        link_contact: NDArray[np.bool_],
        contact_point: Array,
        stiffness: Array | None = None,
        payload: Array | None = None,
    ) -> Loads:
        """Loads of every cut for states whose link poses and per-link ground contacts are given.

        ``link_contact`` is (N, links of the design) in the order modules × links,
        ``contact_point`` (N, links, 3) is where each touching link meets the ground, and
        ``stiffness`` (N, links) how firmly (1 on the ground, toward 0 at the edge of the contact
        tolerance; default 1). ``payload`` (N, modules), kg: what each module holds at its centre (a
        carried box), which weighs on the module's body link.
        """
        config = self.config
        n = solution.module_poses.shape[0]
        if n >= COMPILED_STATES and len(self.loops) <= DENSE_LOOPS:
            return self._loads_compiled(solution, link_contact, contact_point, stiffness, payload)
        poses = np.concatenate(
            [solution.link_poses[:, m, : len(t.link_names)] for m, t in enumerate(config.module_types)], axis=1
        )  # (N, links, 4, 4)
        link_masses, local_com = self._mass
        com = rotate(poses[..., :3, :3], local_com) + poses[..., :3, 3]
        masses = np.broadcast_to(link_masses, (n, link_masses.size))  # (N, links)
        if payload is not None and payload.any():
            body = self.offset[:-1]  # each module's body link
            held = np.zeros((n, link_masses.size))
            held[:, body] = payload
            centre = poses[:, body][..., :3, 3]  # where a module holds its payload: its centre
            com = com.copy()
            com[:, body] = (link_masses[body, None] * com[:, body] + payload[..., None] * centre) / np.maximum(
                link_masses[body, None] + payload[..., None], 1e-300
            )
            masses = masses + held
        total_mass = masses.sum(axis=1)  # (N,)
        design_com = np.einsum("nl,nli->ni", masses, com) / total_mass[:, None]
        local = self._standing_alone(contact_point[..., :2], link_contact, stiffness, com[..., :2], masses)
        support = ground_support(contact_point[..., :2], link_contact, total_mass * GRAVITY, design_com[:, :2], stiffness, local)
        # Each link's vertical force (up positive: its support less its weight) and its first moment.
        force = support - masses * GRAVITY  # (N, links)
        first_moment = support[..., None] * contact_point[..., :2] - (masses[..., None] * GRAVITY) * com[..., :2]
        order = self.order
        force_sum = np.concatenate([np.zeros((n, 1)), np.cumsum(force[:, order], axis=1)], axis=1)
        moment_sum = np.concatenate([np.zeros((n, 1, 2)), np.cumsum(first_moment[:, order], axis=1)], axis=1)
        mass_sum = np.concatenate([np.zeros((n, 1)), np.cumsum(masses[:, order], axis=1)], axis=1)
        contact_sum = np.concatenate(
            [np.zeros((n, 1), dtype=np.int64), np.cumsum(link_contact[:, order].astype(np.int64), axis=1)], axis=1
        )
        t = self._cut_arrays
        # All cuts at once: the side away from the root ("far"), held by the cut against its weight and support.
        far_force = force_sum[:, t["last"]] - force_sum[:, t["first"]]  # (N, C)
        far_first = moment_sum[:, t["last"]] - moment_sum[:, t["first"]]  # (N, C, 2)
        far_mass = mass_sum[:, t["last"]] - mass_sum[:, t["first"]]  # (N, C)
        far_contacts = contact_sum[:, t["last"]] - contact_sum[:, t["first"]]  # (N, C)
        far_touch = far_contacts > 0
        near_touch = (contact_sum[:, -1:] - far_contacts) > 0
        hanging = np.where(
            ~far_touch & near_touch, far_mass, np.where(far_touch & ~near_touch, total_mass[:, None] - far_mass, 0.0)
        )
        # Where each cut is and which way it points: the far face's normal, or the joint's axis.
        connector = t["connector"]
        frames = np.where(
            connector[None, :, None, None],
            solution.face_poses[:, t["face"]],
            poses[:, t["link"]],
        )
        origin = frames[..., :3, 3]
        normal = np.where(connector[None, :, None], frames[..., :3, 2], rotate(frames[..., :3, :3], t["axis"]))
        # The wrench each cut exerts on its far side: it balances the far side's vertical forces f at
        # points p, (0, 0, −Σf) and −Σ (p − o) × (0, 0, f) about the cut's origin o ...
        force_on_far = np.zeros(far_force.shape + (3,))
        force_on_far[..., 2] = -far_force
        moment_on_far = -np.stack(
            [
                far_first[..., 1] - far_force * origin[..., 1],
                far_force * origin[..., 0] - far_first[..., 0],
                np.zeros_like(far_force),
            ],
            axis=-1,
        )
        # ... plus, around loops, the redundant wrenches the loop analysis finds.
        if self.loops:
            close = self._close_loops if len(self.loops) <= DENSE_LOOPS else self._close_loops_sparse
            force_on_far, moment_on_far = close(solution, force_on_far, moment_on_far, origin, normal)
            hanging = np.where(self.on_loop[None], 0.0, hanging)
        pull = np.einsum("nci,nci->nc", force_on_far, normal)  # along the far face's normal: positive pulls it off
        shear = np.linalg.norm(force_on_far - pull[..., None] * normal, axis=-1)
        moment_along = np.einsum("nci,nci->nc", moment_on_far, normal)
        bending = np.linalg.norm(moment_on_far - moment_along[..., None] * normal, axis=-1)
        torque = np.abs(moment_along)
        limits = t["connector_limits"]  # (cuts, 3): pull, shear, bending (joint cuts: never read)
        connector_fraction = np.maximum.reduce(
            [np.maximum(pull, 0.0) / limits[:, 0], shear / limits[:, 1], bending / limits[:, 2]]
        )
        fraction = np.where(connector[None], connector_fraction, torque / t["torque_limit"][None])
        detail = np.where(
            connector[None, :, None],
            np.stack([pull, shear, bending, hanging], axis=-1),
            np.stack([torque, np.zeros_like(torque), np.zeros_like(torque), hanging], axis=-1),
        )
        return Loads(self.cuts, fraction, detail)

    def _loads_compiled(
        self,
        solution: Solution,
        link_contact: NDArray[np.bool_],
        contact_point: Array,
        stiffness: Array | None,
        payload: Array | None,
    ) -> Loads:
        """:meth:`loads` by :func:`~modcad.verify.kernels.loads_kernel`: the same arithmetic, state by state."""
        from modcad.verify.kernels import loads_kernel

        n = solution.module_poses.shape[0]
        a = self._kernel_arrays
        cuts = len(self.cuts)
        fraction = np.empty((n, cuts))
        detail = np.empty((n, cuts, 4))
        with_payload = payload is not None and bool(payload.any())
        loads_kernel(
            np.ascontiguousarray(solution.module_poses),
            np.ascontiguousarray(solution.local),
            a["link_module"], a["link_local"], self.offset, a["link_mass"], a["local_com"],
            np.ascontiguousarray(link_contact), np.ascontiguousarray(contact_point),
            np.ones(link_contact.shape) if stiffness is None else np.ascontiguousarray(stiffness, dtype=float),
            np.ascontiguousarray(payload, dtype=float) if with_payload else np.zeros((n, len(self.offset) - 1)),
            with_payload, self.order, a["first"], a["last"], a["connector"], a["link"], a["face_module"],
            a["face_link"], a["face_frame"], a["axis"], a["connector_limits"], a["torque_limit"], self.on_loop,
            self._loop_rows, a["loop_sign"], a["loop_face_module"], a["loop_face_link"], a["loop_face_frame"],
            1.0 / self.stiffness[0], 1.0 / self.stiffness[1], self._servo_compliance,
            fraction, detail,
        )  # fmt: skip
        return Loads(self.cuts, fraction, detail)

    @cached_property
    def _kernel_arrays(self) -> dict[str, NDArray]:  # type: ignore[type-arg]
        """The design's tables for the compiled kernel, contiguous and typed as it takes them."""
        t = self._cut_arrays
        modules, links, frames = self.config.kinematics.face_links
        link_mass, local_com = self._mass
        counts = np.diff(self.offset)
        loop_faces = np.array([face for _, _, face in self.loops], dtype=np.int64)
        return {
            "link_module": np.repeat(np.arange(counts.size), counts).astype(np.int64),
            "link_local": (np.arange(int(self.offset[-1])) - np.repeat(self.offset[:-1], counts)).astype(np.int64),
            "link_mass": np.ascontiguousarray(link_mass, dtype=float),
            "local_com": np.ascontiguousarray(local_com, dtype=float),
            "first": t["first"].astype(np.int64),
            "last": t["last"].astype(np.int64),
            "connector": t["connector"],
            "link": t["link"].astype(np.int64),
            "face_module": modules[t["face"]].astype(np.int64),
            "face_link": links[t["face"]].astype(np.int64),
            "face_frame": np.ascontiguousarray(frames[t["face"]], dtype=float),
            "axis": np.ascontiguousarray(t["axis"], dtype=float),
            "connector_limits": np.ascontiguousarray(t["connector_limits"], dtype=float),
            "torque_limit": t["torque_limit"].astype(float),
            "loop_sign": np.ascontiguousarray(self.loop_sign[self._loop_rows], dtype=float).reshape(
                self._loop_rows.size, len(self.loops)
            ),
            "loop_face_module": modules[loop_faces].astype(np.int64),
            "loop_face_link": links[loop_faces].astype(np.int64),
            "loop_face_frame": np.ascontiguousarray(frames[loop_faces], dtype=float).reshape(-1, 4, 4),
        }

    @cached_property
    def stiffness(self) -> tuple[float, float]:
        """Connector force (N/m) and moment (N·m/rad) stiffness, from the design's module types: a
        hundred times the stiffest servo in rotation and, in translation, a block of half the largest
        pitch. Each joint is its own type's servo (:attr:`_servo_compliance`)."""
        types = list(dict.fromkeys(self.config.module_types))
        gains = [t.spec.simulation.servo_gain.value for t in types if t.joint_count] or [1.0]
        moment = CONNECTOR_TO_SERVO * max(gains)
        half_pitch = max(t.pitch for t in types) / 2
        return (moment / half_pitch**2, moment)

    @cached_property
    def _servo_compliance(self) -> Array:
        """(cuts,): 1 / the servo gain of each joint cut's module type (rad/(N·m)); 0 for a connector."""
        types = self.config.module_types
        inverse = {id(t): 1.0 / t.spec.simulation.servo_gain.value for t in dict.fromkeys(types) if t.joint_count}
        each_joint = np.repeat([inverse.get(id(t), 0.0) for t in types], [t.joint_count for t in types])
        joint = self._cut_table["joint"]
        compliance = np.zeros(joint.size)
        compliance[joint >= 0] = each_joint[joint[joint >= 0]]
        return compliance

    def _close_loops(self, solution: Solution, force: Array, moment: Array, origin: Array, normal: Array) -> tuple[Array, Array]:
        """Share the loads around the design's loops as its elastic parts would: the least strain energy.

        Cut at the connections that close loops, the design is a tree whose cuts carry ``force`` and
        ``moment`` (N, C, 3). Each loop connection k carries an unknown wrench x_k (force and moment,
        at its child face); every tree cut between its two links carries ±x_k too, moved to the cut.
        The x that makes Σ wᵀ·compliance·w smallest over all cuts is what springs would settle to:
        connectors are stiff in every direction, joints are servos, soft about their axes
        (:attr:`stiffness`) and stiff otherwise. The result is the loads of every cut, loops
        included, and of the loop connections themselves.
        """
        n = force.shape[0]
        loops = len(self.loops)
        rows = self._loop_rows  # only the cuts that some loop passes through take part
        cuts = rows.size
        point = solution.face_poses[:, [face for _, _, face in self.loops]][..., :3, 3]  # (N, L, 3)
        lever = point[:, None] - origin[:, rows, None]  # (N, R, L, 3): from each cut to each loop connection
        sign = self.loop_sign[rows]  # (R, L)
        # A unit x_k = (f, m) adds ±(f, lever × f + m) at each cut: with S the signs (each cut's 3 × 3L
        # block [s₁I … s_L I]) and X the signed cross-product matrices [s₁[lever₁]× … s_L[lever_L]×],
        # the cut wrenches are (F + S f, M + X f + S m). A cut's compliance is a·I for forces and
        # C (3 × 3) for moments, so the least strain energy is the 6L system
        #   [a SᵀS + XᵀCX   XᵀCS] [f]     [a SᵀF + XᵀCM]
        #   [SᵀCX           SᵀCS] [m] = − [SᵀCM        ]   (sums over the cuts),
        # built here from (N, 3R, 3L) stacks with a few batched products.
        spread = np.kron(sign, np.eye(3))  # (3R, 3L): S of every cut, stacked
        crossed = (sign[None, :, :, None, None] * _skew(lever)).transpose(0, 1, 3, 2, 4)  # (N, R, 3, L, 3)
        crossed = crossed.reshape(n, cuts * 3, loops * 3)  # X stacked: rows cut then axis, columns loop then axis
        moment_compliance = self._moment_compliance(normal)  # (N, R, 3, 3)
        force_compliance = 1.0 / self.stiffness[0]

        def by_cut(matrix: Array) -> Array:  # C applied cut by cut to a stack (N, 3R, K)
            blocks = matrix.reshape(n, cuts, 3, -1)
            return (moment_compliance @ blocks).reshape(n, cuts * 3, -1)

        c_crossed = by_cut(crossed)
        c_spread = by_cut(np.broadcast_to(spread, (n,) + spread.shape))
        x_t = np.swapaxes(crossed, 1, 2)
        system = np.empty((n, 6 * loops, 6 * loops))
        f, m = slice(0, 3 * loops), slice(3 * loops, 6 * loops)
        system[:, f, f] = force_compliance * (spread.T @ spread) + x_t @ c_crossed
        system[:, f, m] = x_t @ c_spread
        system[:, m, f] = np.swapaxes(system[:, f, m], 1, 2)
        system[:, m, m] = spread.T @ c_spread
        loop_force = force[:, rows].reshape(n, cuts * 3, 1)
        c_moment = by_cut(moment[:, rows].reshape(n, cuts * 3, 1))
        right = np.concatenate([force_compliance * (spread.T @ loop_force) + x_t @ c_moment, spread.T @ c_moment], axis=1)
        x = np.linalg.solve(system, -right)  # (N, 6L, 1): forces f of every loop, then moments m
        force, moment = force.copy(), moment.copy()
        force[:, rows] += (spread @ x[:, f]).reshape(n, cuts, 3)
        moment[:, rows] += (crossed @ x[:, f] + spread @ x[:, m]).reshape(n, cuts, 3)
        return force, moment

    def _moment_compliance(self, normal: Array) -> Array:
        """The moment compliance (N, R, 3, 3) of every cut on a loop (its force compliance is isotropic,
        ``1 / stiffness[0]``): a connector stiff; a joint soft about its axis."""
        rows = self._loop_rows
        compliance = np.broadcast_to(np.eye(3) / self.stiffness[1], normal.shape[:1] + (rows.size, 3, 3)).copy()
        joint = ~self._cut_arrays["connector"][rows]
        axis = normal[:, rows][:, joint]
        servo = self._servo_compliance[rows][joint]  # each joint its own type's servo
        compliance[:, joint] += axis[..., :, None] * axis[..., None, :] * servo[None, :, None, None]
        return compliance

    def _close_loops_sparse(
        self, solution: Solution, force: Array, moment: Array, origin: Array, normal: Array
    ) -> tuple[Array, Array]:
        """:meth:`_close_loops` for many loops, by the displacement method: the same least strain energy.

        Each link on a loop moves by a small twist u (about its own origin); each cut on a loop, tree
        cut or loop connection, is a spring between its near and far links, at the cut's origin: as
        stiff as the inverse of its compliance (:attr:`stiffness` in translation, the inverse of
        :meth:`_moment_compliance` in rotation). The loads on each link are its own
        and those of the parts hanging from it beyond bridges (the tree wrenches already found); the top
        link of each group of loops is held still (the rest of the design holds it). ``K u = f`` is
        sparse (a block per cut) and solved exactly: the links between just two others first, by
        blocks (:mod:`~modcad.verify.elastic`), the rest by a sparse factorization. A cut's wrench on
        its far side is ``−k · (relative twist)``.
        """
        n = force.shape[0]
        s = self._sparse_structure
        rows = self._loop_rows
        plan: Plan = s["plan"]
        # (N, nodes, 3): each link's origin, contiguous for the kernels
        position = np.ascontiguousarray(solution.link_poses[:, s["module"], s["local"]][..., :3, 3])
        o = origin[:, rows]  # (N, E, 3)
        # The tree's wrenches on each link on a loop: −W of its own cut, +W of the cuts below it.
        tree = s["tree"]
        wrench = np.concatenate([force[:, rows], moment[:, rows]], axis=-1)[:, tree]  # about the cut's origin
        load = np.zeros((n, plan.free.size, 6))
        for nodes, sign in ((plan.far[tree], -1.0), (plan.near[tree], 1.0)):
            about = wrench.copy()
            about[..., 3:] += np.cross(o[:, tree] - position[:, nodes], wrench[..., :3])
            np.add.at(load.transpose(1, 0, 2), nodes, sign * about.transpose(1, 0, 2))
        compliance = self._servo_compliance[rows]
        axis = normal[:, rows]
        total = np.empty((n, rows.size, 6))
        for k in range(n):
            total[k] = plan.solve(o[k], position[k], self.stiffness, compliance, axis[k], load[k])
        force, moment = force.copy(), moment.copy()
        force[:, rows], moment[:, rows] = total[..., :3], total[..., 3:]
        return force, moment

    @cached_property
    def _sparse_structure(self) -> dict[str, Any]:
        """For :meth:`_close_loops_sparse`: each cut on a loop's near and far links, the links on loops
        (which module and link each is), which are held (the top of each group of loops), and the
        plan of their elastic system (:class:`~modcad.verify.elastic.Plan`)."""
        rows = self._loop_rows
        tree_cuts = len(self.cuts) - len(self.loops)
        tree = rows < tree_cuts
        loops = np.array(self.loops, dtype=np.int64).reshape(-1, 3)[rows[~tree] - tree_cuts]
        far = self.order[self._cut_table["first"][rows]]  # a tree cut's far side: the link it enters first
        far[~tree] = loops[:, 1]
        near = self.parent_of[far]
        near[~tree] = loops[:, 0]
        nodes, inverse = np.unique(np.concatenate([near, far]), return_inverse=True)
        near_local, far_local = inverse[: rows.size], inverse[rows.size :]
        graph = scipy.sparse.coo_matrix((np.ones(rows.size), (near_local, far_local)), shape=(nodes.size,) * 2)
        _, group = scipy.sparse.csgraph.connected_components(graph, directed=False)
        held = np.zeros(nodes.size, dtype=bool)  # the first link of each group in depth-first order
        order = np.lexsort((self.position[nodes], group))
        held[order[np.r_[True, group[order][1:] != group[order][:-1]]]] = True
        owner = np.searchsorted(self.offset, nodes, side="right") - 1  # each link's module
        return {
            "tree": tree,
            "module": owner,
            "local": nodes - self.offset[owner],
            "plan": Plan(near_local, far_local, ~held),
        }

    @cached_property
    def _loop_rows(self) -> NDArray[np.int64]:
        """The cuts some loop passes through: the tree cuts that are not bridges, and the loop connections."""
        return np.flatnonzero(self.on_loop)

    def _standing_alone(
        self, points: Array, touching: NDArray[np.bool_], stiffness: Array | None, com: Array, masses: Array
    ) -> Array:
        """Each module's weight on its own touching links, balancing its own moments where it can, (N, links)."""
        starts = self.offset[:-1]
        counts = np.diff(self.offset)
        firm = np.where(touching, 1.0 if stiffness is None else stiffness, 0.0)
        module_mass = np.add.reduceat(masses, starts, axis=1)  # (N, modules)
        module_com = np.add.reduceat(masses[..., None] * com, starts, axis=1) / module_mass[..., None]
        relative = points - np.repeat(module_com, counts, axis=1)
        basis = np.concatenate([np.ones(relative.shape[:2] + (1,)), relative], axis=2)  # (N, links, 3)
        gram = np.add.reduceat(np.einsum("nl,nli,nlj->nlij", firm, basis, basis), starts, axis=1)  # (N, modules, 3, 3)
        target = np.zeros(gram.shape[:3])
        target[..., 0] = module_mass * GRAVITY
        coefficients = np.einsum("nmij,nmj->nmi", np.linalg.pinv(gram, hermitian=True), target)
        own = np.maximum(firm * np.einsum("nli,nli->nl", basis, np.repeat(coefficients, counts, axis=1)), 0.0)
        # Where clipping a pull left a module short, scale its share back to its weight.
        held = np.add.reduceat(own, starts, axis=1)
        scale = np.where(held > 0, module_mass * GRAVITY / np.maximum(held, 1e-300), 0.0)
        return own * np.repeat(scale, counts, axis=1)

    @cached_property
    def _cut_arrays(self) -> dict[str, NDArray[Any]]:
        """The cuts' fields as arrays, with their limits: each joint's torque, each connector's pull, shear
        and bending (∞ where a cut has none)."""
        t = self._cut_table
        tables = self.config.tables
        joint, connector, connection = t["joint"], t["connector"], t["connection"]
        torque_limit = np.full(joint.size, np.inf)
        torque_limit[joint >= 0] = tables.max_torque[joint[joint >= 0]]
        connector_limits = np.full((connection.size, 3), np.inf)
        connector_limits[connector] = tables.connector_limits[connection[connector]]
        fields = ("first", "last", "connector", "face", "link", "axis")
        return {**{k: t[k] for k in fields}, "torque_limit": torque_limit, "connector_limits": connector_limits}


def ground_support(
    points: Array,
    touching: NDArray[np.bool_],
    weight: float | Array,
    centre: Array,
    stiffness: Array | None = None,
    local: Array | None = None,
) -> Array:
    """How the ground shares ``weight`` among touching links, (N, links) in newtons.

    ``points`` (N, links, 2) are where the links touch, ``centre`` (N, 2) the centre of mass over the
    ground. Each link first carries ``local`` (N, links; default nothing): the weight of its own
    module, shared among the module's touching links, so that parts lying on the ground hold
    themselves up. What that leaves unbalanced (the weight of parts off the ground, and the moments)
    is shared as by a rigid body on springs of stiffness kᵢ (``stiffness``, default 1): link i takes
    kᵢ·(a + b·xᵢ + c·yᵢ), the least Σ Δᵢ²/kᵢ that balances. A link this would pull down is let go
    (the most negative one at a time) and the rest solved again. With the centre of mass outside the
    support polygon no balance exists; the forces then lean on the nearest edge.
    """
    n, links = touching.shape
    weight = np.broadcast_to(np.asarray(weight, dtype=float), (n,))
    k = np.ones((n, links)) if stiffness is None else stiffness
    own = np.zeros((n, links)) if local is None else local
    relative = points - centre[:, None, :]
    basis = np.concatenate([np.ones((n, links, 1)), relative], axis=2)  # (N, links, 3)
    target = np.zeros((n, 3))
    target[:, 0] = weight
    active = touching.copy()
    support = np.zeros((n, links))
    for _ in range(links):
        prior = np.where(active, own, 0.0)
        residual = target - np.einsum("nl,nli->ni", prior, basis)
        gram = np.einsum("nl,nli,nlj->nij", active * k, basis, basis)
        coefficients = np.einsum("nij,nj->ni", np.linalg.pinv(gram, hermitian=True), residual)
        support = np.where(active, prior + k * np.einsum("nli,ni->nl", basis, coefficients), 0.0)
        worst = np.argmin(support, axis=1)
        pulled = support[np.arange(n), worst] < -1e-9 * weight
        if not pulled.any():
            break
        active[np.flatnonzero(pulled), worst[pulled]] = False
    support = np.maximum(support, 0.0)
    total = support.sum(axis=1, keepdims=True)
    return np.where(total > 0, support * (weight[:, None] / np.maximum(total, 1e-300)), 0.0)
