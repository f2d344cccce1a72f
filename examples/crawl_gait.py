"""How the walkbot's crawl in the standard library is made, and a way to make it again.

The walkbot stands on four legs, each a chain of three modules hanging from a corner of its body.
All twelve leg joints are tilts about the body's x axis (side to side), so every leg moves in the
vertical plane along the walking direction (+y, toward the front legs): the hip at the top
module's centre, the knee at the middle one's, the ankle at the foot module's, whose front plate
is the foot. A foot stays flat when the three tilts add up to zero.

The gait is a crawl: one foot in the air at a time (rear right, front right, rear left, front
left), the body carried forward a quarter of a stride after each step with all four feet down.
Every pose is the legs' inverse kinematics for where the feet should be (``leg_angles``), every
move a set of ``set()`` actions whose speeds make all joints arrive together (``move``). The body
stays at one height, the legs a little bent (``HEIGHT``), so that a foot can reach a stride's half
ahead or behind its hip; the swinging foot is lifted ``LIFT`` clear of the ground.

Each action ends within ``TOLERANCE`` of its target, so the exact schedule keeps the stance feet
level to a fraction of a millimetre; a loaded servo in the simulation sags by more than that, so
each action also ends at its time plus a margin (``timeout``) instead of waiting for ever.

    python examples/crawl_gait.py        # prints the walkbot's standing pose and gait (as in walkbot.yaml)
"""

from __future__ import annotations

import math

PITCH = 0.1  # m, centre to centre of two joined modules
HEIGHT = 0.197  # m, from a hip (top leg module's centre) down to its foot module's centre
LIFT = 0.015  # m, how high the swinging foot clears the ground
STRIDE = 0.05  # m, how far the body goes in one stride (four steps)
SPEED = math.radians(60.0)  # rad/s, the fastest joint of each move
TOLERANCE = "0.1deg"
LEGS = {"rear_right": "a.f1", "front_right": "a.f2", "rear_left": "b.f2", "front_left": "b.f1"}
ORDER = ("rear_right", "front_right", "rear_left", "front_left")


def leg_angles(ahead: float, below: float) -> tuple[float, float, float]:
    """Hip, knee and ankle tilts (radians) putting the foot module's centre ``ahead`` of its hip and
    ``below`` it, foot flat, knee bent forward."""
    reach = math.hypot(ahead, below)
    bend = math.acos(min(1.0, reach / (2 * PITCH)))
    hip = math.atan2(ahead, below) + bend
    knee = -2 * bend
    return hip, knee, -(hip + knee)


def pose(feet: dict[str, float], lifted: str | None = None) -> dict[str, float]:
    """Every leg joint for feet ``ahead`` of their hips (metres), one of them perhaps in the air."""
    out: dict[str, float] = {}
    for leg, ahead in feet.items():
        below = HEIGHT - (LIFT if leg == lifted else 0.0)
        for module, angle in zip(("m1", "m2", "m3"), leg_angles(ahead, below), strict=True):
            out[f"{LEGS[leg]}.{module}.tilt"] = angle
    return out


def move(start: dict[str, float], end: dict[str, float]) -> str:
    """One move: every joint that changes, at speeds that make them arrive together."""
    changes = {joint: end[joint] - start[joint] for joint in end if abs(end[joint] - start[joint]) > 1e-9}
    duration = max(abs(d) for d in changes.values()) / SPEED
    actions = [
        f"set({joint}, {math.degrees(end[joint]):.3f}deg, speed={math.degrees(abs(d) / duration):.3f}deg/s, "
        f"tolerance={TOLERANCE}, timeout={duration * 1.05 + 0.03:.3f}s)"
        for joint, d in changes.items()
    ]
    return actions[0] if len(actions) == 1 else f"parallel({', '.join(actions)})"


def start() -> dict[str, float]:
    """Where the feet are (ahead of their hips) when a stride begins: each leg a quarter stride further
    back than the one that steps after it, the first to step furthest back. The walkbot stands so."""
    return {leg: STRIDE * (-0.5 + 0.25 * k) for k, leg in enumerate(ORDER)}


def gait() -> dict[str, str]:
    """The walkbot's gait behaviors, by name, in the order they are written in walkbot.yaml."""
    straight = {leg: 0.0 for leg in LEGS}
    standing = {joint: 0.0 for joint in pose(straight)}
    feet = start()
    behaviors: dict[str, str] = {"stand": move(pose(feet), standing), "ready": move(standing, pose(feet))}
    moves = []
    current = pose(feet)
    for leg in ORDER:  # lift the foot, swing it a stride forward, put it down, carry the body a quarter on
        lifted = pose(feet, leg)
        feet[leg] += STRIDE
        swung = pose(feet, leg)
        placed = pose(feet)
        feet = {other: ahead - STRIDE / 4 for other, ahead in feet.items()}
        shifted = pose(feet)
        moves += [move(current, lifted), move(lifted, swung), move(swung, placed), move(placed, shifted)]
        current = shifted
    # One behavior: its steps only make sense in this order, each from where the one before left the feet.
    behaviors["stride"] = f"series({', '.join(moves)})"
    behaviors["walk"] = "series(ready, repeat(4, stride))"
    return behaviors


if __name__ == "__main__":
    print("state:")
    for joint, angle in pose(start()).items():
        print(f"  {joint}: {math.degrees(angle):.3f}deg")
    print("behaviors:")
    for name, text in gait().items():
        print(f"  {name}: {text}")
