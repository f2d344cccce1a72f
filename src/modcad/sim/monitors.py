"""Event monitors: one per kind of event a simulation reports, each asked once per control period.

A monitor is created from the simulation before the run starts (``Monitor.start(simulation, ...)``),
holds only the state its kind needs, and its :meth:`~Monitor.check` looks at the simulation after a
control period and returns the events that period produced (most periods: none).

Events:
- *disconnection*: a connector (weld) whose load passes a limit of the module type: pull-off force
  along the face normal, shear across it, bending moment across it. Loads are the weld's
  constraint force and torque, smoothed over :data:`LOAD_SMOOTHING` so that a single contact impulse
  does not count; a broken weld is switched off and the parts really separate.
- *tracking*: a joint whose actuator is saturated while it is more than :data:`TRACKING_ERROR`
  from its set-point for longer than :data:`TRACKING_TIME`.
- *fall*: the root module tips more than :data:`FALL_ANGLE` from its attitude as placed (the design has
  left its stance and come to rest on other parts, or not at all; also while it is being set down, as
  a design that rolls over on its wheels does).
- *collision*: two modules that are not joined are in contact in MuJoCo while the behavior drives
  them into each other: their shapes overlap at the set-points (modcad's exact check, the one
  ``verify`` uses). Modules built face to face that press a little under load are not a collision.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import NDArray

from modcad import naming

if TYPE_CHECKING:
    from modcad.behavior.schedule import Run
    from modcad.sim.runner import Simulation

Array = NDArray[np.float64]
LOAD_SMOOTHING = 0.02  # s: time constant of the low-pass filter on connector loads
TRACKING_ERROR = math.radians(5.0)
TRACKING_TIME = 0.3  # s
FALL_ANGLE = math.radians(30.0)  # from the root's starting attitude: a walking gait rocks by a few degrees
PENETRATION = 3e-4  # m: MuJoCo contact this deep between two modules is checked against the set-points
OVERLAP_CHECK_PERIOD = 0.05  # s: at most this often
CONNECTOR_LOADS = ("pull", "shear", "bending")  # the loads a connector has limits for, in the order of its limits


@dataclass(frozen=True)
class Event:
    kind: str  # disconnection, tracking, fall, collision
    time: float
    message: str
    modules: tuple[str, ...] = ()
    joints: tuple[str, ...] = ()
    data: dict[str, Any] = field(default_factory=dict, compare=False)

    def to_json(self) -> dict[str, Any]:
        return {
            "kind": self.kind,
            "time": round(self.time, 4),
            "message": self.message,
            "modules": list(self.modules),
            "joints": list(self.joints),
            "data": self.data,
        }


class Monitor(Protocol):
    """Watches a running simulation for one kind of event."""

    def check(self, simulation: Simulation, time: float, setpoints: Array) -> list[Event]:
        """The new events after the control period that ended at ``time`` (seconds), which drove the joints
        toward ``setpoints`` (radians, one per joint)."""
        ...


@dataclass
class DisconnectionMonitor:
    """Smooths every connector's load and breaks the connectors whose load passes a limit."""

    alpha: float  # the low-pass filter's weight of a new load: period / (LOAD_SMOOTHING + period)
    smoothed: Array  # (connections, 3): pull, shear, bending, smoothed
    intact: NDArray[np.bool_]  # (connections,): not broken in this run

    @classmethod
    def start(cls, simulation: Simulation, period: float) -> DisconnectionMonitor:
        """Every connector intact and unloaded; loads are sampled every ``period`` seconds."""
        count = len(simulation.config.connections)
        return cls(period / (LOAD_SMOOTHING + period), np.zeros((count, 3)), np.ones(count, dtype=bool))

    def check(self, simulation: Simulation, time: float, setpoints: Array) -> list[Event]:
        self.smoothed += self.alpha * (simulation.connector_loads() - self.smoothed)
        smoothed, limits = self.smoothed, simulation.connector_limits
        ratios = np.maximum(smoothed, [0.0, -np.inf, -np.inf]) / limits  # pushing the faces together is no load
        events = []
        for e in np.flatnonzero(self.intact & (ratios.max(axis=1, initial=0.0) > 1.0)):
            connection = simulation.config.connections[e]
            k = int(np.argmax(ratios[e]))
            self.intact[e] = False
            simulation.break_connection(int(e))
            kind = CONNECTOR_LOADS[k]
            unit = "N·m" if kind == "bending" else "N"
            events.append(
                Event(
                    "disconnection",
                    time,
                    f"connector {connection} broke at {time:.3f} s: {kind} {smoothed[e, k]:.2f} ({unit}), "
                    f"{ratios[e, k]:.2f}× its limit",
                    modules=(naming.owner(connection.face_a), naming.owner(connection.face_b)),
                    data={"load": float(smoothed[e, k]), "kind": kind, "limit": float(limits[e, k])},
                )
            )
        return events


@dataclass
class TrackingMonitor:
    """Times how long each joint's actuator has been saturated and off its set-point; reports each joint once."""

    period: float  # s between checks
    struggling: Array  # (joints,): s each joint has been saturated and off, up to now
    reported: set[int] = field(default_factory=set)  # joints already reported

    @classmethod
    def start(cls, simulation: Simulation, period: float) -> TrackingMonitor:
        """No joint struggling yet; checked every ``period`` seconds."""
        return cls(period, np.zeros(simulation.config.joint_count))

    def check(self, simulation: Simulation, time: float, setpoints: Array) -> list[Event]:
        joints = simulation.config.joints
        force = np.abs(simulation.data.actuator_force[simulation.actuators])
        error = np.abs(simulation.joint_angles() - setpoints)
        bad = (force >= 0.98 * simulation.force_limit) & (error > TRACKING_ERROR)
        self.struggling = np.where(bad, self.struggling + self.period, 0.0)
        events = []
        for j in np.flatnonzero(self.struggling > TRACKING_TIME):
            if j in self.reported:
                continue
            self.reported.add(int(j))
            joint = joints[j]
            events.append(
                Event(
                    "tracking",
                    time - TRACKING_TIME,  # when it started struggling
                    f"{joint} cannot reach its set-point: {math.degrees(error[j]):.1f}° off with its actuator at its "
                    f"{simulation.force_limit[j]:g} N·m limit",
                    modules=(naming.owner(joint),),
                    joints=(joint,),
                    data={"error_deg": math.degrees(float(error[j])), "torque": float(force[j])},
                )
            )
        return events


@dataclass
class FallMonitor:
    """Compares the root module's up axis with its attitude as placed; reports the first fall only."""

    placed: Array  # 3×3: the root's attitude as placed, in the world frame
    fallen: bool = False

    @classmethod
    def start(cls, simulation: Simulation) -> FallMonitor:
        """Falls are measured from the root's attitude now: start it with the design as placed, before it settles."""
        return cls(simulation.data.xmat[simulation.root_body].reshape(3, 3).copy())

    def check(self, simulation: Simulation, time: float, setpoints: Array) -> list[Event]:
        if self.fallen:
            return []
        up = simulation.data.xmat[simulation.root_body].reshape(3, 3)[:, 2]
        tipped = math.acos(min(1.0, max(-1.0, float(up @ self.placed[:, 2]))))  # rad between the up axes
        if not tipped > FALL_ANGLE:
            return []
        self.fallen = True
        root = simulation.config.root
        return [
            Event(
                "fall",
                time,
                f"the design fell: its root {root} tipped more than {math.degrees(FALL_ANGLE):.0f}° "
                f"from its attitude as placed at {time:.3f} s",
                modules=(root,),
            )
        ]


@dataclass
class CollisionMonitor:
    """Checks modules that press into each other in MuJoCo against their shapes at the set-points.

    Neighbours built face to face press a little where a loaded servo sags; that is contact, not a
    collision. Each pair is reported once, and the exact check runs at most every
    :data:`OVERLAP_CHECK_PERIOD`.
    """

    apart: set[frozenset[str]]  # pairs the behavior keeps apart by construction: never checked
    touching: set[frozenset[str]] = field(default_factory=set)  # pairs already reported
    next_overlap_check: float = 0.0  # s: the exact check waits until then

    @classmethod
    def start(cls, simulation: Simulation, kinematic_run: Run | None) -> CollisionMonitor:
        """Nothing reported yet. Module pairs that ``kinematic_run`` (the behavior, run kinematically) moves only
        in parallel planes, apart along their normal (legs side by side): their faces may press where a servo
        sags, but they can never collide (verification's certificate), so their contacts need no exact check."""
        if kinematic_run is None:
            return cls(set())
        config = simulation.config
        rooted = config.kinematics.solve(kinematic_run.start_state, placement="root")
        pairs = simulation.collision_check_model().apart_in_plane(rooted.link_poses[0], kinematic_run.max_speeds())
        names = config.modules
        return cls({frozenset((names[a], names[b])) for a, b in pairs})

    def check(self, simulation: Simulation, time: float, setpoints: Array) -> list[Event]:
        d = simulation.data
        deep = np.flatnonzero(d.contact.dist[: d.ncon] < -PENETRATION) if d.ncon else ()
        pressed = set()
        for contact in deep:
            a, b = simulation.geom_module[d.contact.geom1[contact]], simulation.geom_module[d.contact.geom2[contact]]
            pair = frozenset((a, b))
            if a and b and a != b and pair not in simulation.joined and pair not in self.touching and pair not in self.apart:
                pressed.add(pair)
        if not pressed or time < self.next_overlap_check:
            return []
        self.next_overlap_check = time + OVERLAP_CHECK_PERIOD
        events = []
        for pair in sorted(simulation.overlapping(setpoints, pressed), key=sorted):
            self.touching.add(pair)
            events.append(
                Event(
                    "collision",
                    time,
                    f"modules {' and '.join(sorted(pair))} collide at {time:.3f} s",
                    modules=tuple(sorted(pair)),
                )
            )
        return events
