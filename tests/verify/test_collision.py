"""Self-collision with exact shapes: touching is not a collision, overlapping is, and nothing slips
between samples."""

from __future__ import annotations

import numpy as np
import pytest

import modcad.loading as loading
from modcad import Configuration, compose
from modcad.configuration.generated import lattice
from modcad.transforms import translation
from modcad.verify import collision, verify
from modcad.verify.collision import CollisionModel
from tests.behavior.helpers import with_behaviors


@pytest.fixture(scope="module")
def apart(module: Configuration) -> Configuration:
    """Modules a and b are not joined to each other (c joins them, far away)."""
    return compose({"a": module, "c": module, "b": module}, [("a.front", "c.back", 0), ("c.front", "b.back", 0)])


def _verdict(config: Configuration, offset: tuple[float, float, float]) -> bool:
    """Place b at ``offset`` from a (both upright) and ask the narrow phase whether they overlap."""
    model = CollisionModel(config)
    local = config.kinematics.local_link_poses(np.atleast_2d(config.default_state))
    poses = np.broadcast_to(np.eye(4), (1, 3, 4, 4)).copy()
    poses[0, config.module_index["b"]] = translation(offset)
    poses[0, config.module_index["c"]] = translation((5.0, 5.0, 5.0))  # out of the way
    centres, rotations = model.table.world_frames(poses[:, :, None] @ local)
    a, b = config.module_index["a"], config.module_index["b"]
    hit, clearance, _ = model.evaluate(centres, rotations, np.array([0]), np.array([a]), np.array([b]))
    return bool(hit[0])


@pytest.mark.parametrize("axis", [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0)])  # wheel to wheel; back plate to front plate
def test_side_by_side_one_millimetre_apart_is_no_collision_and_one_overlapping_is(
    apart: Configuration, axis: tuple[float, float, float]
) -> None:
    direction = np.array(axis)
    assert not _verdict(apart, tuple(0.101 * direction))
    assert not _verdict(apart, tuple(0.100 * direction))  # touching, one pitch apart
    assert _verdict(apart, tuple(0.099 * direction))
    # A sphere per module (radius ≥ half the module's diagonal) would call all three a collision.
    assert CollisionModel(apart).module_radius[0] > 0.0505


def test_joined_modules_are_never_reported(pair: Configuration) -> None:
    for tilt in np.deg2rad([-90, -45, 0, 45, 90]):
        assert verify(pair, state=pair.state({"a.tilt": tilt})).by_check("collision") == ()


def test_fingers_closing_into_each_other() -> None:
    grasper = loading.load("grasper")
    report = verify(grasper, state=grasper.state({"f1.m1.pan": np.radians(45), "f2.m1.pan": -np.radians(45)}))
    (finding,) = report.by_check("collision")
    assert finding.modules == ("f1.m3", "f2.m3") and finding.severity == "error"
    assert "overlap" in finding.message


def test_a_collision_between_two_samples_is_found() -> None:
    """Hooks whose tips (0.1 m from their pans' axes, 0.1 m apart) touch beyond 30° swing to 40° and back
    between two samples 0.5 s apart: sampling alone misses it."""
    grasper = with_behaviors(
        loading.load("grasper"),
        slam="series(parallel(set(f1.m1.pan, 40deg), set(f2.m1.pan, -40deg)), "
        "parallel(set(f1.m1.pan, 0deg), set(f2.m1.pan, 0deg)))",
    )
    report = verify(grasper, "slam", dt=0.5, min_duration=0.01)
    model = CollisionModel(grasper)
    from modcad.behavior.schedule import execute

    run = execute(grasper, grasper.behavior("slam"))
    samples = np.append(np.arange(0.0, run.settled, 0.5), run.settled)
    _, _, _, hit, _, _ = model.check_states(run.sample(samples))
    assert not hit.any()  # plain sampling sees nothing
    (finding,) = report.by_check("collision")
    assert finding.modules == ("f1.m3", "f2.m3")
    # They reach 39° (within 1° of 40°) at 39°/(138°/s) = 0.283 s: they meet before and part after.
    assert 0.1 < finding.t_start < 0.283 < finding.t_end < 0.5
    assert "collisions lasting ≥ 10 ms cannot be missed" in report.guarantee
    assert report.summary["refined_samples"] > 0


def test_legs_side_by_side_swinging_in_their_own_planes_are_certified_apart() -> None:
    """Two chains joined wheel to wheel at their first modules: tilting turns each about the common
    axle direction, so each chain's modules stay within their own 0.1 m slab along it and cannot meet;
    a pan turns the modules beyond it out of that plane, and the certificate no longer holds for them."""
    chain = loading.load("chain3")
    legs = compose({"a": chain, "b": chain}, [("a.m1.left", "b.m1.right", 0)], name="legs")
    model = CollisionModel(legs)
    index = legs.module_index
    link_poses = legs.kinematics.solve(np.atleast_2d(legs.default_state), placement="root").link_poses[0]
    tilts = [j for j in legs.joints if j.endswith(".tilt")]
    speeds = np.zeros(legs.joint_count)
    speeds[[legs.joint_index[j] for j in tilts]] = 1.0
    pairs = [sorted((index[f"a.m{p}"], index[f"b.m{q}"])) for p in (1, 2, 3) for q in (1, 2, 3) if (p, q) != (1, 1)]
    cross = {(i, j) for i, j in pairs}  # every pair across the legs but the two joined modules
    assert model.apart_in_plane(link_poses, speeds) == cross
    speeds[legs.joint_index["a.m2.pan"]] = 1.0
    assert model.apart_in_plane(link_poses, speeds) == {p for p in cross if index["a.m1"] in p}
    # And it is true: at random tilts in their whole range, no certified pair overlaps.
    rng = np.random.default_rng(7)
    states = np.tile(legs.default_state, (200, 1))
    states[:, [legs.joint_index[j] for j in tilts]] = rng.uniform(-np.pi / 2, np.pi / 2, (200, len(tilts)))
    _, _, _, hit, clearance, _ = model.check_states(states, np.array(sorted(cross)))
    assert not hit.any() and clearance.min() >= 0.0


@pytest.mark.parametrize(("design", "behavior"), [("grasper", "palm.drive"), ("walkbot", "a.grasp"), ("centaur", "walk")])
def test_evaluating_every_sample_or_only_where_the_motion_bound_cannot_clear_gives_the_same_collisions(
    design: str, behavior: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The sample pass evaluates every 8th sample exactly and the others only where the bound from those
    cannot clear them: the same collisions, from and to the same samples, as evaluating every sample."""
    config = loading.load(design)
    found = {}
    for grid in (1, collision.GRID):
        monkeypatch.setattr(collision, "GRID", grid)
        report = verify(config, behavior, dt=0.002)
        found[grid] = [(f.modules, f.t_start, f.t_end) for f in report.findings if f.check == "collision"]
    assert found[1] == found[collision.GRID]
    assert design == "centaur" or found[1]  # the grasper and the walker's fingers do collide


def test_a_bound_between_grid_samples_never_exceeds_the_exact_clearance() -> None:
    """Where the sample pass certifies a sample by the motion bound from the grid samples, the clearance it
    records is at most the one evaluating the shapes there gives (a lower bound, as the refinement between
    samples needs)."""
    config = loading.load("walkbot")
    model = CollisionModel(config)
    from modcad.behavior.schedule import execute

    run = execute(config, config.behavior("a.grasp"))
    times = np.arange(0.0, run.settled, 0.002)
    states = run.sample(times)
    pairs = model.pairs
    watched = collision._sample_pass(model, states, times, pairs, collision._Motion(model, pairs, run.travel), None)
    sample = np.concatenate([samples for _, samples, *_ in watched.values()])
    pair = np.concatenate([np.full(len(samples), p) for p, (_, samples, *_) in watched.items()])
    bounded = np.concatenate([clear for _, _, _, clear, _, _ in watched.values()])
    _, exact, _ = collision._evaluate_distinct(model, states, sample, pairs[pair, 0], pairs[pair, 1])
    off_grid = (sample % collision.GRID != 0) & (sample != len(times) - 1)
    assert off_grid.any()
    assert np.all(bounded <= exact + 1e-12)
    assert (bounded[off_grid] < exact[off_grid]).any()  # some were certified by the bound, not evaluated


def test_the_motion_bound_counts_how_far_the_joints_on_the_path_turn() -> None:
    """A pair's motion bound counts the angle its path's joints turn, both ways, and bounds how much any two
    modules' distance changes between two times: the walker's fingers, closed and opened again by a.grasp."""
    config = loading.load("walkbot")
    model = CollisionModel(config)
    from modcad.behavior.schedule import execute

    run = execute(config, config.behavior("a.grasp"))
    index = config.module_index
    pair = np.array([sorted((index["a.f1.m3"], index["a.f2.m3"]))])
    joints, _ = model.path(int(pair[0, 0]), int(pair[0, 1]))
    start, end = run.sample(0.0), run.final_state
    # Each joint turns at least by the difference of its angles, and the bound is the lever times the sum.
    turned = run.travel(np.array([run.settled]))[0, joints] - run.travel(np.array([0.0]))[0, joints]
    assert np.all(turned >= np.abs(end[joints] - start[joints]) - 1e-12)
    # And it holds: the two modules' body origins (points of their shapes' carriers) never come closer, or
    # go further apart, between two times than the bound allows.
    times = np.linspace(0.0, run.settled, 100)
    pairs = model.pairs
    closer = collision._Motion(model, pairs, run.travel).at(times)  # (times, pairs)
    origins = config.kinematics.solve(run.sample(times), placement="root").module_poses[..., :3, 3]
    distance = np.linalg.norm(origins[:, pairs[:, 0]] - origins[:, pairs[:, 1]], axis=2)  # (times, pairs)
    change = np.abs(distance[:, None] - distance[None, :])
    assert np.all(change <= np.abs(closer[:, None] - closer[None, :]) + 1e-12)
    assert change.max() > 0.001  # the modules do move (3 mm at most: the pans turn the bodies about their axles)


def test_a_behavior_of_one_sample_reports_the_collision_it_starts_in() -> None:
    """Fingers already closed into each other, and a behavior that asks for the angle they have: it is over
    at once (one sample), and that sample collides, as the configuration check says."""
    grasper = loading.load("grasper")
    pinched = grasper.state({"f1.m1.pan": np.radians(45), "f2.m1.pan": -np.radians(45)})
    config = with_behaviors(grasper, b="set(f1.m1.pan, 45deg)")
    report = verify(config, "b", state=pinched)
    assert report.summary.samples == 1
    assert [(f.modules, f.t_start, f.t_end) for f in report.by_check("collision")] == [(("f1.m3", "f2.m3"), 0.0, 0.0)]


@pytest.mark.slow
def test_a_pair_overlapping_while_its_joints_rest_is_not_certified_apart_by_rounding(monkeypatch: pytest.MonkeyPatch) -> None:
    """The centaur's walker grasps its own palm while only the torso's pan turns: the pair's motion bound is
    the same at both ends of those stretches, computed two ways that round differently, and must never let
    an overlapping sample pass as apart. The collision is one interval, as evaluating every sample finds."""
    text = (
        "series(parallel(set(body.a.f1.m1.left, 75.4deg, speed=37deg/s)), parallel(set(body.b.palm.m1.pan, 54.9deg, "
        "speed=54deg/s)), parallel(set(arm.f1.m3.right, 37.8deg, speed=121deg/s), set(body.a.palm.m2.pan, -84.0deg, "
        "speed=98deg/s)), parallel(set(front.pan, -18.5deg, speed=134deg/s)))"
    )
    config = loading.load("centaur").with_behaviors({"b": text})
    found = {}
    for grid in (1, collision.GRID):
        monkeypatch.setattr(collision, "GRID", grid)
        report = verify(config, "b", dt=0.001)
        found[grid] = [(f.modules, f.t_start, f.t_end) for f in report.findings if f.check == "collision"]
    assert found[collision.GRID] == found[1]
    assert [f for f in found[1] if f[0] == ("body.a.f1.m2", "body.b.palm.m3")][0][1:] == pytest.approx((3.708, 3.994), abs=2e-3)


@pytest.mark.parametrize("design", ["lattice", "grasper", "centaur"])
def test_a_states_check_evaluating_each_pose_once_finds_the_same_overlaps(module: Configuration, design: str) -> None:
    """``verdicts_only`` evaluates pairs in the same pose once, and stops each clearance bound once it is
    positive: the same candidates, overlaps and overlapping shapes as the full evaluation, at random
    angles and at the same angles in every module (all diagonal pairs of a lattice in one pose)."""
    config = lattice(4, module) if design == "lattice" else loading.load(design)
    model = CollisionModel(config)
    limits = np.clip(config.tables.joint_limits, -np.pi, np.pi)
    rng = np.random.default_rng(3)
    overlaps = 0
    for trial in range(30):
        angles = rng.uniform(limits[:, 0], limits[:, 1]) if trial % 2 else np.resize(rng.uniform(-np.pi, np.pi, 3), len(limits))
        state = np.clip(angles, limits[:, 0], limits[:, 1])[None]
        full, quick = model.check_states(state), model.check_states(state, verdicts_only=True)
        for k in (0, 1, 2, 3, 5):  # sample, i, j, hit, the overlapping shapes
            assert np.array_equal(full[k], quick[k])
        assert np.all(quick[4] <= full[4] + 1e-12)  # a weaker clearance bound
        overlaps += int(full[3].sum())
    assert overlaps > 0
