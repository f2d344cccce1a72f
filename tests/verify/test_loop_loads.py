"""Loads around loops: the displacement method (sparse, for many loops) gives what the redundant
wrenches of the loop connections give (dense, for few), to rounding, on every cut."""

from __future__ import annotations

import numpy as np
import pytest

import modcad.loading as loading
from modcad.configuration.generated import lattice
from modcad.verify import force, verify
from modcad.verify.force import LoadModel
from tests.verify.verdicts import capture_loads


def _loads_both_ways(config, monkeypatch: pytest.MonkeyPatch, behavior: str | None = None):  # noqa: ANN001, ANN202
    captured = capture_loads(monkeypatch)
    results = []
    for dense_loops in (10**6, 0):  # everything dense, then everything sparse
        monkeypatch.setattr(force, "DENSE_LOOPS", dense_loops)
        captured.clear()
        report = verify(config, behavior, dt=0.05) if behavior else verify(config)
        results.append((report, [c for c in captured]))
    return results


@pytest.mark.parametrize(
    ("design", "behavior"),
    [("walkbot", None), ("walkbot", "stride"), ("lattice", None)],
)
def test_the_sparse_method_gives_the_dense_methods_loads(
    design: str, behavior: str | None, monkeypatch: pytest.MonkeyPatch
) -> None:
    config = lattice(4) if design == "lattice" else loading.load(design)
    assert len(config.kinematics.loop_edges) in (3, 9)  # the walkbot's palms: 3 loops; a 4 × 4 lattice: 9
    (dense_report, dense), (sparse_report, sparse) = _loads_both_ways(config, monkeypatch, behavior)
    assert len(dense) == len(sparse) > 0
    for (fraction_a, detail_a), (fraction_b, detail_b) in zip(dense, sparse, strict=True):
        np.testing.assert_allclose(fraction_b, fraction_a, rtol=1e-7, atol=1e-9)
        np.testing.assert_allclose(detail_b, detail_a, rtol=1e-7, atol=1e-9)
    assert [f.message for f in sparse_report.findings] == [f.message for f in dense_report.findings]


def test_a_lattice_of_hundreds_of_loops_is_checked_with_its_loops() -> None:
    """A 20 × 20 lattice lying on its wheels (361 loops): every module stands on its own wheels, so
    the connectors carry next to nothing and the design is valid; the loop analysis ran (its
    loop connections have loads of their own, not the zero of an unclosed loop)."""
    config = lattice(20)
    assert len(config.kinematics.loop_edges) == 361
    report = verify(config)
    assert report.valid
    model = LoadModel(config)
    assert len(model.loops) == 361 and model.on_loop.sum() > 361


def test_the_cuts_on_loops_are_exactly_the_tree_edges_that_are_not_bridges() -> None:
    """Against networkx's bridges, on random trees with random extra edges (and none)."""
    import networkx as nx

    from modcad.verify.force import _on_cycles

    rng = np.random.default_rng(5)
    for trial in range(60):
        count = int(rng.integers(2, 60))
        parent = np.array([-1] + [int(rng.integers(0, v)) for v in range(1, count)])
        children: list[list[int]] = [[] for _ in range(count)]
        for v in range(1, count):
            children[parent[v]].append(v)
        first, last, order, stack = np.zeros(count, int), np.zeros(count, int), [], [(0, False)]
        while stack:  # depth-first ranges, as the load model lays the link tree out
            node, leaving = stack.pop()
            if leaving:
                last[node] = len(order)
                continue
            first[node] = len(order)
            order.append(node)
            stack.append((node, True))
            stack.extend((c, False) for c in reversed(children[node]))
        position = np.empty(count, int)
        position[order] = np.arange(count)
        extra = [tuple(rng.choice(count, 2, replace=False).tolist()) for _ in range(int(rng.integers(0, 4)) if trial % 5 else 0)]
        ends = np.array(extra, dtype=np.int64).reshape(-1, 2)
        graph = nx.MultiGraph([(v, int(parent[v])) for v in range(1, count)] + extra)
        bridges = {frozenset(e) for e in nx.bridges(nx.Graph(graph))} if extra else set()
        # A tree edge doubled by an extra edge between the same two links is on a loop too.
        doubled = {frozenset(e) for e in extra}
        expected = [
            v > 0 and (frozenset((v, int(parent[v]))) not in bridges or frozenset((v, int(parent[v]))) in doubled)
            for v in range(count)
        ]
        if not extra:
            expected = [False] * count
        assert _on_cycles(parent, first, last, position, ends).tolist() == expected, (trial, extra)
