"""Exact kinematic execution: the schedule of every action and each joint's trajectory.

Under the servo model (:mod:`~modcad.behavior.servo`) every joint moves
piecewise linearly, so a behavior's run is computed event by event, with
exact times (no time step): an action starts when the control flow says
(:mod:`~modcad.behavior.control`), and ends when its joint comes within
tolerance of the target (*reached*), when its interrupt condition becomes
true (*interrupt*), or when its timeout passes (*timeout*), whichever comes
first. :meth:`Run.sample` then gives the states at any times in one call.

When two actions command one joint at once (a conflict, which verification
reports), the one that started last commands it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from modcad.behavior.control import Control, EndReason, Leaf, Span
from modcad.behavior.nodes import Action, Carry, Condition, Drop, Node, Wait
from modcad.behavior.servo import Command, JointLimits, resolve
from modcad.errors import BehaviorError, ModcadError

EPS = 1e-12
MAX_EVENTS = 1_000_000
MAX_ACTIONS = 100_000  # actions and waits one behavior runs (repeats counted)

if TYPE_CHECKING:
    from modcad.configuration.configuration import Configuration


@dataclass(frozen=True)
class ActionRecord:
    """One action (or wait) of a run: where it is in the graph, when it ran, why it ended."""

    path: str
    node: Action | Wait
    start: float
    end: float
    reason: EndReason
    setpoint: float | None = None

    @property
    def joint(self) -> str | None:
        return self.node.joint if isinstance(self.node, Action) else None

    def to_json(self) -> dict[str, object]:
        return {
            "action": self.node.text(),
            "path": self.path,
            "joint": self.joint,
            "start": round(self.start, 9),
            "end": round(self.end, 9),
            "why": self.reason,
        }


class _JointMotion:
    """One joint's current straight-line motion: angle ``q0`` at ``t0``, slope ``rate`` until ``stop``."""

    __slots__ = ("q0", "t0", "rate", "stop", "commander", "times", "angles")

    def __init__(self, angle: float) -> None:
        self.q0, self.t0, self.rate, self.stop = angle, 0.0, 0.0, angle
        self.commander: int | None = None
        self.times, self.angles = [0.0], [angle]

    def angle(self, t: float) -> float:
        if self.rate == 0.0:
            return self.q0
        q = self.q0 + self.rate * (t - self.t0)
        return min(q, self.stop) if self.rate > 0 else max(q, self.stop)

    def arrival(self) -> float:
        """When the current motion reaches its stop (inf when not moving)."""
        if self.rate == 0.0:
            return math.inf
        return self.t0 + (self.stop - self.q0) / self.rate

    def set(self, t: float, rate: float, stop: float) -> None:
        q = self.angle(t)
        self.q0, self.t0 = q, t
        # A rate below 1e-12 rad/s is no motion (and would overflow the arrival time).
        self.rate, self.stop = (rate, stop) if stop != q and abs(rate) > 1e-12 else (0.0, q)
        if self.times[-1] != t:
            self.times.append(t)
            self.angles.append(q)
        else:
            self.angles[-1] = q

    def settle(self, t: float) -> None:
        """Stop the motion record at ``t`` when it has arrived."""
        if self.rate != 0.0 and t >= self.arrival() - EPS:
            self.set(t, 0.0, self.stop)


class Run:
    """The result of :func:`execute`: actions with their times, and each joint's trajectory."""

    def __init__(
        self,
        config: Configuration,
        behavior: Node,
        name: str,
        start_state: NDArray[np.float64],
        records: tuple[ActionRecord, ...],
        spans: tuple[Span, ...],
        duration: float,
        settled: float,
        trajectories: tuple[tuple[NDArray[np.float64], NDArray[np.float64]], ...],
    ) -> None:
        self.config = config
        self.behavior = behavior
        self.name = name
        self.start_state = start_state
        self.records = records
        self.spans = spans
        self.duration = duration
        self.settled = settled
        self.trajectories = trajectories

    def __repr__(self) -> str:
        return f"Run({self.name!r}, actions={len(self.records)}, duration={self.duration:.3f}s)"

    @property
    def events(self) -> tuple[ActionRecord, ...]:
        """Every action of the run with its start, end and why it ended (the :attr:`records`)."""
        return self.records

    def sample(self, times: NDArray[np.float64] | float) -> NDArray[np.float64]:
        """Joint angles at ``times`` (any shape ``S``): an array ``S + (joints,)``.

        Times run from 0 to :attr:`settled` (the behavior ends at :attr:`duration`; joints may then
        still be moving to their held set-points); the state is held outside that range.
        """
        t = np.clip(np.asarray(times, dtype=float), 0.0, self.settled)
        out = np.empty(t.shape + (len(self.trajectories),))
        held, angles = self._held
        out[..., held] = angles  # what interpolation would give them, without a call a joint
        for j in self._moving:
            jt, jq = self.trajectories[j]
            out[..., j] = np.interp(t, jt, jq)
        return out

    @cached_property
    def _held(self) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """The joints that keep one angle through the run (most of a large design's), and their angles."""
        held = [j for j, (_, jq) in enumerate(self.trajectories) if np.all(jq == jq[0])]
        return np.array(held, dtype=np.int64), np.array([self.trajectories[j][1][0] for j in held])

    @cached_property
    def _moving(self) -> list[int]:
        """The other joints, in order."""
        held = set(self._held[0].tolist())
        return [j for j in range(len(self.trajectories)) if j not in held]

    @property
    def final_state(self) -> NDArray[np.float64]:
        """The state once every joint has settled after the behavior."""
        return self.sample(self.settled)

    def breakpoints(self) -> NDArray[np.float64]:
        """Every time at which some joint changes speed (sorted, unique)."""
        return np.unique(np.concatenate([t for t, _ in self.trajectories]))

    def payloads(self, times: NDArray[np.float64] | float) -> NDArray[np.float64] | None:
        """The payload each module holds at ``times`` (kg, shape ``S + (modules,)``), or None when the
        behavior carries nothing. A :class:`~modcad.behavior.nodes.Carry` shares its mass equally among
        its modules from its time on; a :class:`~modcad.behavior.nodes.Drop` empties its modules."""
        events = [r for r in self.records if isinstance(r.node, Carry | Drop)]
        if not events:
            return None
        t = np.asarray(times, dtype=float)
        index = self.config.module_index
        held = np.zeros(len(self.config.modules))
        out = np.zeros(t.shape + held.shape)
        for record in events:  # records are in order of start
            node = record.node
            assert isinstance(node, Carry | Drop)
            modules = [index[m] for m in node.modules]
            if isinstance(node, Carry):
                held[modules] += node.mass / len(modules)
            else:
                held[modules] = 0.0
            out[t >= record.start - EPS] = held
        return out

    def max_speeds(self) -> NDArray[np.float64]:
        """The largest speed (rad/s) each joint reaches in the run."""
        out = np.zeros(len(self.trajectories))
        for j, (jt, jq) in enumerate(self.trajectories):
            if len(jt) > 1:
                dt = np.diff(jt)
                moving = dt > EPS
                if moving.any():
                    out[j] = np.max(np.abs(np.diff(jq)[moving] / dt[moving]))
        return out

    def travel(self, times: NDArray[np.float64] | float) -> NDArray[np.float64]:
        """How far (rad) each joint has turned since the start, counting both directions, at ``times``
        (any shape ``S``): an array ``S + (joints,)``, exact (the trajectories are piecewise linear). Between
        two times a joint turns by at most the difference, and by exactly that when it keeps one direction."""
        t = np.clip(np.asarray(times, dtype=float), 0.0, self.settled)
        out = np.zeros(t.shape + (len(self.trajectories),))  # a held joint turns nowhere
        for j in self._moving:
            out[..., j] = np.interp(t, self.trajectories[j][0], self._turned[j])
        return out

    @cached_property
    def _turned(self) -> list[NDArray[np.float64]]:
        """Each joint's travel at its trajectory's knots (see :meth:`travel`)."""
        return [np.concatenate([[0.0], np.cumsum(np.abs(np.diff(jq)))]) for _, jq in self.trajectories]

    def to_json(self) -> dict[str, object]:
        joints = self.config.joints
        final = self.final_state
        return {
            "behavior": self.name,
            "duration": round(self.duration, 9),
            "settled": round(self.settled, 9),
            "events": [r.to_json() for r in self.records],
            "final_state": {j: round(float(v), 9) for j, v in zip(joints, final) if abs(v) > 1e-12},
        }


def _crossing(condition: Condition, motion: _JointMotion, now: float) -> float:
    """The first time ≥ ``now`` at which ``condition`` holds, while ``motion`` lasts (inf if never)."""
    q = motion.angle(now)
    if condition.holds(q):
        return now
    if motion.rate == 0.0:
        return math.inf
    crossing = motion.t0 + (condition.value - motion.q0) / motion.rate
    if crossing < now - EPS or crossing > motion.arrival() + EPS:
        return math.inf
    return max(crossing, now)


def execute(
    config: Configuration,
    behavior: Node,
    start_state: NDArray[np.float64] | None = None,
    *,
    name: str = "behavior",
) -> Run:
    """Run ``behavior`` on ``config`` under the servo model, exactly; returns a :class:`Run`."""
    if behavior.action_count > MAX_ACTIONS:
        raise BehaviorError(
            f"behavior '{name}' runs {behavior.action_count:,} actions (repeats counted); the most is {MAX_ACTIONS:,}"
        )
    state = np.array(config.default_state if start_state is None else start_state, dtype=float)
    limits = JointLimits.of(config)
    motions = [_JointMotion(float(q)) for q in state]
    joint_of: dict[str, int] = config.joint_index
    running: dict[int, tuple[Leaf, Command | None]] = {}

    preempted: list[Leaf] = []

    def on_start(leaf: Leaf) -> None:
        node = leaf.node
        command = None
        if isinstance(node, Action):
            j = joint_of[node.joint]
            motion = motions[j]
            setpoint = motion.stop if math.isfinite(motion.stop) else None
            angle = motion.angle(leaf.start)
            command = resolve(node, angle, limits.lower[j], limits.upper[j], limits.max_speed[j], setpoint)
            if motion.commander is not None and motion.commander in running:
                preempted.append(running[motion.commander][0])
            motion.set(leaf.start, command.rate, command.target)
            motion.commander = leaf.index
            leaf.setpoint = command.goal
        running[leaf.index] = (leaf, command)

    control = Control(behavior, name, on_start)
    control.start(0.0)
    now, events = 0.0, 0
    while running:
        events += 1
        if events > MAX_EVENTS:
            raise ModcadError(f"behavior '{name}' did not finish after {MAX_EVENTS} events; does it loop forever?")
        while preempted:  # an action whose joint another action took over ends now
            leaf = preempted.pop(0)
            if leaf.index in running:
                del running[leaf.index]
                control.finish(leaf, now, "preempted")
        if not running:
            break
        ends: list[tuple[float, Leaf, EndReason]] = []
        for leaf, command in running.values():
            ends.append(_end_of(leaf, command, motions, joint_of, now))
        candidates = [e[0] for e in ends] + [m.arrival() for m in motions]
        t_next = min(candidates)
        if not math.isfinite(t_next):
            stuck = ", ".join(leaf.node.text() for leaf, _ in running.values())
            raise ModcadError(f"behavior '{name}' never ends: {stuck} can never finish (give it a timeout)")
        for m in motions:
            m.settle(t_next)
        now = t_next
        for t_end, leaf, reason in sorted(ends, key=lambda e: (max(e[0], now), e[1].index)):
            if t_end <= now + EPS and leaf.index in running:
                del running[leaf.index]
                node = leaf.node
                if isinstance(node, Action) and node.mode == "velocity":
                    motion = motions[joint_of[node.joint]]
                    if motion.commander == leaf.index:
                        motion.set(now, 0.0, motion.angle(now))  # a velocity action stops its joint
                control.finish(leaf, max(t_end, now), reason)  # its own time, within EPS of now
    duration = control.finished_at or 0.0
    # After the behavior ends, joints still on their way to a held set-point get there.
    settled = max([duration] + [m.arrival() for m in motions if m.rate != 0.0])
    trajectories = []
    for m in motions:
        if m.rate != 0.0:
            m.set(m.arrival(), 0.0, m.stop)
        if m.times[-1] < settled:
            m.times.append(settled)
            m.angles.append(m.q0)
        trajectories.append((np.array(m.times), np.array(m.angles)))
    records = tuple(
        ActionRecord(leaf.path, leaf.node, leaf.start, leaf.end or 0.0, leaf.reason or "timeout", leaf.setpoint)
        for leaf in sorted(control.leaves, key=lambda x: (round(x.start, 9), x.index))
    )
    return Run(config, behavior, name, state, records, tuple(control.spans), duration, settled, tuple(trajectories))


def _end_of(
    leaf: Leaf, command: Command | None, motions: list[_JointMotion], joint_of: dict[str, int], now: float
) -> tuple[float, Leaf, EndReason]:
    """The earliest end of a running leaf given the joints' current motions, and why."""
    node = leaf.node
    if isinstance(node, Wait):
        return leaf.start + node.duration, leaf, "timeout"
    best: tuple[float, EndReason] = (math.inf, "timeout")
    if node.timeout is not None:
        best = (leaf.start + node.timeout, "timeout")
    if node.until is not None:
        t = _crossing(node.until, motions[joint_of[node.until.joint]], now)
        if t < best[0] - EPS:
            best = (t, "interrupt")
    if node.mode == "position" and command is not None:
        motion = motions[joint_of[node.joint]]
        gap = abs(command.target - motion.angle(now))
        if gap <= node.tolerance + EPS:
            t = now
        elif motion.commander == leaf.index and motion.rate != 0.0:
            t = now + (gap - node.tolerance) / abs(motion.rate)
        else:
            t = math.inf  # another action commands the joint now
        if t < best[0] - EPS:
            best = (t, "reached")
    return best[0], leaf, best[1]
