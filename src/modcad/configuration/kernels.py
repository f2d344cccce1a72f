"""The forward kinematics of many states at once, compiled (numba), one state at a time.

:meth:`Kinematics.solve <modcad.configuration.kinematics.Kinematics.solve>` states the method with
NumPy over a batch of states; a behavior check asks it for tens of thousands of states, where the
batch's temporaries (every edge's transforms, every link's rotation) cost more than the arithmetic.
This kernel does the same arithmetic state by state, in the same order of operations (a link's pose
is its parent's times ``T(origin) · R(axis, q)``, a rotation about x, y or z written entry by entry
and any other by Rodrigues' formula; a module's pose is its parent's times the edge's transform, the
parent's face joined to the inverse of the child's), so the two agree to rounding; the tests compare
them on every design of the library.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from modcad.modules.shape_kinds import Box, Cylinder, Sphere


@njit(cache=True)
def _times(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover - compiled
    """``out = a @ b`` for 4 × 4 rigid transforms (``out`` may not be ``a`` or ``b``). Their last rows are
    (0, 0, 0, 1), so the terms they add are exact zeros and ones, and are left out."""
    for i in range(3):
        for j in range(3):
            out[i, j] = a[i, 0] * b[0, j] + a[i, 1] * b[1, j] + a[i, 2] * b[2, j]
        out[i, 3] = a[i, 0] * b[0, 3] + a[i, 1] * b[1, 3] + a[i, 2] * b[2, 3] + a[i, 3]
    out[3, 0], out[3, 1], out[3, 2], out[3, 3] = 0.0, 0.0, 0.0, 1.0


@njit(cache=True)
def forward_kernel(  # noqa: PLR0913  # pragma: no cover - compiled
    states: np.ndarray,  # (N, joints)
    link_parent: np.ndarray,  # (M, L) each link's parent in its module (-1 the body, -2 no such link)
    link_joint: np.ndarray,  # (M, L) the state index of the joint that turns it (-1 none)
    link_axis: np.ndarray,  # (M, L, 3) its joint's axis
    link_principal: np.ndarray,  # (M, L) 0, 1, 2 for an axis along x, y, z; -1 any other
    link_origin: np.ndarray,  # (M, L, 3) its origin in its parent
    edge_parent: np.ndarray,  # (E,) the spanning tree's edges, parents first
    edge_parent_link: np.ndarray,
    edge_child: np.ndarray,
    edge_child_link: np.ndarray,
    edge_parent_face: np.ndarray,  # (E, 4, 4) the parent's face, joined (offset turned)
    edge_child_face_inverse: np.ndarray,  # (E, 4, 4)
    local: np.ndarray,  # out (N, M, L, 4, 4) link poses in each module's body frame
    poses: np.ndarray,  # out (N, M, 4, 4) body frames, the root's at the origin
) -> None:
    n = states.shape[0]
    modules, links = link_parent.shape
    edges = edge_parent.shape[0]
    scratch = np.empty((4, 4))
    joined = np.empty((4, 4))
    inverse = np.empty((4, 4))
    held = np.empty((4, 4))
    step = np.empty((4, 4))
    for s in range(n):
        for m in range(modules):
            for li in range(links):
                out = local[s, m, li]
                parent = link_parent[m, li]
                if parent < 0:  # the body, or a link this module's type does not have
                    out[:, :] = 0.0
                    for i in range(4):
                        out[i, i] = 1.0
                    continue
                target = scratch if parent != 0 else out  # a link on the body: its pose is T(origin) · R itself
                target[:, :] = 0.0
                joint = link_joint[m, li]
                if joint < 0:
                    for i in range(4):
                        target[i, i] = 1.0
                else:
                    k = link_principal[m, li]
                    if k >= 0:
                        theta = link_axis[m, li, k] * states[s, joint]
                        c, sn = np.cos(theta), np.sin(theta)
                        i, j = (k + 1) % 3, (k + 2) % 3
                        target[k, k] = 1.0
                        target[i, i] = c
                        target[j, j] = c
                        target[i, j] = -sn
                        target[j, i] = sn
                    else:
                        theta = states[s, joint]
                        c, sn = np.cos(theta), np.sin(theta)
                        ax, ay, az = link_axis[m, li, 0], link_axis[m, li, 1], link_axis[m, li, 2]
                        cross = ((0.0, -az, ay), (az, 0.0, -ax), (-ay, ax, 0.0))
                        for i in range(3):
                            for j in range(3):
                                square = cross[i][0] * cross[0][j] + cross[i][1] * cross[1][j] + cross[i][2] * cross[2][j]
                                target[i, j] = ((1.0 if i == j else 0.0) + sn * cross[i][j]) + (1.0 - c) * square
                    target[3, 3] = 1.0
                for i in range(3):
                    target[i, 3] = link_origin[m, li, i]
                if parent != 0:
                    _times(local[s, m, parent], target, out)
        pose = poses[s]  # the root's stays the identity; every other is set from its parent's, parents first
        for m in range(modules):
            pose[m, :, :] = 0.0
            for i in range(4):
                pose[m, i, i] = 1.0
        for e in range(edges):
            _times(local[s, edge_parent[e], edge_parent_link[e]], edge_parent_face[e], joined)
            own = local[s, edge_child[e], edge_child_link[e]]
            inverse[:, :] = 0.0
            for i in range(3):
                for j in range(3):
                    inverse[i, j] = own[j, i]
            for i in range(3):
                inverse[i, 3] = -(inverse[i, 0] * own[0, 3] + inverse[i, 1] * own[1, 3] + inverse[i, 2] * own[2, 3])
            inverse[3, 3] = 1.0
            _times(edge_child_face_inverse[e], inverse, held)
            _times(joined, held, step)
            _times(pose[edge_parent[e]], step, pose[edge_child[e]])


CYLINDER, BOX, SPHERE = Cylinder.code, Box.code, Sphere.code


@njit(cache=True)
def lowest_kernel(  # pragma: no cover - compiled
    module_poses: np.ndarray,  # (N, M, 4, 4) in the world
    local: np.ndarray,  # (N, M, L, 4, 4)
    module: np.ndarray,  # (S,) each shape's module
    link: np.ndarray,  # (S,) and the link that carries it
    kind: np.ndarray,  # (S,) its kind's code: CYLINDER, BOX or SPHERE
    centre: np.ndarray,  # (S, 3) its centre in that link
    frame: np.ndarray,  # (S, 3, 3) its axes in that link
    size: np.ndarray,  # (S, 3) its kind's three numbers
    out: np.ndarray,  # out (N, S) each shape's lowest z
) -> None:
    """:meth:`ShapeTable.lowest_z <modcad.configuration.shapes.ShapeTable.lowest_z>` for shapes of the built-in
    kinds: from only the z row of each shape's link frame, its centre's height less how far it reaches down
    (each kind's ``reach``, :mod:`modcad.modules.shape_kinds`, written out)."""
    n, shapes = module_poses.shape[0], module.shape[0]
    z = np.empty(4)
    for s in range(n):
        for k in range(shapes):
            row, pose = module_poses[s, module[k], 2], local[s, module[k], link[k]]
            for j in range(4):
                z[j] = row[0] * pose[0, j] + row[1] * pose[1, j] + row[2] * pose[2, j] + row[3] * pose[3, j]
            height = z[0] * centre[k, 0] + z[1] * centre[k, 1] + z[2] * centre[k, 2] + z[3]
            d0 = -(z[0] * frame[k, 0, 0] + z[1] * frame[k, 1, 0] + z[2] * frame[k, 2, 0])  # the world's −z, in the shape
            d1 = -(z[0] * frame[k, 0, 1] + z[1] * frame[k, 1, 1] + z[2] * frame[k, 2, 1])
            d2 = -(z[0] * frame[k, 0, 2] + z[1] * frame[k, 1, 2] + z[2] * frame[k, 2, 2])
            if kind[k] == CYLINDER:
                reach = abs(d2) * size[k, 1] + np.sqrt(d0 * d0 + d1 * d1) * size[k, 0]
            elif kind[k] == BOX:
                reach = abs(d0) * size[k, 0] + abs(d1) * size[k, 1] + abs(d2) * size[k, 2]
            else:
                reach = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2) * size[k, 0]
            out[s, k] = height - reach


@njit(cache=True)
def loop_closure_kernel(  # pragma: no cover - compiled
    module_poses: np.ndarray,  # (N, M, 4, 4)
    local: np.ndarray,  # (N, M, L, 4, 4)
    parent: np.ndarray,  # (E,) each loop connection's modules and links
    parent_link: np.ndarray,
    child: np.ndarray,
    child_link: np.ndarray,
    joined: np.ndarray,  # (E, 4, 4) the parent's face, joined (offset turned)
    face: np.ndarray,  # (E, 4, 4) the child's face
    position: np.ndarray,  # out (N, E) how far apart the two faces' frames are
    angle: np.ndarray,  # out (N, E) and by what angle they are turned
) -> None:
    """:attr:`Solution.loop_closures <modcad.configuration.kinematics.Solution.loop_closures>`: the frame the
    parent's face wants the child's in, and the child's face, compared (the rotation between them by its
    trace, ``R_aᵀ R_b``)."""
    n, edges = module_poses.shape[0], parent.shape[0]
    link = np.empty((4, 4))
    a = np.empty((4, 4))
    b = np.empty((4, 4))
    for s in range(n):
        for e in range(edges):
            _times(module_poses[s, parent[e]], local[s, parent[e], parent_link[e]], link)
            _times(link, joined[e], a)
            _times(module_poses[s, child[e]], local[s, child[e], child_link[e]], link)
            _times(link, face[e], b)
            squared, trace = 0.0, 0.0
            for i in range(3):
                offset = 0.0  # the child's face origin in the wanted frame: R_aᵀ (t_b − t_a)
                for k in range(3):
                    offset += a[k, i] * (b[k, 3] - a[k, 3])
                    trace += a[k, i] * b[k, i]
                squared += offset * offset
            position[s, e] = np.sqrt(squared)
            angle[s, e] = np.arccos(min(max((trace - 1.0) / 2.0, -1.0), 1.0))
