"""The step-by-step interpreter agrees with the exact schedule on every library behavior."""

from __future__ import annotations

import numpy as np
import pytest

import modcad.loading as loading
from modcad import Configuration
from modcad.behavior.interpreter import Interpreter, run_stepped
from modcad.behavior.schedule import execute
from modcad.library import library_names
from tests.behavior.helpers import behavior

DT = 0.001
# The long behaviors of the big designs (about a second each) run with the slow tests; the rest stay quick.
SLOW = {
    ("backhoe", "corner_scan"),
    ("backhoe", "patrol"),
    ("backhoe", "square"),
    ("car", "square"),
    ("centaur", "pick_and_carry"),
    ("centaur", "walk"),
    ("walkbot", "walk"),
}
CASES = [
    pytest.param(name, b, marks=[pytest.mark.slow] if (name, b) in SLOW else [])
    for name in library_names()
    for b in loading.load(name).behaviors
]


@pytest.mark.parametrize(("design", "name"), CASES)
def test_stepped_and_exact_runs_agree(design: str, name: str) -> None:
    config = loading.load(design)
    node = config.behavior(name)
    exact = execute(config, node, name=name)
    stepped, times, states = run_stepped(config, node, DT, name=name)
    assert stepped.done
    assert [r.node for r in stepped.records] == [r.node for r in exact.records]
    assert [r.reason for r in stepped.records] == [r.reason for r in exact.records]
    for a, b in zip(exact.records, stepped.records, strict=True):
        assert abs(a.start - b.start) <= DT and abs(a.end - b.end) <= DT, (a, b)
    np.testing.assert_allclose(states, exact.sample(times), atol=np.deg2rad(0.5))


def test_setpoints_ramp_and_interrupts_read_the_sensed_state(module: Configuration) -> None:
    node = behavior(module, "series(set(module.tilt, 30deg, speed=10deg/s), spin(module.left, 1rad/s, for=1s))")
    interpreter = Interpreter(module, node)
    tilt, left = module.joint_index["module.tilt"], module.joint_index["module.left"]
    state = np.zeros(4)
    assert interpreter.setpoints(0.0, state)[tilt] == 0.0
    assert interpreter.setpoints(1.0, state)[tilt] == pytest.approx(np.deg2rad(10))  # ramps at 10°/s
    # The joint is sensed stuck at 0°: the action cannot end however late it is.
    assert interpreter.setpoints(5.0, state)[tilt] == pytest.approx(np.deg2rad(30))
    assert not interpreter.records
    # Sensed within tolerance: it ends, and the spin starts from where the wheel is.
    state[tilt] = np.deg2rad(29.5)
    out = interpreter.setpoints(5.1, state)
    assert interpreter.records[0].reason == "reached"
    assert out[left] == pytest.approx(0.0, abs=0.11)
    interpreter.setpoints(7.0, state)
    assert interpreter.done and interpreter.records[-1].reason == "timeout"


def test_turns_at_a_speed_go_on_from_their_set_point_so_coupled_wheels_stay_in_step(module: Configuration) -> None:
    """Two spins of 1 s at 1 rad/s, the wheel sensed 0.1 rad behind its set-point all along: each turn
    goes on from the set-point the last one held, so the wheel is asked for exactly 2 rad, as the exact
    schedule says; starting from the lagging wheel would lose 0.1 rad a turn (a car's coupled discs
    then drift apart and turn the wheel modules' bodies)."""
    node = behavior(module, "series(spin(module.left, 1rad/s, for=1s), spin(module.left, 1rad/s, for=1s))")
    interpreter = Interpreter(module, node)
    left = module.joint_index["module.left"]
    state = np.zeros(4)
    out = np.zeros(4)
    for t in np.arange(0.0, 2.5, 0.01):
        state[left] = max(out[left] - 0.1, 0.0)  # lags behind what it was asked
        out = interpreter.setpoints(float(t), state)
    assert interpreter.done
    assert out[left] == pytest.approx(2.0, abs=1e-9)
    assert out[left] == pytest.approx(execute(module, node).final_state[left], abs=1e-9)
