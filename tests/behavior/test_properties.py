"""Algebraic facts of the semantics, checked by hypothesis on random behaviors.

- series is associative in effect: series(a, series(b, c)) runs like series(series(a, b), c);
- the parallel of behaviors on disjoint joints runs each of them as if alone.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from modcad import Configuration, compose
from modcad.behavior.nodes import Action, Node, Parallel, Series, Wait, parallel, series
from modcad.behavior.schedule import EPS, execute
from modcad.configuration.configuration import module_configuration
from modcad.modules import load_module_type

PAIR: Configuration = compose(
    {"a": module_configuration(load_module_type()), "b": module_configuration(load_module_type())},
    [("a.front", "b.back", 0)],
)
# The schedule takes times closer than EPS for one event (an action of timeout EPS may end at
# once), so angles agree to within the fastest speed generated below times EPS, plus rounding.
ANGLE_RESOLUTION = 1e-12 + 3.0 * EPS
A_JOINTS = ["a.left", "a.pan", "a.tilt"]
B_JOINTS = ["b.right", "b.pan", "b.tilt"]


def actions(joints: list[str]) -> st.SearchStrategy[Node]:
    angle = st.floats(-1.4, 1.4, allow_nan=False)
    speed = st.one_of(st.none(), st.floats(0.3, 3.0))
    position = st.builds(
        lambda j, q, v, timeout: Action(j, "position", q, speed=v, timeout=timeout),
        st.sampled_from(joints),
        angle,
        speed,
        st.one_of(st.none(), st.floats(0.05, 1.0)),
    )
    velocity = st.builds(
        lambda j, v, t: Action(j, "velocity", speed=v, timeout=t),
        st.sampled_from(joints),
        st.floats(-2.0, 2.0),
        st.floats(0.0, 1.0),
    )
    return st.one_of(position, velocity, st.builds(Wait, st.floats(0.0, 0.5)))


def behaviors(joints: list[str]) -> st.SearchStrategy[Node]:
    return st.recursive(
        actions(joints),
        lambda inner: st.one_of(
            st.lists(inner, min_size=1, max_size=3).map(lambda xs: Series(tuple(xs))),
            st.lists(inner, min_size=1, max_size=3).map(lambda xs: Parallel(tuple(xs))),
        ),
        max_leaves=6,
    )


def _trajectory(node: Node, joints: list[str]) -> tuple[np.ndarray, float]:
    run = execute(PAIR, node)
    times = np.linspace(0, run.settled, 200)
    return run.sample(times)[:, [PAIR.joint_index[j] for j in joints]], run.duration


@settings(max_examples=80, deadline=None)
@given(behaviors(A_JOINTS + B_JOINTS), behaviors(A_JOINTS + B_JOINTS), behaviors(A_JOINTS + B_JOINTS))
def test_series_is_associative_in_effect(a: Node, b: Node, c: Node) -> None:
    left = execute(PAIR, series(a, series(b, c)))
    right = execute(PAIR, series(series(a, b), c))
    assert left.duration == pytest.approx(right.duration, abs=1e-12)
    assert [(r.node, r.reason) for r in left.records] == [(r.node, r.reason) for r in right.records]
    np.testing.assert_allclose([(r.start, r.end) for r in left.records], [(r.start, r.end) for r in right.records], atol=1e-12)
    times = np.linspace(0, max(left.settled, 1e-9), 100)
    np.testing.assert_allclose(left.sample(times), right.sample(times), atol=ANGLE_RESOLUTION)


@settings(max_examples=80, deadline=None)
@given(behaviors(A_JOINTS), behaviors(B_JOINTS))
def test_parallel_of_disjoint_behaviors_runs_each_as_if_alone(a: Node, b: Node) -> None:
    together = execute(PAIR, parallel(a, b))
    alone_a, alone_b = execute(PAIR, a), execute(PAIR, b)
    assert together.duration == pytest.approx(max(alone_a.duration, alone_b.duration), abs=1e-12)
    times = np.linspace(0, together.settled, 150)
    ia = [PAIR.joint_index[j] for j in A_JOINTS]
    ib = [PAIR.joint_index[j] for j in B_JOINTS]
    np.testing.assert_allclose(together.sample(times)[:, ia], alone_a.sample(times)[:, ia], atol=ANGLE_RESOLUTION)
    np.testing.assert_allclose(together.sample(times)[:, ib], alone_b.sample(times)[:, ib], atol=ANGLE_RESOLUTION)


def test_an_action_as_short_as_the_time_resolution_agrees_within_it() -> None:
    """The case hypothesis found: a spin of timeout EPS beside a position action that ends at once."""
    a = Action("a.left", "velocity", speed=2.0, timeout=1e-12)
    b = Action("b.right", "position", 0.0)
    together, alone = execute(PAIR, parallel(a, b)), execute(PAIR, a)
    times = np.linspace(0, together.settled, 150)
    np.testing.assert_allclose(together.sample(times), alone.sample(times), atol=ANGLE_RESOLUTION)
