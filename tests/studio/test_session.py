"""A studio session without a browser: building, posing, behaviors, files, and what is refused."""

from __future__ import annotations

import math
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import modcad.loading as loading
from modcad.configuration.connection import Connection
from modcad.errors import BehaviorError, ConnectorError, ModcadError
from modcad.studio import Session
from modcad.studio.panels.fix import fix_text
from modcad.studio.suggestion import Suggestion
from modcad.verify import verify as verify_design

EXAMPLES = Path(__file__).parents[2] / "examples"


@pytest.fixture
def session(tmp_path: Path) -> Session:
    return Session(tmp_path / "workspace", "grasper")


def test_a_lone_module_rolls_onto_its_front_plate_and_tilted_far_it_rolls_over(tmp_path: Path) -> None:
    session = Session(tmp_path / "workspace", "module")
    verdict = session.verdict()
    # On its wheels the module's centre of mass is ahead of the axle (the front plate's side), so it
    # rolls forward until the front plate's edge comes down: about 3 degrees (MuJoCo settles at 2.8).
    assert verdict.stable and verdict.rolled_deg == pytest.approx(2.93, abs=0.05)
    assert verdict.rolled_deg == pytest.approx(verify_design(loading.load("module")).summary["rolled_deg"], abs=1e-3)
    session.set_joint("m1.tilt", math.radians(45))  # the front plate lifted: nothing catches it
    verdict = session.verdict()
    assert not verdict.stable and bool(verdict.resting.rolled_over[0])


def test_a_module_on_the_grasper_moves_its_centre_of_mass_by_a_tenth(session: Session) -> None:
    verdict = session.verdict()
    # The grasper lies on its palm's wheels; its hooks lean its centre of mass toward the finger tips
    # (+x), so the nearest edge of the support is the wheels' rim behind the axles, 0.045 m from them.
    com_x = float(verdict.support.centre_of_mass[0, 0])
    assert verdict.stable and verdict.report.summary["stability_margin_m"] == pytest.approx(com_x + 0.045, abs=1e-6)
    part = session.attach("palm.m2.left", "module", "module.back", 0)  # on top of the palm, over the axle
    assert part == "module1" and session.design.module_count == 10
    verdict = session.verdict()
    # Ten modules of equal mass, the new one at x = 0: the centre of mass moves to 9/10 of its x.
    assert verdict.report.valid
    assert verdict.report.summary["stability_margin_m"] == pytest.approx(com_x * 9 / 10 + 0.045, abs=1e-6)


def test_undo_redo_and_a_failed_attach_changes_nothing(session: Session) -> None:
    session.attach("palm.m2.left", "grasper", "palm.m2.right", 90)
    with pytest.raises(ModcadError, match="face 'palm.m2.left' is used by two connections"):
        session.attach("palm.m2.left", "module", "module.left", 0)  # that face is taken now
    assert session.design.module_count == 18
    assert session.undo() and session.design.module_count == 9
    assert session.redo() and session.design.module_count == 18
    assert not session.redo()
    with pytest.raises(ModcadError, match="offset 45° is not one of 0, 90, 180, 270"):
        session.attach("palm.m2.left", "module", "module.left", 45)


def test_a_single_module_attaches_by_its_face(session: Session) -> None:
    session.attach("f1.m3.front", "module", "module.back", 90)
    assert session.design.module_count == 10
    assert ("f1.m3.front", "module1.back", 90.0) in session.draft.connections


def test_posing_into_a_collision_lists_the_modules(session: Session) -> None:
    session.set_joint("palm.m1.tilt", math.radians(45))  # leans finger f1 over the palm: its tip hits it
    assert session.verdict().colliding == {"f1.m3", "palm.m1", "palm.m2"}
    session.set_joint("palm.m1.tilt", math.radians(500))  # clamped to the joint's range
    assert session.pose[session.design.joint_index["palm.m1.tilt"]] == pytest.approx(math.pi / 2)


def test_rename_a_part_everywhere(session: Session) -> None:
    session.rename_part("f1", "thumb")
    assert "thumb.m1.tilt" in session.design.joint_index
    assert session.design.behaviors["open"] == (
        "parallel(set(thumb.m1.pan, -4deg, speed=30deg/s), set(f2.m1.pan, 4deg, speed=30deg/s))"
    )
    session.rename_part("palm", "base")
    assert session.design.rest == "base.m2.right" and session.design.root_module == "base.m2"
    with pytest.raises(ModcadError, match="a part is already named 'f2'"):
        session.rename_part("thumb", "f2")
    with pytest.raises(ModcadError, match="not a name"):
        session.rename_part("thumb", "9lives")


def test_behaviors_compose_and_bad_text_is_refused_in_place(session: Session) -> None:
    assert session.compose_behaviors("open_close", "series", ["open", "close"]) == "series(open, close)"
    run = session.run("open_close")
    assert [r.reason for r in run.records if r.joint] == ["reached"] * 4
    with pytest.raises(BehaviorError) as error:
        session.add_behavior("bad", "series(open,")
    assert error.value.line == 1 and error.value.column == 13
    assert "bad" not in session.design.behaviors


def test_save_and_open_inside_the_workspace_only(session: Session, tmp_path: Path) -> None:
    session.compose_behaviors("open_close", "series", ["open", "close"])
    session.set_joint("palm.m1.tilt", math.radians(10))
    path = session.save("mine")
    assert path == tmp_path / "workspace" / "mine.yaml" and "mine.yaml" in session.designs()
    saved = loading.load(path)
    assert saved.behaviors["open_close"] == "series(open, close)"
    assert saved.default_state[saved.joint_index["palm.m1.tilt"]] == pytest.approx(math.radians(10))
    with pytest.raises(ModcadError, match="already exists in the workspace; tick 'overwrite'"):
        session.save("mine")
    session.save("mine", overwrite=True)
    for name in ("../escape", "sub/dir", "/etc/passwd"):
        with pytest.raises(ModcadError, match="not a name"):
            session.save(name)
    for name in ("../outside.yaml", "/etc/hostname", "sub/notes.txt"):
        with pytest.raises(ModcadError, match="outside the library and the workspace"):
            session.open(name)
    with pytest.raises(ModcadError, match="unknown design 'notes.txt'"):
        session.open("notes.txt")
    assert not list((tmp_path / "workspace").glob(".*.tmp"))  # nothing half-written


def test_a_broken_file_is_reported_and_the_design_stays(session: Session, tmp_path: Path) -> None:
    (tmp_path / "workspace" / "broken.yaml").write_text("modcad: 1\nname: broken\nparts: [oops\n")
    with pytest.raises(ModcadError, match="broken.yaml"):
        session.open("broken.yaml")
    assert session.design.name == "grasper" and not session.undo_stack


def test_two_sessions_share_nothing(tmp_path: Path) -> None:
    first, second = Session(tmp_path, "grasper"), Session(tmp_path, "grasper")
    first.attach("palm.m2.right", "grasper", "palm.m2.right", 0)
    assert (first.design.module_count, second.design.module_count) == (18, 9)


def test_building_onto_the_face_a_design_lies_on_stands_it_on_its_root(session: Session) -> None:
    assert session.design.rest == "palm.m2.right"
    session.attach("palm.m2.right", "grasper", "palm.m2.left", 0)  # under the palm
    assert session.design.rest is None and session.design.root_module == "palm.m2"
    session.undo()
    assert session.design.rest == "palm.m2.right"


@pytest.mark.slow
def test_cli_studio_refuses_bad_options(tmp_path: Path) -> None:
    bad = subprocess.run(
        [sys.executable, "-m", "modcad", "studio", "--port", "0", "--workspace", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 2 and "--port must be between 1 and 65535" in bad.stderr and "Traceback" not in bad.stderr
    unknown = subprocess.run(
        [sys.executable, "-m", "modcad", "studio", "nope", "--port", "18123", "--workspace", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert unknown.returncode == 2 and "unknown design 'nope': designs are the library's (" in unknown.stderr


def _outside_part(workspace: Path) -> Path:
    """A design file beside the workspace, and a workspace design that names it as a part."""
    elsewhere = workspace.parent / "elsewhere"
    elsewhere.mkdir(exist_ok=True)
    (elsewhere / "x.yaml").write_text("modcad: 1\nname: x\nmodule: smores\n")
    away = workspace / "away.yaml"
    away.write_text(
        "modcad: 1\nname: away\nparts:\n  a: module\n  b: ../elsewhere/x.yaml\nconnections:\n- [a.front, b.back, 0]\n"
    )
    return elsewhere / "x.yaml"


def test_a_part_outside_the_workspace_is_refused_unread_and_the_design_stays(
    session: Session, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    workspace = tmp_path / "workspace"
    outside = _outside_part(workspace)
    read: list[Path] = []
    read_text = Path.read_text

    def recording(path: Path, *args: Any, **kwargs: Any) -> str:
        read.append(path.resolve())
        return read_text(path, *args, **kwargs)

    monkeypatch.setattr(Path, "read_text", recording)
    message = (
        "'away.yaml': part 'b' is '../elsewhere/x.yaml', which leads outside the library and the workspace; "
        f"the studio reads only library designs and files in {workspace}"
    )
    for refused in (
        lambda: session.open("away.yaml"),
        lambda: session.describe("away.yaml"),
        lambda: session.preview_image("away.yaml"),
        lambda: session.attach("palm.m2.left", "away.yaml", "a.back", 0),
    ):
        with pytest.raises(ModcadError) as error:
            refused()
        assert type(error.value) is ModcadError and str(error.value) == message
    assert outside not in read
    assert session.design.name == "grasper" and not session.undo_stack


def test_a_part_file_that_names_one_outside_is_refused_too(session: Session, tmp_path: Path) -> None:
    workspace = tmp_path / "workspace"
    _outside_part(workspace)
    (workspace / "parts").mkdir()
    (workspace / "parts" / "inner.yaml").write_text("modcad: 1\nname: inner\nparts:\n  only: ../../elsewhere/x.yaml\n")
    (workspace / "outer.yaml").write_text("modcad: 1\nname: outer\nparts:\n  p: parts/inner.yaml\n")
    with pytest.raises(ModcadError, match=r"^'outer.yaml': part 'only' \(in parts/inner.yaml\) is '../../elsewhere/x.yaml', "):
        session.open("outer.yaml")
    # Parts in the workspace (in a folder too) and in the library are read as before.
    (workspace / "parts" / "inner.yaml").write_text("modcad: 1\nname: inner\nparts:\n  only: module\n")
    session.open("outer.yaml")
    assert session.design.name == "outer" and session.design.modules == ("p.only",)


def test_a_lone_module_is_order_0_in_the_header_the_library_line_and_the_verdicts(tmp_path: Path) -> None:
    from modcad.studio.panels.verdicts import title_text, verdict_text

    session = Session(tmp_path / "workspace", "module")
    assert title_text(session) == "### module\n1 module, order 0"
    assert session.describe("module") == "module: 1 module, order 0, 5 behaviors"
    assert verdict_text(session.verdict(), session.size_text()).startswith("**module** · 1 module, order 0\n\n")
    session.rename_part("m1", "solo")  # still the module alone
    assert session.size_text() == "1 module, order 0"
    session.attach("solo.front", "module", "module.back", 0)
    assert session.size_text() == "2 modules, order 1" and session.describe("chain3").startswith("chain3: 3 modules, order 1")
    session.undo()
    assert title_text(session) == "### module\n1 module, order 0"
    grasper = Session(tmp_path / "workspace", "grasper")
    assert title_text(grasper) == "### grasper\n9 modules, order 2"
    assert grasper.describe("grasper") == "grasper: 9 modules, order 2, 4 behaviors"


def test_preview_and_timeline_pictures(session: Session, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    scratch = tmp_path / "scratch"  # this test's own temporary directory: other processes' files are not ours
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    preview = session.preview_image("module")
    assert preview.dtype == np.uint8 and preview.ndim == 3 and preview.shape[2] == 3
    assert preview.shape[:2] <= (240, 320) and (preview.shape[0] == 240 or preview.shape[1] == 320)  # fitted in 320 × 240
    assert session.preview_image("module") is preview  # drawn once while the file is unchanged
    assert not preview.flags.writeable
    timeline = session.timeline("open")[0]
    assert timeline.dtype == np.uint8 and timeline.shape[2] == 3 and timeline.shape[1] > timeline.shape[0]
    assert (timeline < 128).any() and (timeline == 255).any()  # drawn on white
    with pytest.raises(BehaviorError, match="'grasper' has no behavior 'nope'"):
        session.timeline("nope")
    assert tempfile.gettempdir() == str(scratch)
    assert not list(scratch.glob("modcad-studio-*"))  # nothing left behind


def test_simulate_records_the_links_for_playback(session: Session) -> None:
    from modcad.studio.playback import FPS

    simulated = session.simulate("open")
    assert simulated.behavior == "open" and simulated.result.report.valid and not simulated.result.events
    frames, modules, links = simulated.link_poses.shape[:3]
    assert (modules, links) == (9, 5) and simulated.duration == frames / FPS
    # MuJoCo's links where modcad's kinematics puts them, at the start and after the behavior.
    run = session.run("open")
    kinematic = session.design.kinematics.solve(np.stack([session.pose, run.sample(np.array([run.settled]))[0]])).link_poses
    assert np.abs(simulated.frame_at(0.0)[..., :3, 3] - kinematic[0, ..., :3, 3]).max() < 0.001
    assert np.abs(simulated.frame_at(1e6)[..., :3, 3] - kinematic[1, ..., :3, 3]).max() < 0.004
    assert np.array_equal(simulated.frame_at(1e6), simulated.link_poses[-1])
    with pytest.raises(BehaviorError, match="'grasper' has no behavior 'nope'"):
        session.simulate("nope")


def test_the_library_designs_a_walkbot_contains_found_once_per_structure(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import modcad.studio.session as session_module
    from modcad.embedding import contents_text, library_contents

    calls: list[str] = []

    def counted(design: Any) -> Any:
        calls.append(design.name)
        return library_contents(design)

    monkeypatch.setattr(session_module, "library_contents", counted)
    walkbot = Session(tmp_path / "workspace", "walkbot")
    # Its palms close into a ring of six modules joined front to back (a.palm m1 m2 m3, then b.palm's):
    # a chain3 is any three in a row of the ring (6) or a finger (4 of them, joined at a palm's left face,
    # which no chain3 uses); a puma is a module and a chain3 in a row, any four of the ring (6); a grasper
    # needs fingers at both ends of three in a row, which only the two palms have; the walkbot is itself.
    assert walkbot.contents_text() == "walkbot ×1, grasper ×2, puma ×6, chain3 ×10"
    assert walkbot.contents_text() == contents_text(library_contents(loading.load("walkbot")))
    assert [c.name for c in walkbot.contents()] == ["walkbot", "grasper", "puma", "chain3"]
    grasper = walkbot.contents()[1]
    assert sorted(e.modules["palm.m2"] for e in grasper.embeddings) == ["a.palm.m2", "b.palm.m2"]
    assert len(calls) == 1
    walkbot.set_joint("a.f1.m1.tilt", math.radians(20))  # a pose is no new structure
    walkbot.add_behavior("wave", "set(a.f1.m1.tilt, 30deg)")  # nor is a behavior
    assert walkbot.contents_text().startswith("walkbot ×1") and len(calls) == 1
    walkbot.rename_part("a", "left")  # the same designs, at other names
    assert walkbot.contents_text() == "walkbot ×1, grasper ×2, puma ×6, chain3 ×10" and len(calls) == 2
    assert "grasper_left_palm_m2_grasp" in walkbot.adoptable()
    walkbot.undo()
    walkbot.undo()
    assert "grasper_a_palm_m2_grasp" in walkbot.adoptable() and len(calls) == 2  # remembered


def test_a_lone_module_contains_no_library_design_and_three_in_a_row_are_a_chain3(tmp_path: Path) -> None:
    session = Session(tmp_path / "workspace", "module")
    assert session.contents() == () and session.contents_text() == "no library design" and session.adoptable() == {}
    session.attach("m1.front", "module", "module.back", 0)
    assert session.contents_text() == "no library design"  # chain3, the smallest, has three modules
    session.attach("module1.front", "module", "module.back", 0)  # m1, module1, module2 joined as chain3's are
    assert session.contents_text() == "chain3 ×1"
    # chain3's root is its middle module, here module1: the prefix of what it brings.
    assert list(session.adoptable()) == ["chain3_module1_drive", "chain3_module1_turn_left", "chain3_module1_turn_right"]


def test_adopt_a_grasper_behavior_into_the_walkbot_and_run_it(tmp_path: Path) -> None:
    session = Session(tmp_path / "workspace", "walkbot")
    own = list(session.design.behaviors)
    # grasp is series(open, close): it comes with the two it uses, in one undo step.
    added = session.adopt_behavior("grasper_a_palm_m2_grasp")
    assert added == ["grasper_a_palm_m2_close", "grasper_a_palm_m2_open", "grasper_a_palm_m2_grasp"]
    assert session.design.behaviors["grasper_a_palm_m2_grasp"] == "series(grasper_a_palm_m2_open, grasper_a_palm_m2_close)"
    assert set(added) <= set(session.behaviors()) and not set(added) & set(session.adoptable())
    # Grasper a sits in the walkbot as it is (every joint its own, turned by nothing), so the adopted grasp
    # moves the joints part a's own grasp moves, the same way.
    adopted, inherited = session.run("grasper_a_palm_m2_grasp"), session.run("a.grasp")
    assert adopted.settled == pytest.approx(inherited.settled)
    assert [(r.node, r.start, r.end) for r in adopted.records] == [(r.node, r.start, r.end) for r in inherited.records]
    assert np.array_equal(adopted.sample(adopted.settled), inherited.sample(inherited.settled))
    # Checked as any behavior: in the walkbot a's fingers are legs beside b's, so opening them (a pan of 4°,
    # f1 one way and f2 the other) swings each into its neighbour, as a.grasp does.
    report = session.behavior_report("grasper_a_palm_m2_grasp")
    assert not report.valid and {f.modules for f in report.by_check("collision")} == {
        ("a.f1.m2", "b.f2.m2"),
        ("a.f1.m3", "b.f2.m3"),
        ("a.f2.m2", "b.f1.m2"),
        ("a.f2.m3", "b.f1.m3"),
    }
    assert report.findings == session.behavior_report("a.grasp").findings
    assert session.undo() and list(session.design.behaviors) == own
    with pytest.raises(ModcadError) as error:
        session.adopt_behavior("grasper_c_palm_m2_grasp")
    assert type(error.value) is ModcadError
    assert str(error.value).startswith("no adoptable behavior 'grasper_c_palm_m2_grasp'; the adoptable behaviors are ")
    assert "grasper_b_palm_m2_grasp" in str(error.value)
    assert list(session.design.behaviors) == own


def test_adopt_all_of_the_grasper_s_library_designs_in_one_step(session: Session, tmp_path: Path) -> None:
    # A grasper is itself (4 behaviors) and three chain3 (palm, f1, f2: 3 behaviors each).
    assert session.contents_text() == "grasper ×1, chain3 ×3" and len(session.adoptable()) == 4 + 3 * 3
    added = session.adopt_all()
    assert len(added) == 13 and set(added) <= set(session.design.behaviors)
    assert session.adoptable() == {} and session.adopt_all() == []
    path = session.save("adopted")
    assert "chain3_f1_m2_drive" in loading.load(path).behaviors
    assert session.undo() and list(session.design.behaviors) == ["open", "close", "release", "grasp"]


def test_the_library_lists_the_module_types_labelled_as_such(tmp_path: Path) -> None:
    session = Session(tmp_path / "workspace", "module")
    designs = session.designs()
    assert designs[-4:] == ["ckbot", "hub", "smores", "smores_ep"] and "module" in designs  # after the library's
    assert session.label("ckbot") == "module type: ckbot — CKBot-style hinge module…"
    assert session.label("hub") == "module type: hub — Passive hub…"
    assert session.label("grasper") == "grasper"
    assert session.describe("ckbot").startswith(
        "module type: ckbot — CKBot-style hinge module: two halves of a 60 mm cube joined by one hinge"
    )
    assert session.describe("ckbot").endswith(
        " · 1 module, order 0 · joints: hinge · 0.16 kg · "
        "faces back, front, left, right: ckbot_plate (joins ckbot_plate, steel_face)"
    )
    assert session.free_faces("hub") == ["hub.left", "hub.right", "hub.front", "hub.back", "hub.top", "hub.bottom"]
    assert session.preview_image("ckbot").ndim == 3
    session.open("ckbot")  # a single module of the type, as a library module opens
    assert session.order == 0 and session.design.joints == ("m1.hinge",)


def _hub_with_a_ckbot_and_a_smores(tmp_path: Path) -> Session:
    session = Session(tmp_path / "workspace", "module")
    assert session.attach("m1.front", "hub", "hub.back", 0) == "hub1"  # a SMORES face holds to the hub's steel
    # The hub's faces that a CKBot plate joins are offered, with the offsets both allow.
    assert session.joinable_faces(None, "ckbot") == ["ckbot.back", "ckbot.front", "ckbot.left", "ckbot.right"]
    assert session.joinable_faces("hub1.front", "ckbot") == session.joinable_faces(None, "ckbot")
    assert session.join_offsets("hub1.front", "ckbot", "ckbot.back") == (0, 90, 180, 270)
    assert session.attach("hub1.front", "ckbot", "ckbot.back", 90) == "ckbot1"
    return session


def test_a_ckbot_joins_a_hub_but_never_a_smores_face_and_a_refusal_changes_nothing(tmp_path: Path) -> None:
    session = _hub_with_a_ckbot_and_a_smores(tmp_path)
    assert session.design.module_count == 3 and session.verdict().report.valid
    assert session.joinable_faces("m1.back", "ckbot") == []  # a SMORES face: no CKBot face is offered
    assert session.joinable_faces("ckbot1.front", "module") == []
    before, history = session.draft, list(session.undo_stack)
    message = (
        "face 'm1.back' (smores_face connector of smores) cannot join face 'ckbot2.front' (ckbot_plate connector "
        "of ckbot): smores_face joins smores_face, steel_face; ckbot_plate joins ckbot_plate, steel_face"
    )
    for refused in (
        lambda: session.join_offsets("m1.back", "ckbot", "ckbot.front"),
        lambda: session.attach("m1.back", "ckbot", "ckbot.front", 0),
    ):
        with pytest.raises(ConnectorError) as error:
            refused()
        assert str(error.value) == message
    with pytest.raises(
        ConnectorError, match=r"^face 'ckbot1.front' \(ckbot_plate connector of ckbot\) cannot join face 'module1.back' "
    ):
        session.attach("ckbot1.front", "module", "module.back", 0)
    assert session.draft is before and session.undo_stack == history and not session.redo_stack
    assert session.undo() and session.design.module_count == 2  # the history goes on as it was


def test_module_type_parts_are_saved_by_type_and_load_as_the_same_modules(tmp_path: Path) -> None:
    session = _hub_with_a_ckbot_and_a_smores(tmp_path)
    session.set_joint("ckbot1.hinge", math.radians(30))
    path = session.save("mixed")
    text = path.read_text()
    assert "  hub1: hub\n" in text and "  ckbot1: ckbot\n" in text and "  m1: module\n" in text
    saved = loading.load(path)
    types = {m: session.design.module_type_of(m).name for m in session.design.modules}
    assert types == {"m1": "smores", "hub1": "hub", "ckbot1": "ckbot"}
    assert {m: saved.module_type_of(m).name for m in saved.modules} == types
    assert saved.joints == session.design.joints
    assert saved.default_state[saved.joint_index["ckbot1.hinge"]] == pytest.approx(math.radians(30))
    assert np.allclose(
        saved.forward_kinematics(saved.default_state)["ckbot1"], session.design.forward_kinematics(session.pose)["ckbot1"]
    )
    session.open("mixed.yaml")
    assert [(name, part.name) for name, part in session.draft.parts] == [("m1", "module"), ("hub1", "hub"), ("ckbot1", "ckbot")]


# --- designs with rejoin:, and suggesting a fix --------------------------------------------------
FIXED_LEG = "b.f2.m1.back: joined to b.palm.m3.right → b.palm.m3.left"  # the one change that makes it stand


def _legs_up_walkbot(tmp_path: Path) -> Session:
    """A session on the walkbot whose left grasper has its fingers on the wrong wheels (a copy in its workspace)."""
    workspace = tmp_path / "workspace"
    workspace.mkdir()
    for name in ("walkbot_legs_up.yaml", "flipped_grasper.yaml"):
        shutil.copy(EXAMPLES / name, workspace / name)
    return Session(workspace, "walkbot_legs_up.yaml")


def _settled(session: Session, timeout_s: float = 300.0) -> Suggestion | None:
    """The suggestion once its search has ended (polled: how long it takes is no part of the test)."""
    deadline = time.monotonic() + timeout_s
    while (suggestion := session.suggestion()) is not None and suggestion.status == "running":
        assert time.monotonic() < deadline, f"the search for a fix did not end in {timeout_s:.0f} s: {suggestion}"
        time.sleep(0.1)
    return suggestion


def test_a_design_with_rejoin_opens_edits_undoes_and_saves_without_losing_it(tmp_path: Path) -> None:
    session = _legs_up_walkbot(tmp_path)
    text = (EXAMPLES / "walkbot_legs_up.yaml").read_text()
    (tmp_path / "workspace" / "rejoined.yaml").write_text(text + "rejoin:\n  b.palm.m3.right: b.palm.m3.left\n")
    session.open("rejoined.yaml")
    assert session.draft.rejoins == (("b.palm.m3.right", "b.palm.m3.left"),)
    assert Connection("b.palm.m3.left", "b.f2.m1.back", 0.0) in session.design.connections
    assert session.verdict().report.valid
    session.rename_part("b", "leg")
    assert session.design.own_rejoins == {"leg.palm.m3.right": "leg.palm.m3.left"}
    session.attach("a.palm.m2.left", "module", "module.back", 0)
    assert session.design.module_count == 19 and session.design.own_rejoins == {"leg.palm.m3.right": "leg.palm.m3.left"}
    assert session.undo() and session.undo() and session.design.own_rejoins == {"b.palm.m3.right": "b.palm.m3.left"}
    assert session.redo() and session.design.module_count == 18
    saved = loading.load(session.save("kept"))
    assert saved.own_rejoins == {"leg.palm.m3.right": "leg.palm.m3.left"} and verify_design(saved).valid
    session.open("kept.yaml")
    assert session.draft.rejoins == (("leg.palm.m3.right", "leg.palm.m3.left"),) and session.verdict().report.valid


def test_suggest_a_fix_in_the_background_apply_it_and_undo_it(tmp_path: Path) -> None:
    session = _legs_up_walkbot(tmp_path)
    assert session.suggestion() is None and not session.verdict().report.valid
    with pytest.raises(ModcadError, match="^there is no suggested fix to apply; ask for one first"):
        session.apply_suggestion()
    assert session.suggest_fix().status == "running"
    assert not session.verdict().report.valid  # the verdicts go on meanwhile
    with pytest.raises(ModcadError, match=r"^the fix is still being searched for \(\d+ variants checked\)"):
        session.apply_suggestion()
    suggestion = _settled(session)
    assert suggestion is not None and suggestion.status == "found"
    assert suggestion.changes == (FIXED_LEG,) and suggestion.margin_m is not None and suggestion.margin_m > 0
    assert fix_text(suggestion).endswith(f"variants checked):\n\n- {FIXED_LEG}")
    before = session.draft
    assert session.apply_suggestion() == [FIXED_LEG]
    verdict = session.verdict()
    assert verdict.report.valid and verdict.stable
    assert verdict.report.summary["stability_margin_m"] == pytest.approx(suggestion.margin_m, abs=1e-6)
    assert session.draft.rejoins == (("b.palm.m3.right", "b.palm.m3.left"),) and session.suggestion() is None
    assert session.undo() and session.draft is before and not session.verdict().report.valid
    assert session.redo() and session.verdict().report.valid


def test_an_edit_makes_a_suggestion_stale_and_it_is_refused(tmp_path: Path) -> None:
    session = _legs_up_walkbot(tmp_path)
    with pytest.raises(BehaviorError, match="has no behavior 'nope'"):
        session.suggest_fix("nope")
    assert session.suggestion() is None  # refused before a search starts
    session.suggest_fix()
    session.set_joint("a.palm.m2.tilt", math.radians(10))  # a change of the design while it runs
    suggestion = session.suggestion()
    assert suggestion is not None and suggestion.status == "stale"
    draft, undo_steps = session.draft, len(session.undo_stack)
    with pytest.raises(
        ModcadError,
        match="^the design has changed since the fix was suggested; ask for a fix of the design as it is now$",
    ):
        session.apply_suggestion()
    assert session.draft is draft and len(session.undo_stack) == undo_steps and not session.verdict().report.valid
    assert fix_text(session.suggestion()) == "*the design has changed since a fix was sought: suggest one again*"
    session.drop_suggestion()
    assert session.suggestion() is None
