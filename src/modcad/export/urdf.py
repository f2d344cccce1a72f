"""URDF export: a kinematic tree of links named by module path.

Each module becomes its links (body = ``<module path>``, others
``<module path>.<link>``) and its joints (``<module path>.<joint>``, revolute
or continuous with limits, effort and velocity). Each connection of the
configuration's spanning tree is a fixed joint between the two face links;
the modules' own link trees are re-rooted at the face through which they are
attached, so a joint may appear reversed (its axis negated): its angle keeps
its meaning. Connections that close a loop are cut and listed in a comment.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
from numpy.typing import NDArray

from modcad import naming
from modcad.configuration.configuration import Configuration
from modcad.modules.inertia import link_mass_properties
from modcad.modules.module_type import ModuleType
from modcad.modules.shape_kinds import ShapeSpec, numbers


def _numbers(values: NDArray[np.float64] | tuple[float, ...]) -> str:
    return numbers(values, 12)


def _rpy(rotation: NDArray[np.float64]) -> NDArray[np.float64]:
    """Roll, pitch, yaw (URDF: R = Rz(yaw) Ry(pitch) Rx(roll)) of a rotation matrix."""
    pitch = np.arcsin(-np.clip(rotation[2, 0], -1.0, 1.0))
    if abs(np.cos(pitch)) > 1e-9:
        roll = np.arctan2(rotation[2, 1], rotation[2, 2])
        yaw = np.arctan2(rotation[1, 0], rotation[0, 0])
    else:  # gimbal lock: put everything in yaw
        roll = 0.0
        yaw = np.arctan2(-rotation[0, 1], rotation[1, 1])
    return np.array([roll, pitch, yaw])


def _origin(parent: ET.Element, transform: NDArray[np.float64]) -> None:
    ET.SubElement(parent, "origin", xyz=_numbers(transform[:3, 3]), rpy=_numbers(_rpy(transform[:3, :3])))


def _link_name(module: str, module_type: ModuleType, link: str) -> str:
    return naming.link_name(module, link, module_type.link_names[0])


def _geometry(parent: ET.Element, tag: str, shape: ShapeSpec) -> None:
    element = ET.SubElement(parent, tag)
    ET.SubElement(element, "origin", xyz=_numbers(shape.centre), rpy=_numbers(_rpy(shape.frame())))
    kind, attributes = shape.urdf_geometry()
    ET.SubElement(ET.SubElement(element, "geometry"), kind, attributes)


def _add_links(robot: ET.Element, module: str, module_type: ModuleType) -> None:
    for link in module_type.spec.links:
        element = ET.SubElement(robot, "link", name=_link_name(module, module_type, link.name))
        props = link_mass_properties(link)
        inertial = ET.SubElement(element, "inertial")
        ET.SubElement(inertial, "origin", xyz=_numbers(props.centre_of_mass), rpy="0 0 0")
        ET.SubElement(inertial, "mass", value=f"{props.mass:.12g}")
        i = props.inertia
        ET.SubElement(
            inertial,
            "inertia",
            ixx=f"{i[0, 0]:.9g}",
            ixy=f"{i[0, 1]:.9g}",
            ixz=f"{i[0, 2]:.9g}",
            iyy=f"{i[1, 1]:.9g}",
            iyz=f"{i[1, 2]:.9g}",
            izz=f"{i[2, 2]:.9g}",
        )
        for shape in link.shapes:
            _geometry(element, "visual", shape)
            _geometry(element, "collision", shape)


def _add_module_joints(robot: ET.Element, module: str, module_type: ModuleType, start_link: str) -> None:
    """The module's own joints, walking its link tree outward from ``start_link``."""
    for step in module_type.walk_from(start_link):
        current, other, moving = step.parent, step.child, step.moving
        origin = np.asarray(moving.origin) * step.sign
        axis = np.asarray(moving.axis if moving.axis is not None else (1.0, 0.0, 0.0)) * step.sign
        if moving.joint is None:
            joint = ET.SubElement(robot, "joint", name=naming.join(module, moving.name, "fixed"), type="fixed")
        else:
            spec = module_type.joint(moving.joint)
            joint = ET.SubElement(
                robot,
                "joint",
                name=naming.join(module, spec.name),
                type="revolute" if spec.kind == "revolute" else "continuous",
            )
        ET.SubElement(joint, "parent", link=_link_name(module, module_type, current))
        ET.SubElement(joint, "child", link=_link_name(module, module_type, other))
        ET.SubElement(joint, "origin", xyz=_numbers(origin), rpy="0 0 0")
        if moving.joint is not None:
            ET.SubElement(joint, "axis", xyz=_numbers(axis))
            limits = {"effort": f"{spec.max_torque.value:.12g}", "velocity": f"{spec.max_speed_rad_s:.12g}"}
            if spec.kind == "revolute":
                # A reversed joint turns round the negated axis, so its angle (and range) keep their meaning.
                lower, upper = spec.limits_rad
                limits |= {"lower": f"{lower:.12g}", "upper": f"{upper:.12g}"}
            ET.SubElement(joint, "limit", attrib=limits)


def urdf_element(config: Configuration) -> tuple[ET.Element, list[str]]:
    """The ``<robot>`` element and the list of cut (loop-closing) connections."""
    robot = ET.Element("robot", name=config.name)
    for module, module_type in zip(config.modules, config.module_types):
        _add_links(robot, module, module_type)
    kinematics = config.kinematics
    root = config.module_index[config.root]
    start_link = {root: config.module_types[root].link_names[0]}
    for edge in kinematics.tree_edges:
        parent_type, child_type = config.module_types[edge.parent], config.module_types[edge.child]
        parent_module, child_module = config.modules[edge.parent], config.modules[edge.child]
        start_link[edge.child] = child_type.link_names[edge.child_link]
        joint = ET.SubElement(robot, "joint", name=f"{edge.connection.face_a}={edge.connection.face_b}", type="fixed")
        ET.SubElement(joint, "parent", link=_link_name(parent_module, parent_type, parent_type.link_names[edge.parent_link]))
        ET.SubElement(joint, "child", link=_link_name(child_module, child_type, child_type.link_names[edge.child_link]))
        _origin(joint, edge.parent_face @ edge.joining @ edge.child_face_inverse)
    for index, (module, module_type) in enumerate(zip(config.modules, config.module_types)):
        _add_module_joints(robot, module, module_type, start_link[index])
    cut = [str(e.connection) for e in kinematics.loop_edges]
    return robot, cut


def urdf_text(config: Configuration) -> str:
    """The configuration as URDF text."""
    robot, cut = urdf_element(config)
    header = [f"URDF of modcad design '{config.name}': {config.module_count} modules, root link '{config.root}'."]
    if cut:
        header.append("Connections cut to make a tree (they close loops): " + "; ".join(cut))
    for line in reversed(header):
        robot.insert(0, ET.Comment(" " + line.replace("--", "- -") + " "))
    ET.indent(robot)
    return '<?xml version="1.0"?>\n' + ET.tostring(robot, encoding="unicode") + "\n"
