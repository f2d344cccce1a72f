"""The event monitors driven directly, on hand-made states of a small simulation (no stepping)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from modcad import Configuration
from modcad.sim import Simulation
from modcad.sim.monitors import DisconnectionMonitor, FallMonitor, TrackingMonitor
from modcad.sim.runner import FALL_ANGLE, TRACKING_TIME


def _rotation_about_y(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _set_attitude(simulation: Simulation, rotation: np.ndarray) -> None:
    simulation.data.xmat[simulation.root_body] = rotation.reshape(9)


def test_the_fall_monitor_reports_the_first_tip_past_the_fall_angle_from_the_attitude_as_placed(module: Configuration) -> None:
    """Placed on its side (90° about y: its up axis along world x); it then tips by θ further about y, its up
    axis to (cos θ, 0, −sin θ): the angle between the up axes is θ, so 29° is no fall and 31° is one, reported
    once."""
    assert math.degrees(FALL_ANGLE) == pytest.approx(30.0)
    simulation = Simulation(module)
    simulation.reset()
    placed = _rotation_about_y(math.pi / 2)
    _set_attitude(simulation, placed)
    monitor = FallMonitor.start(simulation)
    setpoints = np.zeros(module.joint_count)
    assert monitor.check(simulation, 0.1, setpoints) == []  # still as placed, though 90° from upright

    _set_attitude(simulation, _rotation_about_y(math.radians(29.0)) @ placed)
    assert monitor.check(simulation, 0.2, setpoints) == []

    _set_attitude(simulation, _rotation_about_y(math.radians(31.0)) @ placed)
    (event,) = monitor.check(simulation, 0.5, setpoints)
    assert (event.kind, event.time, event.modules, event.joints, event.data) == ("fall", 0.5, ("module",), (), {})
    assert event.message == "the design fell: its root module tipped more than 30° from its attitude as placed at 0.500 s"

    _set_attitude(simulation, placed)  # back up and over again: the design has fallen once
    assert monitor.check(simulation, 0.6, setpoints) == []
    _set_attitude(simulation, _rotation_about_y(math.radians(-60.0)) @ placed)
    assert monitor.check(simulation, 0.7, setpoints) == []


def test_the_tracking_monitor_reports_a_joint_saturated_and_off_for_longer_than_the_tracking_time(
    module: Configuration,
) -> None:
    """Checks every 1/16 s (exact in binary): saturated for 4 periods is 0.25 s, not yet; the 5th makes 0.3125 s >
    0.3 s, so the event comes at t = 0.3125 s, dated back to when it began: 0.3125 − 0.3 = 0.0125 s. The tilt is
    10° off at its 2.3 N·m limit (pushing the other way: the torque is a magnitude). The pan, at its limit but
    3° off (within 5°), and the left wheel, 20° off but under its limit, are never reported."""
    assert TRACKING_TIME == 0.3
    simulation = Simulation(module)
    simulation.reset()
    tilt, pan, left = (module.joints.index(f"module.{j}") for j in ("tilt", "pan", "left"))
    d = simulation.data
    d.qpos[simulation.joint_qpos] = 0.0
    setpoints = np.zeros(module.joint_count)
    setpoints[[tilt, pan, left]] = np.radians([10.0, 3.0, 20.0])
    d.actuator_force[simulation.actuators] = 0.0
    d.actuator_force[simulation.actuators[tilt]] = -2.3
    d.actuator_force[simulation.actuators[pan]] = 1.4
    d.actuator_force[simulation.actuators[left]] = 1.1  # its limit is 1.2: 1.1 < 0.98 × 1.2
    assert simulation.force_limit[[tilt, pan, left]].tolist() == [2.3, 1.4, 1.2]

    period = 1 / 16
    monitor = TrackingMonitor.start(simulation, period)
    for k in range(1, 5):
        assert monitor.check(simulation, k * period, setpoints) == []
    (event,) = monitor.check(simulation, 5 * period, setpoints)
    assert (event.kind, event.modules, event.joints) == ("tracking", ("module",), ("module.tilt",))
    assert event.time == pytest.approx(0.0125)
    assert event.message == "module.tilt cannot reach its set-point: 10.0° off with its actuator at its 2.3 N·m limit"
    assert event.data == {"error_deg": pytest.approx(10.0), "torque": 2.3}
    assert monitor.check(simulation, 6 * period, setpoints) == []  # reported once


def test_the_tracking_clock_restarts_when_the_joint_reaches_its_set_point(module: Configuration) -> None:
    """4 periods saturated (0.25 s), one on target, 4 more (0.25 s again): never more than 0.3 s in a row."""
    simulation = Simulation(module)
    simulation.reset()
    tilt = module.joints.index("module.tilt")
    simulation.data.qpos[simulation.joint_qpos] = 0.0
    simulation.data.actuator_force[simulation.actuators[tilt]] = 2.3
    off, on = np.zeros(module.joint_count), np.zeros(module.joint_count)
    off[tilt] = math.radians(10.0)
    period = 1 / 16
    monitor = TrackingMonitor.start(simulation, period)
    for k, setpoints in enumerate([off] * 4 + [on] + [off] * 4, start=1):
        assert monitor.check(simulation, k * period, setpoints) == []
    assert monitor.struggling[tilt] == 0.25


def test_the_disconnection_monitor_smooths_the_load_and_breaks_the_connector_past_its_limit(
    pair: Configuration, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A steady 120 N pull on the 89 N EP-face, checked every 10 ms with a 20 ms filter: each check the smoothed
    load closes a third (0.01 / 0.03) of the gap, so after n checks it is 120 (1 − (2/3)^n): 40, 66.67, 82.96,
    then 96.30 N at the 4th check (t = 0.04 s), 96.30 / 89 = 1.08× the limit. The weld is switched off."""
    simulation = Simulation(pair)
    simulation.reset()
    assert simulation.connector_limits[0, 0] == 89.0
    monkeypatch.setattr(simulation, "connector_loads", lambda: np.array([[120.0, 0.0, 0.0]]))
    monitor = DisconnectionMonitor.start(simulation, 0.01)
    setpoints = np.zeros(pair.joint_count)
    for k in range(1, 4):
        assert monitor.check(simulation, k * 0.01, setpoints) == []
    assert monitor.smoothed[0, 0] == pytest.approx(120 * (1 - (2 / 3) ** 3))
    (event,) = monitor.check(simulation, 0.04, setpoints)
    assert (event.kind, event.time, event.modules) == ("disconnection", 0.04, ("a", "b"))
    assert event.message == "connector a.front : b.back (0 deg) broke at 0.040 s: pull 96.30 (N), 1.08× its limit"
    assert event.data == {"load": pytest.approx(120 * 65 / 81), "kind": "pull", "limit": 89.0}
    assert simulation.broken == {0} and not simulation.data.eq_active[0]
    assert monitor.check(simulation, 0.05, setpoints) == []  # broken once


def test_pushing_a_connector_together_is_no_load(pair: Configuration, monkeypatch: pytest.MonkeyPatch) -> None:
    """The pull is clipped at zero: a connector pressed shut with 1000 N (11× the pull-off limit) holds."""
    simulation = Simulation(pair)
    simulation.reset()
    monkeypatch.setattr(simulation, "connector_loads", lambda: np.array([[-1000.0, 0.0, 0.0]]))
    monitor = DisconnectionMonitor.start(simulation, 0.01)
    for k in range(1, 50):
        assert monitor.check(simulation, k * 0.01, np.zeros(pair.joint_count)) == []
    assert simulation.broken == set()
