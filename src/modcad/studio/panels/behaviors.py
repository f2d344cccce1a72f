"""The *Behaviors* panel: compose two behaviors or write one; play a behavior in the 3D view with
the verdicts of each moment and its Gantt timeline; check it and go to its verdicts; simulate it
in MuJoCo (in the background) and play the simulation back."""

# viser declares its widgets' value setter apart from the getter, which mypy reads as read-only:
# mypy: disable-error-code="misc"

from __future__ import annotations

import threading
import time
import traceback
from typing import TYPE_CHECKING

import numpy as np

from modcad.behavior.schedule import Run
from modcad.errors import BehaviorError
from modcad.studio.panels import NONE
from modcad.studio.panels.verdicts import error_text
from modcad.studio.playback import Simulated
from modcad.verify.report import Finding

if TYPE_CHECKING:
    from modcad.render.timeline import TimeAxis
    from modcad.studio.app import Tab

PLAY_FPS = 20  # time-slider steps a second while playing
SPEEDS = ("0.25×", "0.5×", "1×", "2×")
STEP_S = 0.1  # how far *Step* moves the time slider


class BehaviorsPanel:
    def __init__(self, tab: Tab) -> None:
        self.tab = tab
        self.run: Run | None = None  # the chosen behavior's kinematic run, played by the time slider
        self.simulated: Simulated | None = None  # or a simulation's, when one has finished since
        self.playing = False
        self.findings: list[Finding] = []  # the behavior check's, as listed
        gui, names = tab.client.gui, tab.session.behaviors() or [NONE]
        self.behavior = gui.add_dropdown("Behavior", names)
        self.first = gui.add_dropdown("First", names)
        self.second = gui.add_dropdown("Second", names)
        self.compose_name = gui.add_text("New behavior", "combo")
        series_button = gui.add_button("Series")
        parallel_button = gui.add_button("Parallel")
        self.text = gui.add_text("Behavior text", "", multiline=True)
        self.text_error = gui.add_markdown(" ")
        add_button = gui.add_button("Add behavior")
        gui.add_markdown("**Play**")
        self.time = gui.add_slider("Time (s)", min=0.0, max=1.0, step=0.01, initial_value=0.0)
        self.speed = gui.add_dropdown("Speed", SPEEDS, initial_value="1×")
        play_button = gui.add_button("Play")
        pause_button = gui.add_button("Pause")
        step_button = gui.add_button("Step")
        check_button = gui.add_button("Check behavior")
        self.verdicts = gui.add_dropdown("Verdicts", ["(check the behavior)"])
        jump_button = gui.add_button("Go to verdict")
        simulate_button = gui.add_button("Simulate")
        self.events = gui.add_markdown("")
        self.timeline = gui.add_image(np.full((10, 10, 3), 255, dtype=np.uint8), label="Timeline")
        gui.add_markdown("Drag *Time* to scrub: the red line on the timeline follows; a verdict jumps there")
        self.marked = gui.add_button_group("Verdicts on the timeline", ["(check the behavior)"])
        self.acting = gui.add_button_group("Actions now (select the joint)", [NONE])
        self.picture: np.ndarray | None = None  # the timeline as drawn, without cursor or marks
        self.axis: TimeAxis | None = None

        series_button.on_click(tab.guarded(lambda: self.compose("series")))
        parallel_button.on_click(tab.guarded(lambda: self.compose("parallel")))
        add_button.on_click(tab.guarded(self.add))
        self.behavior.on_update(tab.guarded(self.behavior_chosen))
        self.time.on_update(tab.guarded(self.show_time))
        play_button.on_click(tab.guarded(self.play))
        pause_button.on_click(tab.guarded(self.stop))
        step_button.on_click(tab.guarded(self.step))
        check_button.on_click(tab.guarded(self.check))
        jump_button.on_click(tab.guarded(self.go_to_verdict))
        simulate_button.on_click(tab.guarded(self.simulate))
        self.marked.on_click(tab.guarded(self.marked_clicked))
        self.acting.on_click(tab.guarded(self.acting_clicked))

    def refill(self) -> None:
        names = self.tab.session.behaviors() or [NONE]
        for dropdown in (self.behavior, self.first, self.second):
            dropdown.options = names

    # --- composing and writing ---------------------------------------------------------
    def compose(self, how: str) -> None:
        name = self.compose_name.value.strip()
        text = self.tab.session.compose_behaviors(name, how, [self.first.value, self.second.value])
        self.tab.refill()
        self.behavior.value = name
        self.tab.status(f"added {name}: {text}")

    def add(self) -> None:
        name = self.compose_name.value.strip()
        self.text_error.content = " "
        try:
            self.tab.session.add_behavior(name, self.text.value)
        except BehaviorError as error:  # shown where the text is, as well as in the status line
            self.text_error.content = f"**{error_text(error)}**"
            raise
        self.tab.refill()
        self.behavior.value = name
        self.tab.status(f"added behavior {name}")

    # --- playing -------------------------------------------------------------------------------
    def behavior_chosen(self) -> None:
        """Its text, its run ready to play, and its timeline."""
        s, name = self.tab.session, self.behavior.value
        if name not in s.behaviors():
            return
        text = s.design.behaviors.get(name)
        if text is not None:
            self.text.value = text
        self.run, self.simulated = s.run(name), None
        self.time.max = max(round(self.run.settled, 2), 0.01)
        self.time.value = 0.0
        self.findings = []
        self.marked.options = ("(check the behavior)",)
        self.picture, self.axis = s.timeline(name)
        self.draw_timeline(0.0)

    def show_time(self) -> None:
        """The design at the time slider's moment: the simulation's frame, or the run's pose and its verdicts."""
        t = float(self.time.value)
        if self.simulated is not None:
            self.tab.scene.pose(self.tab.session.pose, self.simulated.frame_at(t)[None])
        elif self.run is not None:
            self.show_moment(self.run, t)
        self.draw_timeline(t)

    # --- the timeline as a scrubber -----------------------------------------------------------
    def draw_timeline(self, t: float) -> None:
        """The timeline with a red cursor at ``t`` and a mark under each verdict's time span; the actions
        running at ``t`` as buttons."""
        if self.picture is None or self.axis is None:
            return
        picture, axis = self.picture.copy(), self.axis
        height, width = picture.shape[:2]
        top, bottom = int(axis.top * height), int(axis.bottom * height)
        for finding in self.findings:
            first = int(axis.x(finding.t_start) * width)
            last = max(int(axis.x(finding.t_end if finding.t_end is not None else finding.t_start) * width), first + 3)
            picture[bottom - 6 : bottom, first:last] = (214, 39, 40) if finding.severity == "error" else (255, 160, 0)
        x = int(axis.x(t) * width)
        picture[top:bottom, max(x - 1, 0) : x + 2] = (214, 39, 40)
        self.timeline.image = picture
        if self.run is not None and self.simulated is None:
            now = sorted({r.joint for r in self.run.records if r.joint is not None and r.start <= t < r.end})
            options = tuple(now[:8]) or (NONE,)
            if tuple(self.acting.options) != options:
                self.acting.options = options

    def marked_clicked(self) -> None:
        """A verdict's button: its moment, its culprits red."""
        label = self.marked.value
        if label and label[0].isdigit():
            self.verdicts.value = next(v for v in self.verdicts.options if v.split(".")[0] == label.split(":")[0])
            self.go_to_verdict()

    def acting_clicked(self) -> None:
        """An action's button: its joint's module selected in the 3D view, with handles."""
        joint = self.acting.value
        if joint in self.tab.session.design.joint_index:
            self.tab.select_module(joint.rpartition(".")[0], joint)

    def show_moment(self, run: Run, t: float) -> None:
        """The design posed as ``run`` has it at ``t`` seconds, with that pose's verdicts."""
        state = run.sample(np.array([t]))[0]
        self.tab.show_verdict(self.tab.session.verdict(state), lambda: self.tab.scene.pose(state))

    def play(self) -> None:
        if self.run is None and self.simulated is None:
            self.behavior_chosen()
        if not self.playing:
            if float(self.time.value) >= self.time.max:
                self.time.value = 0.0
            self.playing = True
            threading.Thread(target=self._player, daemon=True).start()

    def _player(self) -> None:
        while self.playing:
            speed = float(self.speed.value.rstrip("×"))
            with self.tab.lock:
                t = float(self.time.value) + speed / PLAY_FPS
                if t >= self.time.max:
                    t, self.playing = float(self.time.max), False
                self.time.value = round(t, 2)
            time.sleep(1 / PLAY_FPS)

    def stop(self) -> None:
        self.playing = False

    def step(self) -> None:
        self.time.value = min(self.time.max, self.time.value + STEP_S)

    # --- checking and simulating ------------------------------------------------------------
    def check(self) -> None:
        """The behavior check's errors and warnings, with their times."""
        name = self.behavior.value
        report = self.tab.session.behavior_report(name)
        self.findings = [f for f in report.findings if f.severity in ("error", "warning")]
        self.verdicts.options = [
            f"{i + 1}. {f.t_start:.2f} s {f.check}: {f.message[:70]}" for i, f in enumerate(self.findings)
        ] or ["no findings: valid"]
        self.marked.options = tuple(f"{i + 1}: {f.t_start:.2f} s {f.check}" for i, f in enumerate(self.findings[:8])) or (
            "no findings: valid",
        )
        self.draw_timeline(float(self.time.value))
        self.tab.status(f"{name}: {'valid' if report.valid else 'not valid'}, {len(self.findings)} findings")

    def go_to_verdict(self) -> None:
        """The moment of the chosen finding, its culprits in red."""
        label = self.verdicts.value
        if not self.findings or not label[0].isdigit():
            return
        finding = self.findings[int(label.split(".")[0]) - 1]
        if self.run is None:
            self.behavior_chosen()
        if self.run is None:
            return
        self.time.value = round(finding.t_start, 2)
        self.show_moment(self.run, finding.t_start)
        self.tab.scene.paint(set(finding.modules))
        self.draw_timeline(finding.t_start)

    def simulate(self) -> None:
        """MuJoCo in a background thread; the page stays live, and shows the events when it is done."""
        name = self.behavior.value
        self.events.content = f"simulating {name} in MuJoCo…"

        def work() -> None:
            try:
                simulated = self.tab.session.simulate(name)
            except Exception as error:  # shown, never a dead page
                traceback.print_exc()
                self.events.content = f"**simulation failed:** {error_text(error)}"
                return
            result = simulated.result
            events = [f"- {e.time:.2f} s {e.kind}: {e.message}" for e in result.events] or ["- no events"]
            with self.tab.lock:
                self.simulated, self.run = simulated, None
                self.time.max = max(round(simulated.duration, 2), 0.01)
                self.time.value = 0.0
                self.events.content = (
                    f"**simulated {name}**: {'valid' if result.report.valid else 'not valid'}, "
                    f"{result.real_time_factor:.1f}× real time, travelled {result.travelled:.3f} m\n\n" + "\n".join(events)
                )

        threading.Thread(target=work, daemon=True).start()
