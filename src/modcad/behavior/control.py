"""The control flow of a SPAG, shared by every executor: which node runs when.

:class:`Control` walks the graph: starting a series starts its first child,
a finished child starts the next; a parallel starts all children and ends
when the last ends; a repeat runs its body ``count`` times in series. It
knows nothing about joints or time steps: an executor (the exact kinematic
schedule, the step-by-step interpreter) tells it when a leaf (an action or a
wait) has ended, and it answers with the leaves that start then. So the
semantics of series, parallel and repeat live here, once.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

from modcad.behavior.nodes import Action, Named, Node, Parallel, Repeat, Series, Wait, child_path

EndReason = Literal["reached", "interrupt", "timeout", "preempted"]
"""Why an action ended: its joint reached the target, its interrupt condition held, its timeout
passed, or another action took command of its joint (a conflict; verification reports it)."""


@dataclass
class Leaf:
    """One run of an action or a wait: what it is, where it sits in the graph, when it started."""

    index: int
    node: Action | Wait
    path: str
    start: float
    end: float | None = None
    reason: EndReason | None = None
    setpoint: float | None = None  # a position action's set-point as asked (before clamping to the range)


@dataclass(frozen=True)
class Span:
    """When one composite node instance (series, parallel, repeat, named behavior) ran."""

    path: str
    kind: Literal["series", "parallel", "repeat", "behavior"]
    label: str
    depth: int
    start: float
    end: float


@dataclass
class _Instance:
    node: Node
    path: str
    depth: int
    parent: _Instance | None
    start: float
    position: int = 0  # series: child running; parallel: children still running; repeat: iteration
    children_paths: list[str] = field(default_factory=list)


def _kind(node: Node) -> Literal["series", "parallel", "repeat", "behavior"]:
    if isinstance(node, Series):
        return "series"
    if isinstance(node, Parallel):
        return "parallel"
    if isinstance(node, Repeat):
        return "repeat"
    return "behavior"


def _label(node: Node) -> str:
    if isinstance(node, Named):
        return node.name
    if isinstance(node, Action | Wait):
        return node.text()
    return _kind(node)


class Control:
    """Runs the control flow of one behavior; leaves are reported through ``on_start``."""

    def __init__(self, root: Node, name: str, on_start: Callable[[Leaf], None]) -> None:
        self.root = root
        self.name = name
        self.on_start = on_start
        self.leaves: list[Leaf] = []
        self.spans: list[Span] = []
        self.finished_at: float | None = None
        self._owner: dict[int, _Instance | None] = {}

    @property
    def done(self) -> bool:
        return self.finished_at is not None

    def start(self, t: float) -> None:
        self._start(self.root, self.name, 0, None, t)

    def finish(self, leaf: Leaf, t: float, reason: EndReason) -> None:
        """Record that ``leaf`` ended at ``t``; starts whatever follows it."""
        leaf.end, leaf.reason = t, reason
        self._child_done(self._owner.pop(leaf.index), t)

    # --- internals --------------------------------------------------------
    def _start(self, node: Node, path: str, depth: int, parent: _Instance | None, t: float) -> None:
        if isinstance(node, Action | Wait):
            leaf = Leaf(len(self.leaves), node, path, t)
            self.leaves.append(leaf)
            self._owner[leaf.index] = parent
            self.on_start(leaf)
            return
        instance = _Instance(node, path, depth, parent, t)
        if isinstance(node, Series):
            self._start(node.items[0], self._child_path(path, "series", 0, node.items[0]), depth + 1, instance, t)
        elif isinstance(node, Parallel):
            instance.position = len(node.items)
            for i, child in enumerate(node.items):
                self._start(child, self._child_path(path, "parallel", i, child), depth + 1, instance, t)
        elif isinstance(node, Repeat):
            self._start(node.body, self._child_path(path, "repeat", 0, node.body), depth + 1, instance, t)
        elif isinstance(node, Named):
            self._start(node.body, path, depth + 1, instance, t)
        else:  # pragma: no cover - every node kind is handled above
            raise TypeError(f"not a behavior node: {node!r}")

    _child_path = staticmethod(child_path)

    def _child_done(self, instance: _Instance | None, t: float) -> None:
        if instance is None:
            self.finished_at = t
            return
        node = instance.node
        if isinstance(node, Series):
            instance.position += 1
            if instance.position < len(node.items):
                child = node.items[instance.position]
                self._start(
                    child,
                    self._child_path(instance.path, "series", instance.position, child),
                    instance.depth + 1,
                    instance,
                    t,
                )
                return
        elif isinstance(node, Parallel):
            instance.position -= 1
            if instance.position > 0:
                return
        elif isinstance(node, Repeat):
            instance.position += 1
            if instance.position < node.count:
                self._start(
                    node.body,
                    self._child_path(instance.path, "repeat", instance.position, node.body),
                    instance.depth + 1,
                    instance,
                    t,
                )
                return
        self.spans.append(Span(instance.path, _kind(node), _label(node), instance.depth, instance.start, t))
        self._child_done(instance.parent, t)
