"""Variants of a design (offsets, starting angles, rejoined faces), the design-file field they need
(``rejoin:``), and checking many of them in this process."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

import modcad
import modcad.loading as loading
from modcad.errors import DesignFileError, ModcadError
from modcad.explore.search import combinations, explore, joint_axis, offset_axis
from modcad.explore.variants import Change, check_variant, offset_change, vary

EXAMPLES = Path(__file__).parents[2] / "examples"


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def test_rejoin_moves_a_connection_inside_a_part_and_round_trips(tmp_path: Path) -> None:
    """The legs-up walkbot's second finger joined at its palm's left wheel, as the grasper has it."""
    text = (
        "modcad: 1\nname: mended\nparts:\n  w: " + str(EXAMPLES / "walkbot_legs_up.yaml") + "\n"
        "rejoin:\n  w.b.palm.m3.right: w.b.palm.m3.left\n"
    )
    mended = loading.load(_write(tmp_path / "mended.yaml", text))
    assert "w.b.palm.m3.left" in mended.used_faces and "w.b.palm.m3.right" in mended.free_faces
    assert mended.used_faces["w.b.palm.m3.left"].face_b == "w.b.f2.m1.back"
    assert "rejoin:\n  w.b.palm.m3.right: w.b.palm.m3.left\n" in loading.dumps(mended)
    assert modcad.verify(mended).valid  # three legs down: it stands


@pytest.mark.parametrize(
    ("rejoin", "message"),
    [
        ("w.b.palm.m3.left: w.b.palm.m3.right", "rejoin: face 'w.b.palm.m3.left' is not joined inside a part"),
        ("w.b.palm.m3.right: w.b.palm.m2.left", "rejoin: w.b.palm.m3.right moves to a face of the same module: one of"),
        ("w.b.palm.m3.right: w.b.palm.m3.front", "rejoin: face 'w.b.palm.m3.front' is already joined; free faces of w.b.palm.m3"),
        ("w.b.palm.m3.right: w.b.palm.m3.top", "module 'w.b.palm.m3' has no face 'top'; faces are back, front, left, right"),
    ],
)
def test_a_bad_rejoin_names_the_line_and_what_is_allowed(tmp_path: Path, rejoin: str, message: str) -> None:
    text = "modcad: 1\nname: bad\nparts:\n  w: " + str(EXAMPLES / "walkbot_legs_up.yaml") + f"\nrejoin:\n  {rejoin}\n"
    with pytest.raises(DesignFileError) as info:
        loading.load(_write(tmp_path / "bad.yaml", text))
    assert f"{tmp_path / 'bad.yaml'}:6: rejoin." in str(info.value) and message in str(info.value)


def test_vary_states_each_change_as_the_design_file_would() -> None:
    walkbot = modcad.load("walkbot")
    inner = offset_change(walkbot, "b.palm.m1.left", 180)  # a connection inside part b
    own = offset_change(walkbot, "b.palm.m1.back", 180)  # one of the walkbot's own (the ring), by its other face
    tilt = Change("joint", "a.f1.m1.tilt", 0.0, math.radians(10))
    varied = vary(walkbot, (inner, own, tilt))
    assert varied.own_offsets == {"b.palm.m1.left": 180.0}
    assert varied.own_state["a.f1.m1.tilt"] == pytest.approx(math.radians(10))
    ring = next(c for c in varied.own_connections if "b.palm.m1.back" in (c.face_a, c.face_b))
    assert ring.offset_deg == 180.0 and ring.face_a == "a.palm.m3.front"
    assert own.faces() == frozenset({"b.palm.m1.back", "a.palm.m3.front"})
    assert inner.text() == "b.palm.m1.left: offset 0° → 180°" and tilt.text() == "a.f1.m1.tilt: 0° → 10°"
    with pytest.raises(ModcadError, match="offset 45° is not allowed; offsets are 0, 90, 180, 270"):
        offset_change(walkbot, "b.palm.m1.left", 45)
    with pytest.raises(ModcadError, match="face 'b.palm.m2.left' is not joined to anything"):
        offset_change(walkbot, "b.palm.m2.left", 90)


def test_a_variant_that_cannot_be_built_is_a_row_with_its_error() -> None:
    walkbot = modcad.load("walkbot")
    outcome = check_variant(walkbot, (Change("offset", "b.palm.m1.left", 0.0, 45.0),))
    assert not outcome.valid and outcome.margin_m is None
    assert outcome.error is not None and outcome.error.startswith("OffsetError: ")


def test_joint_ranges_are_parsed_like_design_file_angles() -> None:
    walkbot = modcad.load("walkbot")
    axis = joint_axis(walkbot, "a.f1.m1.tilt=-30deg:30deg:15deg")
    current = walkbot.default_state[walkbot.joint_index["a.f1.m1.tilt"]]
    assert len(axis) == 5
    assert [None if c is None else round(math.degrees(float(c.after))) for c in axis] == [
        None if abs(v - math.degrees(current)) < 1e-9 else v for v in (-30, -15, 0, 15, 30)
    ]
    for bad, message in (
        ("a.f1.m1.tilt=-30deg:30deg", "expected JOINT=START:STOP:STEP"),
        ("a.f1.m1.tilt=-100deg:0deg:50deg", r"-100° is outside a.f1.m1.tilt's range \[-90°, 90°\]"),
        ("a.f1.m1.twist=0:1:0.5", "has no joint"),
    ):
        with pytest.raises(ModcadError, match=message):
            joint_axis(walkbot, bad)


def test_explore_checks_every_combination_and_ranks_the_valid_first() -> None:
    """Two hip offsets of the walkbot: 4 × 4 = 16 variants. The walkbot as built is valid; turning one hip
    by a quarter turn swings its leg's hip module out from its neighbour's side (their side-by-side join
    then cannot close), so it is invalid."""
    walkbot = modcad.load("walkbot")
    axes = [offset_axis(walkbot, "b.palm.m1.left"), offset_axis(walkbot, "b.palm.m3.left")]
    variants = combinations(axes)
    assert len(variants) == 16 and variants[0] == ()
    outcomes = explore(walkbot, variants)
    assert len(outcomes) == 16
    valid = [o for o in outcomes if o.valid]
    assert () in [o.changes for o in valid] and outcomes[: len(valid)] == valid  # valid ones first
    quarter = next(o for o in outcomes if [c.after for c in o.changes] == [90.0])
    assert not quarter.valid
    margins = [o.margin_m for o in valid]
    assert margins == sorted(margins, reverse=True)


def test_explore_where_the_legs_up_walkbots_fingers_join() -> None:
    """Each finger of b at its palm's right wheel or moved to the left one: 2 × 2 = 4 variants. Moving
    both gives the walkbot's four legs (margin 90 mm, as the walkbot's); moving one, three legs; the
    design as it is stands on two and tips."""
    from modcad.explore.search import face_axis

    legs_up = modcad.load(EXAMPLES / "walkbot_legs_up.yaml")
    axis = face_axis(legs_up, "b.palm.m1.right")
    assert [None if c is None else c.after for c in axis] == [None, "b.palm.m1.left"]
    outcomes = explore(legs_up, combinations([axis, face_axis(legs_up, "b.palm.m3.right")]))
    assert [len(o.changes) for o in outcomes] == [2, 1, 1, 0] and [o.valid for o in outcomes] == [True, True, True, False]
    assert outcomes[0].margin_m == pytest.approx(0.09, abs=1e-6)
    assert outcomes[0].to_json()["changes"] == {"b.palm.m1.right": "b.palm.m1.left", "b.palm.m3.right": "b.palm.m3.left"}


def test_two_changes_of_one_connection_and_offsets_of_a_rejoined_one() -> None:
    """The car's column joins its front-left wheel module at column.m3.left: moving that end to another
    face, then turning the same connection, changes one connection twice, as a design file would say
    it; on a design that already rejoins a part's connection, that connection's offset is still varied
    (it is written by the face the part has)."""
    car = modcad.load("car")
    turn = offset_change(car, "fl.right", 180)
    again = Change("offset", "column.m3.left", 180.0, 90.0, partner="fl.right")
    varied = vary(car, (turn, again))
    joined = [c for c in varied.own_connections if "fl.right" in (c.face_a, c.face_b)]
    assert len(joined) == 1 and joined[0].offset_deg == 90.0
    legs_up = modcad.load(EXAMPLES / "walkbot_legs_up.yaml")
    moved = vary(legs_up, (Change("face", "b.palm.m3.right", "b.palm.m3.right", "b.palm.m3.left", partner="b.f2.m1.back"),))
    turned = vary(moved, (offset_change(moved, "b.palm.m3.left", 90),))
    assert turned.own_rejoins == {"b.palm.m3.right": "b.palm.m3.left"} and turned.own_offsets == {"b.palm.m3.right": 90.0}
    assert turned.used_faces["b.palm.m3.left"].offset_deg == 90.0
    back = vary(turned, (Change("face", "b.palm.m3.left", "b.palm.m3.left", "b.palm.m3.right", partner="b.f2.m1.back"),))
    assert back.own_rejoins == {}  # moved back where the part has it


def test_a_face_a_rejoin_leaves_is_free_for_another() -> None:
    """Rejoining b's first finger from the right wheel to the left leaves the right wheel free: another
    connection inside b may now be rejoined there (its hook's... here: the second finger's own module)."""
    legs_up = modcad.load(EXAMPLES / "walkbot_legs_up.yaml")
    moved = vary(legs_up, (Change("face", "b.palm.m1.right", "b.palm.m1.right", "b.palm.m1.left", partner="b.f1.m1.back"),))
    assert "b.palm.m1.right" in moved.free_faces
    from modcad.explore.search import face_axis

    back = [c.after for c in face_axis(moved, "b.palm.m1.left") if c is not None]
    assert "b.palm.m1.right" in back
    assert (
        check_variant(moved, (next(c for c in face_axis(moved, "b.palm.m1.left") if c and c.after == "b.palm.m1.right"),)).error
        is None
    )
