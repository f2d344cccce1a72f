"""The small checks: conflicts, limits, loops and the ground, each returning findings."""

from __future__ import annotations

import itertools
import math

import numpy as np
from numpy.typing import NDArray

from modcad import naming
from modcad.behavior.nodes import Action, Named, Node, Parallel, Repeat, Series, child_path
from modcad.behavior.schedule import ActionRecord, Run
from modcad.configuration.configuration import Configuration
from modcad.configuration.kinematics import LoopClosure
from modcad.verify.report import Finding, Severity

Array = NDArray[np.float64]
LOOP_POSITION_TOLERANCE = 1e-3  # m
LOOP_ANGLE_TOLERANCE = math.radians(1.0)
GROUND_TOLERANCE = 4e-3  # m: as much as a resting module rocks onto a plate (the contact tolerance)
GROUND_ERROR = 0.01  # m: a part this far below would lift the robot onto itself


# --- conflict -------------------------------------------------------------------
def _branches(node: Node, path: str) -> list[tuple[Parallel, str, list[tuple[str, Node]]]]:
    """Every parallel node with the paths of its children."""
    out: list[tuple[Parallel, str, list[tuple[str, Node]]]] = []

    def walk(n: Node, p: str) -> None:
        if isinstance(n, Parallel):
            children = [(child_path(p, "parallel", i, c), c) for i, c in enumerate(n.items)]
            out.append((n, p, children))
            for cp, c in children:
                walk(c, cp)
        elif isinstance(n, Series):
            for i, c in enumerate(n.items):
                walk(c, child_path(p, "series", i, c))
        elif isinstance(n, Repeat):
            walk(n.body, child_path(p, "repeat", 0, n.body))
        elif isinstance(n, Named):
            walk(n.body, p)

    walk(node, path)
    return out


def static_conflicts(node: Node, name: str) -> list[Finding]:
    """Two branches of one parallel that can command the same joint (a warning per pair and joint set)."""
    out = []
    seen: set[tuple[str, str]] = set()
    for _, _, children in _branches(node, name):
        for (pa, a), (pb, b) in itertools.combinations(children, 2):
            shared = sorted(a.joints & b.joints)
            if shared and (pa, pb) not in seen:
                seen.add((pa, pb))
                out.append(
                    Finding(
                        "conflict",
                        "warning",
                        f"parallel branches {pa} and {pb} can both command {', '.join(shared)}; "
                        "give each joint to one branch, or run them in series",
                        joints=tuple(shared),
                        modules=tuple(sorted({naming.owner(j) for j in shared})),
                        data={"branches": [pa, pb]},
                    )
                )
    return out


def dynamic_conflicts(run: Run) -> list[Finding]:
    """Two actions commanding one joint at the same time (the later one takes over)."""
    by_joint: dict[str, list[ActionRecord]] = {}
    for record in run.records:
        if record.joint is not None:
            by_joint.setdefault(record.joint, []).append(record)
    out = []
    for joint, records in by_joint.items():
        records.sort(key=lambda r: (r.start, r.path))
        for a, b in itertools.combinations(records, 2):
            overlap_start, overlap_end = b.start, min(a.end, b.end)
            preempted = a.reason == "preempted" and a.end == b.start
            if overlap_start < overlap_end - 1e-12 or preempted:
                out.append(
                    Finding(
                        "conflict",
                        "error",
                        f"{a.node.text()} ({a.path}) and {b.node.text()} ({b.path}) both command {joint} at "
                        f"{overlap_start:.3f} s; the later one takes over. Give the joint to one of them or put them in series",
                        t_start=overlap_start,
                        t_end=max(overlap_end, overlap_start),
                        joints=(joint,),
                        modules=(naming.owner(joint),),
                        data={"actions": [a.path, b.path]},
                    )
                )
    return out


# --- limits --------------------------------------------------------------------
def state_limits(config: Configuration, state: Array) -> list[Finding]:
    limits = config.tables.joint_limits
    out = []
    for j in np.flatnonzero((state < limits[:, 0] - 1e-9) | (state > limits[:, 1] + 1e-9)):
        joint = config.joints[j]
        out.append(
            Finding(
                "limits",
                "error",
                f"{joint} is at {math.degrees(state[j]):.1f}°, outside its range "
                f"[{math.degrees(limits[j, 0]):.0f}°, {math.degrees(limits[j, 1]):.0f}°]; set it inside the range",
                joints=(joint,),
                modules=(naming.owner(joint),),
            )
        )
    return out


def behavior_limits(config: Configuration, run: Run) -> list[Finding]:
    limits, speeds = config.tables.joint_limits, config.tables.max_speed
    out = []
    for record in run.records:
        node = record.node
        if not isinstance(node, Action):
            continue
        j = config.joint_index[node.joint]
        setpoint = record.setpoint
        outside = setpoint is not None and not limits[j, 0] - 1e-9 <= setpoint <= limits[j, 1] + 1e-9
        if node.mode == "position" and setpoint is not None and outside:
            out.append(
                Finding(
                    "limits",
                    "error",
                    f"{node.text()} asks {node.joint} for {math.degrees(setpoint):.1f}°, outside its range "
                    f"[{math.degrees(limits[j, 0]):.0f}°, {math.degrees(limits[j, 1]):.0f}°]; it stops at the limit. "
                    "Choose a set-point inside the range",
                    t_start=record.start,
                    t_end=record.end,
                    joints=(node.joint,),
                    modules=(naming.owner(node.joint),),
                )
            )
        if node.speed is not None and abs(node.speed) > speeds[j] + 1e-9:
            out.append(
                Finding(
                    "limits",
                    "warning",
                    f"{node.text()} asks {node.joint} for {math.degrees(abs(node.speed)):.0f}°/s, above its maximum "
                    f"{math.degrees(speeds[j]):.0f}°/s; it runs at the maximum, so the timing differs from what is written",
                    t_start=record.start,
                    t_end=record.end,
                    joints=(node.joint,),
                    modules=(naming.owner(node.joint),),
                )
            )
    return out


# --- loops ---------------------------------------------------------------------
def loop_findings(closures: tuple[LoopClosure, ...], times: Array | None = None) -> list[Finding]:
    """Loop-closing connections whose faces come apart, a finding per run of samples (by loop, then time)."""
    if not closures:
        return []
    # All loops at once (a lattice closes thousands): (N, loops), then the runs of only those that open.
    position = np.stack([closure.position_error for closure in closures], axis=1)
    angle = np.stack([closure.angle_error for closure in closures], axis=1)
    bad = (position > LOOP_POSITION_TOLERANCE) | (angle > LOOP_ANGLE_TOLERANCE)
    columns = np.flatnonzero(bad.any(axis=0))
    out = []
    for k, start, end in column_runs(bad[:, columns]):
        closure = closures[int(columns[k])]
        # The worst sample of a run: the one furthest past either tolerance (the faces may be turned apart
        # while their centres meet).
        excess = np.maximum(
            closure.position_error[start : end + 1] / LOOP_POSITION_TOLERANCE,
            closure.angle_error[start : end + 1] / LOOP_ANGLE_TOLERANCE,
        )
        worst = int(np.argmax(excess)) + start
        connection = closure.connection
        when = "" if times is None else f" from {times[start]:.3f} s to {times[end]:.3f} s"
        out.append(
            Finding(
                "loop",
                "error",
                f"connection {connection} closes a loop but its faces are {closure.position_error[worst] * 1000:.1f} mm "
                f"and {math.degrees(closure.angle_error[worst]):.1f}° apart{when}; the joints around the loop must "
                "move together so the faces stay joined",
                t_start=0.0 if times is None else float(times[start]),
                t_end=0.0 if times is None else float(times[end]),
                modules=(naming.owner(connection.face_a), naming.owner(connection.face_b)),
                data={
                    "position_error_m": float(closure.position_error[worst]),
                    "angle_error_deg": math.degrees(float(closure.angle_error[worst])),
                },
            )
        )
    return out


CHUNK = 400  # states per batch: bounds the memory of the per-sample arrays and keeps them in the CPU's caches


def chunks(count: int, size: int = CHUNK) -> list[slice]:
    """``count`` samples as consecutive slices of at most ``size``."""
    return [slice(start, min(start + size, count)) for start in range(0, count, size)]


def _runs(mask: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """Index ranges [start, end] where ``mask`` is true."""
    return [(start, end) for _, start, end in column_runs(np.asarray(mask, dtype=bool)[:, None])]


def column_runs(mask: NDArray[np.bool_]) -> list[tuple[int, int, int]]:
    """The runs of every column of ``mask`` (N, K) at once: (column, start, end), by column then start."""
    padded = np.zeros((mask.shape[0] + 2, mask.shape[1]), dtype=np.int8)
    padded[1:-1] = mask
    edges = np.diff(padded, axis=0)
    start_at, start_column = np.nonzero(edges.T == 1)[::-1]
    end_at, _ = np.nonzero(edges.T == -1)[::-1]
    return list(zip(start_column.tolist(), start_at.tolist(), (end_at - 1).tolist()))


# --- ground --------------------------------------------------------------------
def module_lowest(config: Configuration, lowest: Array) -> Array:
    """Each module's lowest z (N, M), from each shape's (N, S)."""
    module = config.kinematics.shapes.module  # the shapes come module by module
    starts = np.searchsorted(module, np.arange(config.module_count))
    out = np.full((lowest.shape[0], config.module_count), np.inf)
    has = np.flatnonzero(np.diff(np.append(starts, len(module))) > 0)  # a module may have no shapes
    if has.size:
        out[:, has] = np.minimum.reduceat(lowest, starts[has], axis=1)
    return out


def ground_findings(config: Configuration, lowest: Array, times: Array) -> list[Finding]:
    """Parts that go below the ground while the design keeps the height its start state gave it.

    ``lowest`` (N, M): each module's lowest z (:func:`module_lowest`) with the root held at its start height."""
    out = []
    below = lowest < -GROUND_TOLERANCE  # (N, M)
    for m in np.flatnonzero(below.any(axis=0)).tolist():
        module = config.modules[m]
        for start, end in _runs(below[:, m]):
            depth = float(-lowest[start : end + 1, m].min())
            severity: Severity = "error" if depth > GROUND_ERROR else "warning"
            effect = "it would lift the robot onto itself or hit the floor" if severity == "error" else "the robot rocks on it"
            out.append(
                Finding(
                    "ground",
                    severity,
                    f"{module} goes {depth * 1000:.1f} mm below the ground from {times[start]:.3f} s to {times[end]:.3f} s "
                    f"(with the robot held at its starting height): {effect}; keep it higher",
                    t_start=float(times[start]),
                    t_end=float(times[end]),
                    modules=(module,),
                    data={"depth_m": depth},
                )
            )
    return out
