"""The studio's CAD tools without a browser: joint handles' axes and signs, removing a part, the ghost of an
attachment and the reasons a face cannot join, gallery thumbnails and their cache, the timeline's time axis."""

from __future__ import annotations

import math
import socket
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from PIL import Image

import modcad.loading as loading
import modcad.studio.thumbnails as thumbnails
from modcad import compose, module_configuration
from modcad.behavior.language import names_used
from modcad.behavior.schedule import execute
from modcad.errors import ModcadError
from modcad.modules import load_module_type
from modcad.render.timeline import plot_timeline
from modcad.studio import Session
from modcad.studio.handles import joint_frames
from modcad.studio.keys import KEYS, help_text

P = 0.1  # the SMORES pitch


@pytest.fixture
def session(tmp_path: Path) -> Session:
    return Session(tmp_path / "workspace", "grasper")


def _pair(root: str):  # noqa: ANN202
    module = module_configuration(load_module_type())
    return compose({"m1": module, "m2": module}, [("m1.front", "m2.back", 0)], name="pair", root=root)


# --- joint handles ----------------------------------------------------------------------------------
def test_a_lone_modules_joints_lie_on_its_axle_and_its_front_normal() -> None:
    """DESIGN.md §2: the wheels turn about x at x = ∓p/2, the tilt about x through the centre, the pan about
    the front face's normal (y at tilt 0). Held by its body, what moves is each joint's own link: sign +1."""
    module = loading.load("module")
    m = module.modules[0]
    frames = {
        joint.rpartition(".")[2]: (point, axis, sign)
        for joint, point, axis, sign in joint_frames(module, m, module.default_state)
    }
    assert set(frames) == {"left", "right", "pan", "tilt"}
    centre = module.kinematics.solve(np.atleast_2d(module.default_state)).module_poses[0, 0]
    body = centre[:3, :3]
    for joint, offset, axis in (
        ("left", (-P / 2, 0, 0), (1, 0, 0)),
        ("right", (P / 2, 0, 0), (1, 0, 0)),
        ("tilt", (0, 0, 0), (1, 0, 0)),
    ):
        point, got, sign = frames[joint]
        # the point may lie anywhere on the axis: its offset from the centre is along the axis
        relative = body.T @ (point - centre[:3, 3])
        assert np.cross(relative - np.array(offset), np.array(axis)) == pytest.approx(np.zeros(3), abs=1e-9)
        assert abs(float((body.T @ got) @ np.array(axis))) == pytest.approx(1.0)
        assert sign == 1.0
    point, got, sign = frames["pan"]
    assert abs(float((body.T @ got) @ np.array([0.0, 1.0, 0.0]))) == pytest.approx(1.0)
    assert sign == 1.0


def test_the_handles_sign_makes_the_moving_side_follow_the_ring() -> None:
    """In a pair m1.front–m2.back, m1's tilt carries m2 when the pair is held by m1 (sign +1), but turns m1's
    own body when it is held by m2 (sign −1); either way a turn of the ring by +δ about the axis turns what
    moves by +δ about it."""
    delta = math.radians(10)
    for root, expected in (("m1", 1.0), ("m2", -1.0)):
        pair = _pair(root)
        state = np.array(pair.default_state, dtype=float)
        joint, point, axis, sign = next(f for f in joint_frames(pair, "m1", state) if f[0] == "m1.tilt")
        assert sign == expected
        turned = state.copy()
        turned[pair.joint_index["m1.tilt"]] += sign * delta
        before = pair.kinematics.solve(np.atleast_2d(state), placement="root").module_poses[0]
        after = pair.kinematics.solve(np.atleast_2d(turned), placement="root").module_poses[0]
        moving = pair.module_index["m2" if root == "m1" else "m1"]
        relative = after[moving, :3, :3] @ before[moving, :3, :3].T
        angle = math.atan2(
            float(
                np.array([relative[2, 1] - relative[1, 2], relative[0, 2] - relative[2, 0], relative[1, 0] - relative[0, 1]])
                @ axis
            ),
            float(np.trace(relative) - 1.0),
        )
        assert angle == pytest.approx(delta, abs=1e-6)
        # what is held does not move
        held = pair.module_index[root]
        assert after[held] == pytest.approx(before[held], abs=1e-12)


def test_a_module_type_without_joints_has_no_handles() -> None:
    hub = loading.load("hub")
    assert joint_frames(hub, hub.modules[0], hub.default_state) == []


# --- removing a part ------------------------------------------------------------------------------
def test_removing_a_part_takes_its_connections_and_the_behaviors_that_use_it(session: Session) -> None:
    session.add_behavior("wiggle", "set(f2.m1.pan, 5deg)")
    session.add_behavior("twice", "series(wiggle, wiggle)")
    removed = session.remove_part("f1")
    # open, close and release drive f1.m1.pan, grasp uses open and close: all four go; f2's own stay.
    assert removed == ["close", "grasp", "open", "release"]
    assert session.design.module_count == 6 and [n for n, _ in session.draft.parts] == ["palm", "f2"]
    assert session.draft.connections == (("palm.m3.left", "f2.m1.back", 0.0),)
    assert set(session.behaviors()) >= {"wiggle", "twice"}
    assert not any(j.startswith("f1.") for j in session.design.joints)
    # a behavior that uses a removed behavior goes too
    assert session.remove_part("f2") == ["twice", "wiggle"]
    assert session.design.module_count == 3
    session.undo()
    session.undo()
    assert session.design.module_count == 9 and "grasp" in session.behaviors()


def test_removing_a_part_that_holds_the_others_together_is_refused_and_changes_nothing(session: Session) -> None:
    before = session.draft
    with pytest.raises(ModcadError, match="removing part 'palm' leaves a design that cannot be built"):
        session.remove_part("palm")
    with pytest.raises(ModcadError, match="no part 'nope'; parts are palm, f1, f2"):
        session.remove_part("nope")
    assert session.draft is before and not session.undo_stack


def test_the_only_part_cannot_be_removed(tmp_path: Path) -> None:
    lone = Session(tmp_path / "workspace", "module")
    with pytest.raises(ModcadError, match="'m1' is the design's only part"):
        lone.remove_part("m1")
    assert lone.part_of("m1") == "m1"


def test_names_used_lists_behaviors_and_paths() -> None:
    assert names_used("series(open, parallel(set(f1.m1.pan, -4deg, speed=30deg/s), c1.drive))") == {
        "open",
        "f1.m1.pan",
        "c1.drive",
    }


# --- attaching: the ghost and what cannot join ---------------------------------------------------------------
def test_the_ghost_of_an_attachment_changes_nothing(session: Session) -> None:
    before = (session.draft, session.design, session.pose.copy())
    result, part = session.attached("palm.m2.left", "module", "module.back", 90)
    assert part == "module1" and result.module_count == 10 and "module1" in result.module_index
    assert session.draft is before[0] and session.design is before[1] and np.array_equal(session.pose, before[2])
    assert not session.undo_stack
    # the same as attaching it: the new module sits one pitch out of the palm's left face
    session.attach("palm.m2.left", "module", "module.back", 90)
    ours = session.design.kinematics.solve(np.atleast_2d(session.design.default_state)).module_poses[0]
    ghost = result.kinematics.solve(np.atleast_2d(result.default_state)).module_poses[0]
    assert ghost[result.module_index["module1"]] == pytest.approx(ours[session.design.module_index["module1"]])
    with pytest.raises(ModcadError, match="offset 45° is not one of 0, 90, 180, 270"):
        session.attached("palm.m2.left", "module", "module.back", 45)


def test_faces_that_cannot_join_say_why(session: Session) -> None:
    reasons = session.part_face_reasons("palm.m2.left", "ckbot")
    assert set(reasons) == set(session.free_faces("ckbot"))
    why = reasons["ckbot.front"]
    assert why is not None and "ckbot_plate" in why and "smores_face" in why and "palm.m2.left" in why
    # the hub's steel faces take SMORES faces; a module's faces join a module's
    assert all(r is None for r in session.part_face_reasons("palm.m2.left", "hub").values())
    assert all(r is None for r in session.part_face_reasons("palm.m2.left", "module").values())
    # with no face chosen every free face is offered
    assert all(r is None for r in session.part_face_reasons(None, "ckbot").values())


# --- keyboard ----------------------------------------------------------------------------------------------
def test_every_shortcut_is_in_the_help_and_none_is_bound_twice() -> None:
    text = help_text()
    assert all(f"| {k.shown} |" in text for k in KEYS)
    bindings = [(k.key, k.modifier) for k in KEYS]
    assert len(bindings) == len(set(bindings))
    assert ("Z", "cmd/ctrl") in bindings and ("Z", "cmd/ctrl+shift") in bindings
    assert ("delete", None) in bindings and ("escape", None) in bindings


# --- thumbnails ----------------------------------------------------------------------------------------
def test_a_thumbnail_is_drawn_once_then_read_from_the_cache(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("MODCAD_CACHE", str(tmp_path))
    monkeypatch.setattr(thumbnails, "_MEMORY", {})
    walkbot = loading.load("walkbot")
    picture = thumbnails.thumbnail(walkbot, "walkbot")
    assert picture.shape[2] == 3 and picture.shape[1] <= thumbnails.SIZE[0] and picture.shape[0] <= thumbnails.SIZE[1]
    assert (picture < 200).any() and (picture > 240).any()  # the design, dark, on a light ground
    files = list((tmp_path / "thumbnails").glob("*.png"))
    assert len(files) == 1
    # With its memory gone (as in a new studio) it is read back from the file, not drawn.
    monkeypatch.setattr(thumbnails, "_MEMORY", {})
    monkeypatch.setattr(thumbnails, "design_picture", lambda *a, **k: pytest.fail("drawn again"))
    again = thumbnails.thumbnail(walkbot, "walkbot")
    assert np.array_equal(again, picture)


def test_a_changed_design_or_a_damaged_file_is_drawn_again(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("MODCAD_CACHE", str(tmp_path))
    monkeypatch.setattr(thumbnails, "_MEMORY", {})
    grasper = loading.load("grasper")
    key = thumbnails.thumbnail_key(grasper, "grasper")
    bent = compose(
        dict(grasper.parts),
        [(c.face_a, c.face_b, c.offset_deg) for c in grasper.own_connections],
        name="g",
        state={"f1.m1.tilt": 0.0},
    )
    assert thumbnails.thumbnail_key(bent, "grasper") != key  # another pose: another picture
    thumbnails.thumbnail(grasper, "grasper")
    path = tmp_path / "thumbnails" / f"{key}.png"
    path.write_bytes(b"not a png")
    monkeypatch.setattr(thumbnails, "_MEMORY", {})
    picture = thumbnails.thumbnail(grasper, "grasper")
    assert picture.shape[2] == 3
    with Image.open(path) as image:  # written again, whole
        assert image.size == (picture.shape[1], picture.shape[0])


def test_the_thumbnail_key_is_the_same_in_another_process() -> None:
    code = (
        "import modcad.loading as l; from modcad.studio.thumbnails import thumbnail_key as k; "
        "print(k(l.load('walkbot'), 'walkbot'))"
    )
    other = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert other == thumbnails.thumbnail_key(loading.load("walkbot"), "walkbot")


# --- the timeline's time axis ---------------------------------------------------------------------------
def test_the_timeline_says_where_its_time_axis_lies(tmp_path: Path) -> None:
    grasper = loading.load("grasper")
    run = execute(grasper, grasper.behavior("grasp"))
    path = tmp_path / "t.png"
    axis = plot_timeline(run, path)
    assert 0.0 < axis.left < axis.right < 1.0 and 0.0 < axis.top < axis.bottom < 1.0
    assert axis.end == pytest.approx(run.settled)
    assert axis.x(0.0) == axis.left and axis.x(axis.end) == axis.right and axis.x(2 * axis.end) == axis.right
    assert axis.x(axis.end / 2) == pytest.approx((axis.left + axis.right) / 2)
    # The plots' frames are drawn where the axis says: dark columns at its left and right ends.
    with Image.open(path) as image:
        grey = np.asarray(image.convert("L"))
    height, width = grey.shape
    rows = slice(int(axis.top * height) + 5, int(axis.bottom * height) - 5)
    for fraction in (axis.left, axis.right):
        column = round(fraction * width)
        assert (grey[rows, column - 1 : column + 2] < 100).mean() > 0.3


# --- dragging a handle, without a browser --------------------------------------------------------------
class _Node:
    """What the handles need of a viser scene node: a pose, a text, callbacks, removal."""

    def __init__(self, **props: object) -> None:
        self.__dict__.update(props)
        self.callbacks: list[object] = []
        self.removed = False

    def on_update(self, callback: object) -> None:
        self.callbacks.append(callback)

    def remove(self) -> None:
        self.removed = True


class _Scene:
    def __init__(self) -> None:
        self.controls: list[_Node] = []
        self.labels: list[_Node] = []

    def add_transform_controls(self, name: str, **props: object) -> _Node:
        node = _Node(name=name, **props)
        self.controls.append(node)
        return node

    def add_label(self, name: str, text: str, **props: object) -> _Node:
        node = _Node(name=name, text=text, **props)
        self.labels.append(node)
        return node


class _Client:
    def __init__(self) -> None:
        self.scene = _Scene()


def _drag(control: _Node, base: np.ndarray, turn: float, phase: str) -> None:
    from scipy.spatial.transform import Rotation

    c, s = math.cos(turn), math.sin(turn)
    x, y, z, w = Rotation.from_matrix(base @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]])).as_quat()
    control.wxyz = (w, x, y, z)
    for callback in control.callbacks:
        callback(type("Event", (), {"phase": phase})())  # type: ignore[operator]


def test_dragging_a_ring_turns_its_joint_and_stops_at_its_limits() -> None:
    from modcad.studio.handles import JointHandles

    pair = _pair("m1")
    state = np.array(pair.default_state, dtype=float)
    lower, upper = pair.tables.joint_limits[pair.joint_index["m1.tilt"]]
    turned: list[tuple[str, float]] = []
    done: list[bool] = []

    def on_turn(joint: str, angle: float) -> float:
        clipped = float(np.clip(angle, lower, upper))  # as the session does
        turned.append((joint, clipped))
        return clipped

    client = _Client()
    handles = JointHandles(client, on_turn, lambda joint: done.append(joint == "m1.tilt"))  # type: ignore[arg-type]
    handles.show(pair, "m1", state)
    assert handles.module == "m1" and [h.joint for h in handles.handles] == ["m1.left", "m1.right", "m1.pan", "m1.tilt"]
    tilt = next(h for h in handles.handles if h.joint == "m1.tilt")
    control = tilt.control
    # only the ring about the joint's axis: no arrows, no planes, the ring's own limits from the joint's
    assert control.active_axes == (False, True, True) and control.disable_axes and control.disable_sliders
    assert control.rotation_limits[0] == pytest.approx((lower - state[tilt.index], upper - state[tilt.index]))
    _drag(control, tilt.base, math.radians(30), "update")
    assert turned[-1] == ("m1.tilt", pytest.approx(math.radians(30)))
    assert tilt.label.text == "tilt 30°"
    _drag(control, tilt.base, math.radians(120), "update")  # past +90°: the joint stops there
    assert turned[-1][1] == pytest.approx(upper) and tilt.label.text == "tilt 90°"
    assert not done
    _drag(control, tilt.base, math.radians(120), "end")
    assert done == [True]
    handles.clear()
    assert control.removed and all(label.removed for label in client.scene.labels) and handles.module is None


def test_a_rings_arc_and_grip_follow_its_turns() -> None:
    """The quarter ring lies at 0.65 of the handle's size about its joint, from the ring's y axis to its z
    axis; its middle is the grip; turning the ring carries each point along the tangent the arc gives,
    with the handle's sign (here held beyond the joint: −1)."""
    from scipy.spatial.transform import Rotation

    from modcad.studio.handles import ARC, JointHandles

    pair = _pair("m2")
    handles = JointHandles(_Client(), lambda _joint, angle: angle, lambda _joint: None)  # type: ignore[arg-type]
    handles.show(pair, "m1", np.array(pair.default_state, dtype=float))
    tilt = next(h for h in handles.handles if h.joint == "m1.tilt")
    assert tilt.sign == -1.0
    centre, radius = np.asarray(tilt.control.position), ARC * JointHandles.size(tilt.n)
    points, tangents = handles.arc("m1.tilt", [0.0, math.pi / 4, math.pi / 2])
    assert np.linalg.norm(points - centre, axis=1) == pytest.approx([radius] * 3)
    assert points[0] == pytest.approx(centre + radius * tilt.base[:, 1])  # the arc's start, on the ring's y axis
    assert points[2] == pytest.approx(centre + radius * tilt.base[:, 2])  # its end, on its z axis
    assert points[1] == pytest.approx(centre + tilt.base @ np.array(JointHandles.grip(tilt.n)))  # its middle: the grip
    assert np.abs(tangents @ tilt.base[:, 0]) == pytest.approx([0.0] * 3, abs=1e-12)  # in the ring's plane
    turn = 1e-6  # a turn of the ring that takes the joint's angle up: by the handle's sign
    _drag(tilt.control, tilt.base, tilt.sign * turn, "update")
    moved = handles.arc("m1.tilt", [0.0, math.pi / 4, math.pi / 2])[0]
    assert (moved - points) / (radius * turn) == pytest.approx(tangents, abs=1e-5)
    w, x, y, z = tilt.control.wxyz
    assert handles.arc("m1.tilt", [math.pi / 4])[1][0] == pytest.approx(tangents[1], abs=1e-5)
    assert Rotation.from_quat([x, y, z, w]).as_matrix()[:, 0] == pytest.approx(tilt.base[:, 0])  # about its axis


def test_a_ring_held_beyond_its_joint_turns_the_joint_the_other_way_from_where_it_was_set() -> None:
    """Held by m2, m1's tilt turns m1's own body: sign −1. Set at 30°, a turn of the ring by +20° takes the
    joint to 10°, and the ring's own stops lie at the joint's limits seen from 30° the other way round."""
    from modcad.studio.handles import JointHandles

    pair = _pair("m2")
    state = np.array(pair.default_state, dtype=float)
    j = pair.joint_index["m1.tilt"]
    state[j] = math.radians(30)
    lower, upper = pair.tables.joint_limits[j]
    turned: list[float] = []
    handles = JointHandles(_Client(), lambda _joint, angle: turned.append(angle) or angle, lambda _joint: None)  # type: ignore[arg-type, func-returns-value]
    handles.show(pair, "m1", state)
    tilt = next(h for h in handles.handles if h.joint == "m1.tilt")
    assert tilt.sign == -1.0 and tilt.start == pytest.approx(math.radians(30))
    assert tilt.control.rotation_limits[0] == pytest.approx(sorted((-(lower - math.radians(30)), -(upper - math.radians(30)))))
    _drag(tilt.control, tilt.base, math.radians(20), "update")
    assert turned[-1] == pytest.approx(math.radians(10))
    # after its drag the ring stays (it goes on counting from where it was set), the others are set again
    first = {h.joint: h.control.name for h in handles.handles}
    handles.show(pair, "m1", state, keep="m1.tilt")
    again = {h.joint: h.control.name for h in handles.handles}
    assert again["m1.tilt"] == first["m1.tilt"] and all(again[j] != first[j] for j in again if j != "m1.tilt")
    assert next(h for h in handles.handles if h.joint == "m1.tilt") is tilt and not tilt.control.removed
    # set again (the pose changed otherwise): new rings under new names, from the joint's new angle
    handles.show(pair, "m1", state)
    assert next(h for h in handles.handles if h.joint == "m1.tilt").control.name != first["m1.tilt"] and tilt.control.removed
    # a late event of a removed ring turns nothing
    count = len(turned)
    _drag(tilt.control, tilt.base, math.radians(5), "update")
    assert len(turned) == count


# --- the verdict's marks in the 3D view ---------------------------------------------------------------
def test_the_support_and_centre_of_mass_marks_are_moved_and_recoloured_not_drawn_anew(tmp_path: Path) -> None:
    """A lone module: stable on its wheels (green marks), its front plate lifted 45° it rolls over (red). The
    marks are the same two scene nodes throughout, at the verdict's support polygon and centre of mass."""
    import viser

    from modcad.studio.scene import GREEN, RED, Scene

    with socket.socket() as probe:  # a port nothing else uses
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    server = viser.ViserServer(host="127.0.0.1", port=port, verbose=False)
    try:
        client = SimpleNamespace(scene=server.scene, camera=SimpleNamespace(), atomic=server.atomic)
        scene = Scene(client, lambda face: None)  # type: ignore[arg-type]
        session = Session(tmp_path / "workspace", "module")
        scene.draw(session.design, session.free_faces(), session.pose)
        standing = session.verdict()
        scene.show_verdict(standing)
        support, com = scene.support, scene.com
        polygon = standing.support.polygons[0]
        assert len(polygon) >= 3 and support.points.shape == (len(polygon), 2, 3)
        assert np.allclose(support.points[:, 0, :2], polygon, atol=1e-6)  # each side starts at a corner
        assert tuple(support.colors) == GREEN and tuple(com.color) == GREEN
        assert np.allclose(com.position[:2], standing.support.centre_of_mass[0, :2])
        session.set_joint("m1.tilt", math.radians(45))
        falling = session.verdict()
        assert not falling.stable
        scene.show_verdict(falling)
        assert scene.support is support and scene.com is com
        assert tuple(support.colors) == RED and tuple(com.color) == RED
        assert np.allclose(com.position[:2], falling.support.centre_of_mass[0, :2])
        assert not np.allclose(com.position[:2], standing.support.centre_of_mass[0, :2])
        edge = falling.support.polygons[0]  # rolled over onto an edge: two points, one segment between them
        assert edge.shape == (2, 2) and support.points.shape == (1, 2, 3)
        assert np.allclose(support.points[0, :, :2], edge, atol=1e-6)
        scene.draw(session.design, session.free_faces(), session.pose)  # drawn anew: the marks stay, and follow
        scene.show_verdict(standing)
        assert scene.support is support and tuple(support.colors) == GREEN
    finally:
        server.stop()
