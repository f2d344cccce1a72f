"""The statics of a behavior's many samples, compiled (numba), one state at a time.

:meth:`LoadModel.loads <modcad.verify.force.LoadModel.loads>` and
:func:`~modcad.verify.stability.centre_of_mass` state the methods with NumPy over a batch of states;
a behavior check asks them for tens of thousands of states, where the batch's temporaries (every
link's pose, every cut's frame, the loops' least-energy systems) cost far more than the arithmetic.
These kernels do the same arithmetic state by state in compiled loops, in the same order of
operations where it matters (depth-first prefix sums, the ground's active set letting go of the most
negative link first), so the two agree to rounding; the tests compare them on every behavior of the
library and the examples. Only designs with few loops (:data:`~modcad.verify.force.DENSE_LOOPS`)
come to the loads kernel; a lattice's sparse system stays with SciPy.

Pseudo-inverses of the 3 × 3 symmetric systems (a module or the design standing on its touching
links) are taken as NumPy's ``pinv(hermitian=True)`` does: eigenvalues under 1e-15 of the largest
are dropped. The eigenvalues come from cyclic Jacobi rotations, which converge to full precision for
a symmetric 3 × 3 matrix in a few sweeps.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from modcad.configuration.kernels import link_pose

GRAVITY = 9.81
PINV_RCOND = 1e-15  # NumPy's default for pinv


@njit(cache=True)
def _pinv3_apply(a: np.ndarray, b: np.ndarray, out: np.ndarray, m: np.ndarray, v: np.ndarray) -> None:  # pragma: no cover
    """``out = pinv(a) @ b`` for a symmetric 3 × 3 ``a``, by Jacobi's eigenvalue rotations (``m``, ``v``: 3 × 3
    scratch, overwritten)."""
    m[:, :] = a
    v[:, :] = 0.0
    for i in range(3):
        v[i, i] = 1.0
    for _sweep in range(50):
        off = m[0, 1] * m[0, 1] + m[0, 2] * m[0, 2] + m[1, 2] * m[1, 2]
        scale = m[0, 0] * m[0, 0] + m[1, 1] * m[1, 1] + m[2, 2] * m[2, 2]
        if off <= 1e-36 * scale or off == 0.0:
            break
        for p in range(2):
            for q in range(p + 1, 3):
                apq = m[p, q]
                if apq == 0.0:
                    continue
                theta = (m[q, q] - m[p, p]) / (2.0 * apq)
                t = (1.0 if theta >= 0.0 else -1.0) / (abs(theta) + np.sqrt(theta * theta + 1.0))
                c = 1.0 / np.sqrt(t * t + 1.0)
                s = t * c
                for k in range(3):  # m ← m·J
                    mkp, mkq = m[k, p], m[k, q]
                    m[k, p] = c * mkp - s * mkq
                    m[k, q] = s * mkp + c * mkq
                for k in range(3):  # m ← Jᵀ·m
                    mpk, mqk = m[p, k], m[q, k]
                    m[p, k] = c * mpk - s * mqk
                    m[q, k] = s * mpk + c * mqk
                for k in range(3):
                    vkp, vkq = v[k, p], v[k, q]
                    v[k, p] = c * vkp - s * vkq
                    v[k, q] = s * vkp + c * vkq
    largest = max(abs(m[0, 0]), abs(m[1, 1]), abs(m[2, 2]))
    cutoff = PINV_RCOND * largest
    out[:] = 0.0
    for e in range(3):
        w = m[e, e]
        if abs(w) > cutoff and w != 0.0:
            along = (v[0, e] * b[0] + v[1, e] * b[1] + v[2, e] * b[2]) / w
            for k in range(3):
                out[k] += along * v[k, e]


@njit(cache=True)
def _solve_symmetric(a: np.ndarray, b: np.ndarray, spare: np.ndarray) -> None:  # pragma: no cover - compiled
    """Solve ``a x = b`` in place (``b`` becomes x) for a symmetric positive definite ``a``, by Cholesky's
    factors (half the work of elimination); should a pivot not be positive, by :func:`_solve` on ``a`` made
    whole again. The factors overwrite only ``a``'s diagonal (kept in ``spare[0]``) and lower triangle (its
    upper triangle mirrors it), and ``b`` is not touched until they are done. Rows are taken side by side
    (four in the factors, two in the forward substitution), so that their chains of subtractions overlap;
    each entry's subtractions keep their order, so the result is the one-row-at-a-time one, bit for bit."""
    n = a.shape[0]
    for j in range(n):
        spare[0, j] = a[j, j]
    for j in range(n):
        d = a[j, j]
        for k in range(j):
            d -= a[j, k] * a[j, k]
        if not d > 0.0:
            for i in range(n):
                a[i, i] = spare[0, i]
                for k in range(i):
                    a[i, k] = a[k, i]
            _solve(a, b)
            return
        d = np.sqrt(d)
        a[j, j] = d
        i = j + 1
        while i + 3 < n:  # four rows at a time: their chains of subtractions side by side, each in its order
            v0, v1, v2, v3 = a[i, j], a[i + 1, j], a[i + 2, j], a[i + 3, j]
            for k in range(j):
                ajk = a[j, k]
                v0 -= a[i, k] * ajk
                v1 -= a[i + 1, k] * ajk
                v2 -= a[i + 2, k] * ajk
                v3 -= a[i + 3, k] * ajk
            a[i, j], a[i + 1, j], a[i + 2, j], a[i + 3, j] = v0 / d, v1 / d, v2 / d, v3 / d
            i += 4
        while i < n:
            v = a[i, j]
            for k in range(j):
                v -= a[i, k] * a[j, k]
            a[i, j] = v / d
            i += 1
    i = 0
    while i + 1 < n:  # L y = b, two rows at a time (the second's last term waits for the first)
        v, w = b[i], b[i + 1]
        for k in range(i):
            v -= a[i, k] * b[k]
            w -= a[i + 1, k] * b[k]
        b[i] = v / a[i, i]
        b[i + 1] = (w - a[i + 1, i] * b[i]) / a[i + 1, i + 1]
        i += 2
    if i < n:
        v = b[i]
        for k in range(i):
            v -= a[i, k] * b[k]
        b[i] = v / a[i, i]
    for i in range(n - 1, -1, -1):  # Lᵀ x = y
        v = b[i]
        for k in range(i + 1, n):
            v -= a[k, i] * b[k]
        b[i] = v / a[i, i]


@njit(cache=True)
def _solve(a: np.ndarray, b: np.ndarray) -> None:  # pragma: no cover - compiled
    """Solve ``a x = b`` in place (``b`` becomes x), Gaussian elimination with partial pivoting."""
    n = a.shape[0]
    for col in range(n):
        pivot = col
        for r in range(col + 1, n):
            if abs(a[r, col]) > abs(a[pivot, col]):
                pivot = r
        if pivot != col:
            for k in range(n):
                a[col, k], a[pivot, k] = a[pivot, k], a[col, k]
            b[col], b[pivot] = b[pivot], b[col]
        d = a[col, col]
        for r in range(col + 1, n):
            f = a[r, col] / d
            if f != 0.0:
                for k in range(col, n):
                    a[r, k] -= f * a[col, k]
                b[r] -= f * b[col]
    for r in range(n - 1, -1, -1):
        s = b[r]
        for k in range(r + 1, n):
            s -= a[r, k] * b[k]
        b[r] = s / a[r, r]


@njit(cache=True)
def loads_kernel(  # noqa: PLR0913, PLR0915  # pragma: no cover - compiled
    module_poses: np.ndarray,  # (N, M, 4, 4)
    local: np.ndarray,  # (N, M, L, 4, 4)
    link_module: np.ndarray,  # (G,) each global link's module
    link_local: np.ndarray,  # (G,) and its index in the module
    module_start: np.ndarray,  # (M + 1,) global link offsets
    link_mass: np.ndarray,  # (G,)
    local_com: np.ndarray,  # (G, 3)
    touching: np.ndarray,  # (N, G) bool
    points: np.ndarray,  # (N, G, 3) where each link touches
    firmness: np.ndarray,  # (N, G) stiffness of each touching link (1 on the ground)
    payload: np.ndarray,  # (N, M) kg held at each module's centre (zeros for none)
    with_payload: bool,
    order: np.ndarray,  # (G,) links in depth-first order
    cut_first: np.ndarray,  # (C,)
    cut_last: np.ndarray,
    cut_connector: np.ndarray,  # (C,) bool
    cut_link: np.ndarray,  # (C,) global link of the cut's frame
    face_module: np.ndarray,  # (C,) for connectors: the far face's module, link and local frame
    face_link: np.ndarray,
    face_frame: np.ndarray,  # (C, 4, 4)
    cut_axis: np.ndarray,  # (C, 3) joints: the axis in the moving link
    connector_limits: np.ndarray,  # (C, 3)
    torque_limit: np.ndarray,  # (C,)
    on_loop: np.ndarray,  # (C,) bool
    loop_rows: np.ndarray,  # (R,) cuts on loops
    loop_sign: np.ndarray,  # (R, K) how each of them carries each loop connection's wrench
    loop_face_module: np.ndarray,  # (K,) the loop connections' child faces
    loop_face_link: np.ndarray,
    loop_face_frame: np.ndarray,  # (K, 4, 4)
    force_compliance: float,
    moment_compliance: float,
    servo_compliance: np.ndarray,
    fraction: np.ndarray,  # out (N, C)
    detail: np.ndarray,  # out (N, C, 4)
) -> None:
    n = module_poses.shape[0]
    links = link_mass.shape[0]
    modules = module_start.shape[0] - 1
    cuts = cut_first.shape[0]
    loops = loop_sign.shape[1]
    pose = np.empty((links, 3, 4))  # each link's world pose, its last row left out
    com = np.empty((links, 3))
    mass = np.empty(links)
    own = np.empty(links)
    support = np.empty(links)
    active = np.empty(links, dtype=np.bool_)
    contact_links = np.empty(links, dtype=np.int64)
    basis = np.empty((links, 3))
    gram = np.empty((3, 3))
    eigen = np.empty((3, 3))  # scratch of _pinv3_apply
    vectors = np.empty((3, 3))
    target = np.empty(3)
    coefficients = np.empty(3)
    force_sum = np.empty(links + 1)
    mass_sum = np.empty(links + 1)
    moment_sum = np.empty((links + 1, 2))
    contact_sum = np.empty(links + 1, dtype=np.int64)
    origin = np.empty((cuts, 3))
    normal = np.empty((cuts, 3))
    force = np.empty((cuts, 3))
    moment = np.empty((cuts, 3))
    hanging = np.empty(cuts)
    size = 6 * loops
    system = np.empty((size, size))
    right = np.empty(size)
    point = np.empty((loops, 3))
    loop_cuts = loop_rows.shape[0]
    group_of = np.zeros(loop_cuts, dtype=np.int64)
    group_sign = np.zeros((loop_cuts, loops))
    groups = _loop_groups(loop_sign, group_of, group_sign) if loops > 0 else 0
    group_sums = np.empty((loop_cuts, 3, 3, 3))
    group_moments = np.empty((loop_cuts, 3, 3))
    group_count = np.empty(loop_cuts)
    lever = np.empty((loops, 3, 3, 3))
    cross = np.empty((3, 3))
    spare = np.empty((size, size))
    for s in range(n):
        # Every link's pose, and its centre of mass in the world.
        for g in range(links):
            link_pose(module_poses, local, s, link_module[g], link_local[g], pose[g])
            c0, c1, c2 = local_com[g, 0], local_com[g, 1], local_com[g, 2]
            for i in range(3):
                com[g, i] = (pose[g, i, 0] * c0 + pose[g, i, 1] * c1 + pose[g, i, 2] * c2) + pose[g, i, 3]
            mass[g] = link_mass[g]
        if with_payload:
            for m in range(modules):
                body = module_start[m]
                held = payload[s, m]
                denominator = max(link_mass[body] + held, 1e-300)
                for i in range(3):
                    com[body, i] = (link_mass[body] * com[body, i] + held * pose[body, i, 3]) / denominator
                mass[body] = link_mass[body] + held
        total_mass = 0.0
        for g in range(links):
            total_mass += mass[g]
        centre_x = 0.0
        centre_y = 0.0
        for g in range(links):
            centre_x += mass[g] * com[g, 0]
            centre_y += mass[g] * com[g, 1]
        centre_x /= total_mass
        centre_y /= total_mass
        weight = total_mass * GRAVITY
        # Each module first stands on its own touching links.
        for m in range(modules):
            lo, hi = module_start[m], module_start[m + 1]
            any_touch = False
            for g in range(lo, hi):
                if touching[s, g] and firmness[s, g] != 0.0:
                    any_touch = True
            if not any_touch:
                for g in range(lo, hi):
                    own[g] = 0.0
                continue
            module_mass = 0.0
            mx = 0.0
            my = 0.0
            for g in range(lo, hi):
                module_mass += mass[g]
            for g in range(lo, hi):
                mx += mass[g] * com[g, 0]
                my += mass[g] * com[g, 1]
            mx /= module_mass
            my /= module_mass
            gram[:, :] = 0.0
            for g in range(lo, hi):
                firm = firmness[s, g] if touching[s, g] else 0.0
                basis[g, 0] = 1.0
                basis[g, 1] = points[s, g, 0] - mx
                basis[g, 2] = points[s, g, 1] - my
                if firm != 0.0:
                    for i in range(3):
                        for j in range(3):
                            gram[i, j] += firm * basis[g, i] * basis[g, j]
            target[0] = module_mass * GRAVITY
            target[1] = 0.0
            target[2] = 0.0
            _pinv3_apply(gram, target, coefficients, eigen, vectors)
            held = 0.0
            for g in range(lo, hi):
                firm = firmness[s, g] if touching[s, g] else 0.0
                value = firm * (basis[g, 0] * coefficients[0] + basis[g, 1] * coefficients[1] + basis[g, 2] * coefficients[2])
                own[g] = max(value, 0.0)
                held += own[g]
            scale = module_mass * GRAVITY / max(held, 1e-300) if held > 0 else 0.0
            for g in range(lo, hi):
                own[g] *= scale
        # The ground shares the rest as a rigid body on springs, letting go of links it would pull down
        # (the most negative first; only touching links take part, every other's support stays 0).
        contacts = 0
        for g in range(links):
            support[g] = 0.0
            active[g] = touching[s, g]
            if active[g]:
                basis[g, 0] = 1.0
                basis[g, 1] = points[s, g, 0] - centre_x
                basis[g, 2] = points[s, g, 1] - centre_y
                contact_links[contacts] = g
                contacts += 1
        for _round in range(links):
            target[0] = weight
            target[1] = 0.0
            target[2] = 0.0
            gram[:, :] = 0.0
            for t in range(contacts):
                g = contact_links[t]
                if active[g]:
                    for i in range(3):
                        target[i] -= own[g] * basis[g, i]
                        for j in range(3):
                            gram[i, j] += firmness[s, g] * basis[g, i] * basis[g, j]
            _pinv3_apply(gram, target, coefficients, eigen, vectors)
            worst = -1  # the first link of the lowest support, should it be negative
            lowest = 0.0
            for t in range(contacts):
                g = contact_links[t]
                if active[g]:
                    support[g] = own[g] + firmness[s, g] * (
                        basis[g, 0] * coefficients[0] + basis[g, 1] * coefficients[1] + basis[g, 2] * coefficients[2]
                    )
                else:
                    support[g] = 0.0
                if support[g] < lowest:
                    lowest = support[g]
                    worst = g
            if worst < 0 or not lowest < -1e-9 * weight:
                break
            active[worst] = False
        carried = 0.0
        for t in range(contacts):
            g = contact_links[t]
            support[g] = max(support[g], 0.0)
            carried += support[g]
        for g in range(links):
            support[g] = support[g] * (weight / max(carried, 1e-300)) if carried > 0 else 0.0
        # Prefix sums in depth-first order: each side's force, first moment, mass and contacts.
        force_sum[0] = 0.0
        mass_sum[0] = 0.0
        moment_sum[0, 0] = 0.0
        moment_sum[0, 1] = 0.0
        contact_sum[0] = 0
        for k in range(links):
            g = order[k]
            f = support[g] - mass[g] * GRAVITY
            force_sum[k + 1] = force_sum[k] + f
            moment_sum[k + 1, 0] = moment_sum[k, 0] + (support[g] * points[s, g, 0] - (mass[g] * GRAVITY) * com[g, 0])
            moment_sum[k + 1, 1] = moment_sum[k, 1] + (support[g] * points[s, g, 1] - (mass[g] * GRAVITY) * com[g, 1])
            mass_sum[k + 1] = mass_sum[k] + mass[g]
            contact_sum[k + 1] = contact_sum[k] + (1 if touching[s, g] else 0)
        # Every cut: where it is, which way it points, and the wrench it holds its far side with.
        for c in range(cuts):
            lo, hi = cut_first[c], cut_last[c]
            far_force = force_sum[hi] - force_sum[lo]
            far_x = moment_sum[hi, 0] - moment_sum[lo, 0]
            far_y = moment_sum[hi, 1] - moment_sum[lo, 1]
            far_mass = mass_sum[hi] - mass_sum[lo]
            far_contacts = contact_sum[hi] - contact_sum[lo]
            far_touch = far_contacts > 0
            near_touch = (contact_sum[links] - far_contacts) > 0
            if not far_touch and near_touch:
                hanging[c] = far_mass
            elif far_touch and not near_touch:
                hanging[c] = total_mass - far_mass
            else:
                hanging[c] = 0.0
            if cut_connector[c]:
                g = module_start[face_module[c]] + face_link[c]
                for i in range(3):  # the face frame's origin and normal (its columns 3 and 2) in the world
                    normal[c, i] = pose[g, i, 0] * face_frame[c, 0, 2] + pose[g, i, 1] * face_frame[c, 1, 2]
                    normal[c, i] += pose[g, i, 2] * face_frame[c, 2, 2]
                    origin[c, i] = pose[g, i, 0] * face_frame[c, 0, 3] + pose[g, i, 1] * face_frame[c, 1, 3]
                    origin[c, i] += pose[g, i, 2] * face_frame[c, 2, 3]
                    origin[c, i] += pose[g, i, 3]
            else:
                g = cut_link[c]
                for i in range(3):
                    origin[c, i] = pose[g, i, 3]
                    normal[c, i] = (
                        pose[g, i, 0] * cut_axis[c, 0] + pose[g, i, 1] * cut_axis[c, 1] + pose[g, i, 2] * cut_axis[c, 2]
                    )
            force[c, 0] = 0.0
            force[c, 1] = 0.0
            force[c, 2] = -far_force
            moment[c, 0] = -(far_y - far_force * origin[c, 1])
            moment[c, 1] = -(far_force * origin[c, 0] - far_x)
            moment[c, 2] = 0.0
        if loops > 0:
            _close_loops(
                pose, module_start, loop_rows, loop_sign, loop_face_module, loop_face_link, loop_face_frame,
                cut_connector, origin, normal, force, moment, force_compliance, moment_compliance, servo_compliance,
                system, right, point, groups, group_of, group_sign, group_sums, group_moments,
                group_count, lever, cross, spare,
            )  # fmt: skip
            for c in range(cuts):
                if on_loop[c]:
                    hanging[c] = 0.0
        # Against the limits.
        for c in range(cuts):
            pull = force[c, 0] * normal[c, 0] + force[c, 1] * normal[c, 1] + force[c, 2] * normal[c, 2]
            along = moment[c, 0] * normal[c, 0] + moment[c, 1] * normal[c, 1] + moment[c, 2] * normal[c, 2]
            shear = 0.0
            bending = 0.0
            for i in range(3):
                a = force[c, i] - pull * normal[c, i]
                b = moment[c, i] - along * normal[c, i]
                shear += a * a
                bending += b * b
            shear = np.sqrt(shear)
            bending = np.sqrt(bending)
            if cut_connector[c]:
                fraction[s, c] = max(
                    max(max(pull, 0.0) / connector_limits[c, 0], shear / connector_limits[c, 1]),
                    bending / connector_limits[c, 2],
                )
                detail[s, c, 0] = pull
                detail[s, c, 1] = shear
                detail[s, c, 2] = bending
            else:
                fraction[s, c] = abs(along) / torque_limit[c]
                detail[s, c, 0] = abs(along)
                detail[s, c, 1] = 0.0
                detail[s, c, 2] = 0.0
            detail[s, c, 3] = hanging[c]


@njit(cache=True)
def _loop_groups(loop_sign: np.ndarray, group_of: np.ndarray, group_sign: np.ndarray) -> int:  # pragma: no cover
    """Group the cuts on loops by the loops they carry, with which signs (rows of ``loop_sign``): each row's
    group into ``group_of``, each group's signs into ``group_sign``; returns the number of groups."""
    rows, loops = loop_sign.shape
    groups = 0
    for r in range(rows):
        found = -1
        for g in range(groups):
            same = True
            for k in range(loops):
                if group_sign[g, k] != loop_sign[r, k]:
                    same = False
                    break
            if same:
                found = g
                break
        if found < 0:
            found = groups
            for k in range(loops):
                group_sign[found, k] = loop_sign[r, k]
            groups += 1
        group_of[r] = found
    return groups


@njit(cache=True)
def _cross_matrix(x: float, y: float, z: float, out: np.ndarray) -> None:  # pragma: no cover - compiled
    """``out`` = [v]×, the matrix of ``v × ·``."""
    out[0, 0], out[0, 1], out[0, 2] = 0.0, -z, y
    out[1, 0], out[1, 1], out[1, 2] = z, 0.0, -x
    out[2, 0], out[2, 1], out[2, 2] = -y, x, 0.0


@njit(cache=True)
def _close_loops(  # noqa: PLR0913, PLR0915  # pragma: no cover - compiled
    pose: np.ndarray,  # (G, 3, 4) each link's world pose
    module_start: np.ndarray,
    loop_rows: np.ndarray,
    loop_sign: np.ndarray,
    loop_face_module: np.ndarray,
    loop_face_link: np.ndarray,
    loop_face_frame: np.ndarray,
    cut_connector: np.ndarray,
    origin: np.ndarray,
    normal: np.ndarray,
    force: np.ndarray,
    moment: np.ndarray,
    force_compliance: float,
    moment_compliance: float,
    servo_compliance: np.ndarray,
    system: np.ndarray,
    right: np.ndarray,
    point: np.ndarray,
    groups: int,
    group_of: np.ndarray,  # (R,) each cut's group (_loop_groups)
    group_sign: np.ndarray,  # (R, K) each group's signs
    sums: np.ndarray,  # scratch (R, 3, 3, 3): each group's S0, S1, S2
    moments: np.ndarray,  # scratch (R, 3, 3): each group's T0, T1 and force sum
    count: np.ndarray,  # scratch (R,)
    lever: np.ndarray,  # scratch (K, 3, 3, 3): each loop's [p]×, [p]×ᵀ·S0, [p]×ᵀ·S1
    cross: np.ndarray,  # scratch (3, 3): [o]×
    spare: np.ndarray,  # scratch like ``system``
) -> None:
    """The least strain energy around the loops (see ``LoadModel._close_loops``), for one state.

    Cut r on the loops carries loop connection k's force f_k and moment m_k with sign s_rk, at the lever
    ``p_k − o_r`` from the cut's origin o_r to the connection's face p_k: its moment is
    ``s_rk ([p_k]× − [o_r]×) f_k + s_rk m_k``. The energy's system sums, over the cuts, products of those
    matrices with the cut's compliance C_r. Cuts that carry the same loops with the same signs are summed
    first, as S0 = ΣC_r, S1 = ΣC_r[o_r]×, S2 = Σ[o_r]×ᵀC_r[o_r]× (and the same of their own wrenches), so
    the blocks of each pair of loops are formed once a group, not once a cut. C_r is μI for a connector and
    μI + σ n nᵀ for a joint about n, so its products come in closed form: with w = n × o,
    C[o]× = μ[o]× + σ n wᵀ and [o]×ᵀC[o]× = μ(|o|²I − o oᵀ) + σ w wᵀ.
    """
    rows = loop_rows.shape[0]
    loops = loop_sign.shape[1]
    half = 3 * loops
    for k in range(loops):  # where each loop connection's child face is
        g = module_start[loop_face_module[k]] + loop_face_link[k]
        for i in range(3):
            point[k, i] = (
                pose[g, i, 0] * loop_face_frame[k, 0, 3]
                + pose[g, i, 1] * loop_face_frame[k, 1, 3]
                + pose[g, i, 2] * loop_face_frame[k, 2, 3]
                + pose[g, i, 3]
            )
    sums[:groups] = 0.0
    moments[:groups] = 0.0
    count[:groups] = 0.0
    ox = cross
    for r in range(rows):
        c = loop_rows[r]
        q = group_of[r]
        # C = μ I (+ σ n nᵀ at a joint): its products with [o]× and M in closed form.
        mu = moment_compliance
        sigma = 0.0 if cut_connector[c] else servo_compliance[c]
        ox0, oy0, oz0 = origin[c, 0], origin[c, 1], origin[c, 2]
        n0, n1, n2 = normal[c, 0], normal[c, 1], normal[c, 2]
        m0, m1, m2 = moment[c, 0], moment[c, 1], moment[c, 2]
        nm = sigma * (n0 * m0 + n1 * m1 + n2 * m2)
        c_m0 = mu * m0 + nm * n0  # C·M
        c_m1 = mu * m1 + nm * n1
        c_m2 = mu * m2 + nm * n2
        moments[q, 0, 0] += c_m0  # T0 = Σ C·M
        moments[q, 0, 1] += c_m1
        moments[q, 0, 2] += c_m2
        moments[q, 1, 0] += c_m1 * oz0 - c_m2 * oy0  # T1 = Σ [o]×ᵀ·C·M = Σ (C·M) × o
        moments[q, 1, 1] += c_m2 * ox0 - c_m0 * oz0
        moments[q, 1, 2] += c_m0 * oy0 - c_m1 * ox0
        moments[q, 2, 0] += force[c, 0]  # Σ F
        moments[q, 2, 1] += force[c, 1]
        moments[q, 2, 2] += force[c, 2]
        _cross_matrix(ox0, oy0, oz0, ox)
        w0 = n1 * oz0 - n2 * oy0  # w = n × o, so that nᵀ[o]× = wᵀ
        w1 = n2 * ox0 - n0 * oz0
        w2 = n0 * oy0 - n1 * ox0
        oo = ox0 * ox0 + oy0 * oy0 + oz0 * oz0
        nv = (n0, n1, n2)
        wv = (w0, w1, w2)
        ov = (ox0, oy0, oz0)
        for i in range(3):
            for j in range(3):
                add0 = sigma * nv[i] * nv[j]  # S0 += C
                add1 = mu * ox[i, j] + sigma * nv[i] * wv[j]  # S1 += C[o]×
                add2 = sigma * wv[i] * wv[j] - mu * ov[i] * ov[j]  # S2 += [o]×ᵀC[o]× = μ(|o|²I − ooᵀ) + σ wwᵀ
                if i == j:
                    add0 += mu
                    add2 += mu * oo
                sums[q, 0, i, j] += add0
                sums[q, 1, i, j] += add1
                sums[q, 2, i, j] += add2
        count[q] += 1.0
    system[:, :] = 0.0
    right[:] = 0.0
    for q in range(groups):
        s0, s1, s2 = sums[q, 0], sums[q, 1], sums[q, 2]
        for k in range(loops):
            if group_sign[q, k] == 0.0:
                continue
            px = lever[k, 0]
            _cross_matrix(point[k, 0], point[k, 1], point[k, 2], px)
            for i in range(3):
                for j in range(3):
                    lever[k, 1, i, j] = px[0, i] * s0[0, j] + px[1, i] * s0[1, j] + px[2, i] * s0[2, j]
                    lever[k, 2, i, j] = px[0, i] * s1[0, j] + px[1, i] * s1[1, j] + px[2, i] * s1[2, j]
        for k1 in range(loops):
            sign1 = group_sign[q, k1]
            if sign1 == 0.0:
                continue
            a0 = 3 * k1
            a_k1, b_k1 = lever[k1, 1], lever[k1, 2]
            for k2 in range(loops):
                sign2 = group_sign[q, k2]
                if sign2 == 0.0:
                    continue
                b0 = 3 * k2
                both = sign1 * sign2
                p_k2, b_k2 = lever[k2, 0], lever[k2, 2]
                for a in range(3):
                    for b in range(3):
                        ff = a_k1[a, 0] * p_k2[0, b] + a_k1[a, 1] * p_k2[1, b] + a_k1[a, 2] * p_k2[2, b]
                        ff += s2[a, b] - b_k1[a, b] - b_k2[b, a]
                        ff *= both
                        if a == b:
                            ff += force_compliance * both * count[q]
                        fm = both * (a_k1[a, b] - s1[b, a])
                        system[a0 + a, b0 + b] += ff
                        system[a0 + a, half + b0 + b] += fm
                        system[half + b0 + b, a0 + a] += fm
                        system[half + a0 + a, half + b0 + b] += both * s0[a, b]
            p_k1 = lever[k1, 0]
            t0, t1, f = moments[q, 0], moments[q, 1], moments[q, 2]
            for a in range(3):
                right[a0 + a] += force_compliance * sign1 * f[a]
                right[a0 + a] += sign1 * (p_k1[0, a] * t0[0] + p_k1[1, a] * t0[1] + p_k1[2, a] * t0[2] - t1[a])
                right[half + a0 + a] += sign1 * t0[a]
    for a in range(2 * half):
        right[a] = -right[a]
    _solve_symmetric(system, right, spare)  # right becomes x: the loop connections' forces, then their moments
    for r in range(rows):
        c = loop_rows[r]
        for k in range(loops):
            sign = loop_sign[r, k]
            if sign == 0.0:
                continue
            lx, ly, lz = point[k, 0] - origin[c, 0], point[k, 1] - origin[c, 1], point[k, 2] - origin[c, 2]
            fx, fy, fz = right[3 * k], right[3 * k + 1], right[3 * k + 2]
            force[c, 0] += sign * fx
            force[c, 1] += sign * fy
            force[c, 2] += sign * fz
            moment[c, 0] += sign * (ly * fz - lz * fy) + sign * right[half + 3 * k]
            moment[c, 1] += sign * (lz * fx - lx * fz) + sign * right[half + 3 * k + 1]
            moment[c, 2] += sign * (lx * fy - ly * fx) + sign * right[half + 3 * k + 2]


@njit(cache=True)
def centre_of_mass_kernel(  # pragma: no cover - compiled
    module_poses: np.ndarray,  # (N, M, 4, 4)
    local: np.ndarray,  # (N, M, L, 4, 4)
    mass: np.ndarray,  # (M, L), zero past a module's own links
    centre: np.ndarray,  # (M, L, 3) each link's centre of mass in its frame
    payload: np.ndarray,  # (N, M) kg held at each module's centre
    out: np.ndarray,  # (N, 3)
) -> None:
    """Each state's centre of mass: each module's first moment in its own frame, turned and moved."""
    n, modules, links = local.shape[0], local.shape[1], local.shape[2]
    design_mass = 0.0
    for m in range(modules):
        for li in range(links):
            design_mass += mass[m, li]
    for s in range(n):
        tx, ty, tz = 0.0, 0.0, 0.0
        held = 0.0
        for m in range(modules):
            bx, by, bz, module_mass = 0.0, 0.0, 0.0, 0.0
            for li in range(links):
                w = mass[m, li]
                if w == 0.0:
                    continue
                pose = local[s, m, li]
                c0, c1, c2 = centre[m, li, 0], centre[m, li, 1], centre[m, li, 2]
                bx += w * (pose[0, 0] * c0 + pose[0, 1] * c1 + pose[0, 2] * c2 + pose[0, 3])
                by += w * (pose[1, 0] * c0 + pose[1, 1] * c1 + pose[1, 2] * c2 + pose[1, 3])
                bz += w * (pose[2, 0] * c0 + pose[2, 1] * c1 + pose[2, 2] * c2 + pose[2, 3])
                module_mass += w
            p = module_poses[s, m]
            weight = module_mass + payload[s, m]
            tx += p[0, 0] * bx + p[0, 1] * by + p[0, 2] * bz + weight * p[0, 3]
            ty += p[1, 0] * bx + p[1, 1] * by + p[1, 2] * bz + weight * p[1, 3]
            tz += p[2, 0] * bx + p[2, 1] * by + p[2, 2] * bz + weight * p[2, 3]
            held += payload[s, m]
        total = design_mass + held
        out[s, 0], out[s, 1], out[s, 2] = tx / total, ty / total, tz / total


POLYGON, LINE, POINT = 0, 1, 2  # the support kinds of support_margins_kernel, by code


@njit(cache=True)
def _segment_distance(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:  # pragma: no cover
    dx, dy = bx - ax, by - ay
    length = dx * dx + dy * dy
    t = 0.0 if length == 0.0 else min(max(((px - ax) * dx + (py - ay) * dy) / length, 0.0), 1.0)
    ex, ey = px - (ax + t * dx), py - (ay + t * dy)
    return np.sqrt(ex * ex + ey * ey)


@njit(cache=True)
def _turns_left(hull: np.ndarray, size: int, x: float, y: float) -> bool:  # pragma: no cover - compiled
    """Whether the chain's last two points and (x, y) turn counterclockwise (strictly: not on a line)."""
    ax, ay, bx, by = hull[size - 2, 0], hull[size - 2, 1], hull[size - 1, 0], hull[size - 1, 1]
    return (bx - ax) * (y - ay) - (by - ay) * (x - ax) > 0.0


@njit(cache=True)
def support_margins_kernel(  # noqa: PLR0912, PLR0915  # pragma: no cover - compiled
    points: np.ndarray,  # (N, C, 3) candidate contact points
    touching: np.ndarray,  # (N, C) bool
    com: np.ndarray,  # (N, 3) centres of mass
    rows: np.ndarray,  # (R,) the states to judge
    margin: np.ndarray,  # out (N,)
    kind: np.ndarray,  # out (N,) POLYGON, LINE or POINT
    vertices: np.ndarray,  # out (N, C, 2) the support polygon (a line's two ends, a point), in order
    count: np.ndarray,  # out (N,) how many vertices
) -> None:
    """:func:`~modcad.verify.stability.support_margin` of the touching points of each state ``rows``: the same
    points (rounded to 1e-9 m, duplicates dropped), the same test for a line (the smaller singular value of
    the spread under 1e-9 of the larger), and the convex hull by the monotone chain (counterclockwise from
    the lowest x, points on an edge dropped, as Qhull drops them); the margin is minus the largest signed
    distance to an edge's line when inside, else minus the distance to the nearest edge."""
    capacity = points.shape[1]
    xy = np.empty((capacity, 2))
    hull = np.empty((2 * capacity + 1, 2))
    for r in range(rows.shape[0]):
        s = rows[r]
        px, py = com[s, 0], com[s, 1]
        k = 0
        for c in range(capacity):
            if touching[s, c]:
                xy[k, 0] = np.rint(points[s, c, 0] * 1e9) / 1e9
                xy[k, 1] = np.rint(points[s, c, 1] * 1e9) / 1e9
                k += 1
        for i in range(1, k):  # sort by x then y (insertion: a few points)
            x0, y0 = xy[i, 0], xy[i, 1]
            j = i - 1
            while j >= 0 and (xy[j, 0] > x0 or (xy[j, 0] == x0 and xy[j, 1] > y0)):
                xy[j + 1, 0], xy[j + 1, 1] = xy[j, 0], xy[j, 1]
                j -= 1
            xy[j + 1, 0], xy[j + 1, 1] = x0, y0
        unique = 0
        for i in range(k):
            if unique == 0 or xy[i, 0] != xy[unique - 1, 0] or xy[i, 1] != xy[unique - 1, 1]:
                xy[unique, 0], xy[unique, 1] = xy[i, 0], xy[i, 1]
                unique += 1
        if unique == 1:
            margin[s] = -np.sqrt((px - xy[0, 0]) ** 2 + (py - xy[0, 1]) ** 2)
            kind[s] = POINT
            vertices[s, 0, 0], vertices[s, 0, 1] = xy[0, 0], xy[0, 1]
            count[s] = 1
            continue
        mx, my = 0.0, 0.0
        for i in range(unique):
            mx += xy[i, 0]
            my += xy[i, 1]
        mx /= unique
        my /= unique
        sxx, sxy, syy = 0.0, 0.0, 0.0
        for i in range(unique):
            dx, dy = xy[i, 0] - mx, xy[i, 1] - my
            sxx += dx * dx
            sxy += dx * dy
            syy += dy * dy
        # The spread's singular values are the square roots of its scatter matrix's eigenvalues.
        half_trace, root = 0.5 * (sxx + syy), np.sqrt(0.25 * (sxx - syy) ** 2 + sxy * sxy)
        large, small = np.sqrt(max(half_trace + root, 0.0)), np.sqrt(max(half_trace - root, 0.0))
        if unique == 2 or small < 1e-9 * max(large, 1e-12):
            if abs(sxy) > 0.0:
                ux, uy = sxy, half_trace + root - sxx
            elif sxx >= syy:
                ux, uy = 1.0, 0.0
            else:
                ux, uy = 0.0, 1.0
            norm = np.sqrt(ux * ux + uy * uy)
            ux, uy = ux / norm, uy / norm
            low, high = np.inf, -np.inf
            for i in range(unique):
                t = (xy[i, 0] - mx) * ux + (xy[i, 1] - my) * uy
                low, high = min(low, t), max(high, t)
            ax, ay, bx, by = mx + low * ux, my + low * uy, mx + high * ux, my + high * uy
            margin[s] = -_segment_distance(px, py, ax, ay, bx, by)
            kind[s] = LINE
            vertices[s, 0, 0], vertices[s, 0, 1], vertices[s, 1, 0], vertices[s, 1, 1] = ax, ay, bx, by
            count[s] = 2
            continue
        size = 0  # the lower chain, then the upper
        for i in range(unique):
            while size >= 2 and not _turns_left(hull, size, xy[i, 0], xy[i, 1]):
                size -= 1
            hull[size, 0], hull[size, 1] = xy[i, 0], xy[i, 1]
            size += 1
        lower = size + 1
        for i in range(unique - 2, -1, -1):
            while size >= lower and not _turns_left(hull, size, xy[i, 0], xy[i, 1]):
                size -= 1
            hull[size, 0], hull[size, 1] = xy[i, 0], xy[i, 1]
            size += 1
        size -= 1  # the last is the first again
        if size < 3:  # flat after all (as Qhull refuses it): the nearest point, on a line
            nearest = np.inf
            for i in range(unique):
                nearest = min(nearest, np.sqrt((px - xy[i, 0]) ** 2 + (py - xy[i, 1]) ** 2))
            margin[s] = -nearest
            kind[s] = LINE
            vertices[s, 0, 0], vertices[s, 0, 1], vertices[s, 1, 0], vertices[s, 1, 1] = xy[0, 0], xy[0, 1], xy[1, 0], xy[1, 1]
            count[s] = 2
            continue
        worst = -np.inf  # the largest signed distance to an edge's line (outward positive)
        for i in range(size):
            ax, ay = hull[i, 0], hull[i, 1]
            bx, by = hull[i + 1, 0], hull[i + 1, 1]
            nx, ny = by - ay, ax - bx
            length = np.sqrt(nx * nx + ny * ny)
            worst = max(worst, (nx * (px - ax) + ny * (py - ay)) / length)
        if worst <= 0.0:
            margin[s] = -worst
        else:
            outside = np.inf
            for i in range(size):
                outside = min(outside, _segment_distance(px, py, hull[i, 0], hull[i, 1], hull[i + 1, 0], hull[i + 1, 1]))
            margin[s] = -outside
        kind[s] = POLYGON
        for i in range(size):
            vertices[s, i, 0], vertices[s, i, 1] = hull[i, 0], hull[i, 1]
        count[s] = size


@njit(cache=True)
def link_contact_kernel(  # pragma: no cover - compiled
    points: np.ndarray,  # (N, C, 3) candidate contact points
    touching: np.ndarray,  # (N, C) bool
    order: np.ndarray,  # (C,) the points by link, in their order within a link
    link_of: np.ndarray,  # (C,) each point's link (of the design)
    tolerance: float,  # m: the contact band
    contact: np.ndarray,  # out (N, links) bool
    point: np.ndarray,  # out (N, links, 3)
    stiffness: np.ndarray,  # out (N, links)
) -> None:
    """:func:`~modcad.verify.verify.link_contact`: each link's touching points summed in their order, their
    mean, and how firmly the link stands (1 at the lowest, 0.01 at the band's edge, 0 off the ground)."""
    n, links = contact.shape
    count = np.empty(links)
    for s in range(n):
        count[:] = 0.0
        point[s] = 0.0
        for k in range(order.shape[0]):
            c = order[k]
            if touching[s, c]:
                li = link_of[c]
                count[li] += 1.0
                for i in range(3):
                    point[s, li, i] += points[s, c, i]
        lowest = np.inf
        for li in range(links):
            contact[s, li] = count[li] > 0.0
            if contact[s, li]:
                for i in range(3):
                    point[s, li, i] /= count[li]
                lowest = min(lowest, point[s, li, 2])
        for li in range(links):
            if contact[s, li]:
                firm = 1.0 - (point[s, li, 2] - lowest) / tolerance
                stiffness[s, li] = min(max(firm, 0.01), 1.0)
            else:
                stiffness[s, li] = 0.0


@njit(cache=True)
def margin_bound_kernel(  # pragma: no cover - compiled
    points: np.ndarray,  # (N, C, 3) candidate contact points
    touching: np.ndarray,  # (N, C) bool
    com: np.ndarray,  # (N, 3)
    margin: np.ndarray,  # (N,) the judged states' margins
    polygon: np.ndarray,  # (N,) bool: judged a polygon
    floor: float,  # a reference margin must be above this to bound anything
    slack: float,  # m taken off every bound (the hull's rounding)
    reference: np.ndarray,  # (K,) judged states
    at: np.ndarray,  # (K,) the states to bound from them
    out: np.ndarray,  # out (K,)
) -> None:
    """The lower bound of :func:`~modcad.verify.stability.support` with ``certify``: the reference's margin less
    how far the centre of mass and the touching points moved (−inf where the touching points differ or the
    reference is not a stable polygon)."""
    for k in range(at.shape[0]):
        r, s = reference[k], at[k]
        if not (polygon[r] and margin[r] > floor):
            out[k] = -np.inf
            continue
        same = True
        feet = 0.0
        for c in range(points.shape[1]):
            if touching[s, c] != touching[r, c]:
                same = False
                break
            if touching[r, c]:
                dx, dy = points[s, c, 0] - points[r, c, 0], points[s, c, 1] - points[r, c, 1]
                feet = max(feet, np.sqrt(dx * dx + dy * dy))
        if not same:
            out[k] = -np.inf
            continue
        dx, dy = com[s, 0] - com[r, 0], com[s, 1] - com[r, 1]
        out[k] = margin[r] - (np.sqrt(dx * dx + dy * dy) + feet) - slack
