"""The per-design tables every check and executor reads, computed once per configuration.

A configuration's joints, links, faces and connections each get the module types' numbers in flat
arrays (joint order is :attr:`Configuration.joints`, link order module by module, link by link, face
order :attr:`Configuration.faces`, connection order :attr:`Configuration.connections`).
:attr:`Configuration.tables` and :attr:`Configuration.face_table` own them; nothing else
concatenates the module types' data again. The numbers are worked out once per distinct module
type and then laid out module by module with one gather, so a design of ten thousand modules of
one type costs little more than one module.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from modcad.configuration.configuration import Configuration
    from modcad.configuration.connection import Connection
    from modcad.modules.module_type import Connector, ModuleType

Array = NDArray[np.float64]


def distinct_types(types: Sequence[ModuleType]) -> tuple[tuple[ModuleType, ...], NDArray[np.int64]]:
    """The distinct module types in the order they first appear, and each module's position among them."""
    position: dict[ModuleType, int] = {}
    numbers = [position.setdefault(t, len(position)) for t in types]
    return tuple(position), np.array(numbers, dtype=np.int64)


def module_by_module(numbers: NDArray[np.int64], counts: Sequence[int] | NDArray[np.int64]) -> NDArray[np.int64]:
    """Where each module's rows are in a table of the distinct types' rows, module after module.

    ``counts[k]`` rows belong to distinct type ``k``, stacked in type order; ``numbers`` says which
    type each module has (:func:`distinct_types`). Indexing the stacked rows with the result gives
    every module's rows in turn, as one list made module by module would.
    """
    counts_array = np.asarray(counts, dtype=np.int64).reshape(-1)
    type_start = np.cumsum(counts_array) - counts_array
    per_module = counts_array[numbers]
    module_start = np.cumsum(per_module) - per_module
    return np.repeat(type_start[numbers] - module_start, per_module) + np.arange(int(per_module.sum()), dtype=np.int64)


@dataclass(frozen=True)
class FaceTable:
    """Every face of a configuration, in :attr:`Configuration.faces` order: its module and its type's data.

    ``kind`` numbers the faces of the distinct module types (the first type's faces in its order,
    then the next type's): two faces of one kind are the same face of the same type, so whatever
    follows from the type alone (connector, link, frame) is kept once per kind.
    """

    index: dict[str, int]  # face path → row
    module: NDArray[np.int64]  # (F,) the module it is on
    kind: NDArray[np.int64]  # (F,) the face of a module type it is
    link: NDArray[np.int64]  # (F,) the link that carries it, in its module type's order
    connectors: tuple[Connector, ...]  # per kind
    frames: tuple[Array, ...]  # per kind: the type's face frame (4×4, in the link's frame), the type's own array
    frame_inverses: tuple[Array, ...]  # per kind, the type's own arrays too

    @staticmethod
    def of(config: Configuration) -> FaceTable:
        types, numbers = distinct_types(config.module_types)
        counts = [len(t.face_names) for t in types]
        rows = module_by_module(numbers, counts)
        links = np.array([t.link_names.index(face.link) for t in types for face in t.spec.faces], dtype=np.int64)
        return FaceTable(
            index={face: row for row, face in enumerate(config.faces)},
            module=np.repeat(np.arange(len(numbers), dtype=np.int64), np.asarray(counts, dtype=np.int64)[numbers]),
            kind=rows,
            link=links[rows],
            connectors=tuple(t.face_connectors[name] for t in types for name in t.face_names),
            frames=tuple(t.face_frames[name] for t in types for name in t.face_names),
            frame_inverses=tuple(t.face_frame_inverses[name] for t in types for name in t.face_names),
        )

    def row(self, config: Configuration, face_path: str) -> int:
        """The row of a face path; a path that is not a face of ``config`` raises what
        :meth:`Configuration.resolve_face` says of it."""
        if face_path not in self.index:
            config.resolve_face(face_path)  # raises: not a face of the design
        return self.index[face_path]

    def connection_faces(self, config: Configuration, connections: Sequence[Connection]) -> NDArray[np.int64]:
        """The rows of each connection's two faces, (C, 2); a face that is not one of ``config``'s raises
        what :meth:`Configuration.resolve_face` says of it (the first such, face_a before face_b)."""
        rows = self.face_rows(connections)
        if -1 in rows:
            position = int(np.argmax(rows.reshape(-1) == -1))
            connection = connections[position // 2]
            self.row(config, connection.face_b if position % 2 else connection.face_a)
        return rows

    def face_rows(self, connections: Sequence[Connection]) -> NDArray[np.int64]:
        """The rows of each connection's two faces, (C, 2), −1 for a face (or anything else) that is not
        one of the table's."""
        index = self.index
        out = [index.get(face, -1) if isinstance(face, str) else -1 for c in connections for face in (c.face_a, c.face_b)]
        return np.array(out, dtype=np.int64).reshape(-1, 2)

    def pairs(self, faces: NDArray[np.int64]) -> tuple[list[tuple[int, int]], NDArray[np.int64]]:
        """The distinct (kind, kind) pairs of face pairs ``faces`` (C, 2), and which one each pair is."""
        kinds, count = self.kind[faces].reshape(-1, 2), len(self.connectors)
        keys, which = np.unique(kinds[:, 0] * count + kinds[:, 1], return_inverse=True)
        return [divmod(int(key), count) for key in keys], which.reshape(-1)


@dataclass(frozen=True)
class DesignTables:
    # Joints, in state order.
    joint_lower: Array  # rad (−inf for a continuous joint)
    joint_upper: Array  # rad (+inf)
    max_speed: Array  # rad/s
    max_torque: Array  # N·m
    # Links, module by module (a module's links in its type's order).
    link_start: NDArray[np.int64]  # (modules + 1,): module m's links are rows link_start[m]:link_start[m + 1]
    link_mass: Array  # kg
    link_centre_of_mass: Array  # (links, 3), in the link's frame
    # Connections: the weaker of the two faces' connectors.
    connector_limits: Array  # (connections, 3): pull (normal force), shear force (N), bending moment (N·m)

    @property
    def joint_limits(self) -> Array:
        """(joints, 2): lower and upper limits, radians."""
        return np.stack([self.joint_lower, self.joint_upper], axis=1)

    @property
    def mass(self) -> float:
        return float(self.link_mass.sum())

    def module_link_masses(self, m: int) -> Array:
        return self.link_mass[self.link_start[m] : self.link_start[m + 1]]

    def module_link_centres(self, m: int) -> Array:
        return self.link_centre_of_mass[self.link_start[m] : self.link_start[m + 1]]

    @staticmethod
    def of(config: Configuration) -> DesignTables:
        types, numbers = distinct_types(config.module_types)
        joints = [spec for t in types for spec in t.spec.joints]
        joint_rows = module_by_module(numbers, [len(t.spec.joints) for t in types])
        limits = np.array([j.limits_rad for j in joints], dtype=float).reshape(-1, 2)[joint_rows]
        links = [link for t in types for link in t.spec.links]
        link_counts = np.array([len(t.spec.links) for t in types], dtype=np.int64)
        link_rows = module_by_module(numbers, link_counts)
        # A connection's limits follow from its two faces' connectors alone: once per pair of face kinds.
        face_table = config.face_table
        pairs, which = face_table.pairs(config.connection_faces)
        connectors = face_table.connectors
        per_pair = [connectors[a].limits_with(connectors[b]) for a, b in pairs]
        return DesignTables(
            joint_lower=limits[:, 0].copy(),
            joint_upper=limits[:, 1].copy(),
            max_speed=np.array([j.max_speed_rad_s for j in joints], dtype=float)[joint_rows],
            max_torque=np.array([j.max_torque.value for j in joints], dtype=float)[joint_rows],
            link_start=np.concatenate([[0], np.cumsum(link_counts[numbers])]).astype(np.int64),
            link_mass=np.array([link.mass.value for link in links], dtype=float)[link_rows],
            link_centre_of_mass=np.array([link.centre_of_mass.value for link in links], dtype=float).reshape(-1, 3)[link_rows],
            connector_limits=np.array(per_pair, dtype=float).reshape(-1, 3)[which],
        )
