"""Module types as validated data.

A module type (SMORES first) is a YAML file: joints, rigid links, faces,
collision shapes, masses and connector limits, each number with its source.
:func:`load_module_type` validates it with pydantic and returns an immutable
:class:`ModuleType` whose link tree is all the kinematics needs, so a second
module type is a new data file.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from functools import cache, cached_property
from importlib import resources
from pathlib import Path
from typing import Literal

import numpy as np
import yaml
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from modcad.errors import ModuleTypeError
from modcad.modules.shape_kinds import ShapeSpec
from modcad.transforms import rigid_inverse

_IDENT = r"^[A-Za-z_][A-Za-z0-9_]*$"
LIBRARY_FILE = Path(__file__).with_name("smores.yaml")


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class Quantity(_Frozen):
    """A number with its unit and where it comes from (or ``estimated: why``)."""

    value: float
    unit: str
    source: str = Field(min_length=3)


class VectorQuantity(_Frozen):
    value: tuple[float, float, float]
    unit: str
    source: str = Field(min_length=3)


class JointSpec(_Frozen):
    """One actuated joint. ``lower``/``upper`` are given for revolute joints only."""

    name: str = Field(pattern=_IDENT)
    kind: Literal["revolute", "continuous"]
    max_speed: Quantity
    max_torque: Quantity
    lower: Quantity | None = None
    upper: Quantity | None = None

    @model_validator(mode="after")
    def _range_matches_kind(self) -> JointSpec:
        _to_rad_s(self.max_speed)
        for bound in (self.lower, self.upper):
            if bound is not None:
                _to_rad(bound)
        if self.kind == "revolute" and (self.lower is None or self.upper is None):
            raise ValueError(f"revolute joint '{self.name}' needs 'lower' and 'upper'")
        if self.kind == "continuous" and (self.lower is not None or self.upper is not None):
            raise ValueError(f"continuous joint '{self.name}' takes no 'lower'/'upper'")
        return self

    @property
    def limits_rad(self) -> tuple[float, float]:
        """Joint range in radians; ``(-inf, inf)`` for a continuous joint."""
        if self.lower is None or self.upper is None:
            return (-np.inf, np.inf)
        return (_to_rad(self.lower), _to_rad(self.upper))

    @property
    def max_speed_rad_s(self) -> float:
        return _to_rad_s(self.max_speed)


class LinkSpec(_Frozen):
    """A rigid part. ``pose = parent · T(origin) · R(axis, angle of joint)``."""

    name: str = Field(pattern=_IDENT)
    parent: str | None = None
    joint: str | None = None
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    axis: tuple[float, float, float] | None = None
    mass: Quantity
    centre_of_mass: VectorQuantity
    shapes: tuple[ShapeSpec, ...] = ()

    @field_validator("axis")
    @classmethod
    def _unit_axis(cls, axis: tuple[float, float, float] | None) -> tuple[float, float, float] | None:
        if axis is not None and abs(float(np.linalg.norm(axis)) - 1.0) > 1e-9:
            raise ValueError("axis must be a unit vector")
        return axis


class FaceSpec(_Frozen):
    """An attachment point: origin on a link, outward normal (face z), face x axis."""

    name: str = Field(pattern=_IDENT)
    link: str
    position: tuple[float, float, float]
    normal: tuple[float, float, float]
    x_axis: tuple[float, float, float]

    @model_validator(mode="after")
    def _orthonormal(self) -> FaceSpec:
        n, x = np.asarray(self.normal), np.asarray(self.x_axis)
        if abs(np.linalg.norm(n) - 1) > 1e-9 or abs(np.linalg.norm(x) - 1) > 1e-9 or abs(n @ x) > 1e-9:
            raise ValueError(f"face '{self.name}': normal and x_axis must be orthogonal unit vectors")
        return self

    def frame(self) -> NDArray[np.float64]:
        """The face frame in its link's frame (4×4)."""
        z = np.asarray(self.normal, dtype=float)
        x = np.asarray(self.x_axis, dtype=float)
        out = np.eye(4)
        out[:3, 0], out[:3, 1], out[:3, 2], out[:3, 3] = x, np.cross(z, x), z, self.position
        return out


class ConnectorSpec(_Frozen):
    offsets_deg: tuple[int, ...]
    normal_force: Quantity
    shear_force: Quantity
    bending_moment: Quantity


class FrictionSpec(_Frozen):
    tyre: Quantity
    body: Quantity


class SimulationSpec(_Frozen):
    """How the physics simulator models the module's servos, each number with its reason."""

    servo_gain: Quantity  # N*m/rad: the position servo's stiffness
    joint_damping: Quantity  # N*m*s/rad
    armature: Quantity  # kg*m^2: the gearbox's reflected inertia

    @model_validator(mode="after")
    def _units(self) -> SimulationSpec:
        for field, unit in (("servo_gain", "N*m/rad"), ("joint_damping", "N*m*s/rad"), ("armature", "kg*m^2")):
            quantity = getattr(self, field)
            if quantity.unit != unit:
                raise ValueError(f"{field} must be in {unit}, not {quantity.unit!r}")
            if quantity.value <= 0:
                raise ValueError(f"{field} must be positive")
        return self

    @property
    def servo_period(self) -> float:
        """The period (s) of a servo swinging its armature alone: 2π √(armature / gain)."""
        return float(2 * np.pi * np.sqrt(self.armature.value / self.servo_gain.value))


class ModuleTypeSpec(_Frozen):
    """The validated content of a module-type file."""

    name: str = Field(pattern=_IDENT)
    description: str = ""
    pitch: Quantity
    joints: tuple[JointSpec, ...]
    links: tuple[LinkSpec, ...]
    faces: tuple[FaceSpec, ...]
    connector: ConnectorSpec
    friction: FrictionSpec
    simulation: SimulationSpec
    tyre_links: tuple[str, ...] = ()

    @model_validator(mode="after")
    def _consistent(self) -> ModuleTypeSpec:
        joint_names = [j.name for j in self.joints]
        link_names = [link.name for link in self.links]
        _unique("joint", joint_names)
        _unique("link", link_names)
        _unique("face", [f.name for f in self.faces])
        seen: set[str] = set()
        used_joints: list[str] = []
        for index, link in enumerate(self.links):
            if index == 0:
                if link.parent is not None or link.joint is not None:
                    raise ValueError(f"the first link '{link.name}' is the body: no parent, no joint")
            elif link.parent not in seen:
                raise ValueError(f"link '{link.name}': parent '{link.parent}' must be a link listed before it")
            if link.joint is not None:
                if link.joint not in joint_names:
                    raise ValueError(f"link '{link.name}': unknown joint '{link.joint}'; joints are {', '.join(joint_names)}")
                if link.axis is None:
                    raise ValueError(f"link '{link.name}' moves with joint '{link.joint}' and needs an 'axis'")
                # A URDF joint turns about an axis through its own frame: the
                # origin offset must lie along the axis so a joint can be reversed.
                if np.linalg.norm(np.cross(link.origin, link.axis)) > 1e-12:
                    raise ValueError(f"link '{link.name}': origin must lie along the joint axis")
                used_joints.append(link.joint)
            seen.add(link.name)
        if sorted(used_joints) != sorted(joint_names):
            raise ValueError("every joint must move exactly one link")
        for face in self.faces:
            if face.link not in seen:
                raise ValueError(f"face '{face.name}': unknown link '{face.link}'")
        for name in self.tyre_links:
            if name not in seen:
                raise ValueError(f"tyre_links: unknown link '{name}'")
        return self


def _unique(what: str, names: list[str]) -> None:
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise ValueError(f"duplicate {what} names: {', '.join(duplicates)}")


_ANGLE = {"deg": float(np.pi / 180), "rad": 1.0}
_SPEED = {"deg/s": float(np.pi / 180), "rad/s": 1.0}


def _in_units(q: Quantity, units: dict[str, float], what: str) -> float:
    if q.unit not in units:
        raise ValueError(f"{what} unit must be {' or '.join(units)}, not {q.unit!r}")
    return q.value * units[q.unit]


def _to_rad(q: Quantity) -> float:
    return _in_units(q, _ANGLE, "angle")


def _to_rad_s(q: Quantity) -> float:
    return _in_units(q, _SPEED, "speed")


@dataclass(frozen=True)
class LinkStep:
    """One step of :meth:`ModuleType.walk_from`: from link ``parent`` (reached) to link ``child``."""

    parent: str
    child: str
    moving: LinkSpec
    sign: float


class ModuleType:
    """An immutable, validated module type with derived arrays for kinematics."""

    def __init__(self, spec: ModuleTypeSpec) -> None:
        self.spec = spec
        self.name = spec.name
        self.joint_names: tuple[str, ...] = tuple(j.name for j in spec.joints)
        self.face_names: tuple[str, ...] = tuple(f.name for f in spec.faces)
        self.link_names: tuple[str, ...] = tuple(link.name for link in spec.links)
        self.pitch = spec.pitch.value
        self.offsets_deg: tuple[int, ...] = spec.connector.offsets_deg

    def __repr__(self) -> str:
        return f"ModuleType({self.name!r})"

    @property
    def joint_count(self) -> int:
        return len(self.joint_names)

    def joint(self, name: str) -> JointSpec:
        return self.spec.joints[self.joint_names.index(name)]

    def face(self, name: str) -> FaceSpec:
        return self.spec.faces[self.face_names.index(name)]

    def link(self, name: str) -> LinkSpec:
        return self.spec.links[self.link_names.index(name)]

    @cached_property
    def face_frames(self) -> dict[str, NDArray[np.float64]]:
        """Each face's frame in its link's frame (4×4), computed once."""
        return {face.name: face.frame() for face in self.spec.faces}

    @cached_property
    def face_frame_inverses(self) -> dict[str, NDArray[np.float64]]:
        return {name: rigid_inverse(frame) for name, frame in self.face_frames.items()}

    @cached_property
    def joint_limits(self) -> NDArray[np.float64]:
        """(joints, 2) lower/upper limits in radians (±inf for continuous)."""
        return np.array([j.limits_rad for j in self.spec.joints])

    @cached_property
    def max_speeds(self) -> NDArray[np.float64]:
        return np.array([j.max_speed_rad_s for j in self.spec.joints])

    @cached_property
    def max_torques(self) -> NDArray[np.float64]:
        return np.array([j.max_torque.value for j in self.spec.joints])

    @cached_property
    def mass(self) -> float:
        return float(sum(link.mass.value for link in self.spec.links))

    def walk_from(self, start: str) -> list[LinkStep]:
        """Every link reached from ``start`` across the link tree, breadth first: each step goes from a
        link already reached to a new one, through the link ``moving`` whose origin and joint join
        them, walked forward (``sign`` 1, parent to child) or against it (-1: the joint reversed,
        origin and axis negated, so that its angle keeps its meaning)."""
        neighbours: dict[str, list[tuple[str, bool]]] = {name: [] for name in self.link_names}
        for link in self.spec.links:
            if link.parent is not None:
                neighbours[link.parent].append((link.name, True))
                neighbours[link.name].append((link.parent, False))
        steps, reached, queue = [], {start}, deque([start])
        while queue:
            current = queue.popleft()
            for other, forward in neighbours[current]:
                if other not in reached:
                    reached.add(other)
                    queue.append(other)
                    steps.append(LinkStep(current, other, self.link(other if forward else current), 1.0 if forward else -1.0))
        return steps

    def link_chain(self, link: str) -> tuple[LinkSpec, ...]:
        """Links from the body (exclusive) down to ``link`` (inclusive)."""
        chain: list[LinkSpec] = []
        current: str | None = link
        while current is not None:
            spec = self.link(current)
            if spec.parent is None:
                break
            chain.append(spec)
            current = spec.parent
        return tuple(reversed(chain))


def load_module_type_file(path: Path) -> ModuleType:
    """Read and validate a module-type file; errors name the file and field."""
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise ModuleTypeError(f"{path}: cannot read module type file: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise ModuleTypeError(f"{path}: not valid YAML: {exc}") from None
    try:
        return ModuleType(ModuleTypeSpec.model_validate(data))
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"]) or "(top level)"
        raise ModuleTypeError(f"{path}: {where}: {first['msg']}") from None


@cache
def load_module_type(name: str = "smores") -> ModuleType:
    """A built-in module type by name (``smores``)."""
    package = resources.files("modcad.modules")
    known = sorted(p.name.removesuffix(".yaml") for p in package.iterdir() if p.name.endswith(".yaml"))
    if name not in known:
        raise ModuleTypeError(f"unknown module type '{name}'; module types are {', '.join(known)}")
    with resources.as_file(package / f"{name}.yaml") as path:
        return load_module_type_file(path)
