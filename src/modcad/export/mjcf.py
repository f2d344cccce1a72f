"""MJCF export: every module as its rigid parts with hinge joints, every connection as a weld.

Each module is a free body tree (body = ``<module path>``, parts ``<module path>.<link>``, joints
``<module path>.<joint>``) placed where modcad's kinematics puts it in the default state; each
connection is a ``weld`` equality between the two face links, so a connector can be switched off
(broken) in simulation; the builder hands back an :class:`MjcfMap` naming the weld of each connection.
Masses and inertias come from the module type, geometry from its collision shapes (wheels with tyre
friction, the rest with body friction), and every joint has a position actuator whose force range is
the joint's torque limit. Contacts between two joined modules are excluded (they meet at the shared
face). A ground plane is added.

Why welds and not one articulated tree (a module nested in the one it hangs from), which MuJoCo
solves about three times faster: the welds' small compliance is what lets a foot plate settle flat
under a loaded leg. Nested rigidly, a leg whose servos sag stands on its plate's edge (a walkbot's
knee-to-foot connector then bends 1.85 N·m instead of the 0.36 N·m a flat foot gives, 0.55 N·m with
welds), and the loads around loops follow which connections were nested, not the joints' compliance.

Each weld holds body 1's point ``relpose[:3]`` on body 2's point ``anchor``, both the centre of the
joined faces, so its constraint wrench is the connector's load at the face (see
:meth:`modcad.sim.runner.Simulation.weld_loads`). Scene objects (:mod:`modcad.sim.scene`) are
added as boxes, fixed or free.

Settings, and why:

- Timestep: 7 steps per period of the stiffest servo among the design's module types (their
  data's servo gain on the joint's armature), to a whole millisecond below, with the implicit-fast
  integrator. For SMORES (100 N·m/rad on 0.002 kg·m², 28 ms) that is 4 ms. Measured against 3 ms
  steps the runs agree (the centaur walks 0.216 m in both, the walkbot 0.201 / 0.198 m, the
  centaur's carried box ends at the same place to 1 mm), and 3 ms costs a third more time.
- Each joint's servo gain, damping and armature are the module type's (``simulation`` in its data
  file, each with its reason).
- Contacts between modules are frictionless (``condim`` 1; MuJoCo takes the larger of two geoms'):
  legs built side by side slide along each other's wheels without dragging, and each such contact
  costs one constraint row instead of four. With the ground and with objects a module keeps its
  friction (tyre or body).
- Newton solver, 10 iterations (5 line-search): a step converges in one or two iterations when
  nothing hits; the cap only matters in collisions.
- Modules in the order of :func:`body_order` (reverse Cuthill–McKee elimination of the welds'
  graph): the same physics, with less fill in the Newton solver's factor, so faster steps (the
  centaur's walk about 13%).
- Welds: ``solref`` 8 ms (two steps, MuJoCo's lower bound) and ``solimp`` 0.99–0.999. MuJoCo's soft
  constraints are as stiff as the bodies they join are heavy, and a module's parts are light: with
  the default impedance (0.9–0.95) a weld bent 2–3° under the centaur's torso (about 40 N·m/rad)
  and the torso fell over on servos that could hold it. At 0.999 a weld bends 0.1°.
- Position servos without damping gain: the joints' own damping and armature are enough at these
  steps, and a derivative gain costs torque whenever a joint moves (a car's wheels then reach only
  60% of their speed).
"""

from __future__ import annotations

import itertools
import xml.etree.ElementTree as ET
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse
from numpy.typing import NDArray
from scipy.sparse.csgraph import reverse_cuthill_mckee

from modcad import naming
from modcad.configuration.configuration import Configuration
from modcad.modules.inertia import link_mass_properties
from modcad.modules.module_type import LinkSpec, ModuleType
from modcad.modules.shape_kinds import Box, numbers
from modcad.transforms import joining_transform, rigid_inverse

if TYPE_CHECKING:
    from modcad.sim.scene import Prop

STEPS_PER_SERVO_PERIOD = 7  # timesteps in the period of the stiffest servo
SOLVER_ITERATIONS = 10  # Newton iterations a step; the servos and welds converge in a few
_LOOKS = {"part": "0.3 0.5 0.8 1", "shade": "0.2 0.35 0.6 1", "rubber": "0.25 0.25 0.25 1"}  # a shape's look: rgba


def _numbers(values: NDArray[np.float64] | tuple[float, ...]) -> str:
    return numbers(values, 10)


def _quat(rotation: NDArray[np.float64]) -> NDArray[np.float64]:
    """A unit quaternion (w, x, y, z) of a rotation matrix."""
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(rotation).as_quat()
    return np.array([w, x, y, z])


def _pose(element: ET.Element, transform: NDArray[np.float64]) -> None:
    element.set("pos", _numbers(transform[:3, 3]))
    element.set("quat", _numbers(_quat(transform[:3, :3])))


@dataclass(frozen=True)
class MjcfMap:
    """How a MuJoCo model built from a configuration is made, by name, so that readers look ids up
    instead of assuming an order.

    ``held_by[c]`` is ``("weld", name)``, the equality that holds connection ``c`` (in
    :attr:`Configuration.connections` order); ``free_bodies`` are the bodies with a free joint
    (named ``<body>.free``); ``joints[j]`` and ``actuators[j]`` are the hinge and the position servo
    of design joint ``j`` (:attr:`Configuration.joints` order); ``link_bodies[m]`` the bodies of
    module ``m``'s links in its type's link order (the first is the module's own body);
    ``props`` the bodies of the scene's moving objects.
    """

    held_by: tuple[tuple[str, str], ...]
    free_bodies: tuple[str, ...]
    joints: tuple[str, ...] = ()
    actuators: tuple[str, ...] = ()
    link_bodies: tuple[tuple[str, ...], ...] = ()
    props: tuple[str, ...] = ()

    def ids(self, model: object) -> MjcfIds:
        """The ids of everything in the map in ``model`` (built from it, perhaps edited since)."""
        import mujoco

        assert isinstance(model, mujoco.MjModel)

        def find(kind: mujoco.mjtObj, name: str) -> int:
            found = mujoco.mj_name2id(model, kind, name)
            if found < 0:
                raise KeyError(f"the MuJoCo model has no {kind.name.removeprefix('mjOBJ_').lower()} '{name}'")
            return int(found)

        body, joint = mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_JOINT
        links = max((len(b) for b in self.link_bodies), default=0)
        link_ids = np.full((len(self.link_bodies), links), -1, dtype=np.int64)
        for m, names in enumerate(self.link_bodies):
            link_ids[m, : len(names)] = [find(body, n) for n in names]
        # A free joint may have been taken out since (a body bolted to the world): it has no address.
        free_joints = {b: mujoco.mj_name2id(model, joint, f"{b}.free") for b in self.free_bodies}
        free = {b: int(model.jnt_qposadr[j]) for b, j in free_joints.items() if j >= 0}
        return MjcfIds(
            joint_qpos=np.array([model.jnt_qposadr[find(joint, j)] for j in self.joints], dtype=np.int64),
            actuators=np.array([find(mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in self.actuators], dtype=np.int64),
            welds=np.array([find(mujoco.mjtObj.mjOBJ_EQUALITY, name) for _, name in self.held_by], dtype=np.int64),
            link_bodies=link_ids,
            free_qpos=free,
            props={name: find(body, name) for name in self.props},
        )


@dataclass(frozen=True)
class MjcfIds:
    """An :class:`MjcfMap` resolved in one MuJoCo model: ``joint_qpos`` (the qpos address of each design
    joint), ``actuators``, ``welds`` (equality id of each connection), ``link_bodies`` (modules × links,
    -1 past a module's links), ``free_qpos`` (the qpos address of each free body's joint) and ``props``."""

    joint_qpos: NDArray[np.int64]
    actuators: NDArray[np.int64]
    welds: NDArray[np.int64]
    link_bodies: NDArray[np.int64]
    free_qpos: dict[str, int]
    props: dict[str, int]

    @property
    def module_bodies(self) -> NDArray[np.int64]:
        return self.link_bodies[:, 0]


def timestep(config: Configuration) -> float:
    """The simulation step for ``config``: :data:`STEPS_PER_SERVO_PERIOD` steps in its stiffest servo's period,
    to a whole millisecond below (at least 1 ms)."""
    servos = [t.spec.simulation.servo_period for t in dict.fromkeys(config.module_types) if t.joint_count]
    period = min(servos, default=STEPS_PER_SERVO_PERIOD * 0.004)  # no joints: the usual 4 ms
    return max(np.floor(period / STEPS_PER_SERVO_PERIOD * 1000) / 1000, 0.001)


def mjcf_element(config: Configuration, props: Sequence[Prop] = ()) -> tuple[ET.Element, MjcfMap]:
    """The MJCF of a configuration in its default state, and which weld holds each connection."""
    root = ET.Element("mujoco", model=config.name)
    step = timestep(config)
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    ET.SubElement(
        root,
        "option",
        timestep=f"{step:g}",
        integrator="implicitfast",
        gravity="0 0 -9.81",
        iterations=str(SOLVER_ITERATIONS),
        ls_iterations="5",
    )
    default = ET.SubElement(root, "default")
    # Stiff welds (see above): the time constant two steps, as MuJoCo allows.
    ET.SubElement(default, "equality", solref=f"{2 * step:g} 1", solimp="0.99 0.999 0.001 0.5 2")
    asset = ET.SubElement(root, "asset")
    ET.SubElement(
        asset,
        "texture",
        name="grid",
        type="2d",
        builtin="checker",
        rgb1="0.82 0.82 0.82",
        rgb2="0.68 0.68 0.68",
        width="200",
        height="200",
    )
    ET.SubElement(asset, "material", name="grid", texture="grid", texrepeat="10 10", texuniform="true", reflectance="0")
    ET.SubElement(
        asset, "texture", type="skybox", builtin="gradient", rgb1="0.75 0.85 0.95", rgb2="0.95 0.97 1", width="64", height="64"
    )
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", pos="0 0 3", dir="0 0 -1", directional="true")
    # The ground: a checker of 10 cm squares, so motion shows (and can be measured) in videos.
    # MuJoCo gives a contact the larger friction of its two geoms: the ground takes none of its own, so a tyre
    # grips with the tyre's friction and a plate slides with the body's (the module type's numbers).
    ET.SubElement(world, "geom", name="ground", type="plane", size="0 0 0.05", friction="0 0 0", condim="3", material="grid")
    for prop in props:  # objects of a scene: fixed ones belong to the world, the rest move freely
        centre = prop.position if prop.fixed else (0.0, 0.0, 0.0)
        half = tuple(float(v) / 2 for v in prop.size)
        box = Box.of(centre=centre, half_extents=half, source=f"scene prop {prop.name}")
        geom_attributes = box.mjcf_geom() | {"friction": f"{prop.friction:g} 0.005 0.0001", "rgba": _numbers(prop.rgba)}
        if prop.fixed:
            ET.SubElement(world, "geom", attrib={"name": f"prop:{prop.name}"} | geom_attributes)
        else:
            body = ET.SubElement(world, "body", name=f"prop:{prop.name}", pos=_numbers(prop.position))
            ET.SubElement(body, "freejoint", name=f"prop:{prop.name}.free")
            ET.SubElement(body, "geom", attrib={"name": f"prop:{prop.name}", "mass": f"{prop.mass:g}"} | geom_attributes)
    solution = config.kinematics.solve(np.atleast_2d(config.default_state))
    actuators = ET.SubElement(root, "actuator")
    link_name = _link_names(config)
    held_by: dict[int, tuple[str, str]] = {}
    free_bodies: list[str] = []
    link_bodies: list[tuple[str, ...]] = []
    connection_index = {c: k for k, c in enumerate(config.connections)}
    for module, module_type in zip(config.modules, config.module_types, strict=True):
        free_bodies.append(module)
        link_bodies.append(tuple(link_name(module, link) for link in module_type.link_names))
    for m in body_order(config):
        module, module_type = config.modules[m], config.module_types[m]
        body = ET.SubElement(world, "body", name=module)
        _pose(body, solution.module_poses[0, m])
        ET.SubElement(body, "freejoint", name=f"{module}.free")
        _module_bodies(body, module, module_type, module_type.link_names[0], actuators)
    equality = ET.SubElement(root, "equality")
    contact = ET.SubElement(root, "contact")
    for module, module_type in zip(config.modules, config.module_types, strict=True):
        # A module's own parts are built not to hit each other (the plate turns about the round body).
        for la, lb in itertools.combinations(module_type.link_names, 2):
            ET.SubElement(contact, "exclude", body1=link_name(module, la), body2=link_name(module, lb))
    for c in config.connections:
        (ma, fa), (mb, fb) = naming.split(c.face_a), naming.split(c.face_b)
        ta, tb = config.module_type_of(ma), config.module_type_of(mb)
        for la, lb in itertools.product(ta.link_names, tb.link_names):
            ET.SubElement(contact, "exclude", body1=link_name(ma, la), body2=link_name(mb, lb))
    for c in config.connections:
        (ma, fa), (mb, fb) = naming.split(c.face_a), naming.split(c.face_b)
        ta, tb = config.module_type_of(ma), config.module_type_of(mb)
        face_a, face_b = ta.face(fa), tb.face(fb)
        relative = face_a.frame() @ joining_transform(np.deg2rad(c.offset_deg)) @ rigid_inverse(face_b.frame())
        name = f"{c.face_a}={c.face_b}"
        weld = ET.SubElement(equality, "weld", name=name, body1=link_name(ma, face_a.link), body2=link_name(mb, face_b.link))
        # The weld point is the faces' common centre, so the constraint wrench is the connector's
        # load. MuJoCo holds body 1's point ``relpose[:3]`` on body 2's point ``anchor`` and the two
        # bodies at the relative rotation ``relpose[3:]``.
        anchor = np.asarray(face_b.position, dtype=float)
        weld.set("anchor", _numbers(anchor))
        point = relative[:3, :3] @ anchor + relative[:3, 3]
        weld.set("relpose", _numbers(np.concatenate([point, _quat(relative[:3, :3])])))
        held_by[connection_index[c]] = ("weld", name)
    mapping = MjcfMap(
        held_by=tuple(held_by[k] for k in range(len(config.connections))),
        free_bodies=tuple(free_bodies),
        joints=tuple(config.joints),  # each hinge and its servo are named after the design joint
        actuators=tuple(config.joints),
        link_bodies=tuple(link_bodies),
        props=tuple(f"prop:{p.name}" for p in props if not p.fixed),
    )
    return root, mapping


def body_order(config: Configuration) -> list[int]:
    """The modules (indices) in the order their bodies are written: Cuthill–McKee order of the graph of
    connections, so that MuJoCo's Newton solver, which factorizes its Hessian (mass matrix plus the
    constraints' terms) from the last degree of freedom to the first in the order of the bodies,
    eliminates them in reverse Cuthill–McKee order. Each module is its own tree and each weld couples
    the two modules it joins; in this order the factor has less fill than in the design's own order
    (the centaur's Hessian factor 8,610 entries instead of 10,242, the walkbot's 5,571 instead of
    6,568) and a step takes less time, with the same physics."""
    count = config.module_count
    a, b = config.face_table.module[config.connection_faces].T  # the modules each connection joins
    if not a.size:
        return list(range(count))
    graph = scipy.sparse.csr_matrix((np.ones(2 * a.size), (np.concatenate([a, b]), np.concatenate([b, a]))), shape=(count, count))
    return [int(m) for m in reverse_cuthill_mckee(graph, symmetric_mode=True)[::-1]]


def _module_bodies(
    start_body: ET.Element, module: str, module_type: ModuleType, start_link: str, actuators: ET.Element
) -> dict[str, ET.Element]:
    """A module's links as nested bodies, walking its link tree outward from ``start_link`` (whose body is
    ``start_body``). A joint met from its moving link's side is reversed (origin and axis negated), so its
    angle keeps its meaning. Returns the body of every link."""
    bodies = {start_link: start_body}
    _link_contents(start_body, module_type, module_type.link(start_link))
    servo = module_type.spec.simulation
    for step in module_type.walk_from(start_link):
        moving, sign = step.moving, step.sign
        name = naming.link_name(module, step.child, module_type.link_names[0])
        body = ET.SubElement(bodies[step.parent], "body", name=name, pos=_numbers(sign * np.asarray(moving.origin)))
        if moving.joint is not None:
            spec = module_type.joint(moving.joint)
            attributes = {
                "name": naming.join(module, moving.joint),
                "type": "hinge",
                "axis": _numbers(sign * np.asarray(moving.axis or (1.0, 0.0, 0.0))),
                "damping": f"{servo.joint_damping.value:g}",
                "armature": f"{servo.armature.value:g}",
            }
            if spec.kind == "revolute":
                lower, upper = spec.limits_rad
                attributes["range"] = f"{lower:.10g} {upper:.10g}"
            ET.SubElement(body, "joint", attributes)
            torque = spec.max_torque.value
            ET.SubElement(
                actuators,
                "position",
                name=naming.join(module, moving.joint),
                joint=naming.join(module, moving.joint),
                kp=f"{servo.servo_gain.value:g}",
                forcerange=f"{-torque:g} {torque:g}",
            )
        _link_contents(body, module_type, module_type.link(step.child))
        bodies[step.child] = body
    return bodies


def _link_contents(body: ET.Element, module_type: ModuleType, link: LinkSpec) -> None:
    """A link's mass and collision shapes, in its own frame."""
    tyre = set(module_type.spec.tyre_links)  # friction; the colours follow each shape's look
    mass_props = link_mass_properties(link)
    values, vectors = np.linalg.eigh(mass_props.inertia)
    if np.linalg.det(vectors) < 0:
        vectors[:, 0] *= -1
    ET.SubElement(
        body,
        "inertial",
        pos=_numbers(mass_props.centre_of_mass),
        quat=_numbers(_quat(vectors)),
        mass=f"{mass_props.mass:.10g}",
        diaginertia=_numbers(np.maximum(values, 1e-9)),
    )
    friction = module_type.spec.friction.tyre.value if link.name in tyre else module_type.spec.friction.body.value
    for shape in link.shapes:
        geom = ET.SubElement(body, "geom", friction=f"{friction:g} 0.005 0.0001", condim="1")
        for key, value in shape.mjcf_geom().items():
            geom.set(key, value)
        geom.set("rgba", _LOOKS[shape.look])


def _link_names(config: Configuration) -> Callable[[str, str], str]:
    def name(module: str, link: str) -> str:
        module_type = config.module_type_of(module)
        return naming.link_name(module, link, module_type.link_names[0])

    return name


def mjcf_text(config: Configuration, props: Sequence[Prop] = ()) -> str:
    """The configuration as MJCF text, in its default state (with the objects of a scene, if any)."""
    element, _ = mjcf_element(config, props)
    element.insert(
        0, ET.Comment(f" MJCF of modcad design '{config.name}': {config.module_count} modules, one weld a connection ")
    )
    ET.indent(element)
    return ET.tostring(element, encoding="unicode") + "\n"


def qpos_of(config: Configuration, model: object, state: NDArray[np.float64], ids: MjcfIds | None = None) -> NDArray[np.float64]:
    """MuJoCo ``qpos`` for a modcad state: free joints at modcad's (ground-placed) poses, hinges at the angles.

    ``ids``: the model's ids (from its :class:`MjcfMap`); looked up by the builder's names if not given."""
    if ids is None:
        ids = mjcf_element(config)[1].ids(model)
    qpos = np.array(model.qpos0)  # type: ignore[attr-defined]
    modules = config.kinematics.solve(np.atleast_2d(state)).module_poses[0]
    for m, module in enumerate(config.modules):
        if module not in ids.free_qpos:
            continue  # bolted to the world
        address = ids.free_qpos[module]
        qpos[address : address + 3] = modules[m, :3, 3]
        qpos[address + 3 : address + 7] = _quat(modules[m, :3, :3])
    qpos[ids.joint_qpos] = state
    return qpos
