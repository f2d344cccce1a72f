"""The behavior language: every construct, units, and every error message."""

from __future__ import annotations

import math

import pytest

from modcad import Configuration
from modcad.behavior.language import parse
from modcad.behavior.nodes import Action, Condition, Named, Parallel, Repeat, Series, Wait
from modcad.errors import BehaviorError
from tests.behavior.helpers import behavior, with_behaviors

DEG = math.pi / 180


def body(config: Configuration, text: str):  # noqa: ANN201
    node = behavior(config, text)
    assert isinstance(node, Named)
    return node.body


def test_action_literals(pair: Configuration) -> None:
    assert body(pair, "set(a.tilt, 45deg)") == Action("a.tilt", "position", 45 * DEG)
    assert body(pair, "set(a.tilt, 45deg, speed=30deg/s, timeout=2s)") == Action(
        "a.tilt", "position", 45 * DEG, speed=30 * DEG, timeout=2.0
    )
    assert body(pair, "set(a.tilt, 0.5rad, tolerance=2deg)") == Action("a.tilt", target=0.5, tolerance=2 * DEG)
    assert body(pair, "move(a.tilt, -10deg)") == Action("a.tilt", target=-10 * DEG, relative=True)
    assert body(pair, "spin(b.left, 90deg/s, for=3s)") == Action("b.left", "velocity", speed=90 * DEG, timeout=3.0)
    assert body(pair, "spin(b.left, 1.5rad/s, until=a.tilt >= 30deg)") == Action(
        "b.left", "velocity", speed=1.5, until=Condition("a.tilt", ">=", 30 * DEG)
    )
    assert body(pair, "spin(b.left, -90deg/s, timeout=500ms, until=a.tilt < -0.1rad)") == Action(
        "b.left", "velocity", speed=-90 * DEG, timeout=0.5, until=Condition("a.tilt", "<", -0.1)
    )
    assert body(pair, "wait(0.5s)") == Wait(0.5)
    assert body(pair, "wait(250ms)") == Wait(0.25)
    assert body(pair, "set(a.tilt, 0.25)") == Action("a.tilt", target=0.25)  # bare numbers are radians


def test_composition_and_references(pair: Configuration) -> None:
    config = with_behaviors(
        pair,
        drive="parallel(spin(a.left, 1rad/s, for=1s), spin(b.left, 1rad/s, for=1s))",
        turn="set(a.pan, 90deg)",
        square="series(drive, turn, drive, turn, drive, turn, drive, turn)",
        loop="repeat(4, series(drive, turn))",
        patrol="parallel(set(b.tilt, 10deg), square)",
    )
    catalog = config.behavior_catalog
    square = catalog.get("square").body
    assert isinstance(square, Series) and len(square.items) == 8
    assert [item.name for item in square.items[:2]] == ["drive", "turn"]  # type: ignore[attr-defined]
    loop = catalog.get("loop").body
    assert isinstance(loop, Repeat) and loop.count == 4 and loop.action_count == 12
    patrol = catalog.get("patrol")
    assert isinstance(patrol.body, Parallel)
    assert patrol.joints == {"a.left", "b.left", "a.pan", "b.tilt"}
    assert patrol.action_count == 1 + 4 * 2 + 4  # set + 4 drives of 2 spins + 4 turns
    assert catalog.get("drive").depth == 2 and patrol.depth == 4
    spin = catalog.get("drive").body.items[0]  # type: ignore[attr-defined]
    assert spin.condition_joints == frozenset()
    assert patrol.text() == "parallel(set(b.tilt, 10deg), square)"


def _error(config: Configuration, text: str) -> BehaviorError:
    with pytest.raises(BehaviorError) as info:
        behavior(config, text)
    return info.value


@pytest.mark.parametrize(
    ("text", "message", "column"),
    [
        ("series(a.tilt", "syntax error: found the end of the text; expected ')' or ','", 14),
        ("set(a.tilt 45deg)", "syntax error: found '45'; expected ')' or ',' or '.'", 12),
        ("wait(3x)", "syntax error: found 'x'; expected ')' or ','", 7),
        ("series(drive))", "syntax error: found ')'; expected the end of the text", 14),
        ("", "syntax error: found the end of the text", 1),
        ("dance(a.tilt)", "unknown function 'dance'; functions are series, parallel, repeat, set, move, spin, wait", 1),
        ("series(nope)", "unknown behavior 'nope'; behaviors are b", 8),
        ("series(a.tilt)", "unknown behavior 'a.tilt' (it is a joint: use it in set(), move() or spin())", 8),
        (
            "set(a.elbow, 1deg)",
            "unknown joint 'a.elbow': module 'a' has no joint 'elbow'; joints are left, pan, right, tilt",
            5,
        ),
        ("set(c.tilt, 1deg)", "unknown joint 'c.tilt': 'pair' has no module 'c' (joint 'c.tilt'); modules are a, b", 5),
        ("set(a.tilt, 45deg/s)", "expected an angle (deg or rad), found 45deg/s", 13),
        ("set(a.tilt, 4deg, speed=3deg)", "expected a speed (deg/s or rad/s), found 3deg", 25),
        ("set(a.tilt, 4deg, speed=-3deg/s)", "'speed' must be positive", 25),
        (
            "set(a.tilt, 4deg, colour=3)",
            "set() has no option 'colour'; options are speed, tolerance, timeout, until",
            26,
        ),
        ("set(a.tilt, 4deg, timeout=1s, timeout=2s)", "set(): 'timeout' is given twice", 31),
        ("set(a.tilt)", "set() takes 2 arguments: set(joint, angle, speed=, tolerance=, timeout=, until=)", 1),
        (
            "spin(a.left, 90deg/s)",
            "spin() never ends: give it a duration (for=3s) or an interrupt (until=m1.tilt >= 30deg)",
            1,
        ),
        ("spin(a.left, 90deg/s, for=1s, timeout=2s)", "spin() takes 'for' or 'timeout', not both", 1),
        ("spin(a.left, 90deg/s, until=3deg)", "expected a condition such as m1.tilt >= 30deg, found 3deg", 29),
        ("repeat(2.5, wait(1s))", "repeat() needs a whole number from 1 to 10,000, found 2.5", 8),
        ("repeat(0, wait(1s))", "repeat() needs a whole number from 1 to 10,000, found 0", 8),
        ("repeat(wait(1s))", "repeat() takes 2 arguments: repeat(count, behavior)", 1),
        ("wait(-1s)", "wait() needs a duration from 0 s to 86400 s (a day), found -1 s", 6),
        ("series()", "series() needs at least one behavior", 1),
        ("parallel(3deg)", "expected a behavior (a name or a call), found 3deg", 10),
        ("series(wait(1s), until=a.tilt > 1)", "series() takes no keyword 'until'", 1),
        ("set(3deg, 3deg)", "expected a joint such as m1.tilt, found 3deg", 5),
    ],
)
def test_errors_say_where_what_was_found_and_expected(pair: Configuration, text: str, message: str, column: int) -> None:
    error = _error(pair, text)
    assert message in str(error), str(error)
    assert (error.line, error.column) == (1, column), (error.line, error.column)


def test_multiline_text_reports_the_line(pair: Configuration) -> None:
    error = _error(pair, "series(\n  wait(1s),\n  nope)")
    assert (error.line, error.column) == (3, 3)


def test_a_behavior_that_uses_itself(pair: Configuration) -> None:
    config = with_behaviors(pair, a1="series(a2, wait(1s))", a2="parallel(a1)")
    with pytest.raises(BehaviorError, match="behavior 'a1' uses itself: a1 -> a2 -> a1"):
        config.behavior_catalog.own  # noqa: B018


def test_a_keyword_cannot_name_a_behavior(pair: Configuration) -> None:
    config = with_behaviors(pair, wait="wait(1s)")
    with pytest.raises(BehaviorError, match="'wait' is a word of the language"):
        config.behavior_catalog.own  # noqa: B018


def test_the_grammar_never_evaluates_python(pair: Configuration) -> None:
    error = _error(pair, "__import__('os').system('true')")
    assert "syntax error" in str(error)
    assert parse("series(a, b)").data == "call"


def test_a_behavior_that_is_not_text_is_refused() -> None:
    with pytest.raises(BehaviorError, match="a behavior is text in the behavior language, got NoneType"):
        parse(None)  # type: ignore[arg-type]


def test_renaming_a_part_rewrites_its_paths_only_and_keeps_the_layout() -> None:
    from modcad.behavior.language import rename_part

    text = "series(f1.open,  set(f1.m1.tilt, 10deg, until=f1.m2.tilt >= 5deg),\n  f10.open, carry(50g, f1.m3), f1)"
    assert rename_part(text, "f1", "thumb") == (
        "series(thumb.open,  set(thumb.m1.tilt, 10deg, until=thumb.m2.tilt >= 5deg),\n  f10.open, carry(50g, thumb.m3), f1)"
    )  # f10 is another part; a lone 'f1' is an own behavior of that name, not a path into the part
