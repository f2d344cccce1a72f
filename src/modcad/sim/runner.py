"""Run a design (and a behavior) in MuJoCo and report what happened as events.

The behavior is driven by the step-by-step SPAG interpreter (``B(t, X) -> X_set``), whose
interrupts read the simulated joint angles; its set-points go to the position actuators. After every
control period each event monitor of :mod:`modcad.sim.monitors` looks at the simulation: connectors
that break (*disconnection*), actuators that cannot reach their set-points (*tracking*), a root module
that tips over (*fall*), modules driven into each other (*collision*).
"""

from __future__ import annotations

import math
import time as wallclock
import xml.etree.ElementTree as ET
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from modcad import naming
from modcad.behavior.interpreter import Interpreter
from modcad.behavior.nodes import Named, Node
from modcad.behavior.schedule import ActionRecord
from modcad.configuration.configuration import Configuration
from modcad.configuration.connection import Connection
from modcad.export.mjcf import MjcfMap, mjcf_element, qpos_of
from modcad.sim import kernels
from modcad.sim.monitors import (
    FALL_ANGLE,
    LOAD_SMOOTHING,
    OVERLAP_CHECK_PERIOD,
    PENETRATION,
    TRACKING_ERROR,
    TRACKING_TIME,
    CollisionMonitor,
    DisconnectionMonitor,
    Event,
    FallMonitor,
    Monitor,
    TrackingMonitor,
)
from modcad.sim.scene import Prop
from modcad.sim.video import VideoRecorder
from modcad.verify.report import Finding, Report

if TYPE_CHECKING:
    from modcad.verify.collision import CollisionModel

__all__ = [
    "CONTROL_PERIOD",
    "FALL_ANGLE",
    "LOAD_SMOOTHING",
    "OVERLAP_CHECK_PERIOD",
    "PENETRATION",
    "SETTLE_TIME",
    "TRACKING_ERROR",
    "TRACKING_TIME",
    "Event",
    "Simulation",
    "SimulationResult",
    "simulate",
]

Array = NDArray[np.float64]
# s: gravity ramps up over the first three quarters of it before the run starts. Slowly enough that a
# design on wheels rolls onto a plate without the momentum to tip over it (0.2 s tipped an arm on two
# wheels that comes to rest 18 mm inside its support): quasi-static, as verification assumes.
SETTLE_TIME = 1.0
# s: set-points, connector loads and events are updated about every 10 ms (a module's control loop), in whole
# timesteps: round(CONTROL_PERIOD / timestep) of them, 2 (8 ms) at the usual 4 ms step.
CONTROL_PERIOD = 0.01


@dataclass(frozen=True)
class SimulationResult:
    design: str
    behavior: str | None
    duration: float
    events: tuple[Event, ...]
    travelled: float  # m, how far the root module's centre moved on the ground plane
    displacement: Array  # m, where the root's centre ended, in the root's starting frame (+y: its body frame's y axis)
    heading_change: float  # rad, how much the root module turned about the vertical
    real_time_factor: float
    report: Report
    props: dict[str, tuple[Array, Array]] = field(default_factory=dict)  # each moving prop's start and end centre

    @property
    def travelled_m(self) -> float:
        """How far the root module's centre moved on the ground plane, metres."""
        return self.travelled

    def to_json(self) -> dict[str, Any]:
        return self.report.to_json() | {
            "events": [e.to_json() for e in self.events],
            "props": {
                name: {"start_m": np.round(start, 4).tolist(), "end_m": np.round(end, 4).tolist()}
                for name, (start, end) in self.props.items()
            },
            "duration": round(self.duration, 4),
            "travelled_m": round(self.travelled, 4),
            "displacement_m": np.round(self.displacement, 4).tolist(),
            "heading_change_deg": round(math.degrees(self.heading_change), 2),
            "real_time_factor": round(self.real_time_factor, 2),
        }


class Simulation:
    """One MuJoCo model of a configuration, ready to run from its default state."""

    def __init__(self, config: Configuration, props: Sequence[Prop] = ()) -> None:
        self.config = config
        self.props = tuple(props)
        self.broken: set[int] = set()
        element, mapping = mjcf_element(config, self.props)
        self.bind(mujoco.MjModel.from_xml_string(ET.tostring(element, encoding="unicode")), mapping)
        self._collision_model: CollisionModel | None = None
        self.joined = {frozenset((naming.owner(c.face_a), naming.owner(c.face_b))) for c in config.connections}
        self.connector_limits = config.tables.connector_limits  # (connections, 3): pull, shear, bending

    def bind(self, model: mujoco.MjModel, mapping: MjcfMap) -> None:
        """Use ``model`` (built by :func:`~modcad.export.mjcf.mjcf_element` as ``mapping`` says, perhaps edited
        since): look up every id the run needs by name."""
        config = self.config
        self.model, self.mapping = model, mapping
        self.data = mujoco.MjData(model)
        self.ids = ids = mapping.ids(model)
        m = model
        self.joint_qpos = ids.joint_qpos
        self.actuators = ids.actuators
        self.root_body = int(ids.module_bodies[config.module_index[config.root]])
        self.force_limit = np.abs(m.actuator_forcerange[self.actuators, 1])
        # Every connection: its weld, the body carrying face A and face A's normal in that body.
        welded = []
        for k, (connection, e) in enumerate(zip(config.connections, ids.welds.tolist(), strict=True)):
            module, face = naming.split(connection.face_a)
            welded.append((k, e, int(m.eq_obj1id[e]), np.asarray(config.module_type_of(module).face(face).normal, dtype=float)))
        self._welded = welded
        self._weld_index = np.array([w[0] for w in welded], dtype=int)
        self._weld_eq = np.array([w[1] for w in welded], dtype=int)
        self._weld_bodies = np.array([w[2] for w in welded], dtype=int)
        self._weld_normals = np.array([w[3] for w in welded]).reshape(-1, 3)
        self._eq_slot = np.full(m.neq, -1)
        self._eq_slot[self._weld_eq] = np.arange(len(welded))
        for k in self.broken:
            e = self._weld_eq[self._weld_index == k]
            self.data.eq_active[e] = 0
        module_of_body = np.full(m.nbody, "", dtype=object)  # the module each body belongs to ("" for the world, props)
        for module, bodies in zip(config.modules, ids.link_bodies, strict=True):
            module_of_body[bodies[bodies >= 0]] = module
        self.geom_module = module_of_body[m.geom_bodyid].astype(str)
        self.prop_bodies = {p.name: ids.props[f"prop:{p.name}"] for p in self.props if not p.fixed}

    @property
    def welds(self) -> list[tuple[Connection, int]]:
        """The connections held by welds now, with their equality ids."""
        return [(self.config.connections[k], e) for k, e, _, _ in self._welded]

    def overlapping(self, state: Array, pairs: set[frozenset[str]] | None = None) -> set[frozenset[str]]:
        """The module pairs (of ``pairs``, default all) whose shapes overlap beyond touching in ``state``,
        by modcad's exact check."""
        modules, index = self.config.modules, self.config.module_index
        only = None if pairs is None else np.array([sorted(index[m] for m in pair) for pair in pairs], dtype=np.int64)
        _, i, j, hit, _, _ = self.collision_check_model().check_states(np.atleast_2d(state), only, verdicts_only=True)
        return {frozenset((modules[a], modules[b])) for a, b in zip(i[hit], j[hit])}

    def _hold(self, records: Sequence[ActionRecord], base_mass: Array, base_ipos: Array) -> None:
        """Give each module's body the mass of the payload it holds after ``records`` (at its centre, its
        body frame's origin: the centre of mass moves toward it; the box's own inertia is left out)."""
        from modcad.behavior.nodes import Carry, Drop

        held = np.zeros(len(self.config.modules))
        index = self.config.module_index
        for record in records:
            node = record.node
            if isinstance(node, Carry):
                held[[index[m] for m in node.modules]] += node.mass / len(node.modules)
            elif isinstance(node, Drop):
                held[[index[m] for m in node.modules]] = 0.0
        m = self.model
        for body, mass in zip(self.ids.module_bodies.tolist(), held, strict=True):
            m.body_mass[body] = base_mass[body] + mass
            m.body_ipos[body] = base_ipos[body] * base_mass[body] / m.body_mass[body]

    def collision_check_model(self) -> CollisionModel:
        """modcad's exact collision model of the configuration (built on first use)."""
        if self._collision_model is None:
            from modcad.verify.collision import CollisionModel

            self._collision_model = CollisionModel(self.config)
        return self._collision_model

    def prop_positions(self) -> dict[str, Array]:
        """Where each moving prop's centre is now."""
        return {name: np.array(self.data.xpos[body]) for name, body in self.prop_bodies.items()}

    def reset(self, state: Array | None = None) -> None:
        mujoco.mj_resetData(self.model, self.data)
        state = self.config.default_state if state is None else state
        self.data.qpos[:] = qpos_of(self.config, self.model, state, self.ids)
        self.data.ctrl[self.actuators] = state
        mujoco.mj_forward(self.model, self.data)

    def settle(self) -> None:
        """Set the design down gently: gravity ramps up over :data:`SETTLE_TIME`, then the clock restarts at 0.

        A design placed exactly on the ground and let go at once under full gravity rings on its soft
        contacts and welds; a real robot is put down by hand. Nothing is recorded while it settles.
        """
        m, d = self.model, self.data
        gravity = np.array(m.opt.gravity)
        steps = int(round(SETTLE_TIME / m.opt.timestep))
        for step in range(steps):
            m.opt.gravity[:] = gravity * min(1.0, (step + 1) / (0.75 * steps))
            mujoco.mj_step(m, d)
        m.opt.gravity[:] = gravity
        d.time = 0.0

    def joint_angles(self) -> Array:
        return np.array(self.data.qpos[self.joint_qpos])

    def connector_loads(self) -> Array:
        """(connections, 3): each connector's pull along face A's normal, shear and bending at the face, now.

        A weld's load is its constraint wrench. MuJoCo lays out each active weld's six constraint rows
        together (force, then torque, in the world frame, at the weld's anchor: the centre of face B),
        welds in order; a switched-off weld has none and reads as unloaded.
        """
        d = self.data
        out = np.empty((len(self.config.connections), 3))
        kernels.connector_loads_kernel(
            d.efc_id, d.efc_force, d.ne, self._eq_slot, self._weld_bodies, d.xmat, self._weld_normals, self._weld_index, out
        )
        return out

    def weld_loads(self) -> Array:
        """:meth:`connector_loads`, under the name the welds gave it."""
        return self.connector_loads()

    def break_connection(self, k: int) -> None:
        """Let connection ``k`` go: its weld is switched off and the parts separate."""
        self.broken.add(k)
        self.data.eq_active[self._weld_eq[self._weld_index == k]] = 0

    def run(
        self,
        behavior: Node | None = None,
        *,
        name: str | None = None,
        duration: float | None = None,
        progress: Callable[[float], None] | None = None,
        on_step: Callable[[Simulation], None] | None = None,
        payloads: bool | None = None,
    ) -> SimulationResult:
        """Simulate for ``duration`` seconds (default: the behavior's length plus 1 s to settle).

        ``payloads``: whether the behavior's :class:`~modcad.behavior.nodes.Carry` and ``Drop`` add and
        take away their masses at the modules that hold them (default: when the simulation has no
        objects; with a scene, the objects themselves are the load).
        """
        config, m, d = self.config, self.model, self.data
        carry = (not self.props if payloads is None else payloads) and behavior is not None and _holds_anything(behavior)
        base_mass, base_ipos = np.array(m.body_mass), np.array(m.body_ipos)
        self.reset()
        fall = FallMonitor.start(self)  # falls are measured from the attitude as placed, before settling
        self.settle()
        interpreter = Interpreter(config, behavior, name=name or "behavior") if behavior is not None else None
        kinematic_run = None
        if behavior is not None:
            from modcad.behavior.schedule import execute

            kinematic_run = execute(config, behavior)
        if duration is None:
            duration = (kinematic_run.settled if kinematic_run is not None else 0.0) + 1.0
        steps = int(math.ceil(duration / m.opt.timestep))
        every = max(1, round(CONTROL_PERIOD / m.opt.timestep))
        period = every * m.opt.timestep
        # Asked in this order after every control period: the events of one period come in it.
        monitors: tuple[Monitor, ...] = (
            DisconnectionMonitor.start(self, period),
            TrackingMonitor.start(self, period),
            fall,
            CollisionMonitor.start(self, kinematic_run),
        )
        events: list[Event] = []
        handled = 0  # interpreter records seen, for payloads
        start_pose = d.xpos[self.root_body].copy(), d.xmat[self.root_body].reshape(3, 3).copy()
        props_start = self.prop_positions()
        target = np.array(d.ctrl[self.actuators])
        kernels.warm()  # loaded before the clock starts, as the model was built
        started = wallclock.perf_counter()
        periods = int(math.ceil(steps / every))
        for period_index in range(periods):
            if interpreter is not None and not interpreter.done:
                d.ctrl[self.actuators] = target = interpreter.setpoints(d.time, self.joint_angles())
                if carry and len(interpreter.records) != handled:
                    handled = len(interpreter.records)
                    self._hold(interpreter.records, base_mass, base_ipos)
            mujoco.mj_step(m, d, nstep=min(every, steps - period_index * every))
            for monitor in monitors:
                events.extend(monitor.check(self, d.time, target))
            if on_step is not None:
                on_step(self)
            if progress is not None and period_index % 50 == 0:
                progress(period_index / periods)
        wall = wallclock.perf_counter() - started
        self.model.body_mass[:], self.model.body_ipos[:] = base_mass, base_ipos
        return self._result(name, duration, events, start_pose, props_start, duration / max(wall, 1e-9))

    def _result(
        self,
        name: str | None,
        duration: float,
        events: Sequence[Event],
        start_pose: tuple[Array, Array],
        props_start: dict[str, Array],
        real_time_factor: float,
    ) -> SimulationResult:
        """What a run of ``duration`` s that started with the root at ``start_pose`` (centre, attitude) and the
        props at ``props_start`` did, from where the simulation is now."""
        config, d = self.config, self.data
        end_position, end_rotation = d.xpos[self.root_body], d.xmat[self.root_body].reshape(3, 3)
        travelled = float(np.linalg.norm((end_position - start_pose[0])[:2]))
        displacement = start_pose[1].T @ (end_position - start_pose[0])
        heading = _heading(end_rotation) - _heading(start_pose[1])
        heading = (heading + math.pi) % (2 * math.pi) - math.pi
        findings = tuple(
            Finding(
                e.kind,
                "error",
                e.message,
                t_start=e.time,
                t_end=e.time,
                modules=e.modules,
                joints=e.joints,
                data=e.data,
            )
            for e in events
        )
        report = Report(
            config.name,
            config.module_count,
            config.order,
            name,
            findings,
            f"simulated {duration:g} s in MuJoCo at {self.model.opt.timestep * 1000:g} ms steps",
        )
        end_props = self.prop_positions()
        return SimulationResult(
            config.name,
            name,
            duration,
            tuple(events),
            travelled,
            displacement,
            heading,
            real_time_factor,
            report,
            {p: (props_start[p], end_props[p]) for p in props_start},
        )


def _holds_anything(behavior: Node) -> bool:
    from modcad.behavior.nodes import Carry, Drop

    return any(isinstance(node, Carry | Drop) for node in behavior.walk())


def _heading(rotation: Array) -> float:
    """The yaw of a frame's y axis (a module type's back-to-front direction) on the ground plane."""
    forward = rotation[:, 1]
    return math.atan2(forward[1], forward[0])


def simulate(
    config: Configuration,
    behavior: str | Node | None = None,
    *,
    duration: float | None = None,
    progress: Callable[[float], None] | None = None,
    video: Path | None = None,
    props: Sequence[Prop] = (),
) -> SimulationResult:
    """Simulate ``config`` (running ``behavior`` if given, among ``props``) and report its events; optionally film it."""
    node = config.behavior(behavior) if isinstance(behavior, str) else behavior
    name = behavior if isinstance(behavior, str) else (node.name if isinstance(node, Named) else None)
    simulation = Simulation(config, props)
    if video is None:
        return simulation.run(node, name=name, duration=duration, progress=progress)
    recorder = VideoRecorder(simulation, video)
    result = simulation.run(node, name=name, duration=duration, progress=progress, on_step=recorder)
    recorder.write()
    return result
