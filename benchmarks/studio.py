"""How long the studio takes to show verdicts after a change, for the 29-module centaur, printed as JSON.

Measured in a real browser (Debian's Chromium, headless, software WebGL, driven by Playwright),
by the page itself: from the input event of a new joint angle, or the click on *Attach*, to the
moment the verdict lines on the page change (a MutationObserver). The server's own part (the
checks and the scene messages) is printed beside it.

    python benchmarks/studio.py
"""

from __future__ import annotations

import json
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

from playwright.sync_api import sync_playwright

from modcad.studio.app import serve

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the browser set-up is the studio tests'
from tests.studio.browser import CHROMIUM, CHROMIUM_ARGS  # noqa: E402

PORT = 8097
WATCH = r"""(event) => {
  window.__latency = [];
  const lines = /verdicts in \d+ ms|worst joint[^\n]*|worst connector[^\n]*|\d+ modules, order \d/g;
  const verdict = () => (document.body.innerText.match(lines) || []).join('|');
  new MutationObserver(() => {
    if (window.__armed && verdict() !== window.__last) {
      window.__latency.push(performance.now() - window.__start);
      window.__armed = false;
    }
  }).observe(document.body, {subtree: true, characterData: true, childList: true});
  document.addEventListener(event, () => {
    if (!window.__armed) { window.__start = performance.now(); window.__last = verdict(); window.__armed = true; }
  }, true);
}"""


def _summary(values: list[float]) -> dict[str, object]:
    ordered = sorted(values)
    p95 = ordered[min(len(ordered) - 1, math.ceil(0.95 * len(ordered)) - 1)]
    return {
        "median": round(statistics.median(values), 1),
        "p95": round(p95, 1),
        "max": round(max(values), 1),
        "runs": len(values),
        "each": [round(v, 1) for v in values],  # in the order they happened
    }


def main() -> None:
    server = serve(tempfile.mkdtemp(), "centaur", port=PORT)
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        page = browser.new_page(viewport={"width": 1400, "height": 900})
        page.goto(f"http://127.0.0.1:{PORT}")
        page.wait_for_function("() => document.body.innerText.includes('verdicts in')", timeout=60000)
        tab = next(iter(server.tabs.values()))  # type: ignore[attr-defined]
        # Pose changes: type a new angle into the joint's number field.
        page.get_by_role("tab", name="Pose").click()
        page.get_by_label("Joint", exact=True).click()
        page.get_by_role("option", name="arm.f1.m1.tilt", exact=True).click()
        row = '//*[normalize-space(text())="Angle (deg)"]/ancestor::div[contains(@class, "mantine-Flex-root")][1]'
        field = page.locator(f'xpath={row}//input[contains(@class, "NumberInput")]').first
        time.sleep(1)
        page.evaluate(WATCH, "input")
        server_pose = []
        for angle in range(-88, -58, 3):
            field.press_sequentially(str(angle)[-1])  # one keystroke: one new angle, one input event
            field.fill(str(angle))
            time.sleep(1.0)
            server_pose.append(tab.last_latency_ms)
        pose = page.evaluate("() => window.__latency")
        # Design changes: attach a module at a free face, undo, again.
        page.get_by_role("tab", name="Build").click()
        page.evaluate(WATCH, "click")
        page.get_by_label("Design", exact=True).click()
        page.get_by_role("option", name="module", exact=True).click()
        time.sleep(1)
        attach = []
        for _ in range(5):
            page.evaluate("() => { window.__latency = []; window.__armed = false; }")
            page.get_by_role("button", name="Attach", exact=True).click()
            time.sleep(1.5)
            got = page.evaluate("() => window.__latency")
            if not got:
                raise SystemExit("Attach changed nothing on the page: " + page.inner_text("body")[:400])
            attach += got
            page.evaluate("() => { window.__latency = []; window.__armed = false; }")
            page.get_by_role("button", name="Undo", exact=True).click()
            time.sleep(1.5)
        browser.close()
    server.stop()
    print(
        json.dumps(
            {
                "design": "centaur",
                "modules": 29,
                "browser": "Chromium headless, software WebGL (no GPU on this machine)",
                "pose_change_to_verdict_on_screen_ms": _summary(pose),
                "attach_click_to_verdict_on_screen_ms": _summary(attach),
                "server_checks_and_scene_for_a_pose_ms": _summary(server_pose),
                "goal_ms": 100,
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
