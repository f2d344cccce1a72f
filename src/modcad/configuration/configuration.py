"""Configurations: named parts joined at faces, and :func:`compose`.

A configuration is immutable. The smallest one is a single module
(:func:`module_configuration`); every other is built by :func:`compose` from
parts (named instances of other configurations) and connections between
their faces. Composition checks the whole request first and either returns a
new configuration or raises one :class:`~modcad.errors.CompositionError`
naming the culprit and the valid choices.

Naming: inside a composed configuration a module is ``<instance>.<path in
the part>``; a part that is itself a single module is just ``<instance>``.
Faces are ``<module path>.<face>``, joints ``<module path>.<joint>``.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from modcad import naming
from modcad.collector import collector_paused
from modcad.configuration.connection import Connection, ConnectionLike, as_connection
from modcad.configuration.tables import DesignTables, FaceTable
from modcad.configuration.union_find import join_in_order
from modcad.errors import (
    CompositionError,
    ConnectorError,
    DisconnectedError,
    DuplicateNameError,
    FaceInUseError,
    OffsetError,
    SelfConnectionError,
    UnknownFaceError,
    UnknownJointError,
    UnknownModuleError,
    UnknownPartError,
    choices,
)
from modcad.modules.module_type import Connector, ModuleType, joinable
from modcad.naming import rename_into

if TYPE_CHECKING:
    from modcad.behavior.catalog import BehaviorCatalog
    from modcad.behavior.nodes import Named
    from modcad.configuration.kinematics import Kinematics

IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def split_face(face_path: str) -> tuple[str, str]:
    """``'a.b.front'`` → ``('a.b', 'front')``."""
    return naming.split(face_path)


@dataclass(frozen=True, eq=False)
class Configuration:
    """A robot design: parts, connections, a default state and behaviors (text for now).

    Use :func:`module_configuration` and :func:`compose` to make one; the
    constructor does not validate.
    """

    name: str
    description: str = ""
    module_type: ModuleType | None = None
    parts: tuple[tuple[str, Configuration], ...] = ()
    own_connections: tuple[Connection, ...] = ()
    own_state: Mapping[str, float] = field(default_factory=dict)
    behaviors: Mapping[str, str] = field(default_factory=dict)
    root_module: str | None = None
    source: str | None = None
    rest_face: str | None = None  # the face that lies on the ground when the design is placed (None: root upright)
    own_offsets: Mapping[str, float] = field(default_factory=dict)  # face path -> offset (deg) of a part's connection
    own_rejoins: Mapping[str, str] = field(default_factory=dict)  # a part's connection's face -> the face it uses here

    def __repr__(self) -> str:
        return f"Configuration({self.name!r}, modules={self.module_count}, order={self.order})"

    # --- structure -----------------------------------------------------
    @property
    def is_module(self) -> bool:
        """True for the order-0 configuration: one module and nothing else."""
        return self.module_type is not None

    @cached_property
    def order(self) -> int:
        """0 for a module, else 1 + the largest order of the parts."""
        if self.is_module:
            return 0
        return 1 + max(part.order for _, part in self.parts)

    @cached_property
    def part_names(self) -> tuple[str, ...]:
        return tuple(name for name, _ in self.parts)

    def part(self, name: str) -> Configuration:
        for part_name, part in self.parts:
            if part_name == name:
                return part
        raise UnknownPartError(f"'{self.name}' has no part '{name}'; parts are {choices(self.part_names)}")

    @cached_property
    def part_name_set(self) -> frozenset[str]:
        """:attr:`part_names` as a set, for membership tests on big designs."""
        return frozenset(self.part_names)

    @cached_property
    def modules(self) -> tuple[str, ...]:
        """Every module's path, in a fixed order (the order of the state vector)."""
        if self.is_module:
            return (self.name,)
        return tuple(rename_into(instance, part, path) for instance, part in self.parts for path in part.modules)

    @cached_property
    def module_types(self) -> tuple[ModuleType, ...]:
        if self.module_type is not None:
            return (self.module_type,)
        return tuple(t for _, part in self.parts for t in part.module_types)

    @cached_property
    def module_index(self) -> dict[str, int]:
        return {path: i for i, path in enumerate(self.modules)}

    def module_type_of(self, module: str) -> ModuleType:
        return self.module_types[self.module_index[module]]

    @property
    def module_count(self) -> int:
        return len(self.modules)

    @cached_property
    def joints(self) -> tuple[str, ...]:
        """Every joint as ``<module path>.<joint>``: modules in order, joints in type order."""
        return tuple(f"{m}.{j}" for m, t in zip(self.modules, self.module_types) for j in t.joint_names)

    @cached_property
    def joint_index(self) -> dict[str, int]:
        return {name: i for i, name in enumerate(self.joints)}

    @property
    def joint_count(self) -> int:
        return len(self.joints)

    @cached_property
    def joint_slices(self) -> tuple[slice, ...]:
        """The slice of the state vector that holds each module's joints."""
        out, start = [], 0
        for t in self.module_types:
            out.append(slice(start, start + t.joint_count))
            start += t.joint_count
        return tuple(out)

    @cached_property
    def connections(self) -> tuple[Connection, ...]:
        """All connections, the parts' included, in full paths (parts first)."""
        inner = tuple(
            Connection(rename_into(instance, part, c.face_a), rename_into(instance, part, c.face_b), c.offset_deg)
            for instance, part in self.parts
            for c in part.connections
        )
        if self.own_offsets:  # joined differently here than in the part: same faces, another turn
            offsets = self.own_offsets
            inner = tuple(replace(c, offset_deg=offsets.get(c.face_a, offsets.get(c.face_b, c.offset_deg))) for c in inner)
        if self.own_rejoins:  # joined at another face of the same module here than in the part
            moved = self.own_rejoins
            inner = tuple(Connection(moved.get(c.face_a, c.face_a), moved.get(c.face_b, c.face_b), c.offset_deg) for c in inner)
        return inner + self.own_connections

    @cached_property
    def faces(self) -> tuple[str, ...]:
        return tuple(f"{m}.{f}" for m, t in zip(self.modules, self.module_types) for f in t.face_names)

    @cached_property
    def face_table(self) -> FaceTable:
        """Every face's row, module and type data, for looking faces up at once (see :class:`FaceTable`)."""
        return FaceTable.of(self)

    @cached_property
    def connection_faces(self) -> NDArray[np.int64]:
        """The face rows (:attr:`face_table`) of each connection's two faces, (connections, 2)."""
        return self.face_table.connection_faces(self, self.connections)

    @cached_property
    def used_faces(self) -> dict[str, Connection]:
        """Face path → the connection that uses it."""
        out: dict[str, Connection] = {}
        for c in self.connections:
            out[c.face_a] = c
            out[c.face_b] = c
        return out

    @cached_property
    def inner_used_faces(self) -> dict[str, Connection]:
        """Faces already joined inside the parts (renamed into this configuration)."""
        out: dict[str, Connection] = {}
        for instance, part in self.parts:
            for face, connection in part.used_faces.items():
                out[rename_into(instance, part, face)] = connection
        return out

    @cached_property
    def rejoined_inner_faces(self) -> dict[str, Connection]:
        """:attr:`inner_used_faces` as joined here: a face a ``rejoin`` moves is listed where it moved to."""
        moved = self.own_rejoins
        return {moved.get(f, f): c for f, c in self.inner_used_faces.items()}

    @cached_property
    def first_use(self) -> dict[str, Connection]:
        """Face path → the first of this configuration's own connections that uses it."""
        out: dict[str, Connection] = {}
        for c in self.own_connections:
            out.setdefault(c.face_a, c)
            out.setdefault(c.face_b, c)
        return out

    @cached_property
    def free_faces(self) -> tuple[str, ...]:
        return tuple(f for f in self.faces if f not in self.used_faces)

    @cached_property
    def root(self) -> str:
        """The module kept upright when the design is placed."""
        if self.root_module is not None:
            return self.root_module
        if self.is_module:
            return self.name
        instance, part = self.parts[0]
        return rename_into(instance, part, part.root)

    @cached_property
    def rest(self) -> str | None:
        """The face that lies flat on the ground when the design is placed, or None (the root stands upright).

        A design's own ``rest``; a design that names neither a root nor a rest takes its first part's,
        unless the design joins something to that face (it then stands on its root, upright).
        """
        if self.rest_face is not None or self.is_module or self.root_module is not None:
            return self.rest_face
        instance, part = self.parts[0]
        if part.rest is None:
            return None
        face = rename_into(instance, part, part.rest)
        return None if any(face in (c.face_a, c.face_b) for c in self.own_connections) else face

    @cached_property
    def default_state(self) -> NDArray[np.float64]:
        """Joint angles (radians) of the default state, in :attr:`joints` order."""
        values = np.zeros(self.joint_count)
        for joint, value in self.state_mapping.items():
            values[self.joint_index[joint]] = value
        values.setflags(write=False)
        return values

    @cached_property
    def state_mapping(self) -> dict[str, float]:
        """Non-zero default joint angles, the parts' renamed, overridden by our own."""
        out: dict[str, float] = {}
        for instance, part in self.parts:
            for joint, value in part.state_mapping.items():
                out[rename_into(instance, part, joint)] = value
        out.update(self.own_state)
        return out

    def state(self, values: Mapping[str, float] | None = None) -> NDArray[np.float64]:
        """The default state with some joints (radians) changed; unknown joints are an error."""
        out = np.array(self.default_state)
        for joint, value in (values or {}).items():
            out[self.resolve_joint(joint)] = value
        return out

    def resolve_joint(self, joint: str) -> int:
        """Index of a joint path in the state vector, or a clear error."""
        if joint in self.joint_index:
            return self.joint_index[joint]
        module, name = naming.split(joint)
        if module in self.module_index:
            names = self.module_type_of(module).joint_names
            raise UnknownJointError(f"module '{module}' has no joint '{name}'; joints are {choices(names)}")
        raise UnknownModuleError(f"'{self.name}' has no module '{module}' (joint '{joint}'); modules are {choices(self.modules)}")

    def resolve_face(self, face_path: str) -> tuple[str, str]:
        """``(module path, face)`` of a face path, or a clear error."""
        if face_path in self.face_table.index:  # a face of the design (never a module path too)
            return split_face(face_path)
        if face_path in self.module_index:
            names = self.module_type_of(face_path).face_names
            raise UnknownFaceError(f"'{face_path}' is a module, not a face: name one of its faces; faces are {choices(names)}")
        module, face = split_face(face_path)
        if module not in self.module_index:
            raise UnknownModuleError(
                f"'{self.name}' has no module '{module}' (face '{face_path}'); modules are {choices(self.modules)}"
            )
        names = self.module_type_of(module).face_names
        if face not in names:
            raise UnknownFaceError(f"module '{module}' has no face '{face}'; faces are {choices(names)}")
        return module, face

    def connector_of(self, face_path: str) -> Connector:
        """The connector type a face carries."""
        table = self.face_table
        return table.connectors[table.kind[table.row(self, face_path)]]

    def join_offsets(self, face_a: str, face_b: str) -> tuple[int, ...]:
        """The offsets (degrees) at which two faces can join, or an error naming both faces and their
        connector types when their connectors do not join at all."""
        a, b = self.connector_of(face_a), self.connector_of(face_b)
        if not a.joins(b):
            raise ConnectorError(
                f"face '{face_a}' ({a.name} connector of {self.module_type_of(split_face(face_a)[0]).name}) cannot join "
                f"face '{face_b}' ({b.name} connector of {self.module_type_of(split_face(face_b)[0]).name}): "
                f"{a.name} joins {_joinable_text(a, b)}; {b.name} joins {_joinable_text(b, a)}"
            )
        allowed = a.offsets_with(b)
        if not allowed:
            raise ConnectorError(
                f"faces '{face_a}' ({a.name}) and '{face_b}' ({b.name}) have no offset in common: "
                f"{a.name} allows {', '.join(map(str, a.offsets_deg))} degrees, {b.name} {', '.join(map(str, b.offsets_deg))}"
            )
        return allowed

    @cached_property
    def mass(self) -> float:
        return float(sum(t.mass for t in self.module_types))

    # --- behaviors -----------------------------------------------------
    @cached_property
    def behavior_catalog(self) -> BehaviorCatalog:
        """Own and inherited behaviors, parsed (see :mod:`modcad.behavior.catalog`)."""
        from modcad.behavior.catalog import BehaviorCatalog

        return BehaviorCatalog(self)

    def with_behaviors(self, behaviors: Mapping[str, str]) -> Configuration:
        """The same design with these own behaviors (text) instead; parsed when first used."""
        return replace(self, behaviors=dict(behaviors))

    def behavior(self, name: str) -> Named:
        """A behavior by name (own, or a part's as ``<instance>.<name>``)."""
        return self.behavior_catalog.get(name)

    @cached_property
    def tables(self) -> DesignTables:
        """Joint limits, speeds and torques, link masses, connector limits: once per design."""
        return DesignTables.of(self)

    # --- kinematics ----------------------------------------------------
    @cached_property
    def kinematics(self) -> Kinematics:
        """The spanning tree and batched kinematics of this configuration."""
        from modcad.configuration.kinematics import Kinematics

        return Kinematics(self)

    def forward_kinematics(
        self, state: NDArray[np.float64] | None = None, *, placement: str = "ground"
    ) -> dict[str, NDArray[np.float64]]:
        """Module body frames in the world: ``{module path: 4×4}``, or ``N×4×4`` for ``N`` states.

        ``placement="ground"`` puts the lowest point at z = 0 with the root
        upright and centred at x = y = 0; ``"root"`` keeps the root's body frame
        at the world origin.
        """
        states, batched = self._states(state)
        poses = self.kinematics.module_poses(states, placement=placement)
        return {m: (poses[:, i] if batched else poses[0, i]) for i, m in enumerate(self.modules)}

    def face_frames(
        self, state: NDArray[np.float64] | None = None, *, placement: str = "ground"
    ) -> dict[str, NDArray[np.float64]]:
        """Every face frame in the world: ``{face path: 4×4}`` (``N×4×4`` when batched)."""
        states, batched = self._states(state)
        frames = self.kinematics.face_poses(states, placement=placement)
        return {f: (frames[:, i] if batched else frames[0, i]) for i, f in enumerate(self.faces)}

    def _states(self, state: NDArray[np.float64] | None) -> tuple[NDArray[np.float64], bool]:
        values = self.default_state if state is None else np.asarray(state, dtype=float)
        if values.shape[-1] != self.joint_count or values.ndim not in (1, 2):
            raise CompositionError(
                f"a state of '{self.name}' has {self.joint_count} joint angles (shape ({self.joint_count},) "
                f"or (N, {self.joint_count})); got shape {values.shape}"
            )
        return np.atleast_2d(values), values.ndim == 2


def module_configuration(module_type: ModuleType, name: str = "module", description: str = "") -> Configuration:
    """The order-0 configuration: a single module of ``module_type``."""
    if not IDENTIFIER.match(name):
        raise DuplicateNameError(f"'{name}' is not a valid name: use letters, digits and '_', not starting with a digit")
    return Configuration(name=name, description=description, module_type=module_type)


@collector_paused()  # a large design makes many lasting objects at once
def compose(
    parts: Mapping[str, Configuration] | Sequence[tuple[str, Configuration]],
    connections: Sequence[ConnectionLike],
    *,
    name: str = "composed",
    description: str = "",
    root: str | None = None,
    state: Mapping[str, float] | None = None,
    behaviors: Mapping[str, str] | None = None,
    source: str | None = None,
    rest: str | None = None,
    offsets: Mapping[str, float] | None = None,
    rejoins: Mapping[str, str] | None = None,
) -> Configuration:
    """Join ``parts`` at their faces into a new configuration.

    Checks everything first: instance names (identifiers, unique), every face
    of every connection (known part, module and face; not already used; not
    on the same part as the other face), offsets the connector allows, that
    all parts end up connected, the root, the rest face, the offsets given for connections inside
    parts (by either face of the connection) and the state's joints. Raises a
    :class:`~modcad.errors.CompositionError` subclass naming the culprit and
    the valid choices; nothing is changed.
    """
    pairs = list(parts.items()) if isinstance(parts, Mapping) else list(parts)
    if not pairs:
        raise CompositionError(f"'{name}' needs at least one part")
    seen_names: set[str] = set()
    for instance, _ in pairs:
        if not IDENTIFIER.match(instance):
            raise DuplicateNameError(
                f"part name '{instance}' is not an identifier: use letters, digits and '_', not starting with a digit"
            )
        if instance in seen_names:
            raise DuplicateNameError(f"two parts are named '{instance}'; instance names must be unique")
        seen_names.add(instance)
    if rest is not None and not isinstance(rest, str):
        raise CompositionError(
            f"rest: expected the path of the face that lies on the ground (e.g. base.back), got {rest!r}", ("rest",)
        )
    if offsets is not None and not (
        isinstance(offsets, Mapping)
        and all(isinstance(f, str) and isinstance(o, int | float) and not isinstance(o, bool) for f, o in offsets.items())
    ):
        raise CompositionError(
            f"offsets: expected a mapping {{face path: offset in degrees}} (e.g. {{b.palm.m1.left: 90}}), got {offsets!r}",
            ("offsets",),
        )

    candidate = Configuration(
        name=name,
        description=description,
        parts=tuple(pairs),
        own_connections=tuple(as_connection(c) for c in connections),
        own_state=dict(state or {}),
        behaviors=dict(behaviors or {}),
        root_module=root,
        source=source,
        rest_face=rest,
        own_offsets=dict(offsets or {}),
        own_rejoins=dict(rejoins or {}),
    )
    for face_path, offset in candidate.own_offsets.items():
        with _located("offsets", face_path):
            _check_offset_override(candidate, face_path, offset)
    for face_path, new_face in candidate.own_rejoins.items():
        with _located("rejoin", face_path):
            _check_rejoin(candidate, face_path, new_face)
    faces = _own_faces(candidate)
    if faces is None or not _all_connections_pass(candidate, faces):
        # One is wrong (or it is a case the check at once is too strict about): one by one, in order,
        # which names the first culprit.
        for index, connection in enumerate(candidate.own_connections):
            with _located("connections", index):
                _check_connection(candidate, connection)
        faces = candidate.face_table.connection_faces(candidate, candidate.own_connections)
    _check_connected(candidate, faces)
    if root is not None and root not in candidate.module_index:
        raise UnknownModuleError(
            f"root '{root}' is not a module of '{name}'; modules are {choices(candidate.modules)}", ("root",)
        )
    if rest is not None:
        with _located("rest"):
            candidate.resolve_face(rest)
            joined = next((c for c in candidate.connections if rest in (c.face_a, c.face_b)), None)
            if joined is not None:
                module = split_face(rest)[0]
                used = {f for c in candidate.connections for f in (c.face_a, c.face_b)}
                free = [f"{module}.{f}" for f in candidate.module_type_of(module).face_names if f"{module}.{f}" not in used]
                raise CompositionError(
                    f"rest face '{rest}' is joined ({joined}): a design lies on a free face; "
                    f"free faces of {module} are {choices(free)}"
                )
    for joint, value in candidate.own_state.items():
        with _located("state", joint):
            candidate.resolve_joint(joint)
            if not np.isfinite(value):
                raise CompositionError(f"state of '{joint}' must be a finite angle, not {value}")
    return candidate


@contextmanager
def _located(*field: str | int) -> Iterator[None]:
    """Attach the request field to a composition error raised inside."""
    try:
        yield
    except CompositionError as exc:
        if not exc.field:
            exc.field = field
        raise


def _part_of(config: Configuration, face_path: str) -> str:
    instance = face_path.split(".", 1)[0]
    if instance not in config.part_name_set:
        raise UnknownPartError(
            f"connection face '{face_path}': '{config.name}' has no part '{instance}'; parts are {choices(config.part_names)}"
        )
    return instance


def _check_connection(config: Configuration, connection: Connection) -> None:
    """One requested connection: known faces on two different parts, free, allowed offset."""
    part_a, part_b = _part_of(config, connection.face_a), _part_of(config, connection.face_b)
    for face_path in (connection.face_a, connection.face_b):
        config.resolve_face(face_path)
    if part_a == part_b:
        raise SelfConnectionError(
            f"connection {connection.face_a} : {connection.face_b} joins part '{part_a}' to itself; "
            "connect faces of two different parts"
        )
    inner_used = config.rejoined_inner_faces
    for face_path, part in ((connection.face_a, part_a), (connection.face_b, part_b)):
        if face_path in inner_used:
            free = [f for f in config.faces if f.startswith(part + ".") and f not in config.used_faces]
            raise FaceInUseError(
                f"face '{face_path}' is already joined inside part '{part}' by {inner_used[face_path]}; "
                f"free faces of '{part}' are {choices(free)}"
            )
        first = config.first_use[face_path]
        if first is not connection:
            raise FaceInUseError(f"face '{face_path}' is used by two connections: {first} and {connection}")
    allowed = config.join_offsets(connection.face_a, connection.face_b)
    if not _offset_in(connection.offset_deg, allowed):
        raise OffsetError(
            f"connection {connection.face_a} : {connection.face_b}: offset {connection.offset_deg:g} deg "
            f"is not allowed; offsets are {', '.join(str(o) for o in allowed)}"
        )


def _own_faces(config: Configuration) -> NDArray[np.int64] | None:
    """:meth:`FaceTable.connection_faces` of the own connections, or None (not an error) if one names no face."""
    rows = config.face_table.face_rows(config.own_connections)
    return None if -1 in rows else rows


def _all_connections_pass(config: Configuration, faces: NDArray[np.int64]) -> bool:
    """Whether every own connection passes :func:`_check_connection`, decided for all of them at once
    from their face rows ``faces`` (:func:`_own_faces`).

    True only when each would: its faces are on two different parts, neither joined inside a part nor
    used by another connection, and their connectors join at its offset. False hands the connections
    to :func:`_check_connection` one by one, which names the first culprit (or, in the odd case this
    is too strict about, passes them all).
    """
    own = config.own_connections
    offsets = [c.offset_deg for c in own]
    if not all(isinstance(o, int | float) for o in offsets):
        return False
    table = config.face_table
    parts = _module_parts(config)[table.module[faces]]
    if (parts[:, 0] == parts[:, 1]).any() or (np.bincount(faces.reshape(-1)) > 1).any():
        return False  # a part joined to itself, or a face used twice
    inner = config.rejoined_inner_faces
    if inner and any(face in inner for c in own for face in (c.face_a, c.face_b)):
        return False
    # The connectors decide the offsets: once per pair of face kinds, then once per distinct offset.
    pairs, which = table.pairs(faces)
    allowed = []
    for a, b in pairs:
        connector, other = table.connectors[a], table.connectors[b]
        allowed.append(connector.offsets_with(other) if connector.joins(other) else ())
    return all(_offset_in(offset, allowed[pair]) for offset, pair in set(zip(offsets, which.tolist())))


def _module_parts(config: Configuration) -> NDArray[np.int64]:
    """The part (its index in :attr:`Configuration.parts`) each module lies in."""
    counts = [part.module_count for _, part in config.parts]
    return np.repeat(np.arange(len(counts), dtype=np.int64), counts)


def _offset_in(offset: float, allowed: Sequence[int]) -> bool:
    return any(min(d := abs(offset - o) % 360.0, 360.0 - d) < 1e-9 for o in allowed)


def _joinable_text(connector: Connector, other: Connector) -> str:
    return ", ".join(joinable(connector, other)) or "nothing"


def _joined_inside_a_part(config: Configuration, face_path: str, field_name: str, what: str) -> dict[str, Connection]:
    """The faces joined inside parts, after checking that ``face_path`` is one of them (for ``field_name``)."""
    config.resolve_face(face_path)
    inner = config.inner_used_faces
    if face_path not in inner:
        joined = sorted(inner)
        raise UnknownFaceError(
            f"{field_name}: face '{face_path}' is not joined inside a part, so it has no connection {what}; "
            f"faces joined inside parts are {', '.join(joined[:12])}{' …' if len(joined) > 12 else ''}"
        )
    return inner


def _check_offset_override(config: Configuration, face_path: str, offset: float) -> None:
    """An offset given for a connection inside a part: a face joined there, an offset its connector allows."""
    _joined_inside_a_part(config, face_path, "offsets", "to turn")
    moved = config.own_rejoins  # offsets name faces as the part has them; the connection may be rejoined here
    here = moved.get(face_path, face_path)
    connection = next(c for c in config.connections if here in (c.face_a, c.face_b))
    before = {new: old for old, new in moved.items()}
    others = [before.get(f, f) for f in (connection.face_a, connection.face_b) if f != here]
    if others and others[0] in config.own_offsets and others[0] != face_path:
        raise OffsetError(f"offsets: connection {connection} is given two offsets, by {face_path} and by {others[0]}")
    allowed = config.join_offsets(connection.face_a, connection.face_b)
    if not _offset_in(offset, allowed):
        raise OffsetError(
            f"offsets: {face_path}: offset {offset:g} deg is not allowed; offsets are {', '.join(str(o) for o in allowed)}"
        )


def _check_rejoin(config: Configuration, face_path: str, new_face: str) -> None:
    """A connection inside a part joined here at ``new_face`` instead of ``face_path``: a free face of the
    same module whose connector joins the other side at the connection's offset."""
    _joined_inside_a_part(config, face_path, "rejoin", "to move")
    module = split_face(face_path)[0]
    if not isinstance(new_face, str) or split_face(new_face)[0] != module:
        faces = [f"{module}.{f}" for f in config.module_type_of(module).face_names]
        raise UnknownFaceError(f"rejoin: {face_path} moves to a face of the same module: one of {choices(faces)}")
    config.resolve_face(new_face)
    # Joined here, after every move, the new face must be used by the moved connection alone.
    users = [c for c in config.connections if new_face in (c.face_a, c.face_b)]
    if new_face == face_path or len(users) != 1:
        free = [f for f in config.free_faces if naming.owner(f) == module]
        raise FaceInUseError(f"rejoin: face '{new_face}' is already joined; free faces of {module} are {choices(free)}")
    connection = users[0]
    allowed = config.join_offsets(connection.face_a, connection.face_b)
    if not _offset_in(connection.offset_deg, allowed):
        raise OffsetError(
            f"rejoin: {face_path} → {new_face}: the connection's offset {connection.offset_deg:g} deg is not allowed "
            f"there; offsets are {', '.join(map(str, allowed))} (give one in offsets:)"
        )


def _check_connected(config: Configuration, faces: NDArray[np.int64]) -> None:
    """That the own connections (checked already; ``faces``, their face rows) join every part to the first."""
    parts = _module_parts(config)[config.face_table.module[faces]].reshape(-1, 2)
    _, group = join_in_order(len(config.parts), parts.tolist())
    loose = [p for p, g in zip(config.part_names, group, strict=True) if g != group[0]]
    if loose:
        raise DisconnectedError(
            f"parts {', '.join(loose)} of '{config.name}' are not connected to part '{config.part_names[0]}'; "
            "add a connection that joins them"
        )
