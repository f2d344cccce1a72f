"""The design-file fields ``rest`` and ``offsets``, through loading.loads / load / dumps / save and compose.

Hand results used below (DESIGN.md section 2 and smores.yaml), p = 0.1 m:

- Lying on the ``right`` wheel: that face's outward normal is the body's +x. The smallest rotation taking +x to -z
  turns 90° about +y (x × (-z) = +y), i.e. Ry(90°): body x → world -z, body y → world y, body z → world +x.
  Every shape of a module lies within |x| ≤ p/2 (the wheel discs reach exactly x = ±0.05, the body cylinder and
  the plates only ±0.04), so the right face's plane is the lowest point and the centre sits p/2 = 0.05 m up.
  (Upright, on its wheels, the centre is a wheel radius up: 0.045 m.)
- chain3 (m1.front–m2.back, m2.front–m3.back, offsets 0, root m2): at zero angles m1, m2, m3 have one attitude
  and their centres are at y = -p, 0, +p in m2's frame. Ry(90°) keeps y, so lying on m2.right the chain still
  runs along world +y (m1 → m3), all three modules lie on their right wheels, centres at (0, -0.1 | 0 | 0.1, 0.05),
  the right faces' centres at z = 0, and the modules' "up" (+z) points along world +x.
- Lying on the ``left`` wheel: normal -x, axis (-x) × (-z) = -y, so Ry(-90°); centres again 0.05 m up.
- An offset α on a front-to-back connection: the front face frame has z = body +y and x = body +z, so Rz(α)
  about the face normal is Ry(α) in the parent's body, and the child = T(0, p, 0) · Ry(α) (same as the
  kinematics tests). (Rz(α) · Rx(π))⁻¹ = Rz(α) · Rx(π), so the joint looks the same from either side and naming
  either face of the connection gives the same result.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import modcad.loading as loading
from modcad import Configuration, compose
from modcad.errors import CompositionError, DesignFileError, OffsetError, UnknownFaceError, UnknownModuleError
from modcad.transforms import rot_y, translation

P = 0.1
DOWN = (0.0, 0.0, -1.0)
LIE_ON_RIGHT = rot_y(np.pi / 2)  # body x -> world -z, body z -> world +x
LIE_ON_LEFT = rot_y(-np.pi / 2)  # body x -> world +z, body z -> world -x


Poses = dict[str, np.ndarray]


def _ground(config: Configuration, state: np.ndarray | None = None) -> tuple[Poses, Poses]:
    """Module poses and face frames of one state, solved in the "ground" frame."""
    solution = config.kinematics.solve(np.atleast_2d(config.default_state if state is None else state), "ground")
    modules = {m: solution.module_poses[0, i] for i, m in enumerate(config.modules)}
    faces = {f: solution.face_poses[0, i] for i, f in enumerate(config.faces)}
    return modules, faces


def _lowest_z(config: Configuration) -> float:
    """The lowest point of every shape of the design in the ground frame (the ground contact)."""
    solution = config.kinematics.solve(np.atleast_2d(config.default_state), "ground")
    return float(config.kinematics.shapes.lowest_z(solution.module_poses, solution.local).min())


# --- 1. rest: <face> lies flat on the ground, facing down -------------------------------------------------------


def test_a_module_lies_on_its_right_wheel() -> None:
    wheel = loading.loads("modcad: 1\nname: wheel\nmodule: smores\nrest: wheel.right\n")
    assert wheel.rest == "wheel.right"
    modules, faces = _ground(wheel)
    np.testing.assert_allclose(modules["wheel"], translation((0, 0, P / 2)) @ LIE_ON_RIGHT, atol=1e-12)
    right = faces["wheel.right"]
    np.testing.assert_allclose(right[:3, 2], DOWN, atol=1e-12)
    np.testing.assert_allclose(right[:3, 3], (0, 0, 0), atol=1e-12)
    assert _lowest_z(wheel) == pytest.approx(0.0, abs=1e-12)
    # The other faces are above the ground: left on top (p up), front and back on their edges (p/2 up).
    assert faces["wheel.left"][2, 3] == pytest.approx(P, abs=1e-12)
    assert faces["wheel.front"][2, 3] == pytest.approx(P / 2, abs=1e-12)
    assert faces["wheel.back"][2, 3] == pytest.approx(P / 2, abs=1e-12)


def test_without_rest_the_module_stands_on_its_wheels() -> None:
    upright = loading.loads("modcad: 1\nname: wheel\nmodule: smores\n")
    assert upright.rest is None
    modules, faces = _ground(upright)
    np.testing.assert_allclose(modules["wheel"], translation((0, 0, 0.045)), atol=1e-12)
    np.testing.assert_allclose(faces["wheel.right"][:3, 2], (1, 0, 0), atol=1e-12)


def test_chain3_lies_on_m2_right_and_runs_along_y() -> None:
    chain = loading.loads("modcad: 1\nname: lying\nparts:\n  p: chain3\nrest: p.m2.right\n")
    assert chain.rest == "p.m2.right"
    np.testing.assert_allclose(chain.kinematics.placement_rotation, LIE_ON_RIGHT, atol=1e-12)
    modules, faces = _ground(chain)
    for name, y in (("p.m1", -P), ("p.m2", 0.0), ("p.m3", P)):
        np.testing.assert_allclose(modules[name], translation((0, y, P / 2)) @ LIE_ON_RIGHT, atol=1e-12)
        np.testing.assert_allclose(faces[f"{name}.right"][:3, 2], DOWN, atol=1e-12)
        np.testing.assert_allclose(faces[f"{name}.right"][:3, 3], (0, y, 0), atol=1e-12)
        np.testing.assert_allclose(modules[name][:3, 2], (1, 0, 0), atol=1e-12)  # the modules' up is world +x
    assert _lowest_z(chain) == pytest.approx(0.0, abs=1e-12)
    assert min(frame[2, 3] for frame in faces.values()) == pytest.approx(0.0, abs=1e-12)


def test_the_rest_face_stays_down_when_its_wheel_turns() -> None:
    chain = loading.loads("modcad: 1\nname: lying\nparts:\n  p: chain3\nrest: p.m2.right\n")
    modules, faces = _ground(chain, chain.state({"p.m2.right": 0.7, "p.m1.left": -1.1}))
    np.testing.assert_allclose(modules["p.m2"], translation((0, 0, P / 2)) @ LIE_ON_RIGHT, atol=1e-12)
    np.testing.assert_allclose(faces["p.m2.right"][:3, 2], DOWN, atol=1e-12)
    np.testing.assert_allclose(faces["p.m2.right"][:3, 3], (0, 0, 0), atol=1e-12)


def test_compose_takes_rest_too() -> None:
    chain3 = loading.load("chain3")
    lying = compose({"p": chain3}, [], name="lying", rest="p.m2.right")
    assert lying.rest == "p.m2.right" and chain3.rest is None
    modules, _ = _ground(lying)
    np.testing.assert_allclose(modules["p.m3"], translation((0, P, P / 2)) @ LIE_ON_RIGHT, atol=1e-12)


# --- 2. inheriting the first part's rest -----------------------------------------------------------------------

LYING3 = """modcad: 1
name: lying3
parts:
  m1: module
  m2: module
  m3: module
connections:
- [m1.front, m2.back, 0]
- [m2.front, m3.back, 0]
root: m2
rest: m2.right
"""

OUTER = "modcad: 1\nname: outer\nparts:\n  a: lying3.yaml\n  b: module\nconnections:\n- [a.m3.front, b.back, 0]\n"


def _outer(tmp_path: Path, extra: str = "") -> Configuration:
    (tmp_path / "lying3.yaml").write_text(LYING3)
    path = tmp_path / "outer.yaml"
    path.write_text(OUTER + extra)
    return loading.load(path)


def test_a_design_without_root_or_rest_inherits_the_first_parts_rest(tmp_path: Path) -> None:
    outer = _outer(tmp_path)
    assert outer.rest == "a.m2.right"
    assert outer.rest_face is None  # inherited, not its own
    modules, faces = _ground(outer)
    np.testing.assert_allclose(faces["a.m2.right"][:3, 2], DOWN, atol=1e-12)
    np.testing.assert_allclose(faces["a.m2.right"][:3, 3], (0, 0, 0), atol=1e-12)
    # b hangs off a.m3's front, one pitch further along +y, lying on its right wheel like the rest.
    np.testing.assert_allclose(modules["b"], translation((0, 2 * P, P / 2)) @ LIE_ON_RIGHT, atol=1e-12)
    # dumps writes only the design's own fields; loading the text again inherits the same rest.
    text = loading.dumps(outer)
    assert "rest:" not in text
    assert loading.loads(text, base=tmp_path).rest == "a.m2.right"


def test_a_design_with_its_own_root_does_not_inherit_the_rest(tmp_path: Path) -> None:
    outer = _outer(tmp_path, "root: a.m2\n")
    assert outer.rest is None
    modules, _ = _ground(outer)
    for name, y in (("a.m1", -P), ("a.m2", 0.0), ("a.m3", P), ("b", 2 * P)):
        np.testing.assert_allclose(modules[name], translation((0, y, 0.045)), atol=1e-12)  # upright on wheels


def test_a_design_with_its_own_rest_uses_it(tmp_path: Path) -> None:
    outer = _outer(tmp_path, "rest: b.left\n")
    assert outer.rest == "b.left"
    modules, faces = _ground(outer)
    np.testing.assert_allclose(faces["b.left"][:3, 2], DOWN, atol=1e-12)
    np.testing.assert_allclose(faces["b.left"][:3, 3], (0, 2 * P, 0), atol=1e-12)
    np.testing.assert_allclose(modules["a.m2"], translation((0, 0, P / 2)) @ LIE_ON_LEFT, atol=1e-12)


def test_only_the_first_part_is_inherited_from(tmp_path: Path) -> None:
    (tmp_path / "lying3.yaml").write_text(LYING3)
    text = "modcad: 1\nname: outer\nparts:\n  b: module\n  a: lying3.yaml\nconnections:\n- [b.front, a.m1.back, 0]\n"
    outer = loading.loads(text, base=tmp_path)
    assert outer.parts[1][1].rest == "m2.right"
    assert outer.rest is None


def test_a_module_parts_rest_is_renamed_to_the_instance(tmp_path: Path) -> None:
    (tmp_path / "wheel.yaml").write_text("modcad: 1\nname: wheel\nmodule: smores\nrest: wheel.right\n")
    text = "modcad: 1\nname: pair\nparts:\n  w: wheel.yaml\n  x: module\nconnections:\n- [w.front, x.back, 0]\n"
    pair = loading.loads(text, base=tmp_path)
    assert pair.rest == "w.right"
    modules, faces = _ground(pair)
    np.testing.assert_allclose(faces["w.right"][:3, 2], DOWN, atol=1e-12)
    np.testing.assert_allclose(modules["x"], translation((0, P, P / 2)) @ LIE_ON_RIGHT, atol=1e-12)


# --- 3. offsets turn a connection inside a part ----------------------------------------------------------------


@pytest.mark.parametrize(
    ("offsets", "degrees"),
    [
        ("", 0),
        ("offsets:\n  p.m2.front: 90\n", 90),
        ("offsets:\n  p.m3.back: 90\n", 90),  # either face of the connection
        ("offsets:\n  p.m2.front: 90deg\n", 90),
        ("offsets:\n  p.m2.front: 180\n", 180),
        ("offsets:\n  p.m2.front: 270\n", 270),
    ],
    ids=["none", "front-90", "back-90", "90deg", "180", "270"],
)
def test_an_offset_turns_m3_about_the_connection_normal(offsets: str, degrees: int) -> None:
    config = loading.loads("modcad: 1\nname: turned\nparts:\n  p: chain3\n" + offsets)
    poses = config.forward_kinematics(placement="root")
    m3_in_m2 = np.linalg.inv(poses["p.m2"]) @ poses["p.m3"]
    m1_in_m2 = np.linalg.inv(poses["p.m2"]) @ poses["p.m1"]
    np.testing.assert_allclose(m3_in_m2, translation((0, P, 0)) @ rot_y(np.deg2rad(degrees)), atol=1e-12)
    np.testing.assert_allclose(m1_in_m2, translation((0, -P, 0)), atol=1e-12)  # the other connection untouched
    assert [c.offset_deg for c in config.connections] == [0, degrees]


def test_offset_90_in_numbers() -> None:
    """Turned 90° about m2's +y: m3's up (+z) points along m2's +x and its axle (+x) along m2's -z."""
    plain = loading.loads("modcad: 1\nname: plain\nparts:\n  p: chain3\n").forward_kinematics(placement="root")
    turned = loading.loads("modcad: 1\nname: turned\nparts:\n  p: chain3\noffsets:\n  p.m2.front: 90\n")
    poses = turned.forward_kinematics(placement="root")
    np.testing.assert_allclose(plain["p.m3"][:3, :3], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(poses["p.m3"][:3, 0], (0, 0, -1), atol=1e-12)
    np.testing.assert_allclose(poses["p.m3"][:3, 1], (0, 1, 0), atol=1e-12)
    np.testing.assert_allclose(poses["p.m3"][:3, 2], (1, 0, 0), atol=1e-12)
    np.testing.assert_allclose(poses["p.m3"][:3, 3], (0, P, 0), atol=1e-12)


def test_compose_offsets_leave_the_part_alone() -> None:
    chain3 = loading.load("chain3")
    turned = compose({"p": chain3}, [], name="turned", offsets={"p.m2.front": 90})
    assert [str(c) for c in turned.connections] == ["p.m1.front : p.m2.back (0 deg)", "p.m2.front : p.m3.back (90 deg)"]
    assert [c.offset_deg for c in chain3.connections] == [0, 0]
    assert [c.offset_deg for c in loading.load("chain3").connections] == [0, 0]


CANONICAL = """modcad: 1
name: turned
parts:
  p: chain3
  w: module
connections:
- [p.m3.front, w.back, 0]
rest: p.m2.right
offsets:
  p.m2.front: 90
"""


def test_rest_and_offsets_round_trip() -> None:
    config = loading.loads(CANONICAL)
    assert config.rest_face == "p.m2.right" and dict(config.own_offsets) == {"p.m2.front": 90}
    assert loading.dumps(config) == CANONICAL
    written = CANONICAL.replace("p.m2.front: 90", "p.m2.front: 90deg").replace("w.back, 0]", "w.back, 0deg]")
    assert written != CANONICAL
    assert loading.dumps(loading.loads(written)) == CANONICAL
    composed = compose(
        {"p": loading.load("chain3"), "w": loading.load("module")},
        [("p.m3.front", "w.back", 0)],
        name="turned",
        rest="p.m2.right",
        offsets={"p.m2.front": 90},
    )
    assert loading.dumps(composed) == CANONICAL


def test_save_and_load_keep_rest_and_offsets(tmp_path: Path) -> None:
    config = loading.loads(CANONICAL)
    saved = loading.save(config, tmp_path / "turned.yaml")
    assert saved.read_text() == CANONICAL
    again = loading.load(saved)
    assert again.rest == "p.m2.right" and dict(again.own_offsets) == {"p.m2.front": 90}
    assert again.connections == config.connections


# --- 4. bad input ---------------------------------------------------------------------------------------------

HEAD = "modcad: 1\nname: bad\nparts:\n  p: chain3\n  w: module\nconnections:\n- [p.m3.front, w.back, 0]\n"  # 7 lines
JOINED = "p.m1.front, p.m2.back, p.m2.front, p.m3.back"  # the faces joined inside part p
NO_MODULE_OTHER = "'wheel' has no module 'other' (face 'other.right'); modules are wheel"


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        (
            HEAD + "rest: p.m2.top\n",
            "bad.yaml:8: rest: UnknownFaceError: module 'p.m2' has no face 'top'; faces are back, front, left, right",
        ),
        (
            HEAD + "rest: p.m9.right\n",
            "bad.yaml:8: rest: UnknownModuleError: 'bad' has no module 'p.m9' (face 'p.m9.right'); "
            "modules are p.m1, p.m2, p.m3, w",
        ),
        (
            "modcad: 1\nname: wheel\nmodule: smores\nrest: wheel.top\n",
            "bad.yaml:4: rest: UnknownFaceError: module 'wheel' has no face 'top'; faces are back, front, left, right",
        ),
        (
            "modcad: 1\nname: wheel\nmodule: smores\nrest: other.right\n",
            f"bad.yaml:4: rest: UnknownModuleError: {NO_MODULE_OTHER}",
        ),
        (
            HEAD + "offsets:\n  p.m1.left: 90\n",
            "bad.yaml:9: offsets.p.m1.left: UnknownFaceError: offsets: face 'p.m1.left' is not joined inside a part, "
            f"so it has no connection to turn; faces joined inside parts are {JOINED}",
        ),
        (  # joined, but by the design's own connection: its offset is written there
            HEAD + "offsets:\n  p.m3.front: 90\n",
            "bad.yaml:9: offsets.p.m3.front: UnknownFaceError: offsets: face 'p.m3.front' is not joined inside a part",
        ),
        (
            HEAD + "offsets:\n  p.m2.nose: 90\n",
            "bad.yaml:9: offsets.p.m2.nose: UnknownFaceError: module 'p.m2' has no face 'nose'; "
            "faces are back, front, left, right",
        ),
        (
            HEAD + "offsets:\n  p.m2.front: 45\n",
            "bad.yaml:9: offsets.p.m2.front: OffsetError: offsets: p.m2.front: offset 45 deg is not allowed; "
            "offsets are 0, 90, 180, 270",
        ),
        (
            HEAD + "offsets:\n  p.m2.front: 90\n  p.m3.back: 180\n",
            "bad.yaml:9: offsets.p.m2.front: OffsetError: offsets: connection p.m2.front : p.m3.back",
        ),
        (
            HEAD + "offsets:\n  p.m2.front: ninety\n",
            "bad.yaml:9: offsets.p.m2.front: expected an angle such as 45deg or 0.5rad, got 'ninety'",
        ),
        (HEAD + "rest: 5\n", "bad.yaml:8: rest: "),
        (HEAD + "offsets:\n- [p.m2.front, 90]\n", "bad.yaml:8: offsets: "),
        (HEAD + "offsets: p.m2.front\n", "bad.yaml:8: offsets: "),
    ],
    ids=[
        "rest-face",
        "rest-module",
        "module-rest-face",
        "module-rest-module",
        "offset-free-face",
        "offset-own-connection",
        "offset-unknown-face",
        "offset-45",
        "two-offsets",
        "offset-text",
        "rest-int",
        "offsets-list",
        "offsets-text",
    ],
)
def test_bad_rest_and_offsets_name_the_line_field_and_choices(body: str, expected: str) -> None:
    with pytest.raises(DesignFileError, match="^" + re.escape(expected)):
        loading.loads(body, origin="bad.yaml")


def test_two_offsets_for_one_connection_name_both_faces() -> None:
    with pytest.raises(DesignFileError, match=r"is given two offsets, by p\.m2\.front and by p\.m3\.back"):
        loading.loads(HEAD + "offsets:\n  p.m2.front: 90\n  p.m3.back: 90\n", origin="bad.yaml")
    with pytest.raises(DesignFileError, match=r"is given two offsets, by p\.m3\.back and by p\.m2\.front"):
        loading.loads(HEAD + "offsets:\n  p.m3.back: 180\n  p.m2.front: 90\n", origin="bad.yaml")


def test_compose_errors_name_the_field() -> None:
    parts = {"p": loading.load("chain3")}
    with pytest.raises(UnknownFaceError, match=r"module 'p\.m2' has no face 'top'; faces are back, front") as info:
        compose(parts, [], rest="p.m2.top")
    assert info.value.field == ("rest",)
    with pytest.raises(UnknownModuleError, match=r"has no module 'q\.m2' .*modules are p\.m1, p\.m2, p\.m3") as info:
        compose(parts, [], rest="q.m2.right")
    assert info.value.field == ("rest",)
    with pytest.raises(UnknownFaceError, match=r"face 'p\.m1\.left' is not joined inside a part") as info:
        compose(parts, [], offsets={"p.m1.left": 90})
    assert info.value.field == ("offsets", "p.m1.left")
    with pytest.raises(OffsetError, match=r"offset 100 deg is not allowed; offsets are 0, 90, 180, 270"):
        compose(parts, [], offsets={"p.m2.front": 100})


def test_a_rest_that_is_not_text_says_a_face_is_expected() -> None:
    with pytest.raises(DesignFileError, match=r"bad\.yaml:8: rest: .*face.*5"):
        loading.loads(HEAD + "rest: 5\n", origin="bad.yaml")


def test_offsets_that_are_a_list_say_a_mapping_of_faces_is_expected() -> None:
    with pytest.raises(DesignFileError, match=r"bad\.yaml:8: offsets: .*face"):
        loading.loads(HEAD + "offsets:\n- [p.m2.front, 90]\n", origin="bad.yaml")


def test_a_rest_that_names_a_module_asks_for_one_of_its_faces() -> None:
    with pytest.raises(DesignFileError, match=r"rest: .*'p\.m2'.*faces are back, front, left, right"):
        loading.loads(HEAD + "rest: p.m2\n", origin="bad.yaml")


def test_a_rest_face_that_is_joined_is_refused() -> None:
    with pytest.raises(DesignFileError, match=r"rest: .*p\.m2\.front.*joined.*free faces of p\.m2 are p\.m2\.left, p\.m2\.right"):
        loading.loads(HEAD + "rest: p.m2.front\n", origin="bad.yaml")


def test_offsets_in_the_single_module_design_are_refused() -> None:
    with pytest.raises(DesignFileError, match=r"single-module design: it takes no 'offsets'"):
        loading.loads("modcad: 1\nname: wheel\nmodule: smores\noffsets:\n  wheel.front: 90\n", origin="bad.yaml")


@pytest.mark.parametrize(
    "kwargs",
    [
        pytest.param(
            {"rest": 5},
            id="rest-int",
        ),
        pytest.param(
            {"offsets": ["p.m2.front"]},
            id="offsets-list",
        ),
        pytest.param(
            {"offsets": {"p.m2.front": "90"}},
            id="offset-text",
        ),
    ],
)
def test_compose_with_wrong_types_raises_a_composition_error(kwargs: dict[str, object]) -> None:
    field = next(iter(kwargs))
    with pytest.raises(CompositionError, match=field):
        compose({"p": loading.load("chain3")}, [], **kwargs)  # type: ignore[arg-type]


# --- 5. the command line -----------------------------------------------------------------------------------------


def test_verify_a_design_with_a_bad_rest_exits_2_with_one_line(tmp_path: Path) -> None:
    design = tmp_path / "bad.yaml"
    design.write_text("modcad: 1\nname: bad\nparts:\n  p: chain3\nrest: p.m2.top\n")
    command = [sys.executable, "-m", "modcad", "verify", str(design)]
    result = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    assert f"{design}:5: rest:" in lines[0]
    assert "module 'p.m2' has no face 'top'; faces are back, front, left, right" in lines[0]


def test_a_first_parts_rest_face_that_the_design_joins_is_not_inherited() -> None:
    grasper, module = loading.load("grasper"), loading.load("module")
    beside = compose({"g": grasper, "b": module}, [("g.palm.m2.left", "b.back", 0)])
    assert beside.rest == "g.palm.m2.right"  # free: the design lies on it as the grasper does
    under = compose({"g": grasper, "b": module}, [("g.palm.m2.right", "b.back", 0)])
    assert under.rest is None and under.root == "g.palm.m2"  # joined: it stands on its root instead
