"""Poses of a module's links and faces in its own body frame, batched over states.

The link tree of a module type (``pose = parent · T(origin) · R(axis, q)``)
is all there is: a new module type needs a data file, not new code here.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from modcad.modules.module_type import ModuleType
from modcad.transforms import Matrix, rotation


def link_poses(module_type: ModuleType, joint_angles: NDArray[np.float64], out: Matrix | None = None) -> Matrix:
    """Every link's pose in the body frame: ``(N, links, 4, 4)`` for ``(N, joints)`` angles.

    ``out`` (shape ``(N, links ≥ L, 4, 4)``) receives the result when given, to spare a copy.
    """
    q = np.asarray(joint_angles, dtype=float)
    n = q.shape[0]
    if out is None:
        out = np.empty((n, len(module_type.link_names), 4, 4))
    out[:, 0] = np.eye(4)
    index = {name: i for i, name in enumerate(module_type.link_names)}
    for i, link in enumerate(module_type.spec.links[1:], start=1):
        parent = index[link.parent or ""]
        target = out[:, i] if parent == 0 else np.empty((n, 4, 4))
        if link.joint is not None and link.axis is not None:
            rotation(link.axis, q[:, module_type.joint_names.index(link.joint)], out=target)
        else:
            target[...] = np.eye(4)
        target[:, :3, 3] = link.origin  # T(origin) · R: the rotation keeps the translation column
        if parent != 0:
            np.matmul(out[:, parent], target, out=out[:, i])
    return out


def face_pose(module_type: ModuleType, links: Matrix, face: str) -> Matrix:
    """A face's frame in the body frame, ``(N, 4, 4)``, from :func:`link_poses`."""
    spec = module_type.face(face)
    return links[:, module_type.link_names.index(spec.link)] @ module_type.face_frames[face]
