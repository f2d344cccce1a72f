"""Batched rigid transforms (4×4 homogeneous matrices) on numpy arrays.

Every function works on stacks: a leading shape ``(...)`` of angles gives
``(..., 4, 4)`` matrices, so kinematics runs over many states in one call.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

Matrix = NDArray[np.float64]


def translation(vector: ArrayLike) -> Matrix:
    """A pure translation (4×4)."""
    out = np.eye(4)
    out[:3, 3] = np.asarray(vector, dtype=float)
    return out


def rotation(axis: ArrayLike, angles: ArrayLike, out: Matrix | None = None) -> Matrix:
    """Rotations about a unit ``axis`` by ``angles`` (radians): shape ``angles.shape + (4, 4)``.

    Rodrigues' formula, vectorised over the angles; rotations about x, y or z
    are written entry by entry. ``out`` receives the result when given.
    """
    a = np.asarray(axis, dtype=float)
    theta = np.asarray(angles, dtype=float)
    principal = np.flatnonzero(np.abs(a) == 1.0)
    if principal.size == 1:
        return _principal_rotation(int(principal[0]), float(a[principal[0]]) * theta, out)
    c, s = np.cos(theta)[..., None, None], np.sin(theta)[..., None, None]
    k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    r3 = np.eye(3) + s * k + (1.0 - c) * (k @ k)
    if out is None:
        out = np.zeros(theta.shape + (4, 4))
    else:
        out[...] = 0.0
    out[..., :3, :3] = r3
    out[..., 3, 3] = 1.0
    return out


def _principal_rotation(index: int, theta: NDArray[np.float64], out: Matrix | None = None) -> Matrix:
    """Rotation about the x, y or z axis (``index`` 0, 1, 2), written entry by entry (into ``out``)."""
    c, s = np.cos(theta), np.sin(theta)
    if out is None:
        out = np.zeros(theta.shape + (4, 4))
    else:
        out[...] = 0.0
    i, j = (index + 1) % 3, (index + 2) % 3
    out[..., index, index] = 1.0
    out[..., i, i] = c
    out[..., j, j] = c
    out[..., i, j] = -s
    out[..., j, i] = s
    out[..., 3, 3] = 1.0
    return out


def rot_x(angle: float) -> Matrix:
    return rotation((1.0, 0.0, 0.0), angle)


def rot_y(angle: float) -> Matrix:
    return rotation((0.0, 1.0, 0.0), angle)


def rot_z(angle: float) -> Matrix:
    return rotation((0.0, 0.0, 1.0), angle)


def rotate(rotations: Matrix, vectors: Matrix) -> Matrix:
    """``rotations (..., 3, 3)`` applied to ``vectors (..., 3)``, broadcast together (a batched matrix
    product: several times faster than the same sum written as ``einsum`` on strided views)."""
    return np.matmul(rotations, vectors[..., None])[..., 0]


def rotate_points(rotations: Matrix, points: Matrix) -> Matrix:
    """``rotations (N, K, 3, 3)`` applied to each of K sets of points ``(K, C, 3)`` or ``(N, K, C, 3)``:
    ``(N, K, C, 3)``."""
    return np.matmul(points, np.swapaxes(rotations, -1, -2))


def rigid_inverse(transform: Matrix) -> Matrix:
    """Inverse of rigid transforms ``(..., 4, 4)`` without a general inverse."""
    r = transform[..., :3, :3]
    t = transform[..., :3, 3]
    out = np.zeros_like(transform)
    rt = np.swapaxes(r, -1, -2)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -rotate(rt, t)
    out[..., 3, 3] = 1.0
    return out


def rotation_angle(r: Matrix) -> NDArray[np.float64]:
    """Angle (radians) of rotation matrices ``(..., 3, 3)`` or ``(..., 4, 4)``."""
    trace = r[..., 0, 0] + r[..., 1, 1] + r[..., 2, 2]
    return np.arccos(np.clip((trace - 1.0) / 2.0, -1.0, 1.0))


def joining_transform(offset_rad: float) -> Matrix:
    """From a parent's face frame to the joined child's face frame: ``Rz(offset) · Rx(π)``."""
    return rot_z(offset_rad) @ rot_x(np.pi)
