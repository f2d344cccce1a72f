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


def test_the_map_gives_the_ids_of_joints_servos_links_and_welds_in_any_order_of_the_model() -> None:
    """Ids come from the map by name: with the model's bodies, joints, servos and welds built in another
    order than the design's (a shuffled copy of the XML), every id still points at the right thing."""
    import xml.etree.ElementTree as ET

    from modcad.export.mjcf import mjcf_element

    config = loading.load("car")
    element, mapping = mjcf_element(config)
    for parent in (element.find("worldbody"), element.find("actuator"), element.find("equality")):
        assert parent is not None
        children = list(parent)
        for child in children:
            parent.remove(child)
        for child in reversed(children):
            parent.append(child)
    model = mujoco.MjModel.from_xml_string(ET.tostring(element, encoding="unicode"))
    ids = mapping.ids(model)
    for j, joint in enumerate(config.joints):
        assert model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)] == ids.joint_qpos[j]
        assert model.actuator(int(ids.actuators[j])).name == joint
    for m, module in enumerate(config.modules):
        names = [model.body(int(b)).name for b in ids.link_bodies[m] if b >= 0]
        assert names[0] == module and all(n.startswith(f"{module}.") for n in names[1:])
        assert len(names) == len(config.module_types[m].link_names)
    for c, weld in zip(config.connections, ids.welds, strict=True):
        assert model.equality(int(weld)).name == f"{c.face_a}={c.face_b}"
    data = mujoco.MjData(model)
    state = np.linspace(-0.5, 0.5, config.joint_count)
    data.qpos[:] = qpos_of(config, model, state, ids)
    mujoco.mj_kinematics(model, data)
    expected = config.kinematics.solve(state[None]).module_poses[0]
    np.testing.assert_allclose(data.xpos[ids.module_bodies], expected[:, :3, 3], atol=1e-9)
    np.testing.assert_allclose(data.qpos[ids.joint_qpos], state)


def test_servo_settings_and_the_timestep_come_from_the_module_types_data() -> None:
    """SMORES: 100 N·m/rad on 0.002 kg·m² swings in 2π√(0.002/100) = 28.1 ms; 7 steps of it, to the
    millisecond below, is 4 ms. The ball test module (50 N·m/rad): 39.7 ms, so 5 ms."""
    from pathlib import Path

    from modcad import module_configuration
    from modcad.export.mjcf import timestep
    from modcad.modules import load_module_type_file

    car = loading.load("car")
    model = mujoco.MjModel.from_xml_string(mjcf_text(car))
    servo = car.module_types[0].spec.simulation
    assert servo.servo_period == pytest.approx(0.0281, abs=1e-4) and model.opt.timestep == pytest.approx(0.004)
    hinges = model.jnt_type == mujoco.mjtJoint.mjJNT_HINGE
    dofs = model.jnt_dofadr[hinges]
    np.testing.assert_allclose(model.dof_damping[dofs], servo.joint_damping.value)
    np.testing.assert_allclose(model.dof_armature[dofs], servo.armature.value)
    np.testing.assert_allclose(model.actuator_gainprm[:, 0], servo.servo_gain.value)
    ball = module_configuration(load_module_type_file(Path(__file__).parents[1] / "modules" / "data" / "ball.yaml"), "ball")
    assert timestep(ball) == pytest.approx(0.005)


def test_modules_are_written_in_an_order_whose_newton_factor_is_smaller_with_the_same_motion(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The bodies come in Cuthill–McKee order of the connections: along a chain from one end to the other;
    on the centaur (loops through its legs, back and arm) MuJoCo's Newton factor has fewer entries than
    in the design's own order, and a second of standing moves every module the same to rounding."""

    import modcad.export.mjcf as mjcf
    from modcad import compose, module_configuration
    from modcad.configuration.generated import chain
    from modcad.modules import load_module_type

    module = module_configuration(load_module_type())
    listed = ["m2", "m0", "m4", "m1", "m3"]  # a chain m0 - m1 - m2 - m3 - m4, its parts listed out of its order
    scrambled = compose([(m, module) for m in listed], [(f"m{i}.front", f"m{i + 1}.back", 0) for i in range(4)])
    along = [scrambled.modules[m] for m in mjcf.body_order(scrambled)]
    assert along in (["m0", "m1", "m2", "m3", "m4"], ["m4", "m3", "m2", "m1", "m0"])  # it runs along the chain
    assert mjcf.body_order(chain(5)) in ([0, 1, 2, 3, 4], [4, 3, 2, 1, 0])
    assert mjcf.body_order(loading.load("module")) == [0]
    config = loading.load("centaur")
    assert sorted(mjcf.body_order(config)) == list(range(config.module_count))
    element, _ = mjcf.mjcf_element(config)
    written = [b.get("name") for b in element.find("worldbody").findall("body")]  # type: ignore[union-attr]
    assert written == [config.modules[m] for m in mjcf.body_order(config)]

    def stand(model: mujoco.MjModel) -> tuple[int, np.ndarray]:
        data = mujoco.MjData(model)
        data.qpos[:] = qpos_of(config, model, config.default_state)
        data.ctrl[:] = [config.default_state[config.joint_index[model.actuator(a).name]] for a in range(model.nu)]
        mujoco.mj_step(model, data, nstep=250)  # 1 s
        bodies = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, module) for module in config.modules]
        return int(data.solver_nnz[0]), data.xpos[bodies].copy()

    ordered, ordered_positions = stand(mujoco.MjModel.from_xml_string(mjcf_text(config)))
    monkeypatch.setattr(mjcf, "body_order", lambda config: list(range(config.module_count)))
    own, own_positions = stand(mujoco.MjModel.from_xml_string(mjcf_text(config)))
    assert ordered < 0.9 * own
    np.testing.assert_allclose(ordered_positions, own_positions, atol=1e-6)
