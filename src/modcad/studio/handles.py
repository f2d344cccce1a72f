"""Joint handles in the 3D view: a selected module's joints as rings on their axes, dragged to pose.

Each joint gets a transform control that can only turn about the joint's axis (viser's gizmo with
its arrows and planes off and only the ring about its own x axis, which is laid along the joint's
axis) and a label with the joint's name and angle. A drag turns the joint by the ring's angle,
clipped at the joint's limits (the ring stops there too); the ring is set back on the joint when the
drag ends, so it is always where the joint is.

Which side of a joint moves depends on where the design is held (its root): when the root is beyond
the joint, turning the joint turns the module's own body the other way. The handle takes the sign
that makes what moves follow the ring.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import viser
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from modcad.configuration.configuration import Configuration
from modcad.studio.scene import wxyz_of

Array = NDArray[np.float64]
RING_M = 0.16  # the size of the largest handle (its quarter ring has 0.65 of it as radius)
ARC = 0.65  # the ring's radius as a fraction of the handle's size (viser's gizmo)
FAN_DEG = 40.0  # how far apart about their axis the arcs of one module's rings lie


@dataclass(eq=False)  # one handle is itself only (``in`` compares identities)
class Handle:
    joint: str
    index: int  # in the state vector
    start: float  # the joint's angle when the ring was set on it (radians)
    sign: float  # +1: what moves turns with the joint's angle; -1: against it
    base: Array  # the ring's rotation (3, 3) when set: its x axis along the joint's axis
    control: Any
    label: Any
    n: int = 0  # its place among the module's joints (its size)


def joint_frames(design: Configuration, module: str, state: Array) -> list[tuple[str, Array, Array, float]]:
    """The joints of ``module``: each one's name, a point on its axis and the axis in the world, at ``state``,
    and the sign that makes the moving side follow a positive turn of the ring (see the module docstring)."""
    module_type = design.module_type_of(module)
    m = design.module_index[module]
    joints = [f"{module}.{j}" for j in module_type.joint_names]
    if not joints:
        return []
    states = np.repeat(np.atleast_2d(state), len(joints) + 1, axis=0)
    step = 1e-3
    for i, joint in enumerate(joints, start=1):
        states[i, design.joint_index[joint]] += step
    links = design.kinematics.solve(states).link_poses  # (J + 1, M, L, 4, 4)
    out = []
    for i, joint in enumerate(joints, start=1):
        short = joint.rpartition(".")[2]
        link = next(k for k, spec in enumerate(module_type.spec.links) if spec.joint == short)
        spec = module_type.spec.links[link]
        pose = links[0, m, link]
        axis = pose[:3, :3] @ np.asarray(spec.axis, dtype=float)
        point = pose[:3, 3]
        # How the link and the body turned about the axis for a small increase of the angle: the one that
        # turned is the moving side.
        turned_link = _turn_about(links[0, m, link, :3, :3], links[i, m, link, :3, :3], axis)
        turned_body = _turn_about(links[0, m, 0, :3, :3], links[i, m, 0, :3, :3], axis)
        moving = turned_link if abs(turned_link) >= abs(turned_body) else turned_body
        out.append((joint, point, axis, 1.0 if moving >= 0 else -1.0))
    return out


def _turn_about(before: Array, after: Array, axis: Array) -> float:
    """How a frame turned about ``axis`` from ``before`` to ``after``: the sine of the angle (its sign is the
    sense of the turn; a small turn's angle itself)."""
    relative = after @ before.T
    vector = np.array([relative[2, 1] - relative[1, 2], relative[0, 2] - relative[2, 0], relative[1, 0] - relative[0, 1]])
    return float(vector @ axis) / 2.0


def _turned(vector: Array, axis: Array, angle: float) -> Array:
    """``vector`` turned by ``angle`` about the unit ``axis`` (Rodrigues)."""
    k = axis / np.linalg.norm(axis)
    out: Array = vector * math.cos(angle) + np.cross(k, vector) * math.sin(angle) + k * (k @ vector) * (1 - math.cos(angle))
    return out


def _ring_rotation(axis: Array, towards: Array | None = None) -> Array:
    """A rotation whose x axis is ``axis``, turned about it so that the middle of the ring's quarter arc
    (between its y and z axes) points ``towards`` (a direction; the arc then lies on the side one looks
    from, in front of the module rather than behind it)."""
    x = axis / np.linalg.norm(axis)
    helper = np.array([0.0, 0.0, 1.0]) if abs(x[2]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = towards - (towards @ x) * x if towards is not None else np.cross(helper, x)
    if np.linalg.norm(u) < 1e-9:  # looking along the axis: any side will do
        u = np.cross(helper, x)
    u = u / np.linalg.norm(u)
    w = np.cross(x, u)
    y = (u - w) / math.sqrt(2.0)  # then z = x × y = (u + w) / √2, and (y + z) / √2 = u
    return np.stack([x, y, np.cross(x, y)], axis=1)


class JointHandles:
    """The handles of one tab's selected module. ``on_turn(joint, angle)`` poses a joint (radians) and
    returns the angle it took (clipped at its limits); ``on_done(joint)`` hears the end of a drag."""

    def __init__(
        self,
        client: viser.ClientHandle,
        on_turn: Callable[[str, float], float],
        on_done: Callable[[str], None],
        guard: Callable[[Callable[[], None]], Callable[[Any], None]] = lambda action: lambda _event: action(),
    ) -> None:
        """``guard(action)`` makes a callback that runs ``action`` as the tab runs its actions (under its
        lock, its errors shown): a drag's events come from viser's worker threads."""
        self.client = client
        self.on_turn, self.on_done, self.guard = on_turn, on_done, guard
        self.module: str | None = None
        self.handles: list[Handle] = []
        self.dragging: str | None = None  # the joint being dragged (its ring is not set again meanwhile)
        self.shown = 0  # how many times handles were set: each time under new names, so the page makes new
        # rings (a ring the page keeps counts its turns from where it was first set, its stops too)

    def show(self, design: Configuration, module: str | None, state: Array, keep: str | None = None) -> None:
        """Handles on the joints of ``module`` (None: none) of ``design`` posed at ``state``, their rings on
        the side the camera looks from. ``keep``: a joint whose ring stays as it is (the one just dragged:
        turning a joint never moves its own axis, and its ring counts the turns of every drag from where it
        was set; the others are set again, as turning it may have moved their axes)."""
        kept = {h.joint: h for h in self.handles if h.joint == keep and self.module == module}
        self.clear(keep=set(kept))
        if module is None or module not in design.module_index:
            return
        self.shown += 1
        frames = joint_frames(design, module, state)
        handles = [
            kept[joint] if joint in kept else self._make(design, n, len(frames), joint, point, axis, sign, state)
            for n, (joint, point, axis, sign) in enumerate(frames)
        ]
        # All at once, the module last: a reader on another thread (a drag's events come on viser's) sees
        # the module's handles whole or none of them.
        self.handles = handles
        self.module = module

    def _make(
        self, design: Configuration, n: int, count: int, joint: str, point: Array, axis: Array, sign: float, state: Array
    ) -> Handle:
        j = design.joint_index[joint]
        start = float(state[j])
        lower, upper = (float(v) for v in design.tables.joint_limits[j])
        # The ring's own limits, as turns from where it is set (the client stops the drag there).
        low, high = sorted(((lower - start) * sign, (upper - start) * sign))
        camera = getattr(getattr(self.client, "camera", None), "position", None)
        towards = None
        if camera is not None:
            # Rings about one axis (a SMORES module's wheels and tilt) fan out on the side one looks from,
            # so that each arc can be grabbed where no other lies.
            fan = math.radians(FAN_DEG) * (n - (count - 1) / 2)
            towards = _turned(np.asarray(camera, dtype=float) - point, axis, fan)
        base = _ring_rotation(axis, towards)
        name = f"/joints/{self.shown}_{n}"
        control = self.client.scene.add_transform_controls(
            name,
            scale=self.size(n),  # rings on one axis nest instead of hiding each other
            active_axes=(False, True, True),  # only the ring about x (the y–z plane's ring)
            disable_axes=True,
            disable_sliders=True,
            rotation_limits=((max(low, -1000.0), min(high, 1000.0)), (0.0, 0.0), (0.0, 0.0)),
            depth_test=False,
            wxyz=wxyz_of(base)[0],
            position=point,
        )
        label = self.client.scene.add_label(
            f"{name}/label",
            _label(joint, start),
            position=1.3 * np.array(self.grip(n)),  # outside the ring: never over where it is grabbed
            font_screen_scale=0.8,
            anchor="bottom-left",
        )
        handle = Handle(joint, j, start, sign, base, control, label, n)
        control.on_update(self._dragged(handle))
        return handle

    @staticmethod
    def size(n: int) -> float:
        """The size of the ``n``-th handle of a module."""
        return RING_M * 0.82**n

    @staticmethod
    def grip(n: int) -> tuple[float, float, float]:
        """The middle of the ``n``-th handle's ring, in the handle's own frame (where to grab it)."""
        r = ARC * JointHandles.size(n) / math.sqrt(2.0)
        return (0.0, r, r)

    def arc(self, joint: str, turns: NDArray[np.float64] | list[float]) -> tuple[Array, Array]:
        """Points of ``joint``'s quarter ring at ``turns`` (radians along it from its start, 0 to π/2; its
        middle, π/4, is :meth:`grip`), in the world, as the ring is now (turned by the drags since it was
        set), and the unit directions in which they move when the ring turns the joint's angle up."""
        handle = next(h for h in self.handles if h.joint == joint)
        w, x, y, z = handle.control.wxyz
        now = Rotation.from_quat([x, y, z, w]).as_matrix()
        turns = np.asarray(turns, dtype=float)
        radial = ARC * self.size(handle.n) * (np.outer(np.cos(turns), now[:, 1]) + np.outer(np.sin(turns), now[:, 2]))
        tangent = handle.sign * np.cross(now[:, 0], radial)
        return np.asarray(handle.control.position) + radial, tangent / np.linalg.norm(tangent, axis=1, keepdims=True)

    def _dragged(self, handle: Handle) -> Callable[[Any], None]:
        def dragged(event: Any) -> None:
            def turn_joint() -> None:
                if handle not in self.handles:
                    return  # a late event of a ring removed since (the design changed, Escape)
                self.dragging = None if event.phase == "end" else handle.joint
                w, x, y, z = handle.control.wxyz
                now = Rotation.from_quat([x, y, z, w]).as_matrix()
                relative = handle.base.T @ now  # a turn about the ring's x axis
                turn = math.atan2(relative[2, 1], relative[1, 1])
                angle = self.on_turn(handle.joint, handle.start + handle.sign * turn)
                handle.label.text = _label(handle.joint, angle)
                if event.phase == "end":
                    self.on_done(handle.joint)

            self.guard(turn_joint)(event)

        return dragged

    def clear(self, keep: set[str] | None = None) -> None:
        """Remove the handles (but those of the joints in ``keep``, which the caller takes back)."""
        for handle in self.handles:
            if keep is None or handle.joint not in keep:
                handle.label.remove()
                handle.control.remove()
        self.handles = []
        self.module = None

    def angles(self) -> dict[str, str]:
        """Each handle's label text, by joint."""
        return {h.joint: str(h.label.text) for h in self.handles}


def _label(joint: str, angle: float) -> str:
    return f"{joint.rpartition('.')[2]} {round(math.degrees(angle))}°"  # an int: never "-0°"
