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


@njit(cache=True, inline="always")
def link_pose(  # pragma: no cover - compiled
    module_poses: np.ndarray, local: np.ndarray, s: int, m: int, li: int, out: np.ndarray
) -> None:
    """``out`` (3 × 4) = the first three rows of link ``li`` of module ``m``'s world pose in state ``s``:
    ``module_poses[s, m] @ local[s, m, li]`` as :func:`_times` forms it, read in place (a view of each
    matrix costs more than the product)."""
    for i in range(3):
        a0, a1, a2, a3 = module_poses[s, m, i, 0], module_poses[s, m, i, 1], module_poses[s, m, i, 2], module_poses[s, m, i, 3]
        for j in range(3):
            out[i, j] = a0 * local[s, m, li, 0, j] + a1 * local[s, m, li, 1, j] + a2 * local[s, m, li, 2, j]
        out[i, 3] = a0 * local[s, m, li, 0, 3] + a1 * local[s, m, li, 1, 3] + a2 * local[s, m, li, 2, 3] + a3


@njit(cache=True)
def turned_kernel(turn: np.ndarray, poses: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover - compiled
    """``out = turn @ poses`` for a rigid ``turn`` (4 × 4) and rigid ``poses`` (N, M, 4, 4), pose by pose (a
    batch's stacked product calls BLAS once per 4 × 4 pair). ``out`` may not be ``poses``."""
    for s in range(poses.shape[0]):
        for m in range(poses.shape[1]):
            _times(turn, poses[s, m], out[s, m])


@njit(cache=True)
def _held(own: np.ndarray, child_face_inverse: np.ndarray, inverse: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover
    """``out = child_face_inverse · own⁻¹``, the rigid inverse by its transpose (``inverse``: 4 × 4 scratch)."""
    inverse[:, :] = 0.0
    for i in range(3):
        for j in range(3):
            inverse[i, j] = own[j, i]
    for i in range(3):
        inverse[i, 3] = -(inverse[i, 0] * own[0, 3] + inverse[i, 1] * own[1, 3] + inverse[i, 2] * own[2, 3])
    inverse[3, 3] = 1.0
    _times(child_face_inverse, inverse, out)


@njit(cache=True)
def forward_kernel(  # noqa: PLR0913, PLR0912, PLR0915  # pragma: no cover - compiled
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
    """The products are :func:`_times`'s, written out on the 3 × 4 part of each transform, the edges'
    indexed in place (a view of an array is built at run time, and there it costs more than the product
    it feeds). A rotation is formed as nine numbers, never as a matrix; what no state changes is formed
    once: the factor ``child face⁻¹ · child link⁻¹`` of an edge whose child link is the body."""
    n = states.shape[0]
    modules, links = link_parent.shape
    edges = edge_parent.shape[0]
    rotation = np.empty((3, 3))
    joined = np.empty((4, 4))
    step = np.empty((4, 4))
    inverse = np.empty((4, 4))
    held = np.empty((edges, 4, 4))  # child face⁻¹ · child link⁻¹ of each edge
    on_body = np.zeros(edges, dtype=np.bool_)  # its child link is the body: the identity in every state
    for e in range(edges):
        if edge_child_link[e] == 0:
            _held(np.eye(4), edge_child_face_inverse[e], inverse, held[e])
            on_body[e] = True
    reached = np.zeros(modules, dtype=np.bool_)  # an edge sets its pose
    for e in range(edges):
        reached[edge_child[e]] = True
    for s in range(n):
        for m in range(modules):
            for li in range(links):
                parent = link_parent[m, li]
                if parent < 0:  # the body, or a link this module's type does not have
                    for i in range(4):
                        for j in range(4):
                            local[s, m, li, i, j] = 1.0 if i == j else 0.0
                    continue
                r00, r01, r02, r10, r11, r12, r20, r21, r22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
                joint = link_joint[m, li]
                if joint >= 0:
                    k = link_principal[m, li]
                    if k >= 0:
                        theta = link_axis[m, li, k] * states[s, joint]
                        c, sn = np.cos(theta), np.sin(theta)
                        if k == 0:
                            r11, r12, r21, r22 = c, -sn, sn, c
                        elif k == 1:
                            r22, r20, r02, r00 = c, -sn, sn, c
                        else:
                            r00, r01, r10, r11 = c, -sn, sn, c
                    else:
                        c, sn = np.cos(states[s, joint]), np.sin(states[s, joint])
                        ax, ay, az = link_axis[m, li, 0], link_axis[m, li, 1], link_axis[m, li, 2]
                        cross = ((0.0, -az, ay), (az, 0.0, -ax), (-ay, ax, 0.0))
                        for i in range(3):
                            for j in range(3):
                                square = cross[i][0] * cross[0][j] + cross[i][1] * cross[1][j] + cross[i][2] * cross[2][j]
                                rotation[i, j] = ((1.0 if i == j else 0.0) + sn * cross[i][j]) + (1.0 - c) * square
                        r00, r01, r02 = rotation[0, 0], rotation[0, 1], rotation[0, 2]
                        r10, r11, r12 = rotation[1, 0], rotation[1, 1], rotation[1, 2]
                        r20, r21, r22 = rotation[2, 0], rotation[2, 1], rotation[2, 2]
                t0, t1, t2 = link_origin[m, li, 0], link_origin[m, li, 1], link_origin[m, li, 2]
                out = local[s, m]
                if parent == 0:  # a link on the body: its pose is T(origin) · R itself
                    out[li, 0, 0], out[li, 0, 1], out[li, 0, 2], out[li, 0, 3] = r00, r01, r02, t0
                    out[li, 1, 0], out[li, 1, 1], out[li, 1, 2], out[li, 1, 3] = r10, r11, r12, t1
                    out[li, 2, 0], out[li, 2, 1], out[li, 2, 2], out[li, 2, 3] = r20, r21, r22, t2
                else:  # its parent's pose times T(origin) · R
                    for i in range(3):
                        a0, a1, a2 = out[parent, i, 0], out[parent, i, 1], out[parent, i, 2]
                        out[li, i, 0] = a0 * r00 + a1 * r10 + a2 * r20
                        out[li, i, 1] = a0 * r01 + a1 * r11 + a2 * r21
                        out[li, i, 2] = a0 * r02 + a1 * r12 + a2 * r22
                        out[li, i, 3] = a0 * t0 + a1 * t1 + a2 * t2 + out[parent, i, 3]
                out[li, 3, 0], out[li, 3, 1], out[li, 3, 2], out[li, 3, 3] = 0.0, 0.0, 0.0, 1.0
        for m in range(modules):  # the root's stays the identity; every other is set from its parent's, parents first
            if not reached[m]:
                for i in range(4):
                    for j in range(4):
                        poses[s, m, i, j] = 1.0 if i == j else 0.0
        for e in range(edges):
            p, pl, child = edge_parent[e], edge_parent_link[e], edge_child[e]
            if not on_body[e]:
                _held(local[s, child, edge_child_link[e]], edge_child_face_inverse[e], inverse, held[e])
            for i in range(3):  # joined = the parent link's pose · its face
                a0, a1, a2, a3 = local[s, p, pl, i, 0], local[s, p, pl, i, 1], local[s, p, pl, i, 2], local[s, p, pl, i, 3]
                for j in range(3):
                    joined[i, j] = (
                        a0 * edge_parent_face[e, 0, j] + a1 * edge_parent_face[e, 1, j] + a2 * edge_parent_face[e, 2, j]
                    )
                joined[i, 3] = (
                    a0 * edge_parent_face[e, 0, 3] + a1 * edge_parent_face[e, 1, 3] + a2 * edge_parent_face[e, 2, 3] + a3
                )
            for i in range(3):  # step = joined · held
                a0, a1, a2, a3 = joined[i, 0], joined[i, 1], joined[i, 2], joined[i, 3]
                for j in range(3):
                    step[i, j] = a0 * held[e, 0, j] + a1 * held[e, 1, j] + a2 * held[e, 2, j]
                step[i, 3] = a0 * held[e, 0, 3] + a1 * held[e, 1, 3] + a2 * held[e, 2, 3] + a3
            for i in range(3):  # the child's pose = the parent's · step
                a0, a1, a2, a3 = poses[s, p, i, 0], poses[s, p, i, 1], poses[s, p, i, 2], poses[s, p, i, 3]
                for j in range(3):
                    poses[s, child, i, j] = a0 * step[0, j] + a1 * step[1, j] + a2 * step[2, j]
                poses[s, child, i, 3] = a0 * step[0, 3] + a1 * step[1, 3] + a2 * step[2, 3] + a3
            poses[s, child, 3, 0], poses[s, child, 3, 1], poses[s, child, 3, 2], poses[s, child, 3, 3] = 0.0, 0.0, 0.0, 1.0


@njit(cache=True)
def shape_frames_kernel(  # pragma: no cover - compiled
    module_poses: np.ndarray,  # (N, M, 4, 4) in the world
    local: np.ndarray,  # (N, M, L, 4, 4)
    module: np.ndarray,  # (K,) each shape's module
    link: np.ndarray,  # (K,) and the link that carries it
    centre: np.ndarray,  # (K, 3) its centre in that link
    frame: np.ndarray,  # (K, 3, 3) its axes in that link
    centres: np.ndarray,  # out (N, K, 3) in the world
    rotations: np.ndarray,  # out (N, K, 3, 3)
) -> None:
    """:meth:`Solution.shape_frames <modcad.configuration.kinematics.Solution.shape_frames>` of K shapes: each
    link's world pose (module pose · local pose), then the shape's centre and axes in it, shape by shape."""
    pose = np.empty((3, 4))
    for s in range(module_poses.shape[0]):
        for k in range(module.shape[0]):
            m, li = module[k], link[k]
            link_pose(module_poses, local, s, m, li, pose)
            for i in range(3):
                p0, p1, p2 = pose[i, 0], pose[i, 1], pose[i, 2]
                centres[s, k, i] = (p0 * centre[k, 0] + p1 * centre[k, 1] + p2 * centre[k, 2]) + pose[i, 3]
                for j in range(3):
                    rotations[s, k, i, j] = p0 * frame[k, 0, j] + p1 * frame[k, 1, j] + p2 * frame[k, 2, j]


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
            m, li = module[k], link[k]  # indexed in place: a view of an array costs more than this product
            r0, r1, r2, r3 = (
                module_poses[s, m, 2, 0],
                module_poses[s, m, 2, 1],
                module_poses[s, m, 2, 2],
                module_poses[s, m, 2, 3],
            )
            for j in range(4):
                z[j] = (
                    r0 * local[s, m, li, 0, j]
                    + r1 * local[s, m, li, 1, j]
                    + r2 * local[s, m, li, 2, j]
                    + r3 * local[s, m, li, 3, j]
                )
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
