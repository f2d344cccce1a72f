"""Collision shapes as kinds that own their geometry.

A module type's data gives each link a few convex shapes, each of one kind:
a cylinder about a link axis, a box, a sphere. A kind is a pydantic model
(the discriminated union :data:`ShapeSpec`, keyed by ``kind``) that knows
everything about its own geometry, so nothing else in modcad asks which
kind a shape is:

- for one shape: its size, frame, volume and inertia, a mesh, and its URDF
  and MJCF elements;
- for many shapes of the kind at once (arrays, for the checks): the support
  point and support value along directions, the lowest point, the bounding
  radius, erosion, ground contact candidates, rolling and symmetry.

Every shape has its own frame in its link (``frame``: the shape's axes as
columns): a cylinder's axis is the frame's z. Its dimensions are three
numbers, ``size``, whose meaning is the kind's own (a box: half extents;
a cylinder: radius, half length, 0; a sphere: radius, 0, 0). A new kind is a
new class here, added to :data:`KINDS`.
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Iterator
from typing import Annotated, ClassVar, Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field

from modcad.transforms import rotate_points

Array = NDArray[np.float64]

RIM_POINTS = 12  # ground contact candidates around each end disc of a cylinder
FLAT_DISC = float(np.cos(np.radians(1.0)))  # |axis·z| from which a cylinder stands on an end disc

_AXES = {"x": 0, "y": 1, "z": 2}


class _Shape(BaseModel):
    """What every kind has: a centre in its link's frame, an optional name and look, a source."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    code: ClassVar[int]  # the kind's row code in shape tables (its index in KINDS)
    flat_shaded: ClassVar[bool] = False  # drawn with flat faces (no smooth normals)

    centre: tuple[float, float, float]
    name: str | None = Field(default=None, min_length=1)  # what it is, for messages; default: its link
    look: Literal["part", "shade", "rubber"] = "part"  # drawn in its part's colour, a darker shade, or as rubber
    source: str = Field(min_length=3)

    @classmethod
    def of(cls, **fields: object) -> _Shape:
        """A shape of this kind from its fields (the ``kind`` tag filled in)."""
        return cls.model_validate({"kind": cls.model_fields["kind"].annotation.__args__[0]} | fields)  # type: ignore[union-attr]

    # --- one shape -------------------------------------------------------
    @abstractmethod
    def size(self) -> tuple[float, float, float]:
        """The kind's three numbers (see the module's docstring)."""

    def frame(self) -> Array:
        """The shape's axes in its link's frame (3×3, columns)."""
        return np.eye(3)

    def volume(self) -> float:
        return float(type(self).volumes(np.array([self.size()]))[0])

    def inertia(self, mass: float) -> Array:
        """Inertia (3×3, link axes) about the shape's centre of a solid of ``mass`` kg filling it."""
        frame = self.frame()
        return frame @ type(self).own_inertia(np.array(self.size()), mass) @ frame.T

    def mesh(self, segments: int = 24) -> tuple[Array, list[tuple[int, ...]]]:
        """Vertices in the shape's frame and faces (vertex indices, counter-clockwise seen from outside)."""
        return type(self).mesh_of(np.array(self.size()), segments)

    @abstractmethod
    def urdf_geometry(self) -> tuple[str, dict[str, str]]:
        """The URDF geometry element (tag, attributes); its origin is the shape's centre and frame."""

    @abstractmethod
    def mjcf_geom(self) -> dict[str, str]:
        """MJCF geom attributes (type, size and placement in the link's body)."""

    # --- many shapes of the kind (rows of ``size``), vectorised ------------
    @staticmethod
    @abstractmethod
    def volumes(size: Array) -> Array: ...

    @staticmethod
    @abstractmethod
    def own_inertia(size: Array, mass: float) -> Array:
        """Inertia about the centre in the shape's own frame (3×3) of one shape of ``size`` (3,)."""

    @staticmethod
    @abstractmethod
    def reach(direction: Array, size: Array) -> Array:
        """The support value: how far the shape reaches from its centre along ``direction`` (…, 3),
        given in the shape's frame (not necessarily unit), for sizes (…, 3)."""

    @staticmethod
    @abstractmethod
    def support_point(direction: Array, size: Array) -> Array:
        """The shape's point farthest along ``direction`` (K, 3), in the shape's frame."""

    @staticmethod
    @abstractmethod
    def bounding_radius(size: Array) -> Array:
        """How far any point of the shape is from its centre (K,)."""

    @staticmethod
    @abstractmethod
    def eroded(size: Array, amount: float) -> Array:
        """The size of each shape with ``amount`` taken off its whole surface (never negative)."""

    @staticmethod
    @abstractmethod
    def ground_points(rotation: Array, centre: Array, size: Array) -> Array:
        """Candidate ground contact points (N, K, C, 3) of K shapes posed in N states: rotations
        (N, K, 3, 3) and centres (N, K, 3) in the world; their lowest points among them, exact."""

    @staticmethod
    @abstractmethod
    def outline(size: Array) -> tuple[Array, float]:
        """Points (P, 3) in the shape's frame, and a slack: no point of the shape is farther from any
        origin than the farthest of these points plus the slack."""

    @staticmethod
    def rolling_radius(rotation: Array, size: Array, direction: Array) -> Array:
        """The radius with which each shape (world rotations (K, 3, 3)) rolls about a horizontal
        line through its centre along the unit ``direction`` (3,); 0 where it cannot roll."""
        return np.zeros(rotation.shape[0])

    @staticmethod
    def symmetric_about(size: Array, direction: Array) -> bool:
        """Whether the shape looks the same turned by any angle about the line through its centre
        along ``direction`` (shape frame)."""
        return False

    @staticmethod
    @abstractmethod
    def mesh_of(size: Array, segments: int) -> tuple[Array, list[tuple[int, ...]]]: ...


class Cylinder(_Shape):
    """A solid cylinder about the link's ``axis``, ``radius`` and ``half_length`` in metres."""

    code: ClassVar[int] = 0
    kind: Literal["cylinder"]
    axis: Literal["x", "y", "z"]
    radius: float = Field(gt=0)
    half_length: float = Field(gt=0)

    def size(self) -> tuple[float, float, float]:
        return (self.radius, self.half_length, 0.0)

    def frame(self) -> Array:
        # The shape's z is the link's axis; x and y follow it cyclically (right-handed).
        a = _AXES[self.axis]
        return np.eye(3)[:, [(a + 1) % 3, (a + 2) % 3, a]]

    def urdf_geometry(self) -> tuple[str, dict[str, str]]:
        return "cylinder", {"radius": f"{self.radius:.12g}", "length": f"{2 * self.half_length:.12g}"}

    def mjcf_geom(self) -> dict[str, str]:
        centre, along = np.asarray(self.centre), self.half_length * self.frame()[:, 2]
        ends = np.concatenate([centre - along, centre + along])
        return {"type": "cylinder", "fromto": numbers(ends), "size": f"{self.radius:.10g}"}

    @staticmethod
    def volumes(size: Array) -> Array:
        return np.pi * size[:, 0] ** 2 * 2 * size[:, 1]

    @staticmethod
    def own_inertia(size: Array, mass: float) -> Array:
        r, h = size[0], 2 * size[1]
        across = mass * (3 * r**2 + h**2) / 12
        return np.diag([across, across, mass * r**2 / 2])

    @staticmethod
    def reach(direction: Array, size: Array) -> Array:
        along = np.abs(direction[..., 2])
        across = np.sqrt(direction[..., 0] ** 2 + direction[..., 1] ** 2)
        return along * size[..., 1] + across * size[..., 0]

    @staticmethod
    def support_point(direction: Array, size: Array) -> Array:
        across = direction.copy()
        across[:, 2] = 0.0
        norm = np.linalg.norm(across, axis=1)
        radial = np.where(norm[:, None] > 1e-15, across / np.maximum(norm, 1e-300)[:, None], 0.0)
        out = size[:, 0, None] * radial
        out[:, 2] = np.sign(direction[:, 2]) * size[:, 1]
        return out

    @staticmethod
    def bounding_radius(size: Array) -> Array:
        return np.hypot(size[:, 0], size[:, 1])

    @staticmethod
    def eroded(size: Array, amount: float) -> Array:
        out = np.maximum(size - amount, 0.0)
        out[:, 2] = 0.0
        return out

    @staticmethod
    def ground_points(rotation: Array, centre: Array, size: Array) -> Array:
        n, count = centre.shape[:2]
        up = np.array([0.0, 0.0, 1.0])
        # The exact lowest point of each end disc's rim (the ring points may straddle it).
        down = -rotation[:, :, 2, :]  # world -z in each shape's frame, (N, K, 3)
        down_across = down.copy()
        down_across[..., 2] = 0.0
        norm = np.linalg.norm(down_across, axis=2, keepdims=True)
        low = np.where(norm > 1e-9, down_across / np.maximum(norm, 1e-12), 0.0) * size[None, :, 0, None]
        ends = np.stack([low + size[None, :, 1, None] * up, low - size[None, :, 1, None] * up], axis=2)  # (N, K, 2, 3)
        exact = rotate_points(rotation, ends) + centre[:, :, None, :]
        # A cylinder on its side touches along the line of its two exact lowest points: points around
        # its rims near the bottom are not support (they would widen it by up to √(2·r·tolerance)).
        # Only an end disc lying flat stands on its whole rim.
        flat = np.abs(rotation[:, :, 2, 2]) >= FLAT_DISC
        world = np.repeat(exact, RIM_POINTS, axis=2)  # each end's exact point in place of its rim points ...
        state, shape = np.nonzero(flat)
        if state.size:  # ... but where a disc lies flat, the points around both rims
            angles = np.linspace(0, 2 * np.pi, RIM_POINTS, endpoint=False)
            radius, half = size[shape, 0][:, None, None], size[shape, 1][:, None, None]
            ring = radius * np.stack([np.cos(angles), np.sin(angles), np.zeros(RIM_POINTS)], axis=1)[None]  # (F, R, 3)
            rims = np.concatenate([ring + half * up, ring - half * up], axis=1)  # (F, 2R, 3)
            world[state, shape] = rotate_points(rotation[None, state, shape], rims[None])[0] + centre[state, shape][:, None, :]
        return np.concatenate([world, exact], axis=2).reshape(n, count, 2 * RIM_POINTS + 2, 3)

    @staticmethod
    def outline(size: Array) -> tuple[Array, float]:
        rim = np.linspace(0, 2 * np.pi, 24, endpoint=False)
        ring = size[0] * np.stack([np.cos(rim), np.sin(rim), np.zeros(24)], axis=1)
        ends = np.array([0.0, 0.0, size[1]])
        return np.concatenate([ring + ends, ring - ends]), float(size[0] * (1 - np.cos(np.pi / 24)))

    @staticmethod
    def rolling_radius(rotation: Array, size: Array, direction: Array) -> Array:
        axis = rotation[:, :, 2]  # each cylinder's axis in the world
        aligned = np.abs(np.abs(axis @ direction) - 1.0) <= 1e-6
        return np.where(aligned, size[:, 0], 0.0)

    @staticmethod
    def symmetric_about(size: Array, direction: Array) -> bool:
        return bool(abs(abs(direction[2]) - 1.0) <= 1e-12)

    @staticmethod
    def mesh_of(size: Array, segments: int) -> tuple[Array, list[tuple[int, ...]]]:
        angles = np.linspace(0, 2 * np.pi, segments, endpoint=False)
        ring = size[0] * np.stack([np.cos(angles), np.sin(angles)], axis=1)
        top = np.column_stack([ring, np.full(segments, size[1])])
        bottom = np.column_stack([ring, np.full(segments, -size[1])])
        vertices = np.concatenate([top, bottom])
        faces: list[tuple[int, ...]] = [tuple(range(segments)), tuple(range(2 * segments - 1, segments - 1, -1))]
        faces += [(i, i + segments, (i + 1) % segments + segments, (i + 1) % segments) for i in range(segments)]
        return vertices, faces


class Box(_Shape):
    """A box along its link's axes, ``half_extents`` in metres."""

    code: ClassVar[int] = 1
    flat_shaded: ClassVar[bool] = True
    kind: Literal["box"]
    half_extents: tuple[Annotated[float, Field(gt=0)], Annotated[float, Field(gt=0)], Annotated[float, Field(gt=0)]]

    def size(self) -> tuple[float, float, float]:
        return self.half_extents

    def urdf_geometry(self) -> tuple[str, dict[str, str]]:
        return "box", {"size": " ".join(f"{2 * v:.12g}" for v in self.half_extents)}

    def mjcf_geom(self) -> dict[str, str]:
        return {"type": "box", "pos": numbers(self.centre), "size": numbers(self.half_extents)}

    @staticmethod
    def volumes(size: Array) -> Array:
        return 8 * np.prod(size, axis=1)

    @staticmethod
    def own_inertia(size: Array, mass: float) -> Array:
        a, b, c = (2 * size) ** 2
        return np.diag([mass * (b + c) / 12, mass * (a + c) / 12, mass * (a + b) / 12])

    @staticmethod
    def reach(direction: Array, size: Array) -> Array:
        return np.einsum("...i,...i->...", np.abs(direction), size)

    @staticmethod
    def support_point(direction: Array, size: Array) -> Array:
        return np.sign(direction) * size

    @staticmethod
    def bounding_radius(size: Array) -> Array:
        return np.linalg.norm(size, axis=1)

    @staticmethod
    def eroded(size: Array, amount: float) -> Array:
        return np.maximum(size - amount, 0.0)

    @staticmethod
    def ground_points(rotation: Array, centre: Array, size: Array) -> Array:
        local = _CORNERS[None, :, :] * size[:, None, :]  # (K, 8, 3)
        return rotate_points(rotation, local) + centre[:, :, None, :]

    @staticmethod
    def outline(size: Array) -> tuple[Array, float]:
        return _CORNERS * size, 0.0

    @staticmethod
    def mesh_of(size: Array, segments: int) -> tuple[Array, list[tuple[int, ...]]]:
        faces: list[tuple[int, ...]] = [(1, 3, 2, 0), (6, 7, 5, 4), (4, 5, 1, 0), (3, 7, 6, 2), (2, 6, 4, 0), (5, 7, 3, 1)]
        return _CORNERS * size, faces


class Sphere(_Shape):
    """A solid ball of ``radius`` metres."""

    code: ClassVar[int] = 2
    kind: Literal["sphere"]
    radius: float = Field(gt=0)

    def size(self) -> tuple[float, float, float]:
        return (self.radius, 0.0, 0.0)

    def urdf_geometry(self) -> tuple[str, dict[str, str]]:
        return "sphere", {"radius": f"{self.radius:.12g}"}

    def mjcf_geom(self) -> dict[str, str]:
        return {"type": "sphere", "pos": numbers(self.centre), "size": f"{self.radius:.10g}"}

    @staticmethod
    def volumes(size: Array) -> Array:
        return 4 / 3 * np.pi * size[:, 0] ** 3

    @staticmethod
    def own_inertia(size: Array, mass: float) -> Array:
        return np.eye(3) * 0.4 * mass * size[0] ** 2

    @staticmethod
    def reach(direction: Array, size: Array) -> Array:
        return np.linalg.norm(direction, axis=-1) * size[..., 0]

    @staticmethod
    def support_point(direction: Array, size: Array) -> Array:
        norm = np.linalg.norm(direction, axis=1)
        return np.where(norm[:, None] > 1e-15, direction / np.maximum(norm, 1e-300)[:, None], 0.0) * size[:, :1]

    @staticmethod
    def bounding_radius(size: Array) -> Array:
        return size[:, 0].copy()

    @staticmethod
    def eroded(size: Array, amount: float) -> Array:
        out = np.zeros_like(size)
        out[:, 0] = np.maximum(size[:, 0] - amount, 0.0)
        return out

    @staticmethod
    def ground_points(rotation: Array, centre: Array, size: Array) -> Array:
        lowest = centre.copy()
        lowest[..., 2] -= size[None, :, 0]
        return lowest[:, :, None, :]

    @staticmethod
    def outline(size: Array) -> tuple[Array, float]:
        return np.zeros((1, 3)), float(size[0])  # every point is within the radius of the centre

    @staticmethod
    def rolling_radius(rotation: Array, size: Array, direction: Array) -> Array:
        return size[:, 0].copy()

    @staticmethod
    def symmetric_about(size: Array, direction: Array) -> bool:
        return True

    @staticmethod
    def mesh_of(size: Array, segments: int) -> tuple[Array, list[tuple[int, ...]]]:
        rings = max(segments // 2, 4)
        polar = np.linspace(0, np.pi, rings + 1)[1:-1]
        azimuth = np.linspace(0, 2 * np.pi, segments, endpoint=False)
        p, a = np.meshgrid(polar, azimuth, indexing="ij")
        band = np.stack([np.sin(p) * np.cos(a), np.sin(p) * np.sin(a), np.cos(p)], axis=-1).reshape(-1, 3)
        vertices = size[0] * np.concatenate([[[0.0, 0.0, 1.0]], band, [[0.0, 0.0, -1.0]]])
        last = len(vertices) - 1
        faces: list[tuple[int, ...]] = []
        for j in range(segments):
            k = (j + 1) % segments
            faces.append((0, 1 + j, 1 + k))
            for i in range(rings - 2):
                faces.append((1 + i * segments + j, 1 + (i + 1) * segments + j, 1 + (i + 1) * segments + k, 1 + i * segments + k))
            base = 1 + (rings - 2) * segments
            faces.append((base + j, last, base + k))
        return vertices, faces


ShapeSpec = Annotated[Cylinder | Box | Sphere, Field(discriminator="kind")]
KINDS: tuple[type[_Shape], ...] = (Cylinder, Box, Sphere)  # by code
ShapeKind = type[_Shape]

_CORNERS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)


def by_kind(codes: NDArray[np.int64]) -> Iterator[tuple[ShapeKind, NDArray[np.int64]]]:
    """Each kind present among ``codes`` with the positions that have it."""
    for code in np.unique(codes).tolist():
        yield KINDS[code], np.flatnonzero(codes == code)


def triangles(faces: list[tuple[int, ...]]) -> NDArray[np.int32]:
    """Faces of a mesh split into triangles (fans), for viewers that take only triangles."""
    return np.array([(face[0], face[i], face[i + 1]) for face in faces for i in range(1, len(face) - 1)], dtype=np.int32)


def numbers(values: object, digits: int = 10) -> str:
    """Numbers as the space-separated list URDF and MJCF attributes take."""
    return " ".join(f"{float(v):.{digits}g}" for v in np.asarray(values, dtype=float).ravel())
