"""The behavior check judges a state's support only where a bound cannot settle it.

``come_to_rest(..., certify=True)`` must give, for every state of a behavior: the exact margin (to
rounding: many states are judged by the compiled hull) and kind wherever it judged the state;
elsewhere a bound that is no more than the exact margin, above the floor, with the state a stable
polygon; the same rolling; and the same smallest margin.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import modcad
from modcad import Configuration
from modcad.behavior.schedule import execute
from modcad.verify.rest import come_to_rest
from modcad.verify.stability import MARGIN_FLOOR, STRIDE, support_margin

EXAMPLES = Path(__file__).parents[2] / "examples"


def placed(config: Configuration, behavior: str, dt: float, until: float | None = None):  # noqa: ANN201
    run = execute(config, config.behavior(behavior))
    times = np.arange(0.0, run.settled if until is None else min(until, run.settled), dt)
    states = run.sample(times)
    oriented = config.kinematics.solve(states, placement="root").oriented()
    payloads = run.payloads(times)
    return oriented.on_ground(), payloads


def compare(config: Configuration, behavior: str, dt: float, until: float | None = None) -> float:
    """Check the certified rest against the exact one; the share of states judged."""
    solution, payload = placed(config, behavior, dt, until)
    exact = come_to_rest(config, solution, payload)
    fast = come_to_rest(config, solution, payload, certify=True)
    judged = fast.support.judged
    assert judged is not None
    np.testing.assert_array_equal(fast.rolled, exact.rolled)
    np.testing.assert_array_equal(fast.rolled_over, exact.rolled_over)
    # A behavior's states are judged by the compiled hull, one state by Qhull's: the same margin to rounding.
    np.testing.assert_allclose(fast.support.margin[judged], exact.support.margin[judged], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(fast.support.kind[judged], exact.support.kind[judged])
    bound = fast.support.margin[~judged]
    assert np.all(exact.support.kind[~judged] == "polygon")
    assert np.all(bound <= exact.support.margin[~judged])
    assert np.all(bound > MARGIN_FLOOR)
    assert fast.support.margin.min() == pytest.approx(exact.support.margin.min(), abs=1e-8)
    return float(judged.mean())


def test_the_centaur_carrying_is_judged_at_few_states() -> None:
    share = compare(modcad.load("centaur"), "pick_and_carry", 0.002, until=3.0)
    # It stands on four feet with the centre of mass ~5 cm inside: far fewer than every state need a hull.
    assert share < 0.2


def test_a_walk_lifting_its_feet() -> None:
    compare(modcad.load("walkbot"), "walk", 0.005)


def test_a_car_whose_wheels_roll_it_over() -> None:
    compare(modcad.load("car"), "fl.drive", 0.005)


@pytest.mark.parametrize(("design", "behavior"), [("cantilever.yaml", "lift"), ("module_leaning_forward.yaml", "m.drive")])
def test_examples_that_tip(design: str, behavior: str) -> None:
    compare(modcad.load(EXAMPLES / design), behavior, 0.005)


def test_a_still_design_is_judged_every_stride() -> None:
    """Nothing moves: every bound equals the margin of the state it comes from, so only the first
    state of each stride and the last are judged (the walkbot stands on its four feet as placed; a lone
    module would roll onto its plate, and every state that rolls is judged)."""
    from modcad.configuration.kinematics import Solution

    config = modcad.load("walkbot")
    one = config.kinematics.solve(np.atleast_2d(config.default_state)).on_ground()
    n = 5 * STRIDE + 3
    solution = Solution(
        one.kinematics,
        np.repeat(one.states, n, axis=0),
        np.repeat(one.local, n, axis=0),
        np.repeat(one.module_poses, n, axis=0),
    )
    fast = come_to_rest(config, solution, certify=True)
    assert fast.support.judged is not None
    assert fast.support.judged.sum() == 6 + 1  # states 0, 32, ..., 160 and the last
    assert np.all(fast.support.margin >= fast.support.margin[0] - 1e-8)


def test_the_bound_holds_for_points_moved_by_hand() -> None:
    """The margin moves no more than the centre and the points do (a square of side 2 shrunk by 0.1
    on every side, the centre moved 0.05: the margin 1 drops by 0.15 at most, here exactly)."""
    square = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    margin, kind, _ = support_margin(square, np.zeros(2))
    assert (margin, kind) == (1.0, "polygon")
    moved, _, _ = support_margin(square * 0.9, np.array([0.05, 0.0]))
    reach = 0.05 + float(np.linalg.norm(square[0] * 0.1))
    assert moved == pytest.approx(0.85)
    assert moved >= margin - reach
