"""The elastic system of many loops: eliminating the nodes between two others first, then factorizing
what is left, gives what a dense solve of the whole stiffness gives, built here from the springs'
transports and the inverse of their compliance (no closed forms)."""

from __future__ import annotations

import importlib

import numpy as np
import pytest

from modcad.configuration.generated import lattice

elastic = importlib.import_module("modcad.verify.elastic")
force = importlib.import_module("modcad.verify.force")

STIFFNESS = (2.0e4, 50.0)  # force (N/m) and moment (N·m/rad), as different as the load model's


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _dense_wrenches(near, far, free, origin, position, compliance, axis, load):  # noqa: ANN001, ANN202
    """Every spring's wrench on its far side from a dense solve: K = Σ Tᵀ k T with k the inverse of the
    6 × 6 compliance, the held nodes' rows and columns dropped."""
    count = free.size
    big = np.zeros((6 * count, 6 * count))
    springs = []
    for e in range(near.size):
        c = np.zeros((6, 6))
        c[:3, :3] = np.eye(3) / STIFFNESS[0]
        c[3:, 3:] = np.eye(3) / STIFFNESS[1] + compliance[e] * np.outer(axis[e], axis[e])
        k = np.linalg.inv(c)
        transports = []
        for node in (near[e], far[e]):
            t = np.eye(6)
            t[:3, 3:] = -_skew(origin[e] - position[node])
            transports.append(t)
        t_near, t_far = transports
        g = np.zeros((6, 6 * count))  # relative twist at the spring = g u
        g[:, 6 * far[e] : 6 * far[e] + 6] += t_far
        g[:, 6 * near[e] : 6 * near[e] + 6] -= t_near
        big += g.T @ k @ g
        springs.append((k, g))
    dof = np.repeat(free, 6)
    twist = np.zeros(6 * count)
    twist[dof] = np.linalg.solve(big[np.ix_(dof, dof)], load.ravel()[dof])
    return np.array([-k @ (g @ twist) for k, g in springs])


def _network(rng: np.random.Generator, count: int, extra: int):  # noqa: ANN202
    """A random tree of ``count`` nodes with ``extra`` more springs (some parallel to others), node 0
    held, some joints (servo compliance about a unit axis) among stiff connectors."""
    near = [int(rng.integers(0, v)) for v in range(1, count)]
    far = list(range(1, count))
    for _ in range(extra):
        a, b = rng.choice(count, 2, replace=False)
        near.append(int(a))
        far.append(int(b))
    if count > 2:  # a parallel spring
        near.append(near[0])
        far.append(far[0])
    e = len(near)
    axis = rng.normal(size=(e, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    compliance = np.where(rng.random(e) < 0.5, rng.uniform(0.1, 2.0, e), 0.0)
    free = np.ones(count, dtype=bool)
    free[0] = False
    return (
        np.array(near, dtype=np.int64),
        np.array(far, dtype=np.int64),
        free,
        rng.normal(scale=0.1, size=(e, 3)),
        rng.normal(scale=0.1, size=(count, 3)),
        compliance,
        axis,
        rng.normal(size=(count, 6)),
    )


@pytest.mark.parametrize("solver", ["cholmod", "superlu"])
def test_condensing_then_factorizing_gives_the_dense_solution(solver: str, monkeypatch: pytest.MonkeyPatch) -> None:
    if solver == "superlu":
        monkeypatch.setattr(elastic, "cvxopt", None)
    rng = np.random.default_rng(11)
    left = []
    for count, extra in [(2, 0), (3, 1), (6, 2), (12, 3), (25, 12), (40, 40)]:
        near, far, free, origin, position, compliance, axis, load = _network(rng, count, extra)
        plan = elastic.Plan(near, far, free)
        left.append(plan.size)
        for _ in range(2):  # the second, of other springs and loads, reuses the first's symbolic factorization
            expected = _dense_wrenches(near, far, free, origin, position, compliance, axis, load)
            got = plan.solve(origin, position, STIFFNESS, compliance, axis, load)
            np.testing.assert_allclose(got, expected, rtol=1e-8, atol=1e-8 * np.abs(expected).max())
            origin, position = origin + rng.normal(scale=0.05, size=origin.shape), position[::-1].copy()
            compliance, load = compliance[::-1].copy(), rng.normal(size=load.shape)
    assert left[0] == 0 and max(left) > 0  # trees are eliminated entirely; the denser ones leave a system


def test_a_ring_is_eliminated_entirely() -> None:
    """Every node of a ring lies between two others: nothing is left to factorize (the last node
    eliminated has no free neighbour left)."""
    rng = np.random.default_rng(3)
    count = 7
    near = np.arange(count, dtype=np.int64)
    far = np.roll(near, -1)
    free = np.ones(count, dtype=bool)
    free[0] = False
    plan = elastic.Plan(near, far, free)
    assert plan.size == 0 and len(plan.steps) == count - 1
    origin, position = rng.normal(size=(count, 3)), rng.normal(size=(count, 3))
    compliance, axis, load = np.full(count, 0.5), np.tile([0.0, 0.0, 1.0], (count, 1)), rng.normal(size=(count, 6))
    got = plan.solve(origin, position, STIFFNESS, compliance, axis, load)
    expected = _dense_wrenches(near, far, free, origin, position, compliance, axis, load)
    np.testing.assert_allclose(got, expected, rtol=1e-8, atol=1e-8 * np.abs(expected).max())


def test_a_lattice_leaves_only_bodies_with_three_neighbours_or_more_to_factorize() -> None:
    """A 4 × 4 lattice (module m{r}_{c} is number 4r + c): its 64 links on loops are the 16 bodies, the
    12 left and 12 right wheels joined to a neighbour, and the hinge and front plate of the 12 modules
    below the last row. Each of those 48 lies between two links and is eliminated. Then so are the
    bodies left with two free neighbours: the corners m0_3, m3_0 and m3_3, and m0_1 and m1_0, next to
    the held body m0_0. The other 10 bodies are factorized: 60 unknowns."""
    config = lattice(4)
    structure = force.LoadModel(config)._sparse_structure
    plan = structure["plan"]
    module, local = structure["module"], structure["local"]
    assert plan.free.size == 64
    assert module[~plan.free].tolist() == [0] and local[~plan.free].tolist() == [0]  # m0_0's body is held
    eliminated = plan.steps[:, 0]
    assert (local[eliminated] != 0).sum() == 48
    assert sorted(module[eliminated][local[eliminated] == 0].tolist()) == [1, 3, 4, 12, 15]
    assert (local[plan.remaining] == 0).all()
    assert sorted(module[plan.remaining].tolist()) == [2, 5, 6, 7, 8, 9, 10, 11, 13, 14]
    assert plan.size == 60


def test_a_spring_from_a_node_to_itself_is_refused() -> None:
    with pytest.raises(ValueError, match="node 1 to itself"):
        elastic.Plan(np.array([0, 1]), np.array([1, 1]), np.array([False, True]))
