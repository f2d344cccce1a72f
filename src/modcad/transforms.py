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


def rotation(axis: ArrayLike, angles: ArrayLike) -> Matrix:
    """Rotations about a unit ``axis`` by ``angles`` (radians): shape ``angles.shape + (4, 4)``.

    Rodrigues' formula, vectorised over the angles.
    """
    a = np.asarray(axis, dtype=float)
    theta = np.asarray(angles, dtype=float)
    c, s = np.cos(theta)[..., None, None], np.sin(theta)[..., None, None]
    k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    r3 = np.eye(3) + s * k + (1.0 - c) * (k @ k)
    out = np.zeros(theta.shape + (4, 4))
    out[..., :3, :3] = r3
    out[..., 3, 3] = 1.0
    return out


def rot_x(angle: float) -> Matrix:
    return rotation((1.0, 0.0, 0.0), angle)


def rot_y(angle: float) -> Matrix:
    return rotation((0.0, 1.0, 0.0), angle)


def rot_z(angle: float) -> Matrix:
    return rotation((0.0, 0.0, 1.0), angle)


def rigid_inverse(transform: Matrix) -> Matrix:
    """Inverse of rigid transforms ``(..., 4, 4)`` without a general inverse."""
    r = transform[..., :3, :3]
    t = transform[..., :3, 3]
    out = np.zeros_like(transform)
    rt = np.swapaxes(r, -1, -2)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", rt, t)
    out[..., 3, 3] = 1.0
    return out


def rotation_angle(r: Matrix) -> NDArray[np.float64]:
    """Angle (radians) of rotation matrices ``(..., 3, 3)`` or ``(..., 4, 4)``."""
    trace = r[..., 0, 0] + r[..., 1, 1] + r[..., 2, 2]
    return np.arccos(np.clip((trace - 1.0) / 2.0, -1.0, 1.0))


def joining_transform(offset_rad: float) -> Matrix:
    """From a parent's face frame to the joined child's face frame: ``Rz(offset) · Rx(π)``."""
    return rot_z(offset_rad) @ rot_x(np.pi)
