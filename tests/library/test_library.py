"""The standard library (the paper's Fig. 7): counts, order, and standing on the ground cleanly."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import ConvexHull, Delaunay

import modcad.loading as loading
from modcad.library import library_names
from tests.geometry import overlapping_modules

EXPECTED = {  # name: (order, modules)
    "module": (0, 1),
    "chain3": (1, 3),
    "car": (2, 7),
    "grasper": (2, 9),
    "puma": (2, 5),
    "walkbot": (3, 18),
    "backhoe": (3, 19),
    "centaur": (4, 24),
}
PARTS = {
    "chain3": {"m1": "module", "m2": "module", "m3": "module"},
    "car": {"column": "chain3", "fl": "module", "fr": "module", "rl": "module", "rr": "module"},
    "grasper": {"palm": "chain3", "f1": "chain3", "f2": "chain3"},
    "puma": {"base": "module", "foot": "module", "arm": "chain3"},
    "walkbot": {"a": "grasper", "b": "grasper"},
    "backhoe": {"c1": "car", "c2": "car", "arm": "puma"},
    "centaur": {
        "body": "walkbot",
        "waist": "module",
        "chest": "module",
        "upper_left": "module",
        "fore_left": "module",
        "upper_right": "module",
        "fore_right": "module",
    },
}


def test_the_library_is_complete() -> None:
    assert set(library_names()) == set(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_counts_and_order(name: str) -> None:
    config = loading.load(name)
    assert (config.order, config.module_count) == EXPECTED[name]
    assert config.joint_count == 4 * config.module_count
    assert {instance: part.name for instance, part in config.parts} == PARTS.get(name, {})


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_stands_on_the_ground_without_overlaps(name: str) -> None:
    config = loading.load(name)
    solution = config.kinematics.solve(np.atleast_2d(config.default_state))
    lowest = config.kinematics.shapes.lowest_z(solution.module_poses, solution.local)[0]
    assert lowest.min() == pytest.approx(0.0, abs=1e-12)
    root = solution.module_poses[0, config.module_index[config.root]]
    np.testing.assert_allclose(root[:3, 2], (0, 0, 1), atol=1e-12)  # root upright
    assert overlapping_modules(config) == []
    # Its centre of mass (module centres, equal masses: a close estimate) is over its footprint.
    table = config.kinematics.shapes
    centres, _ = table.world_frames(solution.link_poses)
    touching = centres[0][lowest < 3e-3][:, :2]
    centre_of_mass = solution.module_poses[0, :, :2, 3].mean(axis=0)
    hull = touching[ConvexHull(touching).vertices]
    assert Delaunay(hull).find_simplex(centre_of_mass) >= 0


def test_only_the_walkbot_body_closes_loops() -> None:
    """The walkbot's palms are joined at all three modules (a rigid body); its loops agree."""
    for name in library_names():
        config = loading.load(name)
        loops = [str(e.connection) for e in config.kinematics.loop_edges]
        if name in ("walkbot", "centaur"):
            prefix = "" if name == "walkbot" else "body."
            assert loops == [
                f"{prefix}a.palm.m1.right : {prefix}b.palm.m3.right (0 deg)",
                f"{prefix}a.palm.m3.right : {prefix}b.palm.m1.right (0 deg)",
            ]
            assert all(c.agrees()[0] for c in config.kinematics.loop_closures(np.atleast_2d(config.default_state)))
        else:
            assert loops == []


def test_renders_every_design(tmp_path) -> None:  # noqa: ANN001
    from modcad.render import render_design

    for name in library_names():
        render_design(loading.load(name), tmp_path / f"{name}.png")
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000


def test_the_overlap_helper_sees_fingers_that_close_into_each_other() -> None:
    """The library check above can fail: fold both fingers of the grasper fully inward."""
    grasper = loading.load("grasper")
    closed = grasper.state({"f1.m2.tilt": np.pi / 2, "f2.m2.tilt": -np.pi / 2})
    assert overlapping_modules(grasper, closed) == [("f1.m3", "f2.m3")]


BEHAVIORS = {
    "module": {"drive", "turn_left", "turn_right", "forward", "backward"},
    "chain3": {"drive", "turn_left", "turn_right"},
    "car": {"drive", "turn_left", "turn_right", "square"},
    "grasper": {"open", "close", "grasp", "release", "open1", "close1", "relax1", "open2", "close2", "relax2"},
    "puma": {"reach", "lift", "sweep"},
    "walkbot": {
        "stand",
        "feet_level",
        "shift_forward",
        "step_rear_left",
        "step_front_left",
        "push",
        "step_rear_right",
        "step_front_right",
        "home",
        "stride",
        "walk",
    },
    "backhoe": {"drive", "turn", "scan", "patrol", "corner_scan", "square"},
    "centaur": {"hold", "lift", "turn_back", "turn_front", "lower", "release", "grasp", "pick_and_carry", "put_back"},
}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_library_behaviors_stay_within_ranges_and_speeds(name: str) -> None:
    from modcad.behavior.nodes import Action
    from modcad.behavior.schedule import execute

    config = loading.load(name)
    assert set(config.behaviors) == BEHAVIORS[name]
    limits = np.concatenate([t.joint_limits for t in config.module_types])
    speeds = np.concatenate([t.max_speeds for t in config.module_types])
    for behavior in config.behaviors:
        node = config.behavior(behavior)
        for action in (n for n in node.walk() if isinstance(n, Action)):
            j = config.joint_index[action.joint]
            if action.mode == "position" and not action.relative:
                assert limits[j, 0] <= action.target <= limits[j, 1], (behavior, action)
            assert action.speed is None or abs(action.speed) <= speeds[j] + 1e-12, (behavior, action)
        run = execute(config, node)
        assert np.all(run.max_speeds() <= speeds + 1e-9)
        states = run.sample(np.linspace(0, run.settled, 400))
        assert np.all(states >= limits[:, 0] - 1e-9) and np.all(states <= limits[:, 1] + 1e-9)


def test_composed_behaviors_are_the_papers() -> None:
    backhoe = loading.load("backhoe")
    assert backhoe.behaviors["drive"] == "parallel(c1.drive, c2.drive)"
    assert backhoe.behaviors["patrol"] == "parallel(scan, square)"
    assert (
        loading.load("car").behaviors["square"]
        == "series(drive, turn_left, drive, turn_left, drive, turn_left, drive, turn_left)"
    )
    # A composed design has the behaviors of its parts under their instance paths.
    walk = loading.load("walkbot").behavior("walk")
    assert loading.load("centaur").behavior("body.walk").joints == {f"body.{j}" for j in walk.joints}
    legs = ("a.f1", "a.f2", "b.f1", "b.f2")
    swings = {f"{palm}.left" for palm in ("a.palm.m1", "a.palm.m3", "b.palm.m1", "b.palm.m3")}
    assert {f"{leg}.m{i}.tilt" for leg in legs for i in (1, 2, 3)} | swings == walk.joints  # hips, knees, ankles
