"""Big designs: the checks and tables made at once give what one connection at a time gives."""

from __future__ import annotations

import networkx as nx
import pytest

from modcad import Configuration, compose
from modcad.configuration.union_find import UnionFind, join_in_order
from modcad.errors import FaceInUseError, OffsetError


def grid(module: Configuration, side: int) -> tuple[list[tuple[str, Configuration]], list[tuple[str, str, float]]]:
    """A square of modules joined on every side (so full of loops), as parts and connections."""
    parts = [(f"m{r}_{c}", module) for r in range(side) for c in range(side)]
    connections = [(f"m{r}_{c}.right", f"m{r}_{c + 1}.left", 0.0) for r in range(side) for c in range(side - 1)]
    connections += [(f"m{r}_{c}.front", f"m{r + 1}_{c}.back", 0.0) for r in range(side - 1) for c in range(side)]
    return parts, connections


def test_the_first_culprit_is_named_among_many(module: Configuration) -> None:
    parts, connections = grid(module, 4)
    connections[20] = (connections[20][0], connections[20][1], 45.0)
    connections[7] = ("m0_0.right", "m3_3.front", 0.0)  # m0_0.right is joined by connection 0 already
    with pytest.raises(FaceInUseError) as caught:
        compose(parts, connections)
    assert caught.value.field == ("connections", 7)
    del connections[7]
    with pytest.raises(OffsetError, match=r"^connection m\d_\d\.\w+ : m\d_\d\.\w+: offset 45 deg is not allowed") as bad:
        compose(parts, connections)
    assert bad.value.field == ("connections", 19)


def test_the_spanning_tree_is_networkx_breadth_first(module: Configuration) -> None:
    parts, connections = grid(module, 5)
    config = compose(parts, connections, root="m2_1")
    tree, loops = nx.Graph(), []
    tree.add_nodes_from(range(config.module_count))
    groups = UnionFind(range(config.module_count))
    for c in config.connections:
        a, b = (config.module_index[f.rsplit(".", 1)[0]] for f in (c.face_a, c.face_b))
        if groups.union(a, b):
            tree.add_edge(a, b, connection=c)
        else:
            loops.append(c)
    expected = [(p, q, tree.edges[p, q]["connection"]) for p, q in nx.bfs_edges(tree, config.module_index["m2_1"])]
    kinematics = config.kinematics
    assert [(e.parent, e.child, e.connection) for e in kinematics.tree_edges] == expected
    assert [e.connection for e in kinematics.loop_edges] == loops


def test_join_in_order_is_union_find() -> None:
    pairs = [(0, 1), (2, 3), (1, 0), (3, 4), (4, 2), (5, 5), (1, 4), (0, 3)]
    groups = UnionFind(range(7))
    merged, group = join_in_order(7, pairs)
    assert merged == [groups.union(a, b) for a, b in pairs]
    assert [group[i] == group[0] for i in range(7)] == [groups.find(i) == groups.find(0) for i in range(7)]
