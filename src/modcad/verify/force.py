"""Quasi-static loads under gravity on every connector and joint, without a physics engine.

For each connector (a connection of the spanning tree) and each joint, cut
the design there into two sides. If one side has no ground contact, it
hangs from the cut: the cut carries that side's weight and its moment about
the cut. A connector is compared with the module type's connector limits
(pull-off force along the face normal, shear across it, bending moment
across it); a joint with its torque limit (the moment about its axis). When
both sides touch the ground the load is shared in a way statics alone does
not decide, and is not reported; likewise for a cut inside a loop.

The link tree of the whole design is laid out in depth-first order once, so
each side's mass, first moment and contacts are differences of prefix sums:
all cuts of all states at once, in time linear in the size of the design.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import networkx as nx
import numpy as np
from numpy.typing import NDArray

from modcad.configuration.configuration import Configuration
from modcad.configuration.kinematics import Solution

Array = NDArray[np.float64]
GRAVITY = 9.81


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

    cuts: tuple[Cut, ...]
    fraction: Array  # (N, cuts)
    detail: Array  # (N, cuts, 4): force along normal, shear, bending (connectors) or torque (joints), hanging mass


class LoadModel:
    """The design's link tree in depth-first order, and its cuts."""

    def __init__(self, config: Configuration) -> None:
        self.config = config
        types = config.module_types
        self.offset = np.concatenate([[0], np.cumsum([len(t.link_names) for t in types])]).astype(int)
        total = int(self.offset[-1])
        adjacency: list[list[tuple[int, str, Any]]] = [[] for _ in range(total)]
        for m, module_type in enumerate(types):
            for li, link in enumerate(module_type.spec.links):
                if link.parent is not None:
                    parent = int(self.offset[m] + module_type.link_names.index(link.parent))
                    child = int(self.offset[m] + li)
                    joint = f"{config.modules[m]}.{link.joint}" if link.joint else None
                    adjacency[parent].append((child, "joint", (m, li, joint)))
                    adjacency[child].append((parent, "joint", (m, li, joint)))
        kinematics = config.kinematics
        for e in kinematics.tree_edges:
            a = int(self.offset[e.parent] + e.parent_link)
            b = int(self.offset[e.child] + e.child_link)
            adjacency[a].append((b, "connector", e))
            adjacency[b].append((a, "connector", e))
        root = int(self.offset[config.module_index[config.root]])
        order: list[int] = []
        first, last = np.zeros(total, int), np.zeros(total, int)
        via: list[tuple[str, Any] | None] = [None] * total
        stack: list[tuple[int, int, bool]] = [(root, -1, False)]
        seen = np.zeros(total, dtype=bool)
        parent_of = np.full(total, -1)
        while stack:  # iterative DFS: first = entry position, last = exit position
            node, parent, leaving = stack.pop()
            if leaving:
                last[node] = len(order)
                continue
            seen[node] = True
            parent_of[node] = parent
            first[node] = len(order)
            order.append(node)
            stack.append((node, parent, True))
            for other, kind, data in adjacency[node]:
                if not seen[other]:
                    via[other] = (kind, data)
                    stack.append((other, node, False))
        self.order = np.array(order)
        self.position = np.empty(total, dtype=int)
        self.position[self.order] = np.arange(len(order))
        # A cut that is not a bridge of the whole link graph (loops included) lies on a loop.
        graph = nx.Graph()
        graph.add_nodes_from(range(total))
        graph.add_edges_from((a, b) for a, neighbours in enumerate(adjacency) for b, _, _ in neighbours)
        graph.add_edges_from(
            (int(self.offset[e.parent] + e.parent_link), int(self.offset[e.child] + e.child_link)) for e in kinematics.loop_edges
        )
        bridges = {frozenset(edge) for edge in nx.bridges(graph)} if kinematics.loop_edges else None
        cuts: list[Cut] = []
        face_index = {f: i for i, f in enumerate(config.faces)}
        for node in range(total):
            step = via[node]
            if step is None:
                continue
            lo, hi = int(first[node]), int(last[node])
            if bridges is not None and frozenset((node, int(parent_of[node]))) not in bridges:
                continue  # inside a loop: the cut does not split the design
            kind, data = step
            if kind == "connector":
                e = data
                far_module = e.child if self.offset[e.child] <= node < self.offset[e.child + 1] else e.parent
                far_link = node - int(self.offset[far_module])
                module_type = types[far_module]
                face_name = next(
                    f.name
                    for f in module_type.spec.faces
                    if module_type.link_names.index(f.link) == far_link
                    and f"{config.modules[far_module]}.{f.name}" in (e.connection.face_a, e.connection.face_b)
                )
                cuts.append(
                    Cut(
                        "connector",
                        str(e.connection),
                        (config.modules[e.parent], config.modules[e.child]),
                        None,
                        lo,
                        hi,
                        node,
                        face_index[f"{config.modules[far_module]}.{face_name}"],
                        None,
                    )
                )
            else:
                m, li, joint = data
                spec = types[m].spec.links[li]
                cuts.append(
                    Cut(
                        "joint",
                        joint or "",
                        (config.modules[m],),
                        joint,
                        lo,
                        hi,
                        int(self.offset[m] + li),
                        None,
                        np.asarray(spec.axis, dtype=float),
                    )
                )
        self.cuts = tuple(cuts)

    @cached_property
    def _mass(self) -> tuple[Array, Array]:
        masses, coms = [], []
        for module_type in self.config.module_types:
            for link in module_type.spec.links:
                masses.append(link.mass.value)
                coms.append(link.centre_of_mass.value)
        return np.array(masses), np.array(coms)

    def loads(self, solution: Solution, link_contact: NDArray[np.bool_]) -> Loads:
        """Loads of every cut for states whose link poses and per-link ground contact are given.

        ``link_contact`` is (N, links of the design) in the order modules × links.
        """
        config = self.config
        n = solution.link_poses.shape[0]
        poses = np.concatenate(
            [solution.link_poses[:, m, : len(t.link_names)] for m, t in enumerate(config.module_types)], axis=1
        )  # (N, links, 4, 4)
        masses, local_com = self._mass
        com = np.einsum("nlij,lj->nli", poses[..., :3, :3], local_com) + poses[..., :3, 3]
        ordered_mass = masses[self.order]
        ordered_moment = (masses[:, None] * com.transpose(1, 0, 2).reshape(len(masses), -1)).reshape(len(masses), n, 3)[
            self.order
        ]
        ordered_contact = link_contact[:, self.order].astype(np.int64)
        zero = np.zeros((1,))
        mass_sum = np.concatenate([zero, np.cumsum(ordered_mass)])
        moment_sum = np.concatenate([np.zeros((1, n, 3)), np.cumsum(ordered_moment, axis=0)], axis=0)
        contact_sum = np.concatenate([np.zeros((n, 1), dtype=np.int64), np.cumsum(ordered_contact, axis=1)], axis=1)
        total_mass, total_moment = mass_sum[-1], moment_sum[-1]
        t = self._cut_arrays
        # All cuts at once: the side away from the root ("far") and the rest ("near").
        far_mass = mass_sum[t["last"]] - mass_sum[t["first"]]  # (C,)
        far_moment = (moment_sum[t["last"]] - moment_sum[t["first"]]).transpose(1, 0, 2)  # (N, C, 3)
        far_contacts = contact_sum[:, t["last"]] - contact_sum[:, t["first"]]  # (N, C)
        far_touch = far_contacts > 0
        near_touch = (contact_sum[:, -1:] - far_contacts) > 0
        hanging_far = ~far_touch & near_touch
        hanging_near = far_touch & ~near_touch
        mass = np.where(hanging_far, far_mass[None], np.where(hanging_near, total_mass - far_mass[None], 0.0))
        first_moment = np.where(hanging_far[..., None], far_moment, total_moment[:, None, :] - far_moment)
        side_com = first_moment / np.maximum(mass, 1e-12)[..., None]
        weight = mass * GRAVITY  # (N, C)
        # Where each cut is and which way it points: the far face's normal, or the joint's axis.
        connector = t["connector"]
        frames = np.where(
            connector[None, :, None, None],
            solution.face_poses[:, t["face"]],
            poses[:, t["link"]],
        )
        origin = frames[..., :3, 3]
        normal = np.where(connector[None, :, None], frames[..., :3, 2], np.einsum("ncij,cj->nci", frames[..., :3, :3], t["axis"]))
        lever = side_com - origin
        # Gravity on the hanging side, (0, 0, −w), about the cut: moment = lever × (0, 0, −w).
        moment = np.stack([-weight * lever[..., 1], weight * lever[..., 0], np.zeros_like(weight)], axis=-1)
        along_normal = normal[..., 2] * weight  # the support force (0, 0, w) along the normal
        pull = np.where(hanging_far, along_normal, -along_normal)
        shear = np.sqrt(np.maximum(weight**2 - along_normal**2, 0.0))
        moment_along = np.einsum("nci,nci->nc", moment, normal)
        bending = np.linalg.norm(moment - moment_along[..., None] * normal, axis=-1)
        torque = np.abs(moment_along)
        limits = self._limits
        connector_fraction = np.maximum.reduce(
            [np.maximum(pull, 0.0) / limits["normal"], shear / limits["shear"], bending / limits["bending"]]
        )
        fraction = np.where(connector[None], connector_fraction, torque / t["torque_limit"][None])
        detail = np.where(
            connector[None, :, None],
            np.stack([pull, shear, bending, mass], axis=-1),
            np.stack([torque, np.zeros_like(torque), np.zeros_like(torque), mass], axis=-1),
        )
        return Loads(self.cuts, fraction, detail)

    @cached_property
    def _cut_arrays(self) -> dict[str, NDArray]:  # type: ignore[type-arg]
        cuts = self.cuts
        limits = self._limits
        return {
            "first": np.array([c.first for c in cuts], dtype=int),
            "last": np.array([c.last for c in cuts], dtype=int),
            "connector": np.array([c.kind == "connector" for c in cuts], dtype=bool),
            "face": np.array([c.face if c.face is not None else 0 for c in cuts], dtype=int),
            "link": np.array([c.link for c in cuts], dtype=int),
            "axis": np.array([c.axis if c.axis is not None else (0.0, 0.0, 1.0) for c in cuts], dtype=float),
            "torque_limit": np.array([limits[c.joint] if c.joint else np.inf for c in cuts], dtype=float),
        }

    @cached_property
    def _limits(self) -> dict[str, float]:
        config = self.config
        out = {
            "normal": min(t.spec.connector.normal_force.value for t in config.module_types),
            "shear": min(t.spec.connector.shear_force.value for t in config.module_types),
            "bending": min(t.spec.connector.bending_moment.value for t in config.module_types),
        }
        for joint in config.joint_index:
            module = joint.rpartition(".")[0]
            module_type = config.module_type_of(module)
            out[joint] = float(module_type.max_torques[module_type.joint_names.index(joint.rpartition(".")[2])])
        return out
