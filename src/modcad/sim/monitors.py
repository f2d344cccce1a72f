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
from modcad.sim.kernels import pressing_kernel, smooth_loads_kernel, tracking_kernel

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
        limits = simulation.connector_limits
        if not smooth_loads_kernel(self.smoothed, simulation.connector_loads(), self.alpha, limits, self.intact):
            return []  # the filter moved on; nothing intact is past a limit
        smoothed = self.smoothed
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
    reported: NDArray[np.bool_]  # (joints,): already reported
    saturated: Array  # (joints,): the actuator force from which a joint counts as saturated

    @classmethod
    def start(cls, simulation: Simulation, period: float) -> TrackingMonitor:
        """No joint struggling yet; checked every ``period`` seconds."""
        count = simulation.config.joint_count
        return cls(period, np.zeros(count), np.zeros(count, dtype=bool), 0.98 * simulation.force_limit)

    def check(self, simulation: Simulation, time: float, setpoints: Array) -> list[Event]:
        d = simulation.data
        if not tracking_kernel(
            d.actuator_force, simulation.actuators, d.qpos, simulation.joint_qpos, np.asarray(setpoints, dtype=float),
            self.saturated, TRACKING_ERROR, self.period, self.struggling, self.reported, TRACKING_TIME,
        ):  # fmt: skip
            return []
        joints = simulation.config.joints
        force = np.abs(d.actuator_force[simulation.actuators])
        error = np.abs(simulation.joint_angles() - setpoints)
        events = []
        for j in np.flatnonzero((self.struggling > TRACKING_TIME) & ~self.reported):
            self.reported[j] = True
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
        x, placed = simulation.data.xmat[simulation.root_body], self.placed  # the root's up axis: x[2], x[5], x[8]
        cosine = float(x[2] * placed[0, 2] + x[5] * placed[1, 2] + x[8] * placed[2, 2])
        tipped = math.acos(min(1.0, max(-1.0, cosine)))  # rad between the up axes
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
    geom_module: NDArray[np.int64]  # each geom's module (index), -1 for the ground and props
    watched: NDArray[np.bool_]  # (modules, modules): the pairs whose pressing is checked (not joined, apart, reported)
    touching: set[frozenset[str]] = field(default_factory=set)  # pairs already reported
    next_overlap_check: float = 0.0  # s: the exact check waits until then

    @classmethod
    def start(cls, simulation: Simulation, kinematic_run: Run | None) -> CollisionMonitor:
        """Nothing reported yet. Module pairs that ``kinematic_run`` (the behavior, run kinematically) moves only
        in parallel planes, apart along their normal (legs side by side): their faces may press where a servo
        sags, but they can never collide (verification's certificate), so their contacts need no exact check."""
        config = simulation.config
        names = config.modules
        apart: set[tuple[int, int]] = set()
        if kinematic_run is not None:
            rooted = config.kinematics.solve(kinematic_run.start_state, placement="root")
            apart = simulation.collision_check_model().apart_in_plane(rooted.link_poses[0], kinematic_run.max_speeds())
        watched = ~np.eye(len(names), dtype=bool)
        index = config.module_index
        for a, b in [*apart, *((index[x], index[y]) for x, y in map(tuple, simulation.joined))]:
            watched[a, b] = watched[b, a] = False
        geom_module = np.array([index.get(module, -1) for module in simulation.geom_module.tolist()], dtype=np.int64)
        return cls({frozenset((names[a], names[b])) for a, b in apart}, geom_module, watched)

    def check(self, simulation: Simulation, time: float, setpoints: Array) -> list[Event]:
        d = simulation.data
        count = d.ncon
        if count == 0:
            return []
        contacts = d.contact
        first, second = np.empty(count, dtype=np.int64), np.empty(count, dtype=np.int64)
        found = pressing_kernel(
            contacts.dist, contacts.geom1, contacts.geom2, count, PENETRATION, self.geom_module, self.watched, first, second
        )
        if found == 0:
            return []
        names = simulation.config.modules
        pressed = {frozenset((names[a], names[b])) for a, b in zip(first[:found].tolist(), second[:found].tolist())}
        if not pressed or time < self.next_overlap_check:
            return []
        self.next_overlap_check = time + OVERLAP_CHECK_PERIOD
        events = []
        index = simulation.config.module_index
        for pair in sorted(simulation.overlapping(setpoints, pressed), key=sorted):
            self.touching.add(pair)
            a, b = (index[m] for m in pair)
            self.watched[a, b] = self.watched[b, a] = False
            events.append(
                Event(
                    "collision",
                    time,
                    f"modules {' and '.join(sorted(pair))} collide at {time:.3f} s",
                    modules=tuple(sorted(pair)),
                )
            )
        return events
