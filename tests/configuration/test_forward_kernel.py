"""The compiled forward kinematics (:func:`modcad.configuration.kernels.forward_kernel`) on the paths the
library's designs do not take: a joint about an axis along none of x, y, z (Rodrigues' formula), one about
−z, a fixed link on a moving one, and a connection to a link other than the child's body."""

from __future__ import annotations

import numpy as np

from modcad.configuration.kernels import forward_kernel, turned_kernel


def _turn(axis: np.ndarray, angle: float) -> np.ndarray:
    cross = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + np.sin(angle) * cross + (1.0 - np.cos(angle)) * cross @ cross


def _transform(rotation: np.ndarray, origin: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = rotation, origin
    return out


def test_links_and_modules_as_the_products_say() -> None:
    rng = np.random.default_rng(7)
    tilted = np.array([1.0, 2.0, 2.0]) / 3.0
    parent = np.array([[-1, 0, 1, 2]] * 2)  # the body, then three links in a chain
    joint = np.array([[-1, 0, 1, -1], [-1, 2, 3, -1]])
    axis = np.zeros((2, 4, 3))
    axis[:, 1], axis[:, 2] = tilted, (0.0, 0.0, -1.0)
    principal = np.array([[-1, -1, 2, -1]] * 2)
    origin = rng.normal(size=(2, 4, 3))
    faces = [_transform(_turn(tilted, 0.7), rng.normal(size=3)), _transform(_turn(tilted, -1.3), rng.normal(size=3))]
    states = rng.uniform(-np.pi, np.pi, (6, 4))
    local, poses = np.empty((6, 2, 4, 4, 4)), np.empty((6, 2, 4, 4))
    forward_kernel(
        states, parent, joint, axis, principal, origin,
        np.array([0]), np.array([3]), np.array([1]), np.array([2]),  # module 0's link 3 holds module 1's link 2
        faces[0][None], faces[1][None], local, poses,
    )  # fmt: skip
    for s, state in enumerate(states):
        expected = np.empty((2, 4, 4, 4))
        for m in range(2):
            expected[m, 0] = np.eye(4)
            expected[m, 1] = _transform(_turn(tilted, state[2 * m]), origin[m, 1])
            expected[m, 2] = expected[m, 1] @ _transform(_turn(np.array([0.0, 0.0, 1.0]), -state[2 * m + 1]), origin[m, 2])
            expected[m, 3] = expected[m, 2] @ _transform(np.eye(3), origin[m, 3])
        np.testing.assert_allclose(local[s], expected, rtol=0, atol=1e-12)
        child = (expected[0, 3] @ faces[0]) @ (faces[1] @ np.linalg.inv(expected[1, 2]))
        np.testing.assert_allclose(poses[s], np.stack([np.eye(4), child]), rtol=0, atol=1e-12)


def test_turned_poses_are_the_products() -> None:
    rng = np.random.default_rng(11)
    tilted = np.array([2.0, -1.0, 2.0]) / 3.0
    turn = _transform(_turn(tilted, 0.4), rng.normal(size=3))
    poses = np.array(
        [[_transform(_turn(tilted, a), rng.normal(size=3)) for a in rng.uniform(-3, 3, 3)] for _ in range(5)]
    )  # (5, 3, 4, 4)
    out = np.empty_like(poses)
    turned_kernel(turn, poses, out)
    np.testing.assert_allclose(out, turn @ poses, rtol=0, atol=1e-14)
    np.testing.assert_array_equal(out[..., 3, :], np.broadcast_to([0.0, 0.0, 0.0, 1.0], (5, 3, 4)))


def test_shape_frames_of_many_states_are_those_of_the_link_poses() -> None:
    import modcad.loading as loading

    config = loading.load("centaur")
    rng = np.random.default_rng(3)
    states = config.default_state + rng.uniform(-0.6, 0.6, (80, config.joint_count))  # compiled from 64 states
    rows = np.array([0, 5, 17, 40, config.kinematics.shapes.count - 1])
    compiled = config.kinematics.solve(states).shape_frames(rows)
    solution = config.kinematics.solve(states)
    reference = config.kinematics.shapes.world_frames(solution.link_poses, rows)  # by the batch's products
    for ours, theirs in zip(compiled, reference, strict=True):
        assert ours.shape == theirs.shape
        np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-14)


def test_many_states_are_turned_as_the_design_is_placed() -> None:
    import modcad.loading as loading

    config = loading.load("walkbot")  # it rests on a face: its placement turns it
    turn = config.kinematics.placement_rotation
    assert not np.allclose(turn, np.eye(4))
    rng = np.random.default_rng(5)
    states = config.default_state + rng.uniform(-0.5, 0.5, (70, config.joint_count))  # compiled from 64 states
    rooted = config.kinematics.solve(states, placement="root")
    oriented = rooted.oriented()
    assert oriented.module_poses.flags.c_contiguous
    np.testing.assert_allclose(oriented.module_poses, turn @ rooted.module_poses, rtol=0, atol=1e-14)
    assert oriented.local is rooted.local
