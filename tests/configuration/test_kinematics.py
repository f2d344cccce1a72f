"""Forward kinematics against poses worked out by hand (DESIGN.md section 2).

Hand results used below, with p = 0.1 m, all in the root's body frame:
- front-to-back, offset α, parent tilt θ and pan φ: child = Rx(θ) · T(0, p, 0) · Ry(φ + α)
  (the face x axis is the module's +z; Rz(α) about the front normal is Ry(α) in the body).
- right-to-left, offset α, parent right wheel θr, child left wheel θl:
  child = T(p, 0, 0) · Rx(θr + α − θl).
"""

from __future__ import annotations

import numpy as np
import pytest

import modcad.loading as loading
from modcad import Configuration, compose
from modcad.configuration.kinematics import COMPILED_STATES
from modcad.library import library_names
from modcad.transforms import rot_x, rot_y, translation

P = 0.1
ANGLES = [0.0, np.pi / 6, -np.pi / 4, np.pi / 2]
OFFSETS = [0, 90, 180, 270]


def test_single_module_stands_on_its_wheels(module: Configuration) -> None:
    pose = module.forward_kinematics()["module"]
    np.testing.assert_allclose(pose, translation((0, 0, 0.045)), atol=1e-12)


@pytest.mark.parametrize("offset", OFFSETS)
@pytest.mark.parametrize("tilt", ANGLES)
@pytest.mark.parametrize("pan", [0.0, np.pi / 3])
def test_front_to_back(module: Configuration, offset: int, tilt: float, pan: float) -> None:
    config = compose({"a": module, "b": module}, [("a.front", "b.back", offset)])
    state = config.state({"a.tilt": tilt, "a.pan": pan, "b.tilt": 0.7, "b.left": 1.0})  # b's own joints don't move b
    fk = config.forward_kinematics(state, placement="root")
    expected = rot_x(tilt) @ translation((0, P, 0)) @ rot_y(pan + np.deg2rad(offset))
    np.testing.assert_allclose(fk["a"], np.eye(4), atol=1e-12)
    np.testing.assert_allclose(fk["b"], expected, atol=1e-12)


@pytest.mark.parametrize("offset", OFFSETS)
@pytest.mark.parametrize("right", ANGLES)
@pytest.mark.parametrize("left", [0.0, 0.4])
def test_right_to_left(module: Configuration, offset: int, right: float, left: float) -> None:
    config = compose({"a": module, "b": module}, [("a.right", "b.left", offset)])
    fk = config.forward_kinematics(config.state({"a.right": right, "b.left": left}), placement="root")
    expected = translation((P, 0, 0)) @ rot_x(right + np.deg2rad(offset) - left)
    np.testing.assert_allclose(fk["b"], expected, atol=1e-12)


@pytest.mark.parametrize("tilts", [(0.0, 0.0), (np.pi / 2, -np.pi / 2), (0.3, 0.5)])
def test_chain_of_three(module: Configuration, tilts: tuple[float, float]) -> None:
    chain = compose({"m1": module, "m2": module, "m3": module}, [("m1.front", "m2.back", 0), ("m2.front", "m3.back", 90)])
    t1, t2 = tilts
    fk = chain.forward_kinematics(chain.state({"m1.tilt": t1, "m2.tilt": t2}), placement="root")
    m2 = rot_x(t1) @ translation((0, P, 0))
    m3 = m2 @ rot_x(t2) @ translation((0, P, 0)) @ rot_y(np.pi / 2)
    np.testing.assert_allclose(fk["m2"], m2, atol=1e-12)
    np.testing.assert_allclose(fk["m3"], m3, atol=1e-12)
    # Two tilts of +90° and -90°: m2 straight above m1, m3 one pitch forward of m2.
    if tilts == (np.pi / 2, -np.pi / 2):
        np.testing.assert_allclose(fk["m2"][:3, 3], (0, 0, P), atol=1e-12)
        np.testing.assert_allclose(fk["m3"][:3, 3], (0, P, P), atol=1e-12)


def test_face_frames_follow_the_convention(module: Configuration) -> None:
    """Face origins p/2 from the centre, z the outward normal, x the module's +z."""
    faces = module.face_frames(placement="root")
    expected = {"left": (-1, 0, 0), "right": (1, 0, 0), "front": (0, 1, 0), "back": (0, -1, 0)}
    for face, normal in expected.items():
        frame = faces[f"module.{face}"]
        np.testing.assert_allclose(frame[:3, 2], normal, atol=1e-12)
        np.testing.assert_allclose(frame[:3, 0], (0, 0, 1), atol=1e-12)
        np.testing.assert_allclose(frame[:3, 3], 0.05 * np.array(normal), atol=1e-12)
    tilted = module.face_frames(module.state({"module.tilt": np.pi / 2}), placement="root")["module.front"]
    np.testing.assert_allclose(tilted[:3, 3], (0, 0, 0.05), atol=1e-12)
    np.testing.assert_allclose(tilted[:3, 2], (0, 0, 1), atol=1e-12)


def test_batched_equals_one_by_one(pair: Configuration) -> None:
    rng = np.random.default_rng(3)
    states = rng.uniform(-1.5, 1.5, size=(50, pair.joint_count))
    batched = pair.forward_kinematics(states)
    assert batched["b"].shape == (50, 4, 4)
    for i in (0, 17, 49):
        single = pair.forward_kinematics(states[i])
        np.testing.assert_allclose(batched["b"][i], single["b"], atol=1e-12)
        np.testing.assert_allclose(batched["a"][i], single["a"], atol=1e-12)


def test_ground_placement_puts_the_lowest_point_at_zero(module: Configuration) -> None:
    config = compose({"a": module, "b": module}, [("a.right", "b.left", 0)])
    fk = config.forward_kinematics(config.state({"a.right": np.pi / 4}))
    # b turns 45° about x; its back plate's lower corner (y = -0.05, z = -0.0425) drops to
    # z = (-0.05 - 0.0425) · sin 45° = -0.0654 below the centres.
    lowest = (0.05 + 0.0425) * np.sin(np.pi / 4)
    np.testing.assert_allclose(fk["a"][:3, 3], (0, 0, lowest), atol=1e-12)
    np.testing.assert_allclose(fk["a"][:3, :3], np.eye(3), atol=1e-12)  # the root stays upright
    np.testing.assert_allclose(fk["b"][:3, 3], (P, 0, lowest), atol=1e-12)


def test_bad_state_shape_is_an_error(pair: Configuration) -> None:
    from modcad.errors import CompositionError

    with pytest.raises(CompositionError, match=r"has 8 joint angles"):
        pair.forward_kinematics(np.zeros(5))


def test_loop_that_agrees(ring: Configuration) -> None:
    (closure,) = ring.kinematics.loop_closures(np.atleast_2d(ring.default_state))
    assert closure.position_error[0] < 1e-12 and closure.angle_error[0] < 1e-9
    assert closure.agrees()[0]


def test_loop_that_disagrees_is_reported_as_data(ring: Configuration) -> None:
    """Tilting m1 by 30° swings its front face away from m4: by 2·(p/2)·sin(15°) and 30°."""
    states = np.stack([ring.default_state, ring.state({"m1.tilt": np.pi / 6})])
    (closure,) = ring.kinematics.loop_closures(states)
    assert str(closure.connection) == "m4.back : m1.front (0 deg)"
    np.testing.assert_allclose(closure.position_error, [0.0, 2 * 0.05 * np.sin(np.pi / 12)], atol=1e-12)
    np.testing.assert_allclose(closure.angle_error, [0.0, np.pi / 6], atol=1e-7)
    assert closure.agrees().tolist() == [True, False]


@pytest.mark.parametrize("name", library_names())
def test_the_compiled_kinematics_agree_with_the_numpy_statement(name: str) -> None:
    """A behavior's many samples are solved by the compiled kernel, one state by NumPy: the same link and
    module poses to rounding, for random angles over the whole circle (arm_car mixes three module types,
    so some modules have fewer links than others)."""
    config = loading.load(name)
    kinematics = config.kinematics
    states = np.random.default_rng(3).uniform(-np.pi, np.pi, (COMPILED_STATES + 5, config.joint_count))
    compiled = kinematics.solve(states, placement="root")
    one_by_one = [kinematics.solve(state, placement="root") for state in states[:10]]
    np.testing.assert_allclose(compiled.local[:10], np.concatenate([s.local for s in one_by_one]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        compiled.module_poses[:10], np.concatenate([s.module_poses for s in one_by_one]), rtol=0, atol=1e-12
    )
    # The placed solution too: the same lowest point on the ground, the same attitude.
    placed = kinematics.solve(states)
    np.testing.assert_allclose(
        placed.module_poses[:10], np.concatenate([kinematics.solve(s).module_poses for s in states[:10]]), atol=1e-12
    )


@pytest.mark.parametrize("name", library_names())
def test_the_compiled_lowest_points_agree_with_the_numpy_statement(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """Each shape's lowest z over many states, compiled or by the kinds' own ``reach``: the same to rounding; the
    library's shapes as they are, then each made a box, a cylinder and a sphere in turn (all three written out)."""
    import dataclasses
    import importlib

    shapes_module = importlib.import_module("modcad.configuration.shapes")
    config = loading.load(name)
    states = np.random.default_rng(4).uniform(-np.pi, np.pi, (COMPILED_STATES + 1, config.joint_count))
    solved = config.kinematics.solve(states, placement="root").oriented()
    table = config.kinematics.shapes
    for kinds in (table.kind, np.zeros_like(table.kind), np.ones_like(table.kind), np.full_like(table.kind, 2)):
        shapes = dataclasses.replace(table, kind=kinds, per_module=None)
        compiled = shapes.lowest_z(solved.module_poses, solved.local)
        monkeypatch.setattr(shapes_module, "COMPILED_STATES", 10**9)
        reference = shapes.lowest_z(solved.module_poses, solved.local)
        monkeypatch.undo()
        np.testing.assert_allclose(compiled, reference, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", ["walkbot", "centaur"])
def test_the_compiled_loop_closures_agree_with_the_numpy_statement(name: str) -> None:
    """How far a loop's faces are apart and turned, over many states: the same to rounding compiled (a
    behavior's samples) or from the link poses, near closed (the default state, nudged) and far from it."""
    config = loading.load(name)
    rng = np.random.default_rng(6)
    for spread in (0.01, np.pi):
        states = config.default_state + rng.uniform(-spread, spread, (COMPILED_STATES + 1, config.joint_count))
        compiled = config.kinematics.solve(states, placement="root").loop_closures
        solved = config.kinematics.solve(states, placement="root")
        assert solved.link_poses.shape[0] == len(states)  # with the link poses at hand, the NumPy statement
        for a, b in zip(compiled, solved.loop_closures, strict=True):
            np.testing.assert_allclose(a.position_error, b.position_error, rtol=0, atol=1e-12)
            np.testing.assert_allclose(a.angle_error, b.angle_error, rtol=0, atol=1e-9)
