"""MJCF export: compiles in stock MuJoCo; its body poses equal modcad's kinematics; welds agree."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import modcad.loading as loading
from modcad.export.mjcf import mjcf_text, qpos_of
from modcad.library import library_names


@pytest.mark.parametrize("name", library_names())
def test_bodies_follow_modcads_kinematics(name: str) -> None:
    config = loading.load(name)
    model = mujoco.MjModel.from_xml_string(mjcf_text(config))
    data = mujoco.MjData(model)
    assert model.nu == config.joint_count and model.neq == len(config.connections)
    rng = np.random.default_rng(7)
    state = rng.uniform(-1.5, 1.5, config.joint_count)
    data.qpos[:] = qpos_of(config, model, state)
    mujoco.mj_kinematics(model, data)
    links = config.kinematics.solve(np.atleast_2d(state)).link_poses[0]
    for m, (module, module_type) in enumerate(zip(config.modules, config.module_types, strict=True)):
        for li, link in enumerate(module_type.link_names):
            body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, module if li == 0 else f"{module}.{link}")
            np.testing.assert_allclose(data.xpos[body], links[m, li, :3, 3], atol=1e-9)
            np.testing.assert_allclose(data.xmat[body].reshape(3, 3), links[m, li, :3, :3], atol=1e-9)
    data.qpos[:] = qpos_of(config, model, config.default_state)
    mujoco.mj_kinematics(model, data)
    for e in range(model.neq):  # each weld holds in the default state: its two points meet, its rotation is theirs
        b1, b2 = model.eq_obj1id[e], model.eq_obj2id[e]
        anchor, point, quat = model.eq_data[e, :3], model.eq_data[e, 3:6], model.eq_data[e, 6:10]
        rotation1, rotation2 = data.xmat[b1].reshape(3, 3), data.xmat[b2].reshape(3, 3)
        np.testing.assert_allclose(data.xpos[b1] + rotation1 @ point, data.xpos[b2] + rotation2 @ anchor, atol=1e-9)
        relative = np.zeros(9)
        mujoco.mju_quat2Mat(relative, quat)
        np.testing.assert_allclose(rotation1.T @ rotation2, relative.reshape(3, 3), atol=1e-9)
        # The weld point is the centre of face B, where the connector's load is read.
        face = next(c for c in config.connections if model.eq(e).name == f"{c.face_a}={c.face_b}").face_b
        module, face_name = face.rpartition(".")[::2]
        np.testing.assert_allclose(anchor, config.module_type_of(module).face(face_name).position, atol=1e-12)


def test_names_actuators_and_limits() -> None:
    config = loading.load("car")
    model = mujoco.MjModel.from_xml_string(mjcf_text(config))
    tilt = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "fl.tilt")
    np.testing.assert_allclose(model.jnt_range[tilt], np.deg2rad([-90, 90]))
    actuator = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, "fl.tilt")
    np.testing.assert_allclose(model.actuator_forcerange[actuator], [-2.3, 2.3])
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "column.m2") >= 0
    assert model.body_mass.sum() == pytest.approx(7 * 0.558)


def test_the_map_names_the_weld_of_every_connection_and_the_free_bodies() -> None:
    """The walkbot's ring of palms closes loops: every connection, loop-closing ones too, has its weld;
    the runner reads loads through this map, not by assuming weld e is connection e."""
    import xml.etree.ElementTree as ET

    from modcad.export.mjcf import mjcf_element

    config = loading.load("walkbot")
    element, mapping = mjcf_element(config)
    model = mujoco.MjModel.from_xml_string(ET.tostring(element, encoding="unicode"))
    assert len(mapping.held_by) == len(config.connections) == 20
    for connection, (kind, name) in zip(config.connections, mapping.held_by, strict=True):
        assert kind == "weld"
        weld = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, name)
        assert weld >= 0 and model.eq_type[weld] == mujoco.mjtEq.mjEQ_WELD
        ids = (model.eq_obj1id[weld], model.eq_obj2id[weld])
        bodies = {mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in ids}
        owners = {face.rpartition(".")[0] for face in (connection.face_a, connection.face_b)}  # the two modules
        assert len(bodies) == 2 and all(any(body == m or body.startswith(f"{m}.") for body in bodies) for m in owners)
    assert mapping.free_bodies == tuple(config.modules)  # every module floats, held to the others by welds
    for body in mapping.free_bodies:
        assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{body}.free") >= 0
