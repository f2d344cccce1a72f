"""Exact kinematic execution on small cases whose times are worked out by hand.

The single SMORES module: max joint speed 2.41 rad/s, tilt range ±90°,
default tolerance 1°.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from modcad import Configuration
from modcad.behavior.schedule import execute
from modcad.errors import ModcadError
from tests.behavior.helpers import behavior

DEG = math.pi / 180
MAX = 2.41


def run(config: Configuration, text: str, start: dict[str, float] | None = None):  # noqa: ANN201
    return execute(config, behavior(config, text), config.state(start), name="b")


def angle(config: Configuration, r, joint: str, t: float) -> float:  # noqa: ANN001
    return float(r.sample(t)[config.joint_index[joint]])


def test_position_action_at_a_given_speed(module: Configuration) -> None:
    # 0 → 30° at 10°/s: within 1° of the target at 2.9 s; the joint gets there at 3.0 s.
    r = run(module, "series(set(module.tilt, 30deg, speed=10deg/s), wait(0.5s))")
    (move, pause) = r.records
    assert (move.start, move.end, move.reason) == (0.0, pytest.approx(2.9), "reached")
    assert (pause.start, pause.end, pause.reason) == (pytest.approx(2.9), pytest.approx(3.4), "timeout")
    assert r.duration == pytest.approx(3.4)
    assert angle(module, r, "module.tilt", 1.5) == pytest.approx(15 * DEG)
    assert angle(module, r, "module.tilt", 2.9) == pytest.approx(29 * DEG)
    assert angle(module, r, "module.tilt", 3.2) == pytest.approx(30 * DEG)  # holds its set-point


def test_default_speed_is_the_maximum(module: Configuration) -> None:
    r = run(module, "set(module.tilt, 60deg)")
    assert r.records[0].end == pytest.approx((59 * DEG) / MAX)


def test_speed_is_capped_at_the_maximum(module: Configuration) -> None:
    r = run(module, "set(module.tilt, 60deg, speed=500deg/s)")
    assert r.records[0].end == pytest.approx((59 * DEG) / MAX)
    assert r.max_speeds()[module.joint_index["module.tilt"]] == pytest.approx(MAX)


def test_parallel_ends_with_its_last_child(module: Configuration) -> None:
    r = run(module, "series(parallel(set(module.tilt, 20deg, speed=10deg/s), spin(module.left, 90deg/s, for=1s)), wait(1s))")
    by_action = {rec.node.text(): rec for rec in r.records}
    assert by_action["set(module.tilt, 20deg, speed=10deg/s)"].end == pytest.approx(1.9)
    assert by_action["spin(module.left, 90deg/s, for=1s)"].end == pytest.approx(1.0)
    assert by_action["spin(module.left, 90deg/s, for=1s)"].reason == "timeout"
    assert by_action["wait(1s)"].start == pytest.approx(1.9)
    assert angle(module, r, "module.left", 0.5) == pytest.approx(45 * DEG)
    assert angle(module, r, "module.left", 1.5) == pytest.approx(90 * DEG)  # a velocity action stops its joint
    assert {s.kind for s in r.spans} >= {"series", "parallel", "behavior"}


def test_interrupt_on_another_joint(module: Configuration) -> None:
    # The tilt passes 15° at 1.5 s, which interrupts the wheel after 1.5 s at 90°/s = 135°.
    r = run(
        module,
        "parallel(spin(module.left, 90deg/s, until=module.tilt >= 15deg), set(module.tilt, 30deg, speed=10deg/s))",
    )
    spin = next(rec for rec in r.records if rec.joint == "module.left")
    assert (spin.end, spin.reason) == (pytest.approx(1.5), "interrupt")
    assert angle(module, r, "module.left", 2.5) == pytest.approx(135 * DEG)
    assert r.duration == pytest.approx(2.9)


def test_interrupt_that_holds_at_the_start(module: Configuration) -> None:
    r = run(module, "spin(module.left, 90deg/s, until=module.tilt <= 10deg)")
    assert (r.records[0].end, r.records[0].reason) == (0.0, "interrupt")


def test_timeout_ends_a_position_action_and_the_joint_holds_its_target(module: Configuration) -> None:
    r = run(module, "series(set(module.tilt, 80deg, speed=10deg/s, timeout=2s), wait(1s))")
    first = r.records[0]
    assert (first.end, first.reason) == (2.0, "timeout")
    assert r.duration == pytest.approx(3.0)
    assert angle(module, r, "module.tilt", 3.0) == pytest.approx(30 * DEG)
    assert r.settled == pytest.approx(8.0)  # it keeps going to 80°, reached at 8 s
    assert r.final_state[module.joint_index["module.tilt"]] == pytest.approx(80 * DEG)


def test_a_set_point_outside_the_range_is_clamped(module: Configuration) -> None:
    r = run(module, "set(module.tilt, 120deg)")
    assert r.records[0].end == pytest.approx(89 * DEG / MAX)
    assert r.final_state[module.joint_index["module.tilt"]] == pytest.approx(90 * DEG)


def test_a_velocity_action_stops_at_the_joint_limit(module: Configuration) -> None:
    r = run(module, "spin(module.tilt, 90deg/s, for=2s)")
    assert angle(module, r, "module.tilt", 0.5) == pytest.approx(45 * DEG)
    assert angle(module, r, "module.tilt", 1.5) == pytest.approx(90 * DEG)
    assert (r.records[0].end, r.records[0].reason) == (2.0, "timeout")


def test_relative_move_from_the_held_set_point(module: Configuration) -> None:
    r = run(module, "series(set(module.tilt, 10deg), move(module.tilt, 20deg), move(module.tilt, -50deg))")
    assert r.final_state[module.joint_index["module.tilt"]] == pytest.approx(-20 * DEG)
    second = r.records[1]
    # The first ends at 9° (within 1°); the move is +20° from the held set-point 10°, so to 30°: from 9°,
    # within 1° after 20°.
    assert second.end - second.start == pytest.approx(20 * DEG / MAX)


def test_start_state_and_continuous_wheels(module: Configuration) -> None:
    r = run(module, "spin(module.right, -180deg/s, for=3s)", start={"module.right": 1.0})
    assert r.final_state[module.joint_index["module.right"]] == pytest.approx(1.0 - 3 * MAX)  # capped at 2.41 rad/s


def test_an_action_already_at_its_target_ends_at_once(module: Configuration) -> None:
    r = run(module, "series(set(module.tilt, 0deg), wait(1s))")
    assert (r.records[0].end, r.records[0].reason) == (0.0, "reached")
    assert r.duration == 1.0


def test_repeat_runs_its_body_in_series(module: Configuration) -> None:
    r = run(module, "repeat(3, series(set(module.tilt, 10deg, speed=10deg/s), set(module.tilt, 0deg, speed=10deg/s)))")
    assert len(r.records) == 6
    # Out to within 1° of 10° at 0.9 s; back from 9° to within 1° of 0° takes 0.8 s; then out from 1°: 0.8 s.
    ends = [rec.end for rec in r.records]
    np.testing.assert_allclose(np.diff([0.0, *ends]), [0.9, 0.8, 0.8, 0.8, 0.8, 0.8], atol=1e-12)


def test_two_actions_on_one_joint_the_later_commands(module: Configuration) -> None:
    r = run(module, "parallel(set(module.tilt, 30deg), set(module.tilt, -30deg))")
    first, second = r.records
    assert (first.end, first.reason) == (0.0, "preempted")
    assert second.reason == "reached"
    assert r.final_state[module.joint_index["module.tilt"]] == pytest.approx(-30 * DEG)


def test_a_behavior_that_never_ends(module: Configuration) -> None:
    with pytest.raises(ModcadError, match="never ends"):
        run(module, "spin(module.left, 90deg/s, until=module.tilt >= 30deg)")


def test_sample_is_vectorised(module: Configuration) -> None:
    r = run(module, "set(module.tilt, 30deg, speed=10deg/s)")
    times = np.linspace(0, 3, 31).reshape(1, 31)
    states = r.sample(times)
    assert states.shape == (1, 31, 4)
    np.testing.assert_allclose(states[0, :, 3], np.minimum(times[0] * 10, 30) * DEG, atol=1e-12)


def test_renaming_two_levels_up() -> None:
    """A module behavior used through chain3 and car drives the right joints of the car."""
    import modcad.loading as loading

    car = loading.load("car")
    drive = car.behavior("drive")
    wheels = [f"column.m{i}" for i in (1, 2, 3)] + ["fl", "fr", "rl", "rr"]
    assert drive.joints == {f"{m}.{side}" for m in wheels for side in ("left", "right")}
    inherited = car.behavior("column.m2.drive")
    assert inherited.joints == {"column.m2.left", "column.m2.right"}
    r = execute(car, inherited)
    final = dict(zip(car.joints, r.final_state, strict=True))
    assert final["column.m2.left"] == pytest.approx(-3 * 138 * DEG)  # the module's drive: -138°/s for 3 s
    assert final["column.m1.left"] == 0.0
    assert {rec.path for rec in r.records} == {"behavior/parallel[0]", "behavior/parallel[1]"}


def test_travel_counts_every_turn_both_ways(module: Configuration) -> None:
    """Out to 60° at 30°/s, a rest, and back: 30° turned after 1 s, 60° all through the rest, 120° at the end
    (back where it started), and nothing for the joints that never move."""
    r = run(module, "series(set(module.tilt, 60deg, speed=30deg/s), wait(1s), set(module.tilt, 0deg, speed=30deg/s))")
    tilt = module.joint_index["module.tilt"]
    travel = r.travel(np.array([0.0, 1.0, 2.1, 2.9, r.settled, r.settled + 5.0]))
    np.testing.assert_allclose(travel[:, tilt], np.radians([0.0, 30.0, 60.0, 60.0, 120.0, 120.0]), atol=1e-9)
    assert r.sample(r.settled)[tilt] == pytest.approx(0.0)
    np.testing.assert_array_equal(np.delete(travel, tilt, axis=1), 0.0)


def test_sampling_gives_held_joints_their_angle_and_moving_ones_theirs(module: Configuration) -> None:
    """The tilt starts at 20° (the start state) and turns to 50° at 30°/s; the pan is set to 10° before the
    run and never moves: it is 10° at every time, before the start and after the end too, and the tilt
    is 20° + 30°/s · t in between, in any shape of times."""
    start = {"module.pan": math.radians(10), "module.tilt": math.radians(20)}
    r = run(module, "set(module.tilt, 50deg, speed=30deg/s)", start)
    tilt, pan = module.joint_index["module.tilt"], module.joint_index["module.pan"]
    times = np.array([[-1.0, 0.0, 0.5], [1.0, r.settled, r.settled + 3.0]])
    states = r.sample(times)
    assert states.shape == (2, 3, len(module.joints))
    np.testing.assert_array_equal(states[..., pan], math.radians(10))
    np.testing.assert_allclose(np.degrees(states[..., tilt]), [[20.0, 20.0, 35.0], [50.0, 50.0, 50.0]], atol=1e-9)
    assert r.sample(0.5).shape == (len(module.joints),) and r.sample(0.5)[pan] == math.radians(10)
