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
