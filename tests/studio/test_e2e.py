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
    for name in ("walkbot_flipped_legs.yaml", "flipped_grasper.yaml"):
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
    import numpy as np
    from scipy.spatial.transform import Rotation

    from modcad.studio.scene import dots

    tab = Studio(browser, studio[0])
    time.sleep(1.0)
    session_tab = max(_server_tabs(studio[0]).values(), key=lambda t: t.client.client_id)  # the newest tab
    camera = session_tab.client.camera
    design = session_tab.session.design
    face = "f2.m3.front"  # a fingertip, clear of the rest in this view
    point = dots(design, design.kinematics.solve(np.atleast_2d(session_tab.session.pose)).face_poses[0], [face])[0]
    w, x, y, z = camera.wxyz
    local = Rotation.from_quat([x, y, z, w]).as_matrix().T @ (point - np.asarray(camera.position))  # the camera looks along +z
    focal = 0.5 * camera.image_height / math.tan(camera.fov / 2)
    size = tab.page.viewport_size
    u = (camera.image_width / 2 + focal * local[0] / local[2]) * size["width"] / camera.image_width
    v = (camera.image_height / 2 + focal * local[1] / local[2]) * size["height"] / camera.image_height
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


def test_suggest_a_fix_for_the_flipped_walkbot_apply_it_and_undo_it(browser: object, studio: tuple[str, Path]) -> None:
    tab = Studio(browser, studio[0])
    tab.choose("Design", "walkbot_flipped_legs.yaml")
    tab.click("Open")
    body = tab.wait_for("walkbot_flipped_legs · 18 modules")
    assert "UNSTABLE: the centre of mass is 10.0 mm outside the support" in body
    tab.click("Suggest a fix")  # the repair runs in the background; the page says how far it has got
    tab.wait_for("searching for a fix…|suggested fix")
    body = tab.wait_for("suggested fix", timeout=180)
    assert "b.f2.m1.back: joined to b.palm.m3.right → b.palm.m3.left" in body and "stability margin 55.4 mm" in body
    tab.shot("10-suggested-fix")
    tab.page.screenshot(path="/tmp/studio_fix.png")
    tab.click("Apply")
    body = tab.wait_for("applied: b.f2.m1.back")
    body = tab.wait_for("stable: margin 55.4 mm")
    assert "UNSTABLE" not in body and "Suggest a fix" not in body and "suggested fix" not in body
    tab.shot("11-fix-applied")
    tab.page.screenshot(path="/tmp/studio_fix_applied.png")
    tab.click("Undo")
    tab.wait_for("UNSTABLE: the centre of mass is 10.0 mm outside the support")
    tab.wait_for("Suggest a fix")
