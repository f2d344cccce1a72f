"""The servo model both executors share: how a commanded joint moves.

A joint either follows a set-point (position mode: it moves toward the
target at a speed, then holds it) or turns at a rate (velocity mode), and it
never leaves its range: a set-point outside the range is clamped to it, a
rate stops at the limit. Speeds are capped at the module type's maximum.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from modcad.behavior.nodes import Action

if TYPE_CHECKING:
    from modcad.configuration.configuration import Configuration


@dataclass(frozen=True)
class JointLimits:
    """Per joint of a configuration: range (radians) and maximum speed (rad/s)."""

    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    max_speed: NDArray[np.float64]

    @staticmethod
    def of(config: Configuration) -> JointLimits:
        tables = config.tables
        return JointLimits(tables.joint_lower, tables.joint_upper, tables.max_speed)


@dataclass(frozen=True)
class Command:
    """What an action asks of its joint, resolved at the action's start.

    ``rate`` is the signed speed: toward ``target`` in position mode, the
    turning rate in velocity mode (``target`` is then the limit it stops at).
    """

    target: float
    rate: float
    velocity_mode: bool
    goal: float | None = None  # a position action's set-point before clamping to the range


def resolve(action: Action, angle: float, lower: float, upper: float, max_speed: float, setpoint: float | None = None) -> Command:
    """The command of ``action`` for a joint at ``angle`` (holding ``setpoint``) with the given range and
    speed cap. A relative action's target is measured from the held set-point (from the angle when none)."""
    if action.mode == "velocity":
        rate = math.copysign(min(abs(action.speed or 0.0), max_speed), action.speed or 0.0)
        return Command(target=upper if rate > 0 else lower, rate=rate, velocity_mode=True)
    base = angle if setpoint is None else setpoint
    goal = base + action.target if action.relative else action.target
    target = min(max(goal, lower), upper)
    speed = min(action.speed, max_speed) if action.speed is not None else max_speed
    return Command(target=target, rate=math.copysign(speed, target - angle), velocity_mode=False, goal=goal)
