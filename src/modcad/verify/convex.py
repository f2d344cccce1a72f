"""Convex shapes through their support functions, for many pairs at once.

Each shape is of a kind (:mod:`~modcad.modules.shape_kinds`) that gives its
support point; the shapes here are posed (centre, rotation) and sized. Two queries on pairs, vectorised over the
pairs with masks (no Python loop over pairs):

- :func:`intersect`: do two shapes overlap? Minkowski portal refinement
  (XenoCollide, G. Snethen 2008) on the Minkowski difference; exact up to a
  numerical tolerance far below a micrometre.
- :func:`clearance_lower_bound`: a certified lower bound on the distance
  between two separated shapes (0 when they may touch): for any unit
  direction n, ``min over A−B of n·m`` bounds the distance from below;
  a few Gilbert (Frank–Wolfe) steps improve the direction.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from modcad.modules.shape_kinds import ShapeKind, by_kind

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Shapes:
    """``K`` convex shapes (one per pair side), each of a kind (its code) with its own frame and size."""

    kind: NDArray[np.int64]  # (K,) codes of :data:`~modcad.modules.shape_kinds.KINDS`
    centre: Array  # (K, 3)
    rotation: Array  # (K, 3, 3): the shape's axes in the world
    size: Array  # (K, 3): the kind's numbers

    @cached_property
    def _groups(self) -> list[tuple[ShapeKind, NDArray[np.int64], Array, Array]]:
        return [(kind, at, self.rotation[at], self.size[at]) for kind, at in by_kind(self.kind)]

    def support(self, d: Array) -> Array:
        """The point of each shape farthest along ``d`` (K, 3)."""
        out = np.empty_like(d)
        for kind, at, rotation, size in self._groups:
            local = np.einsum("kji,kj->ki", rotation, d[at])  # d in the shape's frame
            out[at] = np.einsum("kij,kj->ki", rotation, kind.support_point(local, size))
        return self.centre + out

    def shrunk(self, amount: float) -> Shapes:
        """Every shape eroded by ``amount`` (so that touching shapes do not count as overlapping)."""
        size = np.empty_like(self.size)
        for kind, at, _, own in self._groups:
            size[at] = kind.eroded(own, amount)
        return Shapes(self.kind, self.centre, self.rotation, size)

    def subset(self, keep: NDArray[np.bool_]) -> Shapes:
        return Shapes(self.kind[keep], self.centre[keep], self.rotation[keep], self.size[keep])


def _dot(a: Array, b: Array) -> Array:
    return np.einsum("ki,ki->k", a, b)


def _unit(v: Array) -> Array:
    return v / np.maximum(np.linalg.norm(v, axis=1), 1e-300)[:, None]


def intersect(a: Shapes, b: Shapes, iterations: int = 48, tolerance: float = 1e-10) -> NDArray[np.bool_]:
    """Whether each pair ``(a[k], b[k])`` overlaps (Minkowski portal refinement)."""

    def support(d: Array) -> Array:
        return a.support(d) - b.support(-d)

    k = a.centre.shape[0]
    hit = np.zeros(k, dtype=bool)
    done = np.zeros(k, dtype=bool)
    v0 = a.centre - b.centre
    tiny = np.linalg.norm(v0, axis=1) < 1e-12
    v0[tiny] = (1e-7, 0.0, 0.0)
    n = -v0
    v1 = support(n)
    done |= _dot(v1, n) <= 0.0
    n = np.cross(v1, v0)
    on_line = ~done & (np.linalg.norm(n, axis=1) < 1e-14)
    hit |= on_line
    done |= on_line
    n = np.where(done[:, None], (0.0, 0.0, 1.0), n)
    v2 = support(n)
    done |= _dot(v2, n) <= 0.0
    n = np.cross(v1 - v0, v2 - v0)
    swap = _dot(n, v0) > 0.0
    v1, v2 = np.where(swap[:, None], v2, v1), np.where(swap[:, None], v1, v2)
    n = np.where(swap[:, None], -n, n)
    # Portal discovery: find a triangle (v1, v2, v3) that the ray from v0 through the origin crosses.
    found = np.zeros(k, dtype=bool)
    v3 = np.zeros_like(v0)
    for _ in range(iterations):
        active = ~done & ~found
        if not active.any():
            break
        candidate = support(n)
        miss = active & (_dot(candidate, n) <= 0.0)
        done |= miss
        active &= ~miss
        outside_12 = active & (_dot(np.cross(v1, candidate), v0) < 0.0)
        outside_31 = active & ~outside_12 & (_dot(np.cross(candidate, v2), v0) < 0.0)
        v2 = np.where(outside_12[:, None], candidate, v2)
        v1 = np.where(outside_31[:, None], candidate, v1)
        n = np.where(outside_12[:, None], np.cross(v1 - v0, candidate - v0), n)
        n = np.where(outside_31[:, None], np.cross(candidate - v0, v2 - v0), n)
        portal = active & ~outside_12 & ~outside_31
        v3 = np.where(portal[:, None], candidate, v3)
        found |= portal
    done |= ~found  # undecided after the iterations: treat as apart (never seen on these shapes)
    # Portal refinement: move the portal toward the boundary until the origin is inside or outside.
    for _ in range(iterations):
        active = found & ~done
        if not active.any():
            break
        n = _unit(np.cross(v2 - v1, v3 - v1))
        inside = active & (_dot(n, v1) >= 0.0)
        hit |= inside
        done |= inside
        active &= ~inside
        v4 = support(n)
        out = active & ((_dot(v4, n) <= 0.0) | (_dot(v4 - v3, n) <= tolerance))
        done |= out
        active &= ~out
        cross = np.cross(v4, v0)
        in_1 = _dot(v1, cross) >= 0.0
        in_2 = _dot(v2, cross) >= 0.0
        in_3 = _dot(v3, cross) >= 0.0
        replace_1 = active & ((in_1 & in_2) | (~in_1 & ~in_3))
        replace_3 = active & in_1 & ~in_2
        replace_2 = active & ~in_1 & in_3
        v1 = np.where(replace_1[:, None], v4, v1)
        v2 = np.where(replace_2[:, None], v4, v2)
        v3 = np.where(replace_3[:, None], v4, v3)
    return hit


def clearance_lower_bound(a: Shapes, b: Shapes, steps: int = 6, *, until_apart: bool = False) -> Array:
    """A certified lower bound on each pair's distance (0 where they may touch or overlap).

    ``until_apart``: a pair stops stepping once its bound is positive, which is all a verdict needs
    (the pair is certified apart); its bound is then that of the steps it took, a weaker one. A pair
    that steps on takes the same steps as without it, so its bound is the same.
    """

    x = a.centre - b.centre  # a point of the Minkowski difference A − B
    best = np.zeros(x.shape[0])
    stepping = np.arange(x.shape[0])  # the pairs still stepping (rows of ``best``), with ``a``, ``b`` and ``x`` theirs
    for _ in range(steps):
        direction = _unit(x)
        s = a.support(-direction) - b.support(direction)  # the point of A − B least far along the direction
        best[stepping] = np.maximum(best[stepping], _dot(direction, s))
        # Gilbert's step: the point of segment [x, s] closest to the origin.
        d = s - x
        t = np.clip(-_dot(x, d) / np.maximum(_dot(d, d), 1e-300), 0.0, 1.0)
        x = x + t[:, None] * d
        if until_apart:
            going = best[stepping] <= 0.0
            if not going.any():
                break
            if not going.all():
                stepping, x, a, b = stepping[going], x[going], a.subset(going), b.subset(going)
    return best
