"""MJCF export: every module as its rigid parts with hinge joints, every connection as a weld.

Each module is a free body tree (body = ``<module path>``, parts ``<module path>.<link>``, joints
``<module path>.<joint>``) placed where modcad's kinematics puts it in the default state; each
connection is a ``weld`` equality between the two face links, so a connector can be switched off
(broken) in simulation. Masses and inertias come from the module type, geometry from its
collision shapes (wheels with tyre friction, the rest with body friction), and every joint has a
position actuator whose force range is the joint's torque limit. Contacts between two joined
modules are excluded (they meet at the shared face). A ground plane is added.

Each weld holds body 1's point ``relpose[:3]`` on body 2's point ``anchor``, both the centre of the
joined faces, so its constraint wrench is the connector's load at the face (see
:meth:`modcad.sim.runner.Simulation.weld_loads`). Scene objects (:mod:`modcad.sim.scene`) are
added as boxes, fixed or free.

Settings, and why:

- Timestep 3 ms with the implicit-fast integrator: 9 steps per period of the stiffest servo
  (100 N·m/rad on 0.002 kg·m² of armature, 28 ms). Measured against 2 ms and 4 ms steps the runs
  agree (the walkbot's walk ends 9.0 / 9.0 / 9.2 cm ahead, the car's drive 32.7 / 32.5 / 32.6 cm,
  the centaur's box at the same place to 1 mm), and 2 ms costs twice the time (the centaur's
  pick_and_carry at 6× real time instead of 13×).
- Newton solver, 10 iterations (5 line-search): a step converges in one or two iterations when
  nothing hits; the cap only matters in collisions.
- Welds: ``solref`` 6 ms (two steps, MuJoCo's lower bound) and ``solimp`` 0.99–0.999. MuJoCo's soft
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
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from modcad.configuration.configuration import Configuration
from modcad.modules.inertia import link_mass_properties
from modcad.transforms import joining_transform, rigid_inverse

if TYPE_CHECKING:
    from modcad.sim.scene import Prop

TIMESTEP = 0.003  # s: 9 steps per period of the stiffest servo (100 N·m/rad on 0.002 kg·m² of armature: 28 ms)
SOLVER_ITERATIONS = 10  # Newton iterations a step; the servos and welds converge in a few
SERVO_GAIN = 100.0  # N·m/rad: a stiff geared servo (1.7 N·m per degree of error); the torque limit caps it
JOINT_DAMPING = 0.05  # N·m·s/rad
ARMATURE = 0.002  # kg·m²: the gearbox's reflected inertia, estimated


def _numbers(values: NDArray[np.float64] | tuple[float, ...]) -> str:
    return " ".join(f"{float(v):.10g}" for v in values)


def _quat(rotation: NDArray[np.float64]) -> NDArray[np.float64]:
    """A unit quaternion (w, x, y, z) of a rotation matrix."""
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(rotation).as_quat()
    return np.array([w, x, y, z])


def _pose(element: ET.Element, transform: NDArray[np.float64]) -> None:
    element.set("pos", _numbers(transform[:3, 3]))
    element.set("quat", _numbers(_quat(transform[:3, :3])))


def mjcf_element(config: Configuration, props: Sequence[Prop] = ()) -> ET.Element:
    root = ET.Element("mujoco", model=config.name)
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    ET.SubElement(
        root,
        "option",
        timestep=str(TIMESTEP),
        integrator="implicitfast",
        gravity="0 0 -9.81",
        iterations=str(SOLVER_ITERATIONS),
        ls_iterations="5",
    )
    default = ET.SubElement(root, "default")
    ET.SubElement(default, "joint", damping=str(JOINT_DAMPING), armature=str(ARMATURE))
    ET.SubElement(default, "equality", solref="0.006 1", solimp="0.99 0.999 0.001 0.5 2")  # stiff welds: see above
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
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", pos="0 0 3", dir="0 0 -1", directional="true")
    # The ground: a checker of 0.1 m squares (one module pitch), so motion shows in videos.
    ET.SubElement(world, "geom", name="ground", type="plane", size="0 0 0.05", friction="1 0.005 0.0001", material="grid")
    for prop in props:  # objects of a scene: fixed ones belong to the world, the rest move freely
        geom_attributes = {
            "type": "box",
            "size": _numbers(np.asarray(prop.size) / 2),
            "friction": f"{prop.friction:g} 0.005 0.0001",
            "rgba": _numbers(prop.rgba),
        }
        if prop.fixed:
            ET.SubElement(world, "geom", attrib={"name": f"prop:{prop.name}", "pos": _numbers(prop.position)} | geom_attributes)
        else:
            body = ET.SubElement(world, "body", name=f"prop:{prop.name}", pos=_numbers(prop.position))
            ET.SubElement(body, "freejoint", name=f"prop:{prop.name}.free")
            ET.SubElement(body, "geom", attrib={"name": f"prop:{prop.name}", "mass": f"{prop.mass:g}"} | geom_attributes)
    solution = config.kinematics.solve(np.atleast_2d(config.default_state))
    actuators = ET.SubElement(root, "actuator")
    for m, (module, module_type) in enumerate(zip(config.modules, config.module_types, strict=True)):
        tyre = set(module_type.spec.tyre_links)
        bodies: dict[str, ET.Element] = {}
        for link in module_type.spec.links:
            name = module if link.parent is None else f"{module}.{link.name}"
            if link.parent is None:
                body = ET.SubElement(world, "body", name=name)
                _pose(body, solution.module_poses[0, m])
                ET.SubElement(body, "freejoint", name=f"{module}.free")
            else:
                body = ET.SubElement(bodies[link.parent], "body", name=name, pos=_numbers(link.origin))
                if link.joint is not None:
                    spec = module_type.joint(link.joint)
                    attributes = {
                        "name": f"{module}.{link.joint}",
                        "type": "hinge",
                        "axis": _numbers(link.axis or (1, 0, 0)),
                    }
                    if spec.kind == "revolute":
                        lower, upper = spec.limits_rad
                        attributes["range"] = f"{lower:.10g} {upper:.10g}"
                    ET.SubElement(body, "joint", attributes)
                    torque = spec.max_torque.value
                    ET.SubElement(
                        actuators,
                        "position",
                        name=f"{module}.{link.joint}",
                        joint=f"{module}.{link.joint}",
                        kp=str(SERVO_GAIN),
                        forcerange=f"{-torque:g} {torque:g}",
                    )
            bodies[link.name] = body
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
                geom = ET.SubElement(body, "geom", friction=f"{friction:g} 0.005 0.0001")
                if shape.kind == "cylinder":
                    axis = np.zeros(3)
                    axis["xyz".index(shape.axis or "x")] = 1.0
                    ends = [np.asarray(shape.centre) + sign * axis * (shape.half_length or 0.0) for sign in (-1, 1)]
                    geom.set("type", "cylinder")
                    geom.set("fromto", _numbers(np.concatenate(ends)))
                    geom.set("size", f"{shape.radius:.10g}")
                    geom.set("rgba", "0.25 0.25 0.25 1" if link.name in tyre else "0.3 0.5 0.8 1")
                else:
                    geom.set("type", "box")
                    geom.set("pos", _numbers(shape.centre))
                    geom.set("size", _numbers(shape.half_extents or (0, 0, 0)))
                    geom.set("rgba", "0.2 0.35 0.6 1")
    equality = ET.SubElement(root, "equality")
    contact = ET.SubElement(root, "contact")
    link_name = _link_names(config)
    for module, module_type in zip(config.modules, config.module_types, strict=True):
        # A module's own parts are built not to hit each other (the plate turns about the round body).
        for la, lb in itertools.combinations(module_type.link_names, 2):
            ET.SubElement(contact, "exclude", body1=link_name(module, la), body2=link_name(module, lb))
    for c in config.connections:
        (ma, fa), (mb, fb) = (c.face_a.rpartition(".")[::2]), (c.face_b.rpartition(".")[::2])
        ta, tb = config.module_type_of(ma), config.module_type_of(mb)
        face_a, face_b = ta.face(fa), tb.face(fb)
        relative = face_a.frame() @ joining_transform(np.deg2rad(c.offset_deg)) @ rigid_inverse(face_b.frame())
        weld = ET.SubElement(
            equality,
            "weld",
            name=f"{c.face_a}={c.face_b}",
            body1=link_name(ma, face_a.link),
            body2=link_name(mb, face_b.link),
        )
        # The weld point is the faces' common centre, so the constraint wrench is the connector's
        # load. MuJoCo holds body 1's point ``relpose[:3]`` on body 2's point ``anchor`` and the two
        # bodies at the relative rotation ``relpose[3:]``.
        anchor = np.asarray(face_b.position, dtype=float)
        weld.set("anchor", _numbers(anchor))
        point = relative[:3, :3] @ anchor + relative[:3, 3]
        weld.set("relpose", _numbers(np.concatenate([point, _quat(relative[:3, :3])])))
        for la, lb in itertools.product(ta.link_names, tb.link_names):
            ET.SubElement(contact, "exclude", body1=link_name(ma, la), body2=link_name(mb, lb))
    return root


def _link_names(config: Configuration) -> Callable[[str, str], str]:
    def name(module: str, link: str) -> str:
        module_type = config.module_type_of(module)
        return module if link == module_type.link_names[0] else f"{module}.{link}"

    return name


def mjcf_text(config: Configuration, props: Sequence[Prop] = ()) -> str:
    """The configuration as MJCF text, in its default state (with the objects of a scene, if any)."""
    element = mjcf_element(config, props)
    element.insert(
        0, ET.Comment(f" MJCF of modcad design '{config.name}': {config.module_count} modules, one weld a connection ")
    )
    ET.indent(element)
    return ET.tostring(element, encoding="unicode") + "\n"


def qpos_of(config: Configuration, model: object, state: NDArray[np.float64]) -> NDArray[np.float64]:
    """MuJoCo ``qpos`` for a modcad state: free joints at modcad's (ground-placed) module poses, hinges at the angles."""
    import mujoco

    assert isinstance(model, mujoco.MjModel)
    qpos = np.array(model.qpos0)
    poses = config.kinematics.solve(np.atleast_2d(state)).module_poses[0]
    for m, module in enumerate(config.modules):
        joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{module}.free")
        address = model.jnt_qposadr[joint]
        qpos[address : address + 3] = poses[m, :3, 3]
        qpos[address + 3 : address + 7] = _quat(poses[m, :3, :3])
    for j, name in enumerate(config.joints):
        joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        qpos[model.jnt_qposadr[joint]] = state[j]
    return qpos
