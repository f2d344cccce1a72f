"""Payloads in behaviors: the carry()/drop() literals, and what each module holds over a run.

Timing by hand: a tilt joint moves at its maximum speed, 2.41 rad/s, and a position action ends
when its joint comes within 1° of the target. ``set(m1.tilt, 30deg)`` from 0° ends at
29° / 2.41 rad/s = 0.210019 s; ``set(m1.tilt, 0deg)`` from there (the joint at 29°, still on its way
to 30°) ends after 28° / 2.41 rad/s = 0.202777 s more, at 0.412796 s. ``carry`` and ``drop`` take
no time.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import modcad
from modcad import Configuration, compose
from modcad.behavior.nodes import Carry, Drop, Named, Node, Series, Wait
from modcad.errors import BehaviorError
from tests.behavior.helpers import behavior, with_behaviors

SPEED = 2.41  # rad/s, the SMORES joints' maximum speed
TOLERANCE = math.radians(1.0)
T_CARRY = (math.radians(30.0) - TOLERANCE) / SPEED  # 0.210019 s
T_DROP = T_CARRY + (math.radians(29.0) - TOLERANCE) / SPEED  # 0.412796 s
LIFT = "series(set(m1.tilt, 30deg), carry(100g, m1, m3), set(m1.tilt, 0deg), drop(m1), wait(1s))"


@pytest.fixture(scope="module")
def chain3() -> Configuration:
    return modcad.load("chain3")


def body(config: Configuration, text: str) -> Node:
    node = behavior(config, text)
    assert isinstance(node, Named)
    return node.body


# --- the language -------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text",
    [
        "carry(50g, m1, m2)",
        "carry(0.05kg, m1, m2)",
        "carry(5e-2kg, m1, m2)",
        "carry(50 g, m1, m2)",
    ],
)
def test_grams_and_kilograms_give_the_same_carry(chain3: Configuration, text: str) -> None:
    node = body(chain3, text)
    assert node == Carry(mass=0.05, modules=("m1", "m2"))
    assert isinstance(node, Carry) and node.mass == pytest.approx(0.05, rel=1e-12) and node.modules == ("m1", "m2")
    assert node.duration == 0.0 and node.joints == frozenset()  # instantaneous, commands no joint


def test_a_bare_number_is_kilograms_as_the_language_documents(chain3: Configuration) -> None:
    """modcad.behavior.language: "a bare number is radians, seconds, rad/s or kilograms"."""
    assert body(chain3, "carry(0.05, m1, m2)") == Carry(mass=0.05, modules=("m1", "m2"))


def test_the_order_of_the_holding_modules_is_kept(chain3: Configuration) -> None:
    assert body(chain3, "carry(1kg, m3, m1)") == Carry(mass=1.0, modules=("m3", "m1"))


def test_drop_parses(chain3: Configuration) -> None:
    assert body(chain3, "drop(m1)") == Drop(modules=("m1",))
    assert body(chain3, "drop(m1, m3)") == Drop(modules=("m1", "m3"))
    assert body(chain3, "drop(m1)") != Wait(0.0)  # a drop is not a plain wait


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("carry(50g, m1, m2)", "carry(50g, m1, m2)"),
        ("carry(0.05kg, m1, m2)", "carry(50g, m1, m2)"),
        ("carry(2.5kg, m3)", "carry(2500g, m3)"),
        ("carry(1g, m2)", "carry(1g, m2)"),
        ("drop(m1, m3)", "drop(m1, m3)"),
        (LIFT, "series(set(m1.tilt, 30deg), carry(100g, m1, m3), set(m1.tilt, 0deg), drop(m1), wait(1s))"),
    ],
)
def test_text_round_trips(chain3: Configuration, text: str, expected: str) -> None:
    node = body(chain3, text)
    assert node.text() == expected
    assert body(chain3, node.text()) == node


def _error(config: Configuration, text: str) -> BehaviorError:
    with pytest.raises(BehaviorError) as info:
        behavior(config, text)
    return info.value


UNITS = "a unit (deg, rad, s, ms, deg/s, rad/s, kg, g)"


@pytest.mark.parametrize(
    ("text", "message", "line", "column"),
    [
        ("carry(50g, m4)", "unknown module 'm4'; modules are m1, m2, m3", 1, 12),
        ("carry(50g, m1, m9)", "unknown module 'm9'; modules are m1, m2, m3", 1, 16),
        ("drop(m9)", "unknown module 'm9'; modules are m1, m2, m3", 1, 6),
        ("series(wait(1s),\n  carry(50g, m9))", "unknown module 'm9'; modules are m1, m2, m3", 2, 14),
        ("carry(50g, m1.tilt)", "unknown module 'm1.tilt'; modules are m1, m2, m3", 1, 12),
        ("carry(50m, m1)", f"syntax error: found 'm'; expected ')' or ',' or {UNITS}", 1, 9),
        ("carry(50mg, m1)", f"syntax error: found 'mg'; expected ')' or ',' or {UNITS}", 1, 9),
        ("carry(50s, m1)", "expected a mass (kg or g), found 50s", 1, 7),
        ("carry(50deg, m1)", "expected a mass (kg or g), found 50deg", 1, 7),
        ("carry(m1, 50g)", "expected a mass (kg or g), found the name 'm1'", 1, 7),
        ("carry(-50g, m1)", "carry() needs a mass above 0, found -0.05 kg", 1, 7),
        ("series(wait(1s),\n   carry(-5g, m1))", "carry() needs a mass above 0, found -0.005 kg", 2, 10),
        ("carry(0kg, m1)", "carry() needs a mass above 0, found 0 kg", 1, 7),
        ("carry(50g)", "carry() takes a mass and the modules that hold it: carry(50g, f1.m3, f2.m3)", 1, 1),
        ("carry()", "carry() takes a mass and the modules that hold it: carry(50g, f1.m3, f2.m3)", 1, 1),
        ("drop()", "drop() takes the modules that let go: drop(f1.m3, f2.m3)", 1, 1),
        ("carry(50g, 3g)", "carry(): expected a module such as f1.m3, found 3g", 1, 12),
        ("drop(wait(1s))", "drop(): expected a module such as f1.m3, found a call of wait()", 1, 6),
        ("carry(50g, m1, m1)", "carry(): module 'm1' is named twice", 1, 16),
        ("carry(50g, m1, grip=2)", "carry() takes no keyword 'grip'", 1, 1),
    ],
)
def test_bad_carry_and_drop_say_where_and_what(
    chain3: Configuration,
    text: str,
    message: str,
    line: int,
    column: int,
) -> None:
    error = _error(chain3, text)
    assert message in str(error), str(error)
    assert (error.line, error.column) == (line, column), str(error)
    assert error.behavior == "b"


def test_the_unknown_function_message_lists_carry_and_drop(chain3: Configuration) -> None:
    error = _error(chain3, "hold(50g, m1)")
    assert "unknown function 'hold'" in str(error) and "carry" in str(error) and "drop" in str(error)


def test_an_infinite_mass_is_refused(chain3: Configuration) -> None:
    error = _error(chain3, "carry(1e999kg, m1)")  # overflows to inf: no finite mass
    assert "expected a mass (kg or g), found 1e999kg, which is not a finite number" in str(error)
    assert (error.line, error.column) == (1, 7)


# --- Run.payloads ---------------------------------------------------------------------------------------


def test_each_module_holds_its_share_from_carry_to_drop(chain3: Configuration) -> None:
    """carry(100g, m1, m3): 0.05 kg each from 0.210019 s; drop(m1) empties m1 at 0.412796 s.

    A drop empties only the modules it names (Run.payloads' documented rule): m3 keeps its 0.05 kg."""
    run = modcad.execute(chain3, behavior(chain3, LIFT))
    carry, drop = (r for r in run.events if isinstance(r.node, Carry | Drop))
    assert carry.start == pytest.approx(T_CARRY, abs=1e-9) and carry.end == carry.start
    assert drop.start == pytest.approx(T_DROP, abs=1e-9)
    assert run.duration == pytest.approx(T_DROP + 1.0, abs=1e-9)
    times = np.array([0.0, 0.1, T_CARRY - 1e-6, T_CARRY, 0.3, T_DROP - 1e-6, T_DROP, 1.0, 1.4])
    expected = np.array(
        [
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            [0.05, 0.0, 0.05],  # from the instant of the carry
            [0.05, 0.0, 0.05],
            [0.05, 0.0, 0.05],
            [0.0, 0.0, 0.05],  # from the instant of the drop
            [0.0, 0.0, 0.05],
            [0.0, 0.0, 0.05],
        ]
    )
    np.testing.assert_allclose(run.payloads(times), expected, atol=1e-12)


def test_dropping_every_holder_empties_them_all(chain3: Configuration) -> None:
    node = behavior(chain3, "series(wait(0.5s), carry(100g, m1, m3), wait(0.5s), drop(m1, m3), wait(0.5s))")
    payloads = modcad.execute(chain3, node).payloads(np.array([0.25, 0.75, 1.25]))
    np.testing.assert_allclose(payloads, [[0, 0, 0], [0.05, 0, 0.05], [0, 0, 0]], atol=1e-12)


def test_payloads_take_any_shape_of_times(chain3: Configuration) -> None:
    run = modcad.execute(chain3, behavior(chain3, LIFT))
    scalar = run.payloads(0.3)
    assert scalar is not None and scalar.shape == (3,)
    np.testing.assert_allclose(scalar, [0.05, 0.0, 0.05])
    grid = run.payloads(np.array([[0.1, 0.3], [1.0, 0.0]]))
    assert grid is not None and grid.shape == (2, 2, 3)
    np.testing.assert_allclose(grid[0, 1], [0.05, 0.0, 0.05])
    np.testing.assert_allclose(grid[1, 0], [0.0, 0.0, 0.05])
    np.testing.assert_allclose(grid[[0, 1], [0, 1]], 0.0)


def test_a_behavior_that_carries_nothing_has_no_payloads(chain3: Configuration) -> None:
    assert modcad.execute(chain3, "drive").payloads(np.array([0.0, 1.0])) is None
    assert modcad.execute(chain3, behavior(chain3, "series(set(m1.tilt, 30deg), wait(1s))")).payloads(0.5) is None


def test_a_drop_alone_holds_nothing(chain3: Configuration) -> None:
    payloads = modcad.execute(chain3, behavior(chain3, "series(wait(1s), drop(m2))")).payloads(np.array([0.5, 2.0]))
    assert payloads is not None
    np.testing.assert_array_equal(payloads, np.zeros((2, 3)))


def test_carries_add_up(chain3: Configuration) -> None:
    """20 g on m2, then 30 g shared by m2 and m3 (15 g each), then 20 g more on m2 by repetition."""
    node = behavior(chain3, "series(repeat(2, series(carry(20g, m2), wait(1s))), carry(30g, m2, m3), wait(1s))")
    payloads = modcad.execute(chain3, node).payloads(np.array([0.5, 1.5, 2.5]))
    np.testing.assert_allclose(payloads, [[0, 0.02, 0], [0, 0.04, 0], [0, 0.055, 0.015]], atol=1e-12)


def test_part_behaviors_hold_with_the_modules_renamed(chain3: Configuration, module: Configuration) -> None:
    """A part's carry names its modules inside the part; seen from the design they get the part's path:
    ``arm.m1``, ``inner.arm.m1`` one level up, and a module part's own name (``hand``) for ``module``."""
    arm = with_behaviors(chain3, lift="series(carry(100g, m1, m3), wait(1s), drop(m1, m3))")
    hand = with_behaviors(module, hold="series(wait(0.5s), carry(30g, module), wait(1s))")
    inner = compose({"arm": arm, "hand": hand}, [("arm.m3.front", "hand.back", 0)], name="inner")
    lift = inner.behavior("arm.lift")
    assert lift.text() == "series(carry(100g, arm.m1, arm.m3), wait(1s), drop(arm.m1, arm.m3))"
    assert isinstance(lift.body, Series) and lift.body.items[0] == Carry(mass=0.1, modules=("arm.m1", "arm.m3"))
    assert inner.behavior("hand.hold").text() == "series(wait(0.5s), carry(30g, hand), wait(1s))"

    outer = compose(
        {"inner": inner.with_behaviors({"both": "parallel(arm.lift, hand.hold)"}), "tail": module},
        [("inner.arm.m1.back", "tail.front", 0)],
        name="outer",
    )
    assert outer.modules == ("inner.arm.m1", "inner.arm.m2", "inner.arm.m3", "inner.hand", "tail")
    both = outer.behavior("inner.both")
    held = {m for node in both.walk() if isinstance(node, Carry | Drop) for m in node.modules}
    assert held == {"inner.arm.m1", "inner.arm.m3", "inner.hand"}
    # 0.05 kg on each arm end until 1 s; 0.03 kg in the hand from 0.5 s; the tail holds nothing.
    payloads = modcad.execute(outer, both).payloads(np.array([0.25, 0.75, 1.25]))
    np.testing.assert_allclose(
        payloads,
        [[0.05, 0, 0.05, 0, 0], [0.05, 0, 0.05, 0.03, 0], [0, 0, 0, 0.03, 0]],
        atol=1e-12,
    )
