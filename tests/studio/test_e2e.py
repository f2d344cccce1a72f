"""The studio in a real browser: Playwright driving Debian's Chromium against a studio on localhost.

Screenshots of the key states are written to ``test-output/studio/`` at the top of the project.
"""

from __future__ import annotations

import math
import re
import shutil
import socket
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from tests.studio.browser import CHROMIUM, CHROMIUM_ARGS

pytestmark = pytest.mark.slow  # a real browser: about 3 minutes in all

ROOT = Path(__file__).parents[2]
SHOTS = ROOT / "test-output" / "studio"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="module")
def studio(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[str, Path]]:
    from modcad.studio.app import serve

    workspace = tmp_path_factory.mktemp("workspace")
    (workspace / "broken.yaml").write_text("modcad: 1\nname: broken\nparts: [oops\n")
    (workspace / "away.yaml").write_text("modcad: 1\nname: away\nparts:\n  a: module\n  b: ../elsewhere/x.yaml\n")
    for name in ("walkbot_legs_up.yaml", "flipped_grasper.yaml", "walkbot_colliding_gait.yaml"):
        shutil.copy(ROOT / "examples" / name, workspace / name)
    port = _free_port()
    server = serve(workspace, "grasper", port=port)
    _SERVERS[f"http://127.0.0.1:{port}"] = server
    yield f"http://127.0.0.1:{port}", workspace
    server.stop()


_SERVERS: dict[str, object] = {}


def _server_tabs(url: str) -> dict[int, Any]:
    """The studio's tabs (one per connected page), to read a tab's camera and session."""
    return _SERVERS[url].tabs  # type: ignore[attr-defined, no-any-return]


@pytest.fixture(scope="module")
def browser() -> Iterator[object]:
    from playwright.sync_api import sync_playwright

    assert CHROMIUM.exists(), "Debian's chromium is needed: apt-get install chromium (.ci/run installs it)"
    SHOTS.mkdir(parents=True, exist_ok=True)
    with sync_playwright() as p:
        chromium = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        yield chromium
        chromium.close()


_OPEN_PAGES: list[Any] = []


@pytest.fixture(autouse=True)
def _close_pages() -> Iterator[None]:
    """Each test closes its tabs: a page left open goes on drawing its 3D view in software, and a
    few of them starve the machine."""
    yield
    while _OPEN_PAGES:
        _OPEN_PAGES.pop().close()


class Studio:
    """A studio tab, driven by the labels a person reads."""

    def __init__(self, browser: object, url: str) -> None:
        self.url = url
        self.before = set(_server_tabs(url)) if url in _SERVERS else set()  # the tabs open before this one
        self.page = browser.new_page(viewport={"width": 1400, "height": 900})  # type: ignore[attr-defined]
        _OPEN_PAGES.append(self.page)
        self.page.goto(url)
        self.wait_for("verdicts in")

    def text(self) -> str:
        return str(self.page.inner_text("body"))

    def wait_for(self, pattern: str, timeout: float = 30.0) -> str:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            body = self.text()
            if re.search(pattern, body):
                return body
            time.sleep(0.1)
        raise AssertionError(f"'{pattern}' did not appear; the page says:\n{self.text()[:3000]}")

    def tab(self, name: str) -> None:
        self.page.get_by_role("tab", name=name).click()

    def choose(self, label: str, option: str) -> None:
        self.page.get_by_label(label, exact=True).click()
        self.page.get_by_role("option", name=option, exact=True).click()
        time.sleep(0.3)

    def click(self, button: str) -> None:
        self.page.get_by_role("button", name=button, exact=True).click()

    def _field(self, label: str, kind: str) -> object:
        """The input beside a label (viser lays each out in one row)."""
        row = f'//*[normalize-space(text())="{label}"]/ancestor::div[contains(@class, "mantine-Flex-root")][1]'
        return self.page.locator(f"xpath={row}//{kind}").first

    def fill(self, label: str, value: str) -> None:
        field = self._field(label, "*[self::input or self::textarea]")
        field.fill(value)  # type: ignore[attr-defined]
        field.press("Tab")  # type: ignore[attr-defined]
        time.sleep(0.3)

    def number(self, label: str, value: float) -> None:
        field = self._field(label, 'input[contains(@class, "NumberInput")]')
        field.fill(str(value))  # type: ignore[attr-defined]
        field.press("Enter")  # type: ignore[attr-defined]

    def shot(self, name: str) -> None:
        self.page.screenshot(path=str(SHOTS / f"{name}.png"))


def test_a_module_on_the_grasper_then_a_lone_module_that_rolls_over(browser: object, studio: tuple[str, Path]) -> None:
    tab = Studio(browser, studio[0])
    assert "grasper" in tab.wait_for("stable: margin 91.8 mm")
    tab.choose("This face", "palm.m2.left")
    tab.choose("Design", "module")
    tab.choose("Its face", "module.back")
    tab.click("Attach")
    body = tab.wait_for("· 10 modules")  # the verdicts' own first line: they are in
    assert "stable: margin 87.1 mm" in body and "no collisions" in body  # the session test works it out
    tab.shot("1-module-on-the-grasper-stable")
    tab.choose("Design", "module")
    tab.click("Open")
    tab.wait_for("stable after rolling 2.9° on its wheels: margin 10.7 mm")
    # A lone module is order 0 in the header, in the verdicts' first line and in the chosen design's line
    # (the lists below the verdicts are refilled after them).
    body = tab.wait_for("1 module, order 0(.|\n)*1 module, order 0(.|\n)*1 module, order 0")
    assert body.count("1 module, order 0") == 3 and "1 modules" not in body and "order 1" not in body
    tab.tab("Pose")
    tab.choose("Joint", "m1.tilt")
    tab.number("Angle (deg)", 45)
    tab.wait_for("UNSTABLE: it rolls over on its wheels")
    tab.shot("2-module-tilted-rolls-over")


def test_pose_a_joint_until_two_modules_collide(browser: object, studio: tuple[str, Path]) -> None:
    tab = Studio(browser, studio[0])
    tab.tab("Pose")
    tab.choose("Joint", "palm.m1.tilt")
    tab.number("Angle (deg)", 45)
    body = tab.wait_for("COLLISION: palm.m1 and f1.m3")
    assert "stable: margin 85.0 mm" in body and "UNSTABLE" not in body  # leaning in, it still stands
    tab.shot("3-posed-into-a-collision")
    tab.number("Angle (deg)", 0)
    tab.wait_for("no collisions")


def test_compose_play_save_and_find_it_again(browser: object, studio: tuple[str, Path]) -> None:
    url, workspace = studio
    tab = Studio(browser, url)
    tab.tab("Behaviors")
    tab.choose("First", "open")
    tab.choose("Second", "close")
    tab.fill("New behavior", "open_close")
    tab.click("Series")
    tab.wait_for(r"added open_close: series\(open, close\)")
    tab.click("Play")
    time.sleep(1.5)
    tab.shot("4-playing-a-composed-behavior")
    tab.click("Check behavior")
    tab.wait_for("open_close: valid")
    tab.click("Simulate")  # MuJoCo runs in a background thread; the page stays live meanwhile
    tab.tab("Pose")
    tab.tab("Behaviors")
    tab.wait_for("simulated open_close: valid", timeout=90)
    tab.shot("4b-simulated-and-playing-back")
    tab.tab("Build")
    tab.fill("Save as", "my_grasper")
    tab.click("Save to workspace")
    tab.wait_for("saved my_grasper.yaml")
    assert "open_close: series(open, close)" in (workspace / "my_grasper.yaml").read_text()
    tab.page.reload()
    tab.wait_for("verdicts in")
    tab.choose("Design", "my_grasper.yaml")
    tab.click("Open")
    tab.wait_for("### my_grasper|my_grasper")
    tab.tab("Behaviors")
    tab.page.get_by_label("Behavior", exact=True).click()
    option = tab.page.get_by_role("option", name="open_close", exact=True)
    option.first.wait_for(timeout=10_000)  # the list opens after a frame of the page, later on a busy machine
    assert option.count() == 1
    tab.shot("5-saved-behavior-found-after-reload")


def test_a_bad_design_file_shows_an_error_and_breaks_nothing(browser: object, studio: tuple[str, Path]) -> None:
    tab = Studio(browser, studio[0])
    tab.choose("Design", "broken.yaml")
    body = tab.wait_for("error:")
    assert "broken.yaml" in body
    tab.click("Open")
    body = tab.wait_for("error:.*broken.yaml")
    assert "9 modules, order 2" in body  # the grasper is still the design
    tab.shot("6-bad-file-reported")
    tab.choose("Design", "away.yaml")
    tab.click("Open")
    body = tab.wait_for("error:.*'away.yaml': part 'b' is '../elsewhere/x.yaml', which leads outside the library")
    assert "9 modules, order 2" in body
    tab.choose("Design", "grasper")
    tab.choose("This face", "palm.m2.left")
    tab.choose("Its face", "palm.m2.right")
    tab.choose("Offset", "90°")
    tab.click("Attach")
    tab.wait_for("· 18 modules")  # and the studio goes on working


def test_two_tabs_are_two_sessions(browser: object, studio: tuple[str, Path]) -> None:
    first, second = Studio(browser, studio[0]), Studio(browser, studio[0])
    first.choose("This face", "palm.m2.left")
    first.choose("Its face", "palm.m2.right")
    first.click("Attach")
    first.wait_for("· 18 modules")
    time.sleep(0.5)
    assert "9 modules, order 2" in second.text() and "18 modules" not in second.text()
    second.shot("7-second-tab-untouched")


def test_click_a_face_in_the_3d_view_to_attach_there(browser: object, studio: tuple[str, Path]) -> None:
    """Project a face's marker through the tab's camera to the page, click it, and attach there."""
    tab = Studio(browser, studio[0])
    session_tab = _server_tab(tab)
    ours = _design_dots(session_tab)
    face = _facing_dot(session_tab, ours)  # a free face in front of the rest in this view
    u, v = _on_screen(tab, session_tab, ours[face])
    # The page picks in its own copy of the scene, which software WebGL fills a frame at a time on a
    # busy machine: click again while the face is not chosen yet (at most three times).
    for _ in range(3):
        tab.page.mouse.click(u, v)
        deadline = time.monotonic() + 5
        while session_tab.chosen_face != face and time.monotonic() < deadline:
            time.sleep(0.1)
        if session_tab.chosen_face == face:
            break
    deadline = time.monotonic() + 30  # the page redraws at a few frames a second when the machine is busy
    while tab.page.get_by_label("This face", exact=True).input_value() != face and time.monotonic() < deadline:
        time.sleep(0.1)
    assert session_tab.chosen_face == face
    assert tab.page.get_by_label("This face", exact=True).input_value() == face
    tab.shot("8-face-clicked")
    tab.choose("Its face", "palm.m2.right")
    tab.click("Attach")
    tab.wait_for("· 18 modules")
    assert (face, "grasper1.palm.m2.right", 0.0) in session_tab.session.draft.connections


def test_module_types_in_the_library_attach_only_where_their_connectors_join(browser: object, studio: tuple[str, Path]) -> None:
    tab = Studio(browser, studio[0])
    tab.choose("This face", "palm.m2.left")  # a SMORES face
    tab.choose("Design", "module type: ckbot — CKBot-style hinge module…")
    body = tab.wait_for("module type: ckbot — CKBot-style hinge module: two halves")
    assert tab.page.get_by_label("Its face", exact=True).input_value() == "(no free face joins this face)"
    tab.click("Attach")
    body = tab.wait_for(r"error:.*face 'palm.m2.left' \(smores_face connector of smores\) cannot join face 'ckbot1.back'")
    assert "9 modules, order 2" in body and "Traceback" not in body  # the grasper as it was
    tab.choose("Design", "module type: hub — Passive hub…")
    tab.choose("Its face", "hub.back")
    tab.click("Attach")
    tab.wait_for("· 10 modules")
    tab.choose("This face", "hub1.front")
    tab.choose("Design", "module type: ckbot — CKBot-style hinge module…")
    tab.choose("Its face", "ckbot.back")
    tab.choose("Offset", "90°")
    tab.click("Attach")
    tab.wait_for("attached ckbot as part 'ckbot1'")
    tab.wait_for("· 11 modules")
    tab.shot("9-ckbot-on-a-hub-on-the-grasper")


def test_suggest_a_fix_for_the_legs_up_walkbot_apply_it_and_undo_it(browser: object, studio: tuple[str, Path]) -> None:
    tab = Studio(browser, studio[0])
    tab.choose("Design", "walkbot_legs_up.yaml")
    tab.click("Open")
    body = tab.wait_for("walkbot_legs_up · 18 modules")
    assert "UNSTABLE: the centre of mass is 10.0 mm outside the support" in body
    tab.click("Suggest a fix")  # the repair runs in the background; the page says how far it has got
    tab.wait_for("searching for a fix…|suggested fix")
    body = tab.wait_for("suggested fix", timeout=180)
    assert "b.f2.m1.back: joined to b.palm.m3.right → b.palm.m3.left" in body and "stability margin 55.4 mm" in body
    tab.shot("10-suggested-fix")
    tab.click("Apply")
    body = tab.wait_for("applied: b.f2.m1.back")
    body = tab.wait_for("stable: margin 55.4 mm")
    assert "UNSTABLE" not in body and "Suggest a fix" not in body and "suggested fix" not in body
    tab.shot("11-fix-applied")
    tab.click("Undo")
    tab.wait_for("UNSTABLE: the centre of mass is 10.0 mm outside the support")
    tab.wait_for("Suggest a fix")


# --- the studio as a CAD tool: handles, gallery, attaching by clicking, the scrubber, the keyboard ---------
def _server_tab(tab: Studio) -> Any:
    """The server's side of ``tab`` (the page shows its verdicts a little before the server lists it)."""
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        new = [t for client_id, t in _server_tabs(tab.url).items() if client_id not in tab.before]
        if new:
            return max(new, key=lambda t: t.client.client_id)
        time.sleep(0.1)
    raise AssertionError("the server has no tab for this page")


def _on_screen(tab: Studio, session_tab: Any, point: Any) -> tuple[float, float]:
    """Where a point of the world is on the page, through the tab's camera."""
    _camera_settled(session_tab)
    ((u, v),) = _project(tab, session_tab, [point])
    return float(u), float(v)


def _camera_settled(session_tab: Any) -> None:
    """Wait until the camera the server knows is the page's, and the page has drawn a frame from it."""
    import numpy as np
    from scipy.spatial.transform import Rotation

    camera = session_tab.client.camera
    # The server moves the camera (a design opened is framed) and the page reports its camera back: wait
    # until the camera the server knows looks at its target (its rotation is the page's, after the move).
    framed = session_tab.scene.framed
    deadline = time.monotonic() + 15
    while True:
        w, x, y, z = camera.wxyz
        rotation = Rotation.from_quat([x, y, z, w]).as_matrix()
        towards = np.asarray(camera.look_at) - np.asarray(camera.position)
        looks = rotation[:, 2] @ towards / np.linalg.norm(towards) > math.cos(math.radians(1.0))
        there = framed is None or np.linalg.norm(np.asarray(camera.position) - framed[1]) < 1e-3
        if (looks and there) or time.monotonic() > deadline:
            break
        time.sleep(0.1)
    time.sleep(0.3)  # and the page has drawn a frame from there


def _project(tab: Studio, session_tab: Any, points: Any) -> Any:
    """Where points of the world (N, 3) are on the page (N, 2), through the camera the server knows now."""
    import numpy as np
    from scipy.spatial.transform import Rotation

    camera = session_tab.client.camera
    w, x, y, z = camera.wxyz
    rotation = Rotation.from_quat([x, y, z, w]).as_matrix()
    local = (np.asarray(points, dtype=float) - np.asarray(camera.position)) @ rotation  # the camera looks along +z
    focal = 0.5 * camera.image_height / math.tan(camera.fov / 2)
    size = tab.page.viewport_size
    u = (camera.image_width / 2 + focal * local[:, 0] / local[:, 2]) * size["width"] / camera.image_width
    v = (camera.image_height / 2 + focal * local[:, 1] / local[:, 2]) * size["height"] / camera.image_height
    return np.stack([u, v], axis=1)


def _click_until(tab: Studio, u: float, v: float, done: Any, tries: int = 3) -> None:
    """Click a point of the 3D view until ``done()`` (the page picks in a copy of the scene that software
    WebGL fills a frame at a time)."""
    for _ in range(tries):
        tab.page.mouse.click(u, v)
        deadline = time.monotonic() + 5
        while not done() and time.monotonic() < deadline:
            time.sleep(0.1)
        if done():
            return
    raise AssertionError("the click changed nothing")


def _facing_dot(session_tab: Any, dots: dict[str, Any]) -> str:
    """Of some face dots (face -> world position), the one nearest the camera: in front of the rest."""
    import numpy as np

    camera = np.asarray(session_tab.client.camera.position)
    return min(dots, key=lambda f: float(np.linalg.norm(np.asarray(dots[f]) - camera)))


def _design_dots(session_tab: Any) -> dict[str, Any]:
    """The design's free-face dots, where they are drawn."""
    import numpy as np

    from modcad.studio.scene import dots

    s = session_tab.session
    free = s.free_faces()
    return dict(zip(free, dots(s.design, s.design.kinematics.solve(np.atleast_2d(s.pose)).face_poses[0], free), strict=True))


def _select_module(tab: Studio, session_tab: Any, module: str) -> None:
    import numpy as np

    design = session_tab.session.design
    centre = design.kinematics.solve(np.atleast_2d(session_tab.session.pose)).module_poses[0, design.module_index[module], :3, 3]
    for _ in range(2):  # where the module is on the page, again after a miss (the camera may have moved since)
        try:
            _click_until(tab, *_on_screen(tab, session_tab, centre), lambda: session_tab.handles.module == module)
            return
        except AssertionError:
            pass
    _click_until(tab, *_on_screen(tab, session_tab, centre), lambda: session_tab.handles.module == module)


def _ring_on_screen(tab: Studio, session_tab: Any, joint: str) -> tuple[float, float, float]:
    """A pixel of ``joint``'s ring where no other ring of its module is near (all of a module's rings
    are drawn in one colour, viser's x axis, pink-red, and they cross): the point of its arc farthest on
    the page from the other arcs, then the ring-coloured pixel nearest it in a screenshot. Returns the
    pixel and the turn along the arc (radians) it is at."""
    import io

    import numpy as np
    from PIL import Image

    turns = np.radians(np.arange(10.0, 81.0, 2.5))  # not the arc's ends
    everywhere = np.radians(np.arange(0.0, 90.1, 2.5))
    deadline = time.monotonic() + 10  # the page draws new rings (and ends a camera move) a few frames later
    while True:
        _camera_settled(session_tab)
        others = [h.joint for h in session_tab.handles.handles if h.joint != joint]
        ours = _project(tab, session_tab, session_tab.handles.arc(joint, turns)[0])
        theirs = np.concatenate([_project(tab, session_tab, session_tab.handles.arc(o, everywhere)[0]) for o in others])
        clearance = np.min(np.hypot(*(ours[:, None, :] - theirs[None, :, :]).transpose(2, 0, 1)), axis=1)
        at = int(np.argmax(clearance))
        u, v = ours[at]
        shot = np.asarray(Image.open(io.BytesIO(tab.page.screenshot())).convert("RGB")).astype(int)
        red, green, blue = shot[..., 0], shot[..., 1], shot[..., 2]
        ys, xs = np.nonzero((red > 180) & (green < 110) & (blue > 50) & (blue < 170))
        best = int(np.argmin(np.hypot(xs - u, ys - v))) if len(xs) else -1
        if (best >= 0 and math.hypot(xs[best] - u, ys[best] - v) < 8) or time.monotonic() > deadline:
            break
        time.sleep(0.3)
    assert len(xs), "no ring on the page"
    assert math.hypot(xs[best] - u, ys[best] - v) < 8, "the ring is not where its joint is"
    assert clearance[at] > 12, f"every point of the ring lies within {clearance[at]:.0f} px of another ring"
    return float(xs[best]), float(ys[best]), float(turns[at])


def test_drag_a_joint_handle_and_the_verdict_follows(browser: object, studio: tuple[str, Path]) -> None:
    """Click a finger's middle module, drag its tilt ring: the finger straightens, the palm's pans overload."""
    tab = Studio(browser, studio[0])
    time.sleep(1.0)
    session_tab = _server_tab(tab)
    assert "stable: margin 91.8 mm" in tab.text() and "must hold" not in tab.text()
    _select_module(tab, session_tab, "f1.m2")
    assert [h.joint for h in session_tab.handles.handles] == ["f1.m2.left", "f1.m2.right", "f1.m2.pan", "f1.m2.tilt"]
    tab.wait_for("selected f1.m2 \\(part 'f1'\\): drag a ring")
    joint = session_tab.session.design.joint_index["f1.m2.tilt"]
    assert session_tab.session.pose[joint] == pytest.approx(math.pi / 2)
    u, v, turn = _ring_on_screen(tab, session_tab, "f1.m2.tilt")
    (point,), (tangent,) = session_tab.handles.arc("f1.m2.tilt", [turn])
    (a, b), (c, d) = _project(tab, session_tab, [point, point - 0.03 * tangent])
    step = (c - a, d - b)
    size = math.hypot(*step)
    tab.page.mouse.move(u, v)
    time.sleep(1.0)  # the page finds the ring under the pointer at its next frame (100-250 ms without a GPU)
    tab.page.mouse.down()
    for k in range(1, 13):  # along the ring, away from the tilt's +90° limit, 6 px a step
        tab.page.mouse.move(u + 6 * k * step[0] / size, v + 6 * k * step[1] / size)
        time.sleep(0.15)
    tab.shot("12-dragging-a-joint-handle")
    tab.page.mouse.up()
    body = tab.wait_for("joint palm.m1.pan must hold")  # the straightened finger overloads the palm
    deadline = time.monotonic() + 10
    while session_tab.handles.dragging is not None and time.monotonic() < deadline:  # the drag's end handled
        time.sleep(0.1)
    with session_tab.lock:  # the drag's last events are handled under the tab's lock
        angle = math.degrees(session_tab.session.pose[joint])
        label = session_tab.handles.angles()["f1.m2.tilt"]
    assert -90.0 <= angle < 60.0  # turned from +90°, and never past the joint's limits
    assert label == f"tilt {round(angle) + 0}°"
    assert "margin 91.8 mm" not in body
    tab.tab("Pose")
    assert tab.page.get_by_label("Joint", exact=True).input_value() == "f1.m2.tilt"
    tab.shot("13-joint-dragged-verdict-follows")


def test_choose_a_design_by_its_thumbnail(browser: object, studio: tuple[str, Path]) -> None:
    tab = Studio(browser, studio[0])
    session_tab = _server_tab(tab)
    tab.tab("Gallery")
    card = tab.wait_for("walkbot_legs_up.yaml")
    assert "18 modules, order 3, smores" in tab.wait_for("18 modules, order 3, smores")
    assert "29 modules" in card or "29 modules" in tab.wait_for("29 modules")  # the centaur's card
    # every library card gets its picture (drawn, or read from the cache)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and any(
        c[0].image.shape[0] <= 30 and "does not load" not in c[1].content for c in session_tab.gallery.cards.values()
    ):
        time.sleep(0.5)
    assert all(c[0].image.shape[0] > 30 for c in session_tab.gallery.cards.values() if "does not load" not in c[1].content)
    assert "does not load" in session_tab.gallery.cards["broken.yaml"][1].content
    button = tab.page.get_by_role("button", name="Choose walkbot", exact=True)
    button.scroll_into_view_if_needed()
    button.hover()
    tab.wait_for("Two graspers make a four-legged walker")  # its description, on hover
    tab.shot("14-gallery")
    button.click()
    tab.wait_for("chose walkbot")
    tab.tab("Build")
    assert tab.page.get_by_label("Design", exact=True).input_value() == "walkbot"
    assert "a.palm.m2.right" in session_tab.scene.part_faces  # drawn beside the design, with its free faces


def test_attach_by_two_clicks_with_a_ghost_and_an_offset_from_the_keyboard(browser: object, studio: tuple[str, Path]) -> None:
    tab = Studio(browser, studio[0])
    session_tab = _server_tab(tab)
    session = session_tab.session
    tab.tab("Gallery")
    tab.page.get_by_role("button", name="Choose module", exact=True).click()
    tab.wait_for("chose module")
    ours = _design_dots(session_tab)
    face = _facing_dot(session_tab, ours)  # a free face in front, as a person would click
    _click_until(tab, *_on_screen(tab, session_tab, ours[face]), lambda: session_tab.chosen_face == face)
    deadline = time.monotonic() + 10
    while not session_tab.scene.part_faces and time.monotonic() < deadline:
        time.sleep(0.1)
    theirs = dict(session_tab.scene.part_faces)
    other = _facing_dot(session_tab, theirs)  # the module's faces all join a SMORES face
    _click_until(tab, *_on_screen(tab, session_tab, theirs[other]), lambda: session_tab.build.picked)
    tab.wait_for(f"{face} ← {other}")
    assert session_tab.scene.ghost is not None and session.design.module_count == 9  # a ghost, nothing attached yet
    tab.page.mouse.move(5, 450)  # off the panel, so the keys go to the page
    tab.page.keyboard.press("ArrowRight")
    deadline = time.monotonic() + 10
    while session_tab.build.offset.value != "90°" and time.monotonic() < deadline:
        time.sleep(0.1)
    assert session_tab.build.offset.value == "90°"
    tab.shot("15-ghost-before-attach")
    tab.tab("Build")
    tab.click("Attach")
    tab.wait_for("attached module as part 'module1'")  # said when the page is all redrawn
    assert (face, f"module1.{other.rpartition('.')[2]}", 90.0) in session.draft.connections
    assert session_tab.scene.ghost is None and session_tab.scene.part is None  # attached: nothing left beside
    assert session_tab.chosen_face is None
    tab.click("Undo")  # the face is free again
    tab.wait_for("· 9 modules")
    # A face that cannot join: the ckbot's plates do not take a SMORES face; clicking one says why.
    tab.tab("Gallery")
    tab.page.get_by_role("button", name="Choose ckbot", exact=True).click()
    tab.wait_for("chose ckbot")
    _click_until(tab, *_on_screen(tab, session_tab, ours[face]), lambda: session_tab.chosen_face == face)
    deadline = time.monotonic() + 10
    while not any(f.startswith("ckbot.") for f in session_tab.scene.part_faces) and time.monotonic() < deadline:
        time.sleep(0.1)
    theirs = dict(session_tab.scene.part_faces)
    plate = _facing_dot(session_tab, theirs)
    why = f"cannot join here: {plate} has a ckbot_plate connector"
    _click_until(tab, *_on_screen(tab, session_tab, theirs[plate]), lambda: why in tab.text())
    tab.shot("16-a-face-that-cannot-join")


def test_scrub_the_timeline_to_a_verdict(browser: object, studio: tuple[str, Path]) -> None:
    tab = Studio(browser, studio[0])
    session_tab = _server_tab(tab)
    tab.choose("Design", "walkbot_colliding_gait.yaml")
    tab.click("Open")
    tab.wait_for("walkbot_colliding_gait · 18 modules")
    tab.tab("Behaviors")
    tab.choose("Behavior", "bad_walk")
    tab.click("Check behavior")
    tab.wait_for("bad_walk: not valid")
    panel = session_tab.behaviors
    labels = list(panel.marked.options)
    collision = next(label for label in labels if "collision" in label)
    assert collision.endswith("s collision")
    before = panel.timeline.image.copy()
    finding = next(f for f in panel.findings if f.check == "collision")
    tab.page.get_by_role("button", name=collision, exact=True).click()
    deadline = time.monotonic() + 15
    while time.monotonic() < deadline and not (
        set(finding.modules) <= set(session_tab.scene.red) and not (panel.timeline.image == before).all()
    ):
        time.sleep(0.1)
    assert len(finding.modules) == 2 and set(finding.modules) <= set(session_tab.scene.red)  # the culprits in red
    assert float(panel.time.value) == pytest.approx(finding.t_start, abs=0.01)
    after = panel.timeline.image
    assert not (after == before).all()  # the cursor moved on the timeline
    axis = panel.axis
    column = round(axis.x(finding.t_start) * after.shape[1])
    middle = (int(axis.top * after.shape[0]) + int(axis.bottom * after.shape[0])) // 2
    assert tuple(after[middle, column]) == (214, 39, 40)  # the red cursor, at the verdict's time
    tab.page.get_by_text("Actions now").scroll_into_view_if_needed()
    tab.shot("17-scrubbed-to-a-verdict")
    # Drag the time slider (its keys step it): the cursor and the actions running follow.
    slider = tab.page.get_by_role("slider").first
    slider.focus()
    for _ in range(5):
        slider.press("ArrowLeft")
    deadline = time.monotonic() + 10
    while float(panel.time.value) == pytest.approx(finding.t_start, abs=0.005) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert float(panel.time.value) < finding.t_start
    running = [o for o in panel.acting.options if o != "(none)"]
    assert running, "some action runs at this moment"
    tab.page.get_by_role("button", name=running[0], exact=True).click()
    deadline = time.monotonic() + 10
    while session_tab.handles.module is None and time.monotonic() < deadline:
        time.sleep(0.1)
    assert session_tab.handles.module == running[0].rpartition(".")[0]  # its joint's module, with handles


def test_undo_redo_delete_escape_and_help_from_the_keyboard(browser: object, studio: tuple[str, Path]) -> None:
    tab = Studio(browser, studio[0])
    session_tab = _server_tab(tab)
    session = session_tab.session
    tab.choose("This face", "palm.m2.left")
    tab.choose("Design", "module")
    tab.choose("Its face", "module.back")
    tab.click("Attach")
    tab.wait_for("· 10 modules")
    tab.page.mouse.move(5, 450)
    tab.page.mouse.click(5, 450)  # the page (not a field) has the keys
    tab.page.keyboard.press("Control+z")
    tab.wait_for("· 9 modules")
    tab.page.keyboard.press("Control+Shift+z")
    tab.wait_for("· 10 modules")
    _select_module(tab, session_tab, "f1.m2")
    tab.page.keyboard.press("Delete")
    tab.wait_for("removed part 'f1' and the behaviors that used it: close, grasp, open, release")
    tab.wait_for("· 7 modules")
    assert [n for n, _ in session.draft.parts] == ["palm", "f2", "module1"]
    tab.page.keyboard.press("Control+z")
    tab.wait_for("· 10 modules")
    _select_module(tab, session_tab, "f1.m2")
    tab.page.keyboard.press("Escape")
    tab.wait_for("cancelled")
    assert session_tab.handles.module is None and not session_tab.handles.handles
    tab.page.keyboard.press("h")
    tab.wait_for("Ctrl\\+Shift\\+Z")
    assert "remove the selected module's part" in tab.text()
    tab.shot("18-keyboard-shortcuts")
    tab.click("Close")
