"""The elastic system of a design's many loops, condensed, then solved (numba kernels).

This is the arithmetic of :meth:`LoadModel._close_loops_sparse
<modcad.verify.force.LoadModel._close_loops_sparse>`, the displacement method for designs with many
loops (a lattice). Each link on a loop is a node that moves by a small twist u = (v, ω) about its
own origin p; each cut on a loop is a spring between its near and far node at the cut's origin o,
of stiffness k = diag(k₀ I, K_m): K_m inverts the moment compliance I/k₁ + c a aᵀ (c the joint's
servo compliance about its axis a, 0 for a connector), by Sherman and Morrison's formula. A node's
twist seen at the cut is T u = (v − d × ω, ω) with d = o − p, so between nodes x and y the spring
adds, in closed form ([d]× the cross-product matrix, [a]×[b]× = b aᵀ − (a·b) I),

    Tₓᵀ k T_y = [[k₀ I,      −k₀ [d_y]×             ],
                 [k₀ [dₓ]×,  −k₀ [dₓ]×[d_y]× + K_m  ]],

to the stiffness K: +Tₓᵀ k Tₓ on a free node's diagonal block, −T_nᵀ k T_f between near and far.

Most nodes of a lattice (a module's wheels, its hinge and its front plate) lie between exactly two
others. They are eliminated first, exactly: Gaussian elimination by 6 × 6 blocks, in which a node
between x and y leaves a block between x and y and no fill elsewhere (:func:`elimination_plan`
chooses them, and the order, once per design). What is left (a lattice's bodies, a fifth of the
size) goes to the sparse factorization; then the eliminated twists are found back in the reverse
order, and each spring's wrench on its far side is −k (T_f u_f − T_n u_n).

What is left is symmetric positive definite. It is factorized by CHOLMOD's supernodal Cholesky
(SuiteSparse, through cvxopt) when cvxopt is installed, with the fill-reducing order analysed once
per design; otherwise by SciPy's SuperLU in its symmetric mode (no pivoting). On a 10,000-module
lattice CHOLMOD is about four times faster.
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np
import scipy.sparse
import scipy.sparse.linalg
from numba import njit
from numpy.typing import NDArray

try:  # CHOLMOD, when present
    import cvxopt
    import cvxopt.cholmod
except ImportError:  # pragma: no cover - cvxopt is installed with modcad; SuperLU stands in without it
    cvxopt = None

Array = NDArray[np.float64]


@njit(cache=True)
def _remove(neighbour: np.ndarray, via: np.ndarray, degree: np.ndarray, x: int, i: int) -> None:  # pragma: no cover
    """Take ``i`` out of node ``x``'s neighbours (its last neighbour takes the place)."""
    for k in range(degree[x]):
        if neighbour[x, k] == i:
            last = degree[x] - 1
            neighbour[x, k], via[x, k] = neighbour[x, last], via[x, last]
            neighbour[x, last], via[x, last] = -1, -1
            degree[x] = last
            return


@njit(cache=True)
def elimination_plan(  # pragma: no cover - compiled
    slot_a: np.ndarray, slot_b: np.ndarray, free: np.ndarray, max_degree: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Which free nodes to eliminate before the factorization, and in what order: every node with at
    most two neighbours, and every node that comes down to two as others go (eliminating a node between
    x and y never adds a neighbour to x or y, so degrees only fall); a ring or a tree goes entirely.

    ``slot_a``, ``slot_b`` (S,): the pairs of free nodes that some spring joins, each pair once
    (``slot_a < slot_b``). Returns the pairs' nodes ``a``, ``b`` for every slot (those given, then one
    for each elimination that joins two nodes not yet neighbours), the steps (T, 6): the node
    eliminated, its neighbours x and y (−1 where it has fewer) with the slots to them, and the slot
    between x and y (−1 when it has no y); and which nodes were eliminated.
    """
    nodes, given = free.size, slot_a.size
    a_of = np.empty(given + nodes, dtype=np.int64)
    b_of = np.empty(given + nodes, dtype=np.int64)
    a_of[:given], b_of[:given] = slot_a, slot_b
    slots = given
    neighbour = np.full((nodes, max(max_degree, 1)), -1, dtype=np.int64)
    via = np.full((nodes, max(max_degree, 1)), -1, dtype=np.int64)
    degree = np.zeros(nodes, dtype=np.int64)
    for s in range(given):
        a, b = slot_a[s], slot_b[s]
        neighbour[a, degree[a]], via[a, degree[a]] = b, s
        degree[a] += 1
        neighbour[b, degree[b]], via[b, degree[b]] = a, s
        degree[b] += 1
    steps = np.full((nodes, 6), -1, dtype=np.int64)
    eliminated = np.zeros(nodes, dtype=np.bool_)
    queue = np.empty(3 * nodes + 1, dtype=np.int64)  # each elimination queues at most its two neighbours
    head, tail = 0, 0
    for j in range(nodes):
        if free[j] and degree[j] <= 2:
            queue[tail] = j
            tail += 1
    count = 0
    while head < tail:
        i = queue[head]
        head += 1
        if eliminated[i] or degree[i] > 2:
            continue
        eliminated[i] = True
        steps[count, 0] = i
        d = degree[i]
        x, sx = (neighbour[i, 0], via[i, 0]) if d >= 1 else (-1, -1)
        y, sy = (neighbour[i, 1], via[i, 1]) if d == 2 else (-1, -1)
        steps[count, 1], steps[count, 2], steps[count, 3], steps[count, 4] = x, sx, y, sy
        if x >= 0:
            _remove(neighbour, via, degree, x, i)
        if y >= 0:
            _remove(neighbour, via, degree, y, i)
            sxy = -1
            for k in range(degree[x]):
                if neighbour[x, k] == y:
                    sxy = via[x, k]
            if sxy < 0:  # x and y become neighbours: a slot of their own, in i's places
                sxy = slots
                a_of[sxy], b_of[sxy] = min(x, y), max(x, y)
                slots += 1
                neighbour[x, degree[x]], via[x, degree[x]] = y, sxy
                degree[x] += 1
                neighbour[y, degree[y]], via[y, degree[y]] = x, sxy
                degree[y] += 1
            steps[count, 5] = sxy
        for z in (x, y):
            if z >= 0 and not eliminated[z] and degree[z] <= 2:
                queue[tail] = z
                tail += 1
        count += 1
    return a_of[:slots].copy(), b_of[:slots].copy(), steps[:count].copy(), eliminated


@njit(cache=True)
def _spring_block(k0: float, moment: np.ndarray, dx: np.ndarray, dy: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover
    """``out = Tₓᵀ k T_y`` (6 × 6) for a spring at offsets ``dx``, ``dy`` from the two nodes' origins."""
    out[:, :] = 0.0
    dot = dx[0] * dy[0] + dx[1] * dy[1] + dx[2] * dy[2]
    for r in range(3):
        out[r, r] = k0
        for c in range(3):
            # −k₀ [dₓ]×[d_y]× = −k₀ (d_y dₓᵀ − (dₓ·d_y) I), plus K_m
            out[3 + r, 3 + c] = moment[r, c] - k0 * dy[r] * dx[c]
        out[3 + r, 3 + r] += k0 * dot
    # −k₀ [d_y]× (upper right) and k₀ [dₓ]× (lower left)
    out[0, 4], out[0, 5], out[1, 3] = k0 * dy[2], -k0 * dy[1], -k0 * dy[2]
    out[1, 5], out[2, 3], out[2, 4] = k0 * dy[0], k0 * dy[1], -k0 * dy[0]
    out[4, 0], out[5, 0], out[3, 1] = k0 * dx[2], -k0 * dx[1], -k0 * dx[2]
    out[5, 1], out[3, 2], out[4, 2] = k0 * dx[0], k0 * dx[1], -k0 * dx[0]


@njit(cache=True)
def _moment_stiffness(k1: float, c: float, a: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover - compiled
    """``out`` = (I/k₁ + c a aᵀ)⁻¹ = k₁ I − k₁² c / (1 + c k₁ |a|²) · a aᵀ (Sherman–Morrison)."""
    scale = k1 * k1 * c / (1.0 + c * k1 * (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]))
    for r in range(3):
        for q in range(3):
            out[r, q] = -scale * a[r] * a[q]
        out[r, r] += k1


@njit(cache=True)
def _cholesky(a: np.ndarray, low: np.ndarray) -> None:  # pragma: no cover - compiled
    """The lower Cholesky factor ``low`` of a symmetric positive definite 6 × 6 ``a`` (its lower triangle read)."""
    for j in range(6):
        s = a[j, j]
        for k in range(j):
            s -= low[j, k] * low[j, k]
        low[j, j] = np.sqrt(s)
        for i in range(j + 1, 6):
            s = a[i, j]
            for k in range(j):
                s -= low[i, k] * low[j, k]
            low[i, j] = s / low[j, j]
        for i in range(j):
            low[i, j] = 0.0


@njit(cache=True)
def _forward(low: np.ndarray, b: np.ndarray, columns: int) -> None:  # pragma: no cover - compiled
    """``b ← L⁻¹ b`` in place for the first ``columns`` columns of ``b`` (6 × k), ``low`` = L lower triangular."""
    for col in range(columns):
        for i in range(6):
            s = b[i, col]
            for k in range(i):
                s -= low[i, k] * b[k, col]
            b[i, col] = s / low[i, i]


@njit(cache=True)
def _backward(low: np.ndarray, b: np.ndarray) -> None:  # pragma: no cover - compiled
    """``b ← L⁻ᵀ b`` in place for a vector ``b`` (6), ``low`` = L lower triangular."""
    for i in range(5, -1, -1):
        s = b[i]
        for k in range(i + 1, 6):
            s -= low[k, i] * b[k]
        b[i] = s / low[i, i]


@njit(cache=True)
def _block_to(blocks: np.ndarray, a_of: np.ndarray, slot: int, i: int, out: np.ndarray) -> None:  # pragma: no cover
    """``out`` = K(i, other end of ``slot``): the slot's block as stored (rows of its node a) or its transpose."""
    if a_of[slot] == i:
        out[:, :] = blocks[slot]
    else:
        out[:, :] = blocks[slot].T


@njit(cache=True)
def _subtract_gram(w: np.ndarray, first: int, out: np.ndarray) -> None:  # pragma: no cover - compiled
    """``out −= Wᵀ W`` for the 6 × 6 W in columns ``first`` … ``first + 5`` of ``w`` (symmetric: a triangle, mirrored)."""
    for r in range(6):
        for c in range(r + 1):
            s = 0.0
            for k in range(6):
                s += w[k, first + r] * w[k, first + c]
            out[r, c] -= s
            if c != r:
                out[c, r] -= s


@njit(cache=True)
def _subtract_cross(w: np.ndarray, first: int, second: int, out: np.ndarray, transpose: bool) -> None:  # pragma: no cover
    """``out −= Aᵀ B`` (``transpose``: its transpose, ``out −= Bᵀ A``) for the 6 × 6 A and B in the columns
    from ``first`` and from ``second`` of ``w``."""
    for r in range(6):
        for c in range(6):
            s = 0.0
            for k in range(6):
                s += w[k, first + r] * w[k, second + c]
            if transpose:
                out[c, r] -= s
            else:
                out[r, c] -= s


@njit(cache=True)
def _subtract_applied(w: np.ndarray, first: int, column: int, out: np.ndarray) -> None:  # pragma: no cover - compiled
    """``out −= Aᵀ v`` for the 6 × 6 A in columns from ``first`` of ``w`` and the vector v in its ``column``."""
    for r in range(6):
        s = 0.0
        for k in range(6):
            s += w[k, first + r] * w[k, column]
        out[r] -= s


@njit(cache=True)
def _subtract_times(a: np.ndarray, v: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover - compiled
    """``out −= a v`` for a 6 × 6 ``a`` and vectors ``v``, ``out``."""
    for r in range(6):
        s = 0.0
        for k in range(6):
            s += a[r, k] * v[k]
        out[r] -= s


@njit(cache=True)
def condense(  # noqa: PLR0913, PLR0915  # pragma: no cover - compiled
    near: np.ndarray,
    far: np.ndarray,
    spring_slot: np.ndarray,
    origin: np.ndarray,
    position: np.ndarray,
    k0: float,
    k1: float,
    compliance: np.ndarray,
    axis: np.ndarray,
    load: np.ndarray,
    free: np.ndarray,
    a_of: np.ndarray,
    steps: np.ndarray,
    remaining: np.ndarray,
    alive: np.ndarray,
    diagonal: np.ndarray,
    blocks: np.ndarray,
    factor: np.ndarray,
    gain: np.ndarray,
    rest: np.ndarray,
    values: np.ndarray,
    right: np.ndarray,
) -> None:
    """Assemble the stiffness of the springs (``near``, ``far`` (E,) nodes; ``spring_slot`` (E,) their
    pair's slot, −1 where one end is held; ``origin`` (E, 3), ``compliance`` (E,) and ``axis`` (E, 3);
    the nodes' ``position`` (J, 3)) into each free node's ``diagonal`` block and each slot's block,
    eliminate the nodes of ``steps`` from it and from ``load`` (J, 6), keeping for :func:`expand` each
    step's ``factor`` L of its node's block D = L Lᵀ (T, 6, 6), ``gain`` L⁻¹ K(i, x) and L⁻¹ K(i, y)
    (T, 2, 6, 6) and ``rest`` L⁻¹ bᵢ (T, 6), and write what is left: the blocks of the
    ``remaining`` nodes and ``alive`` slots into ``values`` (each remaining node's diagonal block, then
    each alive slot's block, then their transposes, row by row), their loads into ``right``."""
    diagonal[:, :, :] = 0.0
    blocks[:, :, :] = 0.0
    moment = np.empty((3, 3))
    block = np.empty((6, 6))
    dn, df = np.empty(3), np.empty(3)
    for e in range(near.size):
        n, f = near[e], far[e]
        for r in range(3):
            dn[r] = origin[e, r] - position[n, r]
            df[r] = origin[e, r] - position[f, r]
        _moment_stiffness(k1, compliance[e], axis[e], moment)
        if free[f]:
            _spring_block(k0, moment, df, df, block)
            diagonal[f] += block
        if free[n]:
            _spring_block(k0, moment, dn, dn, block)
            diagonal[n] += block
        s = spring_slot[e]
        if s >= 0:  # K(near, far) = −T_nᵀ k T_f; the slot keeps K(a, b): that, or K(far, near)
            if a_of[s] == n:
                _spring_block(k0, moment, dn, df, block)
            else:
                _spring_block(k0, moment, df, dn, block)
            blocks[s] -= block
    b = load.copy()
    w = np.empty((6, 13))  # L⁻¹ [K(i, x)  K(i, y)  bᵢ], D = L Lᵀ
    for t in range(steps.shape[0]):
        i, x, sx, y, sy, sxy = steps[t, 0], steps[t, 1], steps[t, 2], steps[t, 3], steps[t, 4], steps[t, 5]
        low = factor[t]
        _cholesky(diagonal[i], low)
        w[:, :] = 0.0
        w[:, 12] = b[i]
        if x >= 0:
            _block_to(blocks, a_of, sx, i, w[:, :6])
        if y >= 0:
            _block_to(blocks, a_of, sy, i, w[:, 6:12])
        _forward(low, w, 13)
        # Eliminating i: K(p, q) −= K(i, p)ᵀ D⁻¹ K(i, q) = (L⁻¹ K(i, p))ᵀ (L⁻¹ K(i, q)), and so for b.
        if x >= 0:
            _subtract_gram(w, 0, diagonal[x])
            _subtract_applied(w, 0, 12, b[x])
        if y >= 0:
            _subtract_gram(w, 6, diagonal[y])
            _subtract_applied(w, 6, 12, b[y])
            _subtract_cross(w, 0, 6, blocks[sxy], a_of[sxy] != x)  # the slot keeps K(x, y), or its transpose
        gain[t, 0] = w[:, :6]
        gain[t, 1] = w[:, 6:12]
        rest[t] = w[:, 12]
    k = 0
    for r in range(remaining.size):
        node = remaining[r]
        for p in range(6):
            right[6 * r + p] = b[node, p]
            for q in range(6):
                values[k] = diagonal[node, p, q]
                k += 1
    for transpose in (False, True):
        for s in range(alive.size):
            slot = alive[s]
            for p in range(6):
                for q in range(6):
                    values[k] = blocks[slot, q, p] if transpose else blocks[slot, p, q]
                    k += 1


@njit(cache=True)
def expand(  # noqa: PLR0913  # pragma: no cover - compiled
    near: np.ndarray,
    far: np.ndarray,
    origin: np.ndarray,
    position: np.ndarray,
    k0: float,
    k1: float,
    compliance: np.ndarray,
    axis: np.ndarray,
    steps: np.ndarray,
    factor: np.ndarray,
    gain: np.ndarray,
    rest: np.ndarray,
    remaining: np.ndarray,
    solved: np.ndarray,
    twist: np.ndarray,
    wrench: np.ndarray,
) -> None:
    """Every node's ``twist`` (J, 6; held nodes 0) from the remaining nodes' ``solved`` twists and the
    steps of :func:`condense` taken back in reverse, then each spring's ``wrench`` on its far side
    (E, 6), −k (T_f u_f − T_n u_n)."""
    twist[:, :] = 0.0
    for r in range(remaining.size):
        twist[remaining[r]] = solved[6 * r : 6 * r + 6]
    for t in range(steps.shape[0] - 1, -1, -1):
        i, x, y = steps[t, 0], steps[t, 1], steps[t, 3]
        twist[i] = rest[t]  # uᵢ = D⁻¹ (bᵢ − K(i, x) uₓ − K(i, y) u_y) = L⁻ᵀ (L⁻¹bᵢ − W_x uₓ − W_y u_y)
        if x >= 0:
            _subtract_times(gain[t, 0], twist[x], twist[i])
        if y >= 0:
            _subtract_times(gain[t, 1], twist[y], twist[i])
        _backward(factor[t], twist[i])
    moment = np.empty((3, 3))
    relative = np.empty(6)
    for e in range(near.size):
        n, f = near[e], far[e]
        for r in range(3):  # T u = (v − d × ω, ω), far less near
            relative[3 + r] = twist[f, 3 + r] - twist[n, 3 + r]
        dfx, dfy, dfz = origin[e, 0] - position[f, 0], origin[e, 1] - position[f, 1], origin[e, 2] - position[f, 2]
        dnx, dny, dnz = origin[e, 0] - position[n, 0], origin[e, 1] - position[n, 1], origin[e, 2] - position[n, 2]
        wf, wn = twist[f, 3:], twist[n, 3:]
        relative[0] = (twist[f, 0] - (dfy * wf[2] - dfz * wf[1])) - (twist[n, 0] - (dny * wn[2] - dnz * wn[1]))
        relative[1] = (twist[f, 1] - (dfz * wf[0] - dfx * wf[2])) - (twist[n, 1] - (dnz * wn[0] - dnx * wn[2]))
        relative[2] = (twist[f, 2] - (dfx * wf[1] - dfy * wf[0])) - (twist[n, 2] - (dnx * wn[1] - dny * wn[0]))
        _moment_stiffness(k1, compliance[e], axis[e], moment)
        for r in range(3):
            wrench[e, r] = -k0 * relative[r]
            wrench[e, 3 + r] = -(moment[r, 0] * relative[3] + moment[r, 1] * relative[4] + moment[r, 2] * relative[5])


def _csc_pattern(
    block_row: NDArray[np.int64], block_column: NDArray[np.int64], value_block: NDArray[np.int64], nodes: int
) -> tuple[NDArray[np.int64], NDArray[np.int32], NDArray[np.int32]]:
    """The CSC pattern of a matrix of 6 × 6 blocks (``block_row``, ``block_column``; no two alike) over
    ``nodes`` block rows and columns, whose block k's entry p, q is value ``36 value_block[k] + 6p + q``:
    which value each stored entry takes, its row, and where each column starts. Sorted by block column
    then row, block column J's scalar column q holds, block by block, that block's column q."""
    by_column = np.lexsort((block_row, block_column))
    block_row, block_column, value_block = block_row[by_column], block_column[by_column], value_block[by_column]
    in_column = np.bincount(block_column, minlength=nodes)  # blocks in each block column
    before = np.cumsum(in_column) - in_column  # blocks in the block columns before
    rank_in_column = np.arange(by_column.size) - before[block_column]
    p, q = np.arange(6)[None, None, :], np.arange(6)[None, :, None]  # (block, q, p)
    start = (36 * before[block_column] + 6 * rank_in_column)[:, None, None]
    position = (start + 6 * in_column[block_column][:, None, None] * q + p).ravel()
    order = np.empty(36 * by_column.size, dtype=np.int64)
    order[position] = (36 * value_block[:, None, None] + 6 * p + q).ravel()
    rows = np.empty(order.size, dtype=np.int32)
    rows[position] = np.broadcast_to(6 * block_row[:, None, None] + p, (by_column.size, 6, 6)).ravel()
    indptr = np.concatenate([[0], np.cumsum(np.repeat(6 * in_column, 6))]).astype(np.int32)
    return order, rows, indptr


class Plan:
    """A design's elastic system of springs ``near`` → ``far`` (E,) between nodes, of which the ``free``
    ones (J,) move: which nodes are eliminated first and how, the sparse pattern of the rest, and
    (built on first use) its symbolic factorization; :meth:`solve` gives every spring's wrench."""

    def __init__(self, near: NDArray[np.int64], far: NDArray[np.int64], free: NDArray[np.bool_]) -> None:
        count = free.size
        if np.any(near == far):
            raise ValueError(f"a spring joins node {int(near[np.argmax(near == far)])} to itself")
        self.near, self.far, self.free = near, far, free
        # The pairs of free nodes that springs join, each pair once (parallel springs add up in its block).
        both = free[near] & free[far]
        low, high = np.minimum(near, far), np.maximum(near, far)
        pairs, slot = np.unique(low[both] * count + high[both], return_inverse=True)
        self.spring_slot = np.full(near.size, -1, dtype=np.int64)
        self.spring_slot[both] = slot
        slot_a, slot_b = pairs // count, pairs % count
        degree = np.bincount(np.concatenate([slot_a, slot_b]), minlength=count)
        self.a_of, b_of, self.steps, eliminated = elimination_plan(slot_a, slot_b, free, int(degree.max(initial=0)))
        self.remaining = np.flatnonzero(free & ~eliminated)
        self.alive = np.flatnonzero(~eliminated[self.a_of] & ~eliminated[b_of])
        # What is left, as condense writes it: each remaining node's diagonal block, then each alive
        # slot's block (rows of its node a), then their transposes, each row by row (block k's entry
        # p, q is value 36k + 6p + q).
        rank = np.full(count, -1, dtype=np.int64)
        rank[self.remaining] = np.arange(self.remaining.size)
        a, b = rank[self.a_of[self.alive]], rank[b_of[self.alive]]
        nodes, slots = self.remaining.size, self.alive.size
        self._blocks = (  # each block's block row, block column and where its values are
            np.concatenate([np.arange(nodes), a, b]),
            np.concatenate([np.arange(nodes), b, a]),
            np.arange(nodes + 2 * slots),
        )
        self.size = 6 * nodes
        self.value_count = 36 * (nodes + 2 * slots)
        # For CHOLMOD, the lower triangle: the blocks below the diagonal and the diagonal blocks' lower halves.
        block_row, block_column, value_block = self._blocks
        below = block_row >= block_column
        order, rows, indptr = _csc_pattern(block_row[below], block_column[below], value_block[below], nodes)
        columns = np.repeat(np.arange(self.size), np.diff(indptr))
        lower = rows >= columns
        self._lower = order[lower], rows[lower].astype(np.int64), columns[lower]  # cvxopt reads int64 indices fastest
        self._cholmod: Any = None  # the lower triangle as cvxopt keeps it, and its symbolic factorization
        self._full: tuple[NDArray[np.int64], NDArray[np.int32], NDArray[np.int32]] | None = None  # SuperLU's pattern
        self._factorizing = threading.Lock()  # they are refilled by each solve: one at a time (a design is shared)

    def solve(
        self,
        origin: Array,
        position: Array,
        stiffness: tuple[float, float],
        compliance: Array,
        axis: Array,
        load: Array,
    ) -> Array:
        """Each spring's wrench on its far side (E, 6: force, then moment), for springs at ``origin``
        (E, 3) between nodes at ``position`` (J, 3), of force and moment ``stiffness`` with the joints'
        servo ``compliance`` (E,) about their ``axis`` (E, 3), under the nodes' ``load`` (J, 6)."""
        steps = self.steps
        k0, k1 = stiffness
        near, far = self.near, self.far
        diagonal, blocks = np.empty((self.free.size, 6, 6)), np.empty((self.a_of.size, 6, 6))
        factor, gain, rest = np.empty((len(steps), 6, 6)), np.empty((len(steps), 2, 6, 6)), np.empty((len(steps), 6))
        values, right = np.empty(self.value_count), np.empty(self.size)
        condense(near, far, self.spring_slot, origin, position, k0, k1, compliance, axis, load, self.free, self.a_of,
                 steps, self.remaining, self.alive, diagonal, blocks, factor, gain, rest, values, right)  # fmt: skip
        solved = self._factor_solve(values, right) if self.size else right
        twist, wrench = np.empty((self.free.size, 6)), np.empty((self.near.size, 6))
        expand(
            near,
            far,
            origin,
            position,
            k0,
            k1,
            compliance,
            axis,
            steps,
            factor,
            gain,
            rest,
            self.remaining,
            solved,
            twist,
            wrench,
        )
        return wrench

    def _factor_solve(self, values: Array, right: Array) -> Array:
        """The remaining system's solution: CHOLMOD's if cvxopt is installed, else SuperLU's."""
        if cvxopt is None:
            if self._full is None:  # the whole matrix's pattern, made once
                self._full = _csc_pattern(*self._blocks, self.size // 6)
            order, full_rows, indptr = self._full
            matrix = scipy.sparse.csc_matrix((values[order], full_rows, indptr), shape=(self.size,) * 2)
            factor = scipy.sparse.linalg.splu(
                matrix, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True}
            )
            return np.asarray(factor.solve(right))
        order, rows, columns = self._lower
        with self._factorizing:
            return self._cholmod_solve(values[order], rows, columns, right)

    def _cholmod_solve(self, lower_values: Array, rows: NDArray[np.int64], columns: NDArray[np.int64], right: Array) -> Array:
        """CHOLMOD's solution, the lower triangle's values given in its pattern (``rows``, ``columns``)."""
        if self._cholmod is None:  # the pattern, its fill-reducing order and the factor's: the same for every state
            lower = cvxopt.spmatrix(1.0, rows, columns, (self.size, self.size))
            self._cholmod = lower, cvxopt.cholmod.symbolic(lower)
        lower, factor = self._cholmod
        lower.V = cvxopt.matrix(lower_values)  # new values, the same pattern (column-major, as ``lower``)
        cvxopt.cholmod.numeric(lower, factor)  # refactorizes in place
        out = cvxopt.matrix(right)
        cvxopt.cholmod.solve(factor, out)
        return np.asarray(out).ravel()
