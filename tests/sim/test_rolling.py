"""Physics confirms where a design on its wheels comes to rest: the static rolling verdict and MuJoCo agree.

Wheels are round: ``verify`` lets a design placed on held wheels roll as a rigid body (``come_to_rest``)
until a plate touches, or until it has rolled ``ROLL_LIMIT`` (rolls over), and judges it there. MuJoCo
runs the same design from the same placement; its root module's attitude after settling, against its
attitude as placed, is read from ``data.xmat`` and split into a turn about the root's wheel axle (its
body ``x`` at placement, signed by the right-hand rule: negative turns the front face down).

Tolerance on the roll angle: 0.5°. MuJoCo's contacts are soft: at rest the wheels, which carry most
of the weight, sink 0.18 mm (one module) to 0.33 mm (the 4-module PUMA) into the ground while the
lightly loaded plate barely does, so the plate meets the ground that much earlier. Over the 48 mm
from the wheels' contact to the plate's edge that is 0.21°–0.34° less roll than the rigid static
model; 0.5° allows 0.42 mm of such sinking and still fails a model that does not roll (2.93° off) or
rolls the wrong way. The last test takes the sinking MuJoCo reports out and finds the two angles equal
to 0.02°: the whole difference is the contacts' softness.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from functools import cache
from pathlib import Path

import mujoco
import numpy as np
import pytest
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

import modcad.loading as loading
from modcad import Configuration
from modcad.sim import Simulation
from modcad.sim.runner import FALL_ANGLE
from modcad.verify import verify
from modcad.verify.report import Report
from modcad.verify.rest import ROLL_LIMIT, come_to_rest
from modcad.verify.stability import centre_of_mass, contacts

Array = NDArray[np.float64]
EXAMPLES = Path(__file__).parents[2] / "examples"
ROLL_TOLERANCE = 0.5  # degrees, see the module docstring
SOFTNESS_TOLERANCE = 0.02  # degrees, once MuJoCo's contact sinking is accounted for
RUN_AFTER_SETTLE = 1.0  # s of simulation after the runner's SETTLE_TIME (1 s) of setting the design down
STILL = 0.2  # degrees: how much a design that stands may still turn over the last second


def _tilted_module(degrees: float) -> Configuration:
    """The library's lone module, its state's tilt set to ``degrees``."""
    module = loading.load("module")
    return dataclasses.replace(module, own_state={"module.tilt": math.radians(degrees)})


# name: (design, the static verdict expected: "stands", "rolls over" or "tips")
CASES: dict[str, tuple[Callable[[], Configuration], str]] = {
    "module": (lambda: loading.load("module"), "stands"),
    "module_leaning_forward": (lambda: loading.load(EXAMPLES / "module_leaning_forward.yaml"), "rolls over"),
    "old_puma": (lambda: loading.load(EXAMPLES / "old_puma.yaml"), "stands"),
    "old_puma_leaning": (lambda: loading.load(EXAMPLES / "old_puma_leaning.yaml"), "tips"),
    "module_tilt_45": (lambda: _tilted_module(45.0), "rolls over"),
    # Its front plate's lower edge, below the wheels, is all it stands on (no round edge): it tips onto the plate.
    "module_tilt_minus_45": (lambda: _tilted_module(-45.0), "tips"),
}
STANDING = [name for name, (_, verdict) in CASES.items() if verdict == "stands"]


@dataclasses.dataclass(frozen=True)
class Static:
    report: Report
    verdict: str  # "stands", "rolls over" or "tips"
    rolled_deg: float  # how far come_to_rest rolled it (for a roll-over: ROLL_LIMIT)
    signed_roll_deg: float  # the turn of its rest pose about the root's axle (0 where it rests as placed)
    lean: float  # which way gravity turns it as placed, about the root's axle: -1 or +1
    placed: Array  # (3, 3) the root's attitude as placed


@dataclasses.dataclass(frozen=True)
class Settled:
    placed: Array  # (3, 3) the root's attitude as MuJoCo places it
    fell: bool  # the runner reported a fall
    tilt_deg: float  # angle between the root's z axis as placed and after settling
    roll_deg: float  # the root's turn about its axle as placed
    off_axle_deg: float  # the rest of its turn
    last_second_deg: float  # how much it turned over the last second
    softness_deg: float  # roll lost to the wheels sinking deeper than the plate (standing designs)


def _signed_turn(placed: Array, now: Array) -> tuple[float, float]:
    """The turn from ``placed`` to ``now`` about the placed x axis (the wheel axle), degrees, and its remainder."""
    turn = Rotation.from_matrix(now @ placed.T).as_rotvec()
    axle = placed[:, 0]
    along = float(turn @ axle)
    return math.degrees(along), math.degrees(float(np.linalg.norm(turn - along * axle)))


def _static_verdict(report: Report) -> str:
    errors = [f.message for f in report.by_check("stability") if f.severity == "error"]
    if not errors:
        return "stands"
    return "rolls over" if any("rolls over on its wheels" in m for m in errors) else "tips"


@cache
def _static(name: str) -> Static:
    config = CASES[name][0]()
    report = verify(config)
    solution = config.kinematics.solve(np.atleast_2d(config.default_state))
    resting = come_to_rest(config, solution)
    root = config.module_index[config.root]
    placed = solution.module_poses[0, root, :3, :3]
    signed, _ = _signed_turn(placed, resting.solution.module_poses[0, root, :3, :3])
    # Gravity's torque about the root's axle, about the middle of what it stands on as placed.
    found = contacts(config, solution)
    middle = found.points[0][found.touching[0]].mean(axis=0)
    lever = centre_of_mass(config, solution)[0] - middle
    torque = float(np.cross(lever, [0.0, 0.0, -1.0]) @ placed[:, 0])
    rolled = math.degrees(float(resting.rolled[0]))
    return Static(report, _static_verdict(report), rolled, signed, math.copysign(1.0, torque), placed)


@cache
def _settled(name: str) -> Settled:
    config = CASES[name][0]()
    simulation = Simulation(config)
    model, data = simulation.model, simulation.data
    simulation.reset()
    placed = data.xmat[simulation.root_body].reshape(3, 3).copy()  # what the runner measures a fall from
    attitudes: list[Array] = []

    def record(s: Simulation) -> None:
        attitudes.append(s.data.xmat[s.root_body].reshape(3, 3).copy())

    result = simulation.run(duration=RUN_AFTER_SETTLE, on_step=record)  # settles first, then runs
    end = data.xmat[simulation.root_body].reshape(3, 3).copy()
    roll, off_axle = _signed_turn(placed, end)
    tilt = math.degrees(math.acos(float(np.clip(end[:, 2] @ placed[:, 2], -1.0, 1.0))))
    # The depth of each ground contact: the wheels' against the rest (the plate it leans on).
    ground = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "ground")
    wheel: list[tuple[float, Array]] = []
    other: list[tuple[float, Array]] = []
    for k in range(data.ncon):
        contact = data.contact[k]
        if ground not in (contact.geom1, contact.geom2):
            continue
        geom = contact.geom2 if contact.geom1 == ground else contact.geom1
        body = model.body(model.geom_bodyid[geom]).name
        (wheel if body.endswith("_wheel") else other).append((float(contact.dist), np.array(contact.pos)))
    softness = 0.0
    if wheel and other:
        sink = np.mean([d for d, _ in other]) - np.mean([d for d, _ in wheel])  # > 0: the wheels sink deeper
        lever = np.linalg.norm((np.mean([p for _, p in other], axis=0) - np.mean([p for _, p in wheel], axis=0))[:2])
        softness = math.degrees(float(sink / lever))
    return Settled(
        placed,
        any(e.kind == "fall" for e in result.events),
        tilt,
        roll,
        off_axle,
        _signed_turn(attitudes[0], end)[0] if attitudes else 0.0,
        softness,
    )


@pytest.mark.parametrize("name", list(CASES))
def test_the_static_verdict_is_the_one_expected(name: str) -> None:
    """Each design gets the verdict its description gives, with the numbers the summary reports."""
    static, expected = _static(name), CASES[name][1]
    assert static.verdict == expected
    assert static.report.summary["rolled_deg"] == pytest.approx(static.rolled_deg, abs=1e-3)
    if expected == "rolls over":
        assert static.rolled_deg == pytest.approx(math.degrees(ROLL_LIMIT))
    if expected == "stands":
        assert static.report.summary["stability_margin_m"] > 0 and static.rolled_deg > 0


@pytest.mark.parametrize("name", list(CASES))
def test_mujoco_starts_where_the_static_model_places_the_design(name: str) -> None:
    np.testing.assert_allclose(_settled(name).placed, _static(name).placed, atol=1e-9)


@pytest.mark.parametrize("name", list(CASES))
def test_static_and_mujoco_agree_on_whether_it_stands(name: str) -> None:
    """Stands: upright after settling, no fall. Rolls over or tips: MuJoCo reports a fall, and it has turned more
    than the fall angle from its attitude as placed."""
    static, settled = _static(name), _settled(name)
    falls = static.verdict != "stands"
    assert settled.fell == falls, (static.verdict, settled)
    assert (settled.tilt_deg > math.degrees(FALL_ANGLE)) == falls, (static.verdict, settled)


@pytest.mark.parametrize("name", list(CASES))
def test_it_turns_the_way_the_static_model_says_about_its_axle(name: str) -> None:
    """Gravity's lean as placed, the static rest pose's turn and MuJoCo's turn have one sign, about the wheel axle;
    MuJoCo turns about the axle alone (a roll, not a twist)."""
    static, settled = _static(name), _settled(name)
    assert math.copysign(1.0, settled.roll_deg) == static.lean, (static, settled)
    if static.rolled_deg > 0 and static.verdict != "rolls over":  # a roll-over is judged where placed: no rest pose
        assert math.copysign(1.0, static.signed_roll_deg) == static.lean
        assert abs(static.signed_roll_deg) == pytest.approx(static.rolled_deg, abs=1e-6)
    assert settled.off_axle_deg < 0.1


@pytest.mark.parametrize("name", STANDING)
def test_a_standing_design_rolls_as_far_as_the_static_model_says(name: str) -> None:
    """The lone module rolls onto its front plate, the PUMA onto its back plate: 2.93° in the static model,
    2.72° and 2.59° in MuJoCo (see the module docstring for the tolerance), and it has stopped there."""
    static, settled = _static(name), _settled(name)
    assert settled.roll_deg == pytest.approx(static.signed_roll_deg, abs=ROLL_TOLERANCE)
    assert abs(settled.last_second_deg) < STILL


@pytest.mark.parametrize("name", STANDING)
def test_the_difference_is_the_contacts_softness(name: str) -> None:
    """Take out the roll MuJoCo loses to its wheels sinking deeper than the plate (their depth difference over the
    distance between the contacts) and the static angle is MuJoCo's to 0.02°."""
    static, settled = _static(name), _settled(name)
    assert 0 < settled.softness_deg < ROLL_TOLERANCE
    rigid = abs(settled.roll_deg) + settled.softness_deg
    assert rigid == pytest.approx(static.rolled_deg, abs=SOFTNESS_TOLERANCE)


def test_the_tilted_module_is_judged_the_same_from_its_state() -> None:
    """Giving verify the tilted state of the library module judges it as the design with that default state."""
    module = loading.load("module")
    state = module.state({"module.tilt": math.radians(45.0)})
    assert verify(module, state=state).summary == _static("module_tilt_45").report.summary
