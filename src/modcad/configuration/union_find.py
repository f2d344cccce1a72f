"""Disjoint sets, for telling which connections close loops and which parts are joined."""

from __future__ import annotations

from collections.abc import Hashable, Iterable


class UnionFind:
    """Disjoint sets with path halving; ``union`` says whether two groups were merged."""

    def __init__(self, items: Iterable[Hashable]) -> None:
        self._parent: dict[Hashable, Hashable] = {item: item for item in items}

    def find(self, item: Hashable) -> Hashable:
        parent = self._parent
        while parent[item] != item:
            parent[item] = parent[parent[item]]
            item = parent[item]
        return item

    def union(self, a: Hashable, b: Hashable) -> bool:
        """Join the groups of ``a`` and ``b``; False when they were one group already."""
        root_a, root_b = self.find(a), self.find(b)
        if root_a == root_b:
            return False
        self._parent[root_a] = root_b
        return True


def join_in_order(count: int, pairs: Iterable[Iterable[int]]) -> tuple[list[bool], list[int]]:
    """:class:`UnionFind` of the items ``0 … count − 1`` joined pair after pair, for many pairs at once.

    Returns whether each pair merged two groups (False: they were one group already), and each item's
    group at the end (named by one of its items). The same path halving, on a list, with no call per item.
    """
    parent = list(range(count))
    merged: list[bool] = []
    for a, b in pairs:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        while parent[b] != b:
            parent[b] = parent[parent[b]]
            b = parent[b]
        merged.append(a != b)
        parent[a] = b
    group = []
    for item in range(count):
        root = item
        while parent[root] != root:
            parent[root] = parent[parent[root]]
            root = parent[root]
        group.append(root)
    return merged, group
