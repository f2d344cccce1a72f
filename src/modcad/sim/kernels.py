"""What the simulation reads from MuJoCo after every control period, compiled (numba).

A control period is a few milliseconds of MuJoCo's time; what modcad does between periods (each weld's
load, the monitors) is a handful of small arrays, where NumPy's cost per call is most of the time. The
kernels here do the same arithmetic in one compiled loop.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def connector_loads_kernel(  # pragma: no cover - compiled
    efc_id: np.ndarray,  # MjData.efc_id: each constraint row's object (the equality, for a weld's rows)
    efc_force: np.ndarray,  # MjData.efc_force
    rows: int,  # MjData.ne: the equality rows, first, six a weld
    eq_slot: np.ndarray,  # (neq,) each equality's weld slot (-1 none)
    bodies: np.ndarray,  # (welds,) the body carrying face A of each weld slot
    xmat: np.ndarray,  # MjData.xmat (nbody, 9)
    normals: np.ndarray,  # (welds, 3) face A's normal in that body
    connection: np.ndarray,  # (welds,) the connection each weld holds
    out: np.ndarray,  # out (connections, 3): pull along face A's normal, shear, bending
) -> None:
    """See :meth:`Simulation.connector_loads <modcad.sim.runner.Simulation.connector_loads>`."""
    out[:, :] = 0.0
    for r in range(0, rows, 6):
        slot = eq_slot[efc_id[r]]
        frame, local = xmat[bodies[slot]], normals[slot]
        n0 = frame[0] * local[0] + frame[1] * local[1] + frame[2] * local[2]
        n1 = frame[3] * local[0] + frame[4] * local[1] + frame[5] * local[2]
        n2 = frame[6] * local[0] + frame[7] * local[1] + frame[8] * local[2]
        f0, f1, f2 = efc_force[r], efc_force[r + 1], efc_force[r + 2]
        # The rotational rows act on half the relative rotation vector: their force is twice the torque.
        t0, t1, t2 = 0.5 * efc_force[r + 3], 0.5 * efc_force[r + 4], 0.5 * efc_force[r + 5]
        along = f0 * n0 + f1 * n1 + f2 * n2
        twist = t0 * n0 + t1 * n1 + t2 * n2
        s0, s1, s2 = f0 - along * n0, f1 - along * n1, f2 - along * n2
        b0, b1, b2 = t0 - twist * n0, t1 - twist * n1, t2 - twist * n2
        c = connection[slot]
        out[c, 0] = along
        out[c, 1] = np.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
        out[c, 2] = np.sqrt(b0 * b0 + b1 * b1 + b2 * b2)


@njit(cache=True)
def smooth_loads_kernel(  # pragma: no cover - compiled
    smoothed: np.ndarray,  # (connections, 3), updated in place
    loads: np.ndarray,  # (connections, 3) now
    alpha: float,  # the low-pass filter's weight of a new load
    limits: np.ndarray,  # (connections, 3)
    intact: np.ndarray,  # (connections,) bool
) -> bool:
    """Low-pass filter the loads into ``smoothed``; whether an intact connector's smoothed load is now past a
    limit (pushing the faces together, a negative pull, is no load)."""
    over = False
    for c in range(smoothed.shape[0]):
        for k in range(3):
            smoothed[c, k] += alpha * (loads[c, k] - smoothed[c, k])
        if intact[c]:
            pull = smoothed[c, 0] if smoothed[c, 0] > 0.0 else 0.0
            if pull / limits[c, 0] > 1.0 or smoothed[c, 1] / limits[c, 1] > 1.0 or smoothed[c, 2] / limits[c, 2] > 1.0:
                over = True
    return over


@njit(cache=True)
def tracking_kernel(  # pragma: no cover - compiled
    actuator_force: np.ndarray,  # MjData.actuator_force
    actuators: np.ndarray,  # (joints,) each joint's actuator
    qpos: np.ndarray,  # MjData.qpos
    joint_qpos: np.ndarray,  # (joints,) each joint's address in qpos
    setpoints: np.ndarray,  # (joints,)
    saturated: np.ndarray,  # (joints,) the force at which an actuator counts as saturated
    off: float,  # rad: how far off its set-point a joint counts as off
    period: float,  # s since the last check
    struggling: np.ndarray,  # (joints,) s each joint has been saturated and off, updated in place
    reported: np.ndarray,  # (joints,) bool: already reported
    enough: float,  # s of struggling that make an event
) -> bool:
    """Count each joint's time saturated and off its set-point (a joint that is not starts again from 0);
    whether one not yet reported has struggled for ``enough`` now."""
    due = False
    for j in range(actuators.shape[0]):
        force = abs(actuator_force[actuators[j]])
        error = abs(qpos[joint_qpos[j]] - setpoints[j])
        struggling[j] = struggling[j] + period if force >= saturated[j] and error > off else 0.0
        if struggling[j] > enough and not reported[j]:
            due = True
    return due


@njit(cache=True)
def pressing_kernel(  # pragma: no cover - compiled
    dist: np.ndarray,  # the contacts' distances (negative: penetrating)
    geom1: np.ndarray,
    geom2: np.ndarray,
    count: int,  # MjData.ncon
    depth: float,  # how deep a contact must go to count
    geom_module: np.ndarray,  # each geom's module, -1 for the ground and props
    watched: np.ndarray,  # (modules, modules) bool: the pairs to look for
    first: np.ndarray,  # out (count,): the pressing pairs' modules
    second: np.ndarray,
) -> int:
    """The watched module pairs whose geoms press into each other deeper than ``depth``: how many contacts
    do (their modules into ``first`` and ``second``)."""
    found = 0
    for k in range(count):
        if dist[k] < -depth:
            a, b = geom_module[geom1[k]], geom_module[geom2[k]]
            if a >= 0 and b >= 0 and watched[a, b]:
                first[found], second[found] = a, b
                found += 1
    return found


def warm() -> None:
    """Load (or, the first time after an install, compile) every kernel here, on arrays of the right types
    and no size, so that a run's first control period does not wait for them."""
    none, index, flag = np.zeros(0), np.zeros(0, dtype=np.int64), np.zeros(0, dtype=bool)
    connector_loads_kernel(
        np.zeros(0, dtype=np.int32), none, 0, index, index, np.zeros((0, 9)), np.zeros((0, 3)), index, np.zeros((0, 3))
    )
    smooth_loads_kernel(np.zeros((0, 3)), np.zeros((0, 3)), 0.5, np.ones((0, 3)), flag)
    tracking_kernel(none, index, none, index, none, none, 0.0, 0.0, none, flag, 0.0)
    pressing_kernel(
        none, np.zeros(0, dtype=np.int32), np.zeros(0, dtype=np.int32), 0, 0.0, index, np.zeros((0, 0), dtype=bool), index, index
    )
