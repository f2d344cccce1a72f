"""The Series-Parallel Action Graph: immutable nodes (DESIGN.md section 3).

A behavior is frozen data; running it creates a separate run object, so one
library behavior can be used in many places at once.

- :class:`Action`: one joint, mode ``position`` (move toward ``target`` at
  ``speed``, end within ``tolerance``) or ``velocity`` (turn at ``speed``
  rad/s until ``until`` or ``timeout``). ``relative`` makes the target an
  offset from the angle the joint has when the action starts. An ``until``
  condition or a ``timeout`` ends any action early.
- :class:`Wait`: an action on no joint that lasts ``duration`` seconds.
- :class:`Carry`, :class:`Drop`: instantaneous waits that start or end holding a payload (a mass held
  by some modules), which verification counts from then on.
- :class:`Series`: each child starts when the previous one ends.
- :class:`Parallel`: all children start together; it ends when all have ended.
- :class:`Repeat`: ``count`` times its child, in series (iteration, which the
  paper lists as missing).
- :class:`Named`: a behavior used by name inside another; it changes nothing
  in execution and keeps the name for reports and timelines.

Angles are radians, times seconds, speeds rad/s.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Literal

from modcad import naming

Operator = Literal[">=", "<=", ">", "<"]
DEFAULT_TOLERANCE = math.radians(1.0)


@dataclass(frozen=True)
class Condition:
    """``joint <op> value``: an interrupt on any joint's angle (radians)."""

    joint: str
    op: Operator
    value: float

    def holds(self, angle: float) -> bool:
        if self.op == ">=":
            return angle >= self.value
        if self.op == "<=":
            return angle <= self.value
        if self.op == ">":
            return angle > self.value
        return angle < self.value

    def __str__(self) -> str:
        return f"{self.joint} {self.op} {math.degrees(self.value):g}deg"


class Node:
    """Base of every SPAG node. Subclasses are frozen dataclasses."""

    def children(self) -> tuple[Node, ...]:
        return ()

    @cached_property
    def joints(self) -> frozenset[str]:
        """Every joint this node can command."""
        return frozenset().union(*(c.joints for c in self.children()))

    @cached_property
    def condition_joints(self) -> frozenset[str]:
        """Every joint this node's interrupts read."""
        return frozenset().union(*(c.condition_joints for c in self.children()))

    @cached_property
    def depth(self) -> int:
        """1 for an action or wait; 1 + the deepest child for a composite (a name adds nothing)."""
        return 1 + max((c.depth for c in self.children()), default=0)

    @cached_property
    def action_count(self) -> int:
        """Actions and waits the node runs (a repeat counts each iteration)."""
        return sum(c.action_count for c in self.children())

    def with_children(self, children: tuple[Node, ...]) -> Node:
        """The same node over other children (a leaf has none and returns itself)."""
        return self

    def rename(self, joint_name: Callable[[str], str]) -> Node:
        """The same graph with every joint name mapped (used when a configuration is composed)."""
        return self.with_children(tuple(c.rename(joint_name) for c in self.children()))

    def walk(self) -> Iterator[Node]:
        """This node and all below it, depth first."""
        yield self
        for child in self.children():
            yield from child.walk()

    def text(self) -> str:
        """The node in the behavior language."""
        raise NotImplementedError


class _Leaf(Node):
    """An action or a wait: no children, depth 1 (the default), one step to run."""

    @cached_property
    def action_count(self) -> int:
        return 1


@dataclass(frozen=True, eq=True)
class Action(_Leaf):
    joint: str
    mode: Literal["position", "velocity"] = "position"
    target: float = 0.0
    speed: float | None = None
    tolerance: float = DEFAULT_TOLERANCE
    until: Condition | None = None
    timeout: float | None = None
    relative: bool = False

    @cached_property
    def joints(self) -> frozenset[str]:
        return frozenset({self.joint})

    @cached_property
    def condition_joints(self) -> frozenset[str]:
        return frozenset({self.until.joint}) if self.until else frozenset()

    def rename(self, joint_name: Callable[[str], str]) -> Action:
        until = replace(self.until, joint=joint_name(self.until.joint)) if self.until else None
        return replace(self, joint=joint_name(self.joint), until=until)

    def text(self) -> str:
        extras = []
        if self.mode == "velocity":
            head = f"spin({self.joint}, {_deg(self.speed or 0.0)}/s"
            if self.timeout is not None:
                extras.append(f"for={self.timeout:g}s")
        else:
            head = f"{'move' if self.relative else 'set'}({self.joint}, {_deg(self.target)}"
            if self.speed is not None:
                extras.append(f"speed={_deg(self.speed)}/s")
            if self.tolerance != DEFAULT_TOLERANCE:
                extras.append(f"tolerance={_deg(self.tolerance)}")
            if self.timeout is not None:
                extras.append(f"timeout={self.timeout:g}s")
        if self.until is not None:
            extras.append(f"until={self.until}")
        return head + "".join(f", {e}" for e in extras) + ")"

    def __str__(self) -> str:
        return self.text()


@dataclass(frozen=True)
class Wait(_Leaf):
    duration: float

    def text(self) -> str:
        return f"wait({self.duration:g}s)"


@dataclass(frozen=True)
class Carry(Wait):
    """From now on the robot holds a payload of ``mass`` kg, shared equally by ``modules`` (held at their
    centres): a box between two fingers is held by both. It takes no time and commands no joint (an
    instantaneous wait); verification counts the payload in stability and loads from this moment on."""

    duration: float = 0.0
    mass: float = 0.0
    modules: tuple[str, ...] = ()

    def rename(self, joint_name: Callable[[str], str]) -> Carry:
        return replace(self, modules=tuple(joint_name(m) for m in self.modules))

    def text(self) -> str:
        return f"carry({self.mass * 1000:.6g}g, {', '.join(self.modules)})"


@dataclass(frozen=True)
class Drop(Wait):
    """The ``modules`` let go of what they hold (a :class:`Carry`): instantaneous, like it."""

    duration: float = 0.0
    modules: tuple[str, ...] = ()

    def rename(self, joint_name: Callable[[str], str]) -> Drop:
        return replace(self, modules=tuple(joint_name(m) for m in self.modules))

    def text(self) -> str:
        return f"drop({', '.join(self.modules)})"


@dataclass(frozen=True)
class _Group(Node):
    """A series or a parallel: the same data, a different way of running the children."""

    items: tuple[Node, ...]
    word = ""

    def children(self) -> tuple[Node, ...]:
        return self.items

    def with_children(self, children: tuple[Node, ...]) -> Node:
        return type(self)(children)

    def text(self) -> str:
        return f"{self.word}({', '.join(_ref(c) for c in self.items)})"


@dataclass(frozen=True)
class Series(_Group):
    word = "series"


@dataclass(frozen=True)
class Parallel(_Group):
    word = "parallel"


@dataclass(frozen=True)
class Repeat(Node):
    count: int
    body: Node

    def children(self) -> tuple[Node, ...]:
        return (self.body,)

    @cached_property
    def action_count(self) -> int:
        return self.count * self.body.action_count

    def with_children(self, children: tuple[Node, ...]) -> Node:
        return Repeat(self.count, children[0])

    def text(self) -> str:
        return f"repeat({self.count}, {_ref(self.body)})"


@dataclass(frozen=True)
class Named(Node):
    """A behavior used by name; ``name`` is its path as seen where it is used (``c1.drive``)."""

    name: str
    body: Node = field(compare=True)

    def children(self) -> tuple[Node, ...]:
        return (self.body,)

    @cached_property
    def depth(self) -> int:
        return self.body.depth

    def with_children(self, children: tuple[Node, ...]) -> Node:
        return Named(self.name, children[0])

    def prefixed(self, instance: str, joint_name: Callable[[str], str]) -> Named:
        """Seen from a configuration that holds this one's owner as part ``instance``."""
        renamed = _prefix_names(self, instance).rename(joint_name)
        assert isinstance(renamed, Named)
        return renamed

    def text(self) -> str:
        return self.body.text()


def _prefix_names(node: Node, instance: str) -> Node:
    """Every behavior name in ``node`` seen from the configuration that holds it as ``instance``."""
    children = tuple(_prefix_names(c, instance) for c in node.children())
    if isinstance(node, Named):
        return Named(naming.join(instance, node.name), children[0])
    return node.with_children(children)


def child_path(parent: str, kind: str, index: int, child: Node) -> str:
    """The action path of item ``index`` of a ``kind`` node at ``parent`` (see :mod:`modcad.naming`)."""
    return naming.action_path(parent, kind, index, child.name if isinstance(child, Named) else None)


def _ref(node: Node) -> str:
    return node.name if isinstance(node, Named) else node.text()


def _deg(radians: float) -> str:
    return f"{math.degrees(radians):.6g}deg"


def series(*items: Node) -> Series:
    """Run ``items`` one after another."""
    if not items:
        raise ValueError("series() needs at least one behavior")
    return Series(tuple(items))


def parallel(*items: Node) -> Parallel:
    """Run ``items`` together; done when all are done."""
    if not items:
        raise ValueError("parallel() needs at least one behavior")
    return Parallel(tuple(items))


def repeat(count: int, body: Node) -> Repeat:
    """Run ``body`` ``count`` times in series."""
    if count < 1:
        raise ValueError(f"repeat() needs a count of at least 1, got {count}")
    return Repeat(count, body)
