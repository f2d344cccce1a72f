"""The studio's web page, with viser: every browser tab gets its own :class:`Session`, scene and panels.

The panels (:mod:`modcad.studio.panels`) are the header with the verdicts, always shown (and under
them *Suggest a fix* when they fail), and the *Build*, *Pose* and *Behaviors* tabs; the 3D view is
:mod:`modcad.studio.scene`. This module joins them: a :class:`Tab` runs each action under one lock,
shows what fails in the status line, and after a change redraws the scene, refills the panels' lists
and shows the new verdicts.
"""

from __future__ import annotations

import threading
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

import viser

from modcad.errors import ModcadError
from modcad.studio.handles import JointHandles
from modcad.studio.keys import Keys, help_text
from modcad.studio.panels.behaviors import BehaviorsPanel
from modcad.studio.panels.build import BuildPanel
from modcad.studio.panels.fix import FixPanel
from modcad.studio.panels.gallery import GalleryPanel
from modcad.studio.panels.pose import PosePanel
from modcad.studio.panels.verdicts import Header, error_text
from modcad.studio.scene import Scene
from modcad.studio.session import Session, Verdict

SEND_WAIT_S = 0.02  # at most this long for queued messages to leave before more are queued


def send_now(client: viser.ClientHandle) -> None:
    """Send the messages queued for ``client`` in a window of their own, and return once they are written to
    the page's socket (or after :data:`SEND_WAIT_S`): messages queued next go in a later window, and work
    that holds the interpreter next (refilling the lists after an attach takes up to a second) does not
    hold them back."""
    buffer = client._websock_connection.get_message_buffer()  # viser is pinned: its buffer's cursors are known
    last = buffer.message_counter - 1
    client.flush()
    deadline = time.perf_counter() + SEND_WAIT_S
    while buffer.generator_cursors.get(client.client_id, last) < last and time.perf_counter() < deadline:
        time.sleep(0.0005)
    # The sender has taken them; it encodes and writes them in the same step of its task, so a callback
    # queued on its loop now runs once they are written.
    written = threading.Event()
    try:
        buffer.event_loop.call_soon_threadsafe(written.set)
    except RuntimeError:  # the server's loop has closed: nothing is sent any more
        return
    written.wait(max(0.0, deadline - time.perf_counter()))


class Tab:
    """One browser tab: its session, its 3D view and its panels."""

    def __init__(self, client: viser.ClientHandle, session: Session, start: str) -> None:
        self.client, self.session = client, session
        self.lock = threading.RLock()  # one action at a time: widget events, playback and simulation threads
        self.chosen_face: str | None = None  # the face to attach at, clicked in the view or chosen in the list
        self.last_latency_ms = 0.0  # of the last verdicts shown after a change
        client.gui.configure_theme(control_width="large")  # room for the gallery and the timeline
        self.scene = Scene(
            client,
            lambda face: self.guarded(lambda: self.choose_face(face))(None),
            lambda module: self.guarded(lambda: self.select_module(module))(None),
            lambda face: self.guarded(lambda: self.choose_part_face(face))(None),
        )
        self.handles = JointHandles(client, self.turn_joint, self.turned, self.guarded)
        self.header = Header(client.gui)
        self.fix = FixPanel(self)  # under the verdicts: Suggest a fix, when they fail
        self.tabs = client.gui.add_tab_group()
        with self.tabs.add_tab("Build"):
            self.build = BuildPanel(self, start)
        with self.tabs.add_tab("Gallery"):
            self.gallery = GalleryPanel(self)
        with self.tabs.add_tab("Pose"):
            self.pose = PosePanel(self)
        with self.tabs.add_tab("Behaviors"):
            self.behaviors = BehaviorsPanel(self)
        client.gui.add_button("Keyboard shortcuts (H)").on_click(self.guarded(self.show_help))
        self.keys = Keys(
            self,
            {
                "Undo": self.build.undo,
                "Redo": self.build.redo,
                "Remove part": self.remove_selected,
                "Cancel": self.cancel,
                "Next offset": lambda: self.build.turn_offset(1),
                "Previous offset": lambda: self.build.turn_offset(-1),
                "Attach": self.build.attach,
                "Keyboard shortcuts": self.show_help,
            },
        )

    def start(self) -> None:
        """Show the design and its verdicts (after the server has listed the tab: a page that shows verdicts
        has its tab on the server)."""
        self.build.describe_chosen()
        self.refresh()
        self.scene.frame()

    def guarded(self, action: Callable[[], None]) -> Callable[[Any], None]:
        """Run a UI action; a bad input or a crash is shown in the status line, never a dead page."""

        def handler(_: Any) -> None:
            with self.lock:
                try:
                    self.status("")
                    action()
                except ModcadError as error:
                    self.status(f"**error:** {error_text(error)}")
                except Exception as error:  # a crash in a check: show it, keep the page alive
                    traceback.print_exc()
                    self.status(f"**internal error** (the studio goes on): {type(error).__name__}: {error}")

        return handler

    def status(self, text: str) -> None:
        self.header.status(text)

    def refresh(self) -> None:
        """After a change of design: redraw, verdicts, refill the lists (after the verdicts, which come first,
        as finding the library designs a new structure contains takes up to seconds)."""
        self.build.picked = self.build.offering = False

        def redraw() -> None:  # the rings are 3D too: removed after the verdict lines have gone
            self.handles.clear()
            self.scene.draw(self.session.design, self.session.free_faces(), self.session.pose)

        self.verify_now(redraw)
        self.refill()
        self.build.show_part()

    def refill(self) -> None:
        """Every panel's lists, the library designs the design contains, and the title."""
        self.build.refill()
        self.pose.refill()
        self.behaviors.refill()
        self.header.show_title(self.session)
        self.build.show_contents()

    def verify_now(self, redraw: Callable[[], None] | None = None) -> None:
        """The verdicts of the design in its pose, and how long they took to show; then ``redraw`` (the 3D
        view of a new design or pose) and the verdict's marks in the view, together.

        The verdict lines leave first, in a message window of their own: the page applies a window with
        nothing 3D in it at once, but one with 3D content only at the view's next frame, and a frame takes
        100-250 ms in a browser drawing without a GPU."""
        started = time.perf_counter()
        verdict = self.session.verdict()
        self.fix.show(verdict.report.valid)  # panel text too: it leaves with the verdict lines
        self.show_verdict(verdict, redraw, started)

    def show_verdict(self, verdict: Verdict, redraw: Callable[[], None] | None = None, started: float | None = None) -> None:
        """``verdict``'s lines (and, given ``started``, how long since then they took), sent at once; then
        ``redraw`` and the verdict's marks in the 3D view, together (see :meth:`verify_now`)."""
        self.header.show_verdict(verdict, self.session.size_text())
        if started is not None:
            self.last_latency_ms = (time.perf_counter() - started) * 1000
            self.header.show_latency(self.last_latency_ms)
        send_now(self.client)
        with self.client.atomic():
            if redraw is not None:
                redraw()
            self.scene.show_verdict(verdict)

    def choose_face(self, face: str) -> None:
        with self.lock:
            self.chosen_face = face
            self.build.show_face(face)
            self.scene.mark_chosen(face)
            self.build.offering = True  # a face to attach at: the chosen design beside, to click a face of
            self.build.show_part()

    def choose_part_face(self, face: str) -> None:
        """A face of the design to attach, clicked beside the design: chosen if it can join this face."""
        with self.lock:
            self.build.choose_other_face(face)

    # --- joints in the 3D view ---------------------------------------------------------------
    def select_module(self, module: str, joint: str | None = None) -> None:
        """A module clicked in the 3D view: its joints get handles, the Pose panel shows ``joint`` (default:
        the module's first)."""
        with self.lock:
            s = self.session
            if module not in s.design.module_index:
                return
            self.scene.pose(s.pose)  # the design's pose (a behavior played may have shown another moment)
            self.scene.select(module)
            self.handles.show(s.design, module, s.pose)
            joints = [h.joint for h in self.handles.handles]
            if joints:
                self.pose.show_joint(joint if joint in joints else joints[0])
            part = s.part_of(module)
            self.status(
                f"selected {module} (part '{part}'): "
                + ("drag a ring to turn its joint; " if joints else "it has no joints; ")
                + "Delete removes the part; Escape drops the selection (then click another module)"
            )

    def pose_joint(self, joint: str, angle: float) -> None:
        """Pose ``joint`` (radians, clipped at its limits): the verdicts first (the page shows them before it
        redraws the scene), then the design and the ghost where the pose puts them."""
        self.session.set_joint(joint, angle)

        def redraw() -> None:
            self.scene.pose(self.session.pose)
            self.build.show_ghost()

        self.verify_now(redraw)

    def turn_joint(self, joint: str, angle: float) -> float:
        """A handle dragged: pose ``joint`` and show the verdicts; the angle taken."""
        with self.lock:
            s = self.session
            j = s.design.joint_index[joint]
            if abs(s.pose[j] - angle) > 1e-9:
                self.pose_joint(joint, angle)
                self.pose.show_joint(joint)
            return float(s.pose[j])

    def posed(self) -> None:
        """After the pose changed other than by a ring (the Pose slider): the rings where the joints now are."""
        if self.handles.module is not None and self.handles.dragging is None:
            self.handles.show(self.session.design, self.handles.module, self.session.pose)

    def turned(self, joint: str) -> None:
        """A drag of ``joint``'s ring ended: the module's other rings are set again where their joints now are."""
        with self.lock:
            if self.handles.module is not None:
                self.handles.show(self.session.design, self.handles.module, self.session.pose, keep=joint)

    def remove_selected(self) -> None:
        """Delete: remove the selected module's part with its connections."""
        module = self.scene.selected
        if module is None:
            self.status("select a module first (click it in the 3D view); Delete removes its part")
            return
        part = self.session.part_of(module)
        dropped = self.session.remove_part(part)
        self.chosen_face = None
        self.refresh()
        self.status(f"removed part '{part}'" + (f" and the behaviors that used it: {', '.join(dropped)}" if dropped else ""))

    def cancel(self) -> None:
        """Escape: drop the selection, the chosen faces and the ghost."""
        self.handles.clear()
        self.scene.select(None)
        self.chosen_face = None
        self.scene.mark_chosen(None)
        self.build.forget_faces()
        self.status("cancelled")

    def show_help(self) -> None:
        """The keyboard shortcuts, in an overlay."""
        with self.client.gui.add_modal("Keyboard shortcuts") as modal:
            self.client.gui.add_markdown(help_text())
            self.client.gui.add_button("Close").on_click(lambda _: modal.close())

    def close(self) -> None:
        self.gallery.stop()
        self.behaviors.stop()
        self.fix.stop()


def serve(workspace: Path, start: str = "module", host: str = "127.0.0.1", port: int = 8080) -> viser.ViserServer:
    """Start the studio server; each connecting tab gets its own session."""
    workspace = Path(workspace).resolve()
    Session(workspace, start)  # fails early, with one message, on a bad start design or workspace
    server = viser.ViserServer(host=host, port=port, label="modcad studio", verbose=False)
    tabs: dict[int, Tab] = {}
    server.tabs = tabs  # type: ignore[attr-defined]

    @server.on_client_connect
    def _(client: viser.ClientHandle) -> None:
        tab = Tab(client, Session(workspace, start), start)
        tabs[client.client_id] = tab
        tab.start()

    @server.on_client_disconnect
    def _(client: viser.ClientHandle) -> None:
        tab = tabs.pop(client.client_id, None)
        if tab is not None:
            tab.close()

    return server
