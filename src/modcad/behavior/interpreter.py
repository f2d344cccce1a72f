"""The step-by-step interpreter, the paper's ``B(t, X) -> X_set``.

A physics simulation (and one day a robot) calls :meth:`Interpreter.setpoints`
once a control step with the time and the sensed joint angles; it answers
with a set-point for every joint. Actions end on what is *sensed*: a
position action when its joint is within tolerance of the target, an
interrupt when its condition holds on the sensed angles, a timeout when its
time has passed. The control flow (series, parallel, repeat) is the same
:class:`~modcad.behavior.control.Control` the exact schedule uses.

Set-points move at the commanded speed: a position action's set-point ramps
from where its joint was toward the target, a velocity action's ramps at its
rate, so a servo that tracks set-points reproduces the kinematic run.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from modcad.behavior.control import Control, EndReason, Leaf
from modcad.behavior.nodes import Action, Node, Wait
from modcad.behavior.schedule import EPS, ActionRecord
from modcad.behavior.servo import Command, JointLimits, resolve

if TYPE_CHECKING:
    from modcad.configuration.configuration import Configuration


class Interpreter:
    """Runs one behavior step by step against sensed joint angles."""

    def __init__(
        self,
        config: Configuration,
        behavior: Node,
        start_state: NDArray[np.float64] | None = None,
        *,
        name: str = "behavior",
    ) -> None:
        self.config = config
        self.name = name
        self.limits = JointLimits.of(config)
        self._joint_of = config.joint_index
        state = np.array(config.default_state if start_state is None else start_state, dtype=float)
        self._hold = state.copy()  # each joint's set-point when no action commands it
        self._ramp_start: dict[int, tuple[float, float]] = {}  # leaf index -> (time, angle) at start
        self._commander: dict[int, int] = {}  # joint -> leaf index
        # joint -> (time, angle, rate, target): a position action that ended before its target goes on
        # ramping there at its speed, as in the exact schedule
        self._settling: dict[int, tuple[float, float, float, float]] = {}
        self._running: dict[int, tuple[Leaf, Command | None]] = {}
        self._sensed = state.copy()
        self._control = Control(behavior, name, self._on_start)
        self._started = False
        self._previous: tuple[float, NDArray[np.float64]] = (0.0, state.copy())
        self._now = 0.0
        self._preempted: list[tuple[Leaf, float]] = []

    @property
    def done(self) -> bool:
        return self._control.done

    @property
    def records(self) -> tuple[ActionRecord, ...]:
        """Actions that have ended so far, in order of start."""
        return tuple(
            ActionRecord(leaf.path, leaf.node, leaf.start, leaf.end, leaf.reason, leaf.setpoint)
            for leaf in sorted(self._control.leaves, key=lambda x: (round(x.start, 9), x.index))
            if leaf.end is not None and leaf.reason is not None
        )

    def _on_start(self, leaf: Leaf) -> None:
        command = None
        if isinstance(leaf.node, Action):
            j = self._joint_of[leaf.node.joint]
            angle = self._sensed_at(j, leaf.start, self._now)  # commands start from where the joint is
            limits = self.limits
            command = resolve(leaf.node, angle, limits.lower[j], limits.upper[j], limits.max_speed[j], self._held_setpoint(j))
            if command.velocity_mode:
                # A turn at a speed goes on from the set-point the joint had, not from where it lags: wheels
                # that turn together (a car's coupled discs) stay in step over a series of drives and turns.
                angle = self._setpoint_now(j, leaf.start)
            self._ramp_start[leaf.index] = (leaf.start, angle)
            leaf.setpoint = command.goal
            previous = self._commander.get(j)
            if previous is not None and previous in self._running:
                self._preempted.append((self._running[previous][0], leaf.start))
            self._commander[j] = leaf.index
            self._settling.pop(j, None)
        self._running[leaf.index] = (leaf, command)

    def _held_setpoint(self, j: int) -> float | None:
        """The set-point joint ``j`` is holding or heading for (None while a velocity action turns it)."""
        leaf_index = self._commander.get(j)
        if leaf_index is None or leaf_index not in self._running:
            return float(self._hold[j])
        command = self._running[leaf_index][1]
        return None if command is None or command.velocity_mode else command.target

    def preview(self, t: float) -> NDArray[np.float64]:
        """The set-points the running actions will ask for at ``t``, before anything new is sensed."""
        out = np.array(self._hold)
        for j in self._commander:  # the joints an action commands now ramp
            out[j] = self._setpoint_now(j, t)
        for j in self._settling:  # and those whose action ended short of its target go on to it
            out[j] = self._settling_setpoint(j, t)
        return out

    def _settling_setpoint(self, j: int, t: float) -> float:
        t0, q0, rate, target = self._settling[j]
        q = q0 + rate * max(t - t0, 0.0)
        return min(q, target) if rate > 0 else max(q, target)

    def _setpoint_now(self, j: int, t: float) -> float:
        """The set-point of joint ``j`` at ``t`` (its ramp if commanded, else its hold value)."""
        leaf_index = self._commander.get(j)
        if leaf_index is None or leaf_index not in self._running:
            return self._settling_setpoint(j, t) if j in self._settling else float(self._hold[j])
        leaf, command = self._running[leaf_index]
        assert command is not None
        t0, q0 = self._ramp_start[leaf_index]
        q = q0 + command.rate * max(t - t0, 0.0)
        return min(q, command.target) if command.rate > 0 else max(q, command.target)

    @staticmethod
    def _settling_ramp(t0: float, q0: float, rate: float, target: float, t: float) -> bool:
        """Whether a ramp from ``q0`` at ``t0`` is still short of ``target`` at ``t``."""
        q = q0 + rate * max(t - t0, 0.0)
        return q < target if rate > 0 else q > target

    def _sensed_at(self, j: int, tau: float, t: float) -> float:
        """Joint ``j``'s sensed angle at ``tau`` in the last step, by linear interpolation."""
        t_prev, prev = self._previous
        if t <= t_prev:
            return float(self._sensed[j])
        w = (tau - t_prev) / (t - t_prev)
        return float(prev[j] + w * (self._sensed[j] - prev[j]))

    def _crossing(self, margin: Callable[[float], float], j: int, since: float, start_angle: float | None, t: float) -> float:
        """When, in the last step, ``margin(angle of joint j)`` became ≥ 0 (it is ≥ 0 now)."""
        t0 = max(self._previous[0], since)
        q0 = start_angle if start_angle is not None and since > self._previous[0] else self._sensed_at(j, t0, t)
        m0, m1 = margin(q0), margin(float(self._sensed[j]))
        if m0 >= 0 or t <= t0 or m1 <= m0:
            return t0 if m0 >= 0 else t
        return t0 + (t - t0) * (-m0) / (m1 - m0)

    def _ended(self, leaf: Leaf, command: Command | None, t: float) -> tuple[EndReason, float] | None:
        """Whether ``leaf`` has ended by ``t`` on what is sensed, why, and when (located within the step)."""
        node = leaf.node
        if isinstance(node, Wait):
            return ("timeout", leaf.start + node.duration) if t - leaf.start >= node.duration - EPS else None
        ends: list[tuple[float, EndReason]] = []
        if node.until is not None:
            condition = node.until
            k = self._joint_of[condition.joint]
            if condition.holds(float(self._sensed[k])):
                sign = 1.0 if condition.op in (">=", ">") else -1.0
                ends.append((self._crossing(lambda q: sign * (q - condition.value), k, leaf.start, None, t), "interrupt"))
        if node.mode == "position" and command is not None:
            j = self._joint_of[node.joint]
            if abs(float(self._sensed[j]) - command.target) <= node.tolerance + EPS:
                start_angle = self._ramp_start.get(leaf.index, (0.0, None))[1]
                margin = lambda q: node.tolerance - abs(q - command.target)  # noqa: E731
                ends.append((self._crossing(margin, j, leaf.start, start_angle, t), "reached"))
        if node.timeout is not None and t - leaf.start >= node.timeout - EPS:
            ends.append((leaf.start + node.timeout, "timeout"))
        if not ends:
            return None
        when, why = min(ends, key=lambda e: e[0])
        return why, min(max(when, leaf.start), t)

    def setpoints(self, t: float, sensed_state: NDArray[np.float64]) -> NDArray[np.float64]:
        """Advance to time ``t`` with the sensed joint angles; return a set-point for every joint."""
        if not self._started:
            self._previous = (t, np.asarray(sensed_state, dtype=float).copy())
        self._sensed = np.asarray(sensed_state, dtype=float)
        self._now = t
        if not self._started:
            self._started = True
            self._control.start(t)
        while True:  # actions that end now start others, which may end at once too
            while self._preempted:
                leaf, when = self._preempted.pop(0)
                if leaf.index in self._running:
                    del self._running[leaf.index]
                    self._control.finish(leaf, when, "preempted")
            ended = [(leaf, end) for leaf, command in self._running.values() if (end := self._ended(leaf, command, t))]
            if not ended:
                break
            for leaf, (why, when) in sorted(ended, key=lambda e: (e[1][1], e[0].index)):
                _, command = self._running[leaf.index]
                if isinstance(leaf.node, Action):
                    j = self._joint_of[leaf.node.joint]
                    if self._commander.get(j) == leaf.index:
                        # Hold the last set-point; a velocity action stops its ramp where it was when it ended.
                        if leaf.node.mode == "position" and command is not None:
                            self._hold[j] = command.target
                            t0, q0 = self._ramp_start[leaf.index]
                            if command.rate != 0.0 and self._settling_ramp(t0, q0, command.rate, command.target, t):
                                self._settling[j] = (t0, q0, command.rate, command.target)
                        elif command is not None:
                            t0, q0 = self._ramp_start[leaf.index]
                            q = q0 + command.rate * max(when - t0, 0.0)
                            self._hold[j] = min(q, command.target) if command.rate > 0 else max(q, command.target)
                        else:
                            self._hold[j] = self._sensed_at(j, when, t)
                        del self._commander[j]
                del self._running[leaf.index]
                self._control.finish(leaf, when, why)
        self._previous = (t, self._sensed.copy())
        return self.preview(t)


def run_stepped(
    config: Configuration,
    behavior: Node,
    dt: float,
    *,
    start_state: NDArray[np.float64] | None = None,
    name: str = "behavior",
    max_time: float = math.inf,
) -> tuple[Interpreter, NDArray[np.float64], NDArray[np.float64]]:
    """Drive the interpreter every ``dt`` with the kinematic servo as the plant: each joint moves
    toward its set-point at up to its maximum speed (the set-points already ramp at the commanded
    speeds, so it follows them). Returns the interpreter, the times and the states.

    This is the kinematic model run step by step: the exact schedule must agree with it.
    """
    interpreter = Interpreter(config, behavior, start_state, name=name)
    state = np.array(config.default_state if start_state is None else start_state, dtype=float)
    speeds = interpreter.limits.max_speed
    times, states = [0.0], [state.copy()]
    t = 0.0
    target = interpreter.setpoints(t, state)
    while not interpreter.done and t < max_time:
        t = round(t + dt, 12)
        reach = speeds * dt * (1 + 1e-9)
        previous = state
        state = previous + np.clip(interpreter.preview(t) - previous, -reach, reach)
        target = interpreter.setpoints(t, state)
        # An action that started inside this step (at its located event time) has already moved its
        # set-point; a continuous servo would have followed it from then, so the plant does too.
        state = previous + np.clip(target - previous, -reach, reach)
        times.append(t)
        states.append(state.copy())
    return interpreter, np.array(times), np.array(states)
