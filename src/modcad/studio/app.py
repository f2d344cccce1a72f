"""The studio's web page, with viser: every browser tab gets its own :class:`Session` and panels.

Panels: *Build* (the library, faces, offsets, Attach, undo/redo, rename, save and open), *Pose*
(a joint and its angle), *Behaviors* (compose, edit, play with a timeline, the behavior check's
verdicts, the Gantt chart, Simulate) and *Verdicts* (always shown: stability with the margin,
collisions, loads). The 3D view shows the design with its free faces as dots (click one to
choose it), the support polygon and the centre of mass on the ground; colliding modules turn red.
"""

from __future__ import annotations

import math
import os
import tempfile
import threading
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import viser
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from modcad.errors import BehaviorError, ModcadError
from modcad.studio.session import OFFSETS, Session, Verdict

Array = NDArray[np.float64]
BLUE = (70, 110, 180)
DARK = (60, 60, 60)
RED = (220, 40, 40)
FACE = (250, 200, 40)
CHOSEN = (40, 200, 80)
PLAY_FPS = 20


def _instance(colour: tuple[int, int, int]) -> tuple[int, int, int]:
    """A colour for a batched mesh instance: the page takes these as linear, the others as sRGB."""
    r, g, b = (round(255 * (c / 255) ** 2.2) for c in colour)
    return (r, g, b)


def _count(modules: int) -> str:
    return f"{modules} module" if modules == 1 else f"{modules} modules"


def _message(error: Exception) -> str:
    if isinstance(error, BehaviorError) and getattr(error, "line", None):
        return f"line {error.line}, column {error.column}: {error}"
    return str(error)


@dataclass
class Tab:
    """One browser tab: its session, its widgets and its 3D nodes."""

    client: viser.ClientHandle
    session: Session
    shapes: list[Any] = field(default_factory=list)  # batched meshes, one per kind of shape
    face_nodes: list[Any] = field(default_factory=list)  # the free faces' markers (one batched mesh)
    free: list[str] = field(default_factory=list)  # the free faces, in marker order
    overlay: list[Any] = field(default_factory=list)
    widgets: dict[str, Any] = field(default_factory=dict)
    chosen_face: str | None = None
    run: Any = None
    frames: list[Array] | None = None  # simulated link poses, for playback
    playing: bool = False
    lock: threading.RLock = field(default_factory=threading.RLock)
    last_latency_ms: float = 0.0

    # --- drawing ------------------------------------------------------------------
    def draw_design(self) -> None:
        """Draw the design: one batched mesh per kind of shape, one for the free faces' markers.

        Batching keeps a pose change to a handful of messages however many modules there are.
        """
        scene = self.client.scene
        for group in self.shapes + self.face_nodes:
            group.remove()
        self.shapes, self.face_nodes = [], []
        design = self.session.design
        table = design.kinematics.shapes
        groups: dict[tuple[Any, ...], list[int]] = {}
        for s in range(table.count):
            if table.kind[s] == 1:
                key: tuple[Any, ...] = ("box", *np.round(table.half_extents[s], 6))
            else:
                key = ("cylinder", round(float(table.radius[s]), 6), round(float(table.half_length[s]), 6))
            groups.setdefault((*key, "wheel" in table.labels[s]), []).append(s)
        identity = np.tile([1.0, 0.0, 0.0, 0.0], (1, 1))
        for g, (key, rows) in enumerate(groups.items()):
            vertices, faces = _box(np.array(key[1:4])) if key[0] == "box" else _cylinder(key[1], key[2])
            base = np.array([_instance(DARK if key[-1] else BLUE)] * len(rows), dtype=np.uint8)
            handle = scene.add_batched_meshes_simple(
                f"/design/g{g}",
                vertices,
                faces,
                batched_wxyzs=np.repeat(identity, len(rows), axis=0),
                batched_positions=np.zeros((len(rows), 3)),
                batched_colors=base,
                flat_shading=key[0] == "box",
                cast_shadow=False,
                receive_shadow=False,
            )
            handle.rows = np.array(rows)  # type: ignore[attr-defined]
            handle.modules = [design.modules[table.module[r]] for r in rows]  # type: ignore[attr-defined]
            handle.base = base  # type: ignore[attr-defined]
            handle.shown = base.copy()  # type: ignore[attr-defined]
            self.shapes.append(handle)
        used = {f for c in design.connections for f in (c.face_a, c.face_b)}
        self.free = [f for f in design.faces if f not in used]
        if self.free:
            vertices, faces = _sphere(0.012)
            markers = scene.add_batched_meshes_simple(
                "/faces",
                vertices,
                faces,
                batched_wxyzs=np.repeat(identity, len(self.free), axis=0),
                batched_positions=np.zeros((len(self.free), 3)),
                batched_colors=np.array([_instance(FACE)] * len(self.free), dtype=np.uint8),
                cast_shadow=False,
                receive_shadow=False,
            )

            def clicked(event: Any) -> None:
                if event.instance_index is not None:
                    self.choose_face(self.free[event.instance_index])

            markers.on_click(clicked)
            self.face_nodes.append(markers)
        self.pose_view(self.session.pose)

    def pose_view(self, state: Array, link_poses: Array | None = None) -> None:
        """Move every shape and face marker to ``state`` (or to given link poses, from physics)."""
        design = self.session.design
        table = design.kinematics.shapes
        if link_poses is None:
            solution = design.kinematics.solve(np.atleast_2d(state))
            link_poses = solution.link_poses
            face_poses = solution.face_poses[0]
        else:
            face_poses = None
        centres, rotations = table.world_frames(link_poses)
        x, y, z, w = Rotation.from_matrix(rotations[0] @ _AXIS_TO_Z[table.axis]).as_quat().T
        wxyz = np.stack([w, x, y, z], axis=1)
        with self.client.atomic():
            for handle in self.shapes:
                handle.batched_positions = centres[0, handle.rows]
                handle.batched_wxyzs = wxyz[handle.rows]
            if self.face_nodes:  # face markers follow the kinematic pose; a physics playback hides them
                self.face_nodes[0].visible = face_poses is not None
            if face_poses is not None and self.face_nodes:
                index = {f: i for i, f in enumerate(design.faces)}
                self.face_nodes[0].batched_positions = face_poses[[index[f] for f in self.free], :3, 3]

    def show_verdict(self, verdict: Verdict) -> None:
        report = verdict.report
        stable = verdict.support
        lines = [f"**{report.design}** · {_count(report.modules)}, order {report.order}"]
        margin = float(stable.margin[0])
        rolled = f" after rolling {verdict.rolled_deg:.1f}° on its wheels" if verdict.rolled_deg > 0 else ""
        if bool(verdict.resting.rolled_over[0]):
            lines.append(f"**UNSTABLE**: it rolls over on its wheels ({verdict.rolled_deg:.0f}°)")
        elif verdict.stable:
            lines.append(f"**stable**{rolled}: margin {margin * 1000:.1f} mm")
        else:
            lines.append(
                f"**UNSTABLE**: the centre of mass is {abs(margin) * 1000:.1f} mm outside the support "
                f"(margin {margin * 1000:.1f} mm)"
            )
        collisions = report.by_check("collision")
        if collisions:
            lines.append("**COLLISION**: " + "; ".join(" and ".join(f.modules) for f in collisions))
        else:
            lines.append("no collisions")
        others = [f for f in report.findings if f.check in ("force", "limits", "loop", "ground") and f.severity != "info"]
        others.sort(key=lambda f: f.severity != "error")
        lines += [f"- {f.severity}: {f.message}" for f in others[:5]]
        if len(others) > 5:
            lines.append(f"- … and {len(others) - 5} more")
        worst = report.summary.get("worst_connector")
        if isinstance(worst, dict):
            lines.append(f"worst connector {worst['name']}: {worst['fraction_of_limit'] * 100:.0f}% of its limit")
        worst = report.summary.get("worst_joint")
        if isinstance(worst, dict):
            lines.append(f"worst joint {worst['name']}: {worst['fraction_of_limit'] * 100:.0f}% of its limit")
        self.widgets["verdict"].content = "\n\n".join(lines)
        self.paint(verdict.colliding)
        for node in self.overlay:
            node.remove()
        self.overlay = []
        polygon = stable.polygons[0]
        if len(polygon) >= 2:
            closed = np.vstack([polygon, polygon[:1]]) if len(polygon) > 2 else polygon
            segments = np.stack([closed[:-1], closed[1:]], axis=1)
            points = np.concatenate([segments, np.full(segments.shape[:2] + (1,), 0.002)], axis=2)
            colour = (30, 160, 60) if verdict.stable else RED
            self.overlay.append(self.client.scene.add_line_segments("/support", points, colour, thickness=0.004))
        com = stable.centre_of_mass[0]
        self.overlay.append(
            self.client.scene.add_icosphere(
                "/com", radius=0.012, color=(30, 160, 60) if verdict.stable else RED, position=(com[0], com[1], 0.003)
            )
        )

    def paint(self, red: frozenset[str] | set[str]) -> None:
        """Colliding modules red, the rest their own colours (only groups that change are sent)."""
        for handle in self.shapes:
            colours = np.where(
                np.array([m in red for m in handle.modules])[:, None], np.array(_instance(RED), np.uint8), handle.base
            )
            if not np.array_equal(colours, handle.shown):
                handle.batched_colors = colours
                handle.shown = colours

    # --- actions ------------------------------------------------------------------
    def guarded(self, action: Callable[[], None]) -> Callable[[Any], None]:
        """Run a UI action; a bad input or a crash is shown in the status line, never a dead page."""

        def handler(_: Any) -> None:
            with self.lock:
                try:
                    self.status("")
                    action()
                except ModcadError as error:
                    self.status(f"**error:** {_message(error)}")
                except Exception as error:  # a crash in a check: show it, keep the page alive
                    traceback.print_exc()
                    self.status(f"**internal error** (the studio goes on): {type(error).__name__}: {error}")

        return handler

    def status(self, text: str) -> None:
        self.widgets["status"].content = text or " "

    def refresh(self) -> None:
        """After a change of design: redraw, refill the lists, verdicts."""
        self.draw_design()
        self.refill()
        self.verify_now()

    def verify_now(self) -> None:
        started = time.perf_counter()
        verdict = self.session.verdict()
        self.show_verdict(verdict)
        self.last_latency_ms = (time.perf_counter() - started) * 1000
        self.widgets["latency"].content = f"verdicts in {self.last_latency_ms:.0f} ms"

    def refill(self) -> None:
        w, s = self.widgets, self.session
        faces = s.free_faces()
        w["face"].options = faces or ["(none)"]
        if self.chosen_face in faces:
            w["face"].value = self.chosen_face
        w["joint"].options = list(s.design.joints) or ["(none)"]
        w["part"].options = [name for name, _ in s.draft.parts]
        behaviors = s.behaviors() or ["(none)"]
        for key in ("behavior", "first", "second"):
            w[key].options = behaviors
        w["designs"].options = s.designs()
        w["title"].content = f"### {s.design.name}\n{_count(s.design.module_count)}, order {s.design.order}"

    def choose_face(self, face: str) -> None:
        self.chosen_face = face
        with self.lock:
            if face in self.widgets["face"].options and self.widgets["face"].value != face:
                self.widgets["face"].value = face
            if self.face_nodes:
                colours = [_instance(CHOSEN if f == face else FACE) for f in self.free]
                self.face_nodes[0].batched_colors = np.array(colours, dtype=np.uint8)


_AXIS_TO_Z = np.stack(
    [
        Rotation.from_euler("y", 90, degrees=True).as_matrix(),  # a cylinder along x: viser's is along z
        Rotation.from_euler("x", -90, degrees=True).as_matrix(),
        np.eye(3),
    ]
)


def _cylinder(radius: float, half_length: float, segments: int = 24) -> tuple[Array, NDArray[np.int32]]:
    """A closed cylinder along z, centred at the origin."""
    angles = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    ring = np.stack([radius * np.cos(angles), radius * np.sin(angles)], axis=1)
    vertices = np.concatenate(
        [
            np.c_[ring, np.full(segments, -half_length)],
            np.c_[ring, np.full(segments, half_length)],
            [[0, 0, -half_length], [0, 0, half_length]],
        ]
    )
    faces = []
    for i in range(segments):
        j = (i + 1) % segments
        faces += [[i, j, segments + j], [i, segments + j, segments + i]]  # the side
        faces += [[2 * segments, j, i], [2 * segments + 1, segments + i, segments + j]]  # the ends
    return vertices, np.array(faces, dtype=np.int32)


def _box(half: Array) -> tuple[Array, NDArray[np.int32]]:
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float) * half
    faces = [
        [0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
        [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3],
    ]  # fmt: skip
    return corners, np.array(faces, dtype=np.int32)


def _sphere(radius: float) -> tuple[Array, NDArray[np.int32]]:
    """An icosahedron (a face marker needs no more)."""
    t = (1 + 5**0.5) / 2
    vertices = np.array(
        [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
         [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]], dtype=float
    )  # fmt: skip
    faces = [
        [0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6],
        [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10],
        [8, 6, 7], [9, 8, 1],
    ]  # fmt: skip
    return vertices / np.linalg.norm(vertices[0]) * radius, np.array(faces, dtype=np.int32)


def build_tab(client: viser.ClientHandle, workspace: Path, start: str) -> Tab:
    tab = Tab(client, Session(workspace, start))
    gui, w, s = client.gui, tab.widgets, tab.session
    client.scene.add_grid("/ground", width=2.0, height=2.0, cell_size=0.1, section_size=0.5)
    client.camera.position = (0.75, -0.85, 0.65)
    client.camera.look_at = (0.05, 0.0, 0.12)
    w["title"] = gui.add_markdown("### modcad studio")
    w["status"] = gui.add_markdown(" ")
    w["verdict"] = gui.add_markdown("")
    w["latency"] = gui.add_markdown("")
    tabs = gui.add_tab_group()

    with tabs.add_tab("Build"):
        gui.add_markdown("**Library and workspace**")
        w["designs"] = gui.add_dropdown("Design", s.designs(), initial_value=start if start in s.designs() else None)
        w["design_info"] = gui.add_markdown("")
        w["preview"] = gui.add_image(np.full((10, 10, 3), 255, dtype=np.uint8), label="Preview")
        open_button = gui.add_button("Open")
        gui.add_markdown("**Attach** a design at a face of this one")
        w["face"] = gui.add_dropdown("This face", s.free_faces() or ["(none)"])
        w["other_face"] = gui.add_dropdown("Its face", ["(choose a design)"])
        w["offset"] = gui.add_dropdown("Offset", [f"{o}°" for o in OFFSETS], initial_value="0°")
        attach_button = gui.add_button("Attach")
        with gui.add_folder("Edit"):
            undo_button = gui.add_button("Undo")
            redo_button = gui.add_button("Redo")
            w["part"] = gui.add_dropdown("Part", [name for name, _ in s.draft.parts])
            w["new_name"] = gui.add_text("New name", "")
            rename_button = gui.add_button("Rename part")
        with gui.add_folder("File"):
            w["file"] = gui.add_text("Save as", "my_design")
            w["overwrite"] = gui.add_checkbox("Overwrite", False)
            save_button = gui.add_button("Save to workspace")

    with tabs.add_tab("Pose"):
        w["joint"] = gui.add_dropdown("Joint", list(s.design.joints) or ["(none)"])
        w["angle"] = gui.add_slider("Angle (deg)", min=-180, max=180, step=1, initial_value=0)

    with tabs.add_tab("Behaviors"):
        w["behavior"] = gui.add_dropdown("Behavior", s.behaviors() or ["(none)"])
        w["first"] = gui.add_dropdown("First", s.behaviors() or ["(none)"])
        w["second"] = gui.add_dropdown("Second", s.behaviors() or ["(none)"])
        w["compose_name"] = gui.add_text("New behavior", "combo")
        series_button = gui.add_button("Series")
        parallel_button = gui.add_button("Parallel")
        w["text"] = gui.add_text("Behavior text", "", multiline=True)
        w["text_error"] = gui.add_markdown(" ")
        add_button = gui.add_button("Add behavior")
        gui.add_markdown("**Play**")
        w["time"] = gui.add_slider("Time (s)", min=0.0, max=1.0, step=0.01, initial_value=0.0)
        w["speed"] = gui.add_dropdown("Speed", ["0.25×", "0.5×", "1×", "2×"], initial_value="1×")
        play_button = gui.add_button("Play")
        pause_button = gui.add_button("Pause")
        step_button = gui.add_button("Step")
        check_button = gui.add_button("Check behavior")
        w["findings"] = gui.add_dropdown("Verdicts", ["(check the behavior)"])
        jump_button = gui.add_button("Go to verdict")
        simulate_button = gui.add_button("Simulate")
        w["events"] = gui.add_markdown("")
        w["gantt"] = gui.add_image(np.full((10, 10, 3), 255, dtype=np.uint8), label="Timeline")

    def describe_other() -> None:
        name = w["designs"].value
        w["design_info"].content = s.describe(name)
        faces = s.free_faces(name)
        w["other_face"].options = faces or ["(none)"]
        w["preview"].image = _preview(s, name)

    w["designs"].on_update(tab.guarded(describe_other))

    def do_open() -> None:
        s.open(w["designs"].value)
        tab.chosen_face = None
        tab.refresh()

    open_button.on_click(tab.guarded(do_open))

    def do_attach() -> None:
        offset = float(w["offset"].value.rstrip("°"))
        part = s.attach(w["face"].value, w["designs"].value, w["other_face"].value, offset)
        tab.chosen_face = None
        tab.refresh()
        tab.status(f"attached {w['designs'].value} as part '{part}'")

    attach_button.on_click(tab.guarded(do_attach))
    w["face"].on_update(lambda _: tab.choose_face(w["face"].value))

    def do_undo() -> None:
        if s.undo():
            tab.refresh()

    def do_redo() -> None:
        if s.redo():
            tab.refresh()

    undo_button.on_click(tab.guarded(do_undo))
    redo_button.on_click(tab.guarded(do_redo))

    def do_rename() -> None:
        s.rename_part(w["part"].value, w["new_name"].value.strip())
        tab.refresh()

    rename_button.on_click(tab.guarded(do_rename))

    def do_save() -> None:
        path = s.save(w["file"].value.strip(), overwrite=w["overwrite"].value)
        tab.refill()
        tab.status(f"saved {path.name} in the workspace")

    save_button.on_click(tab.guarded(do_save))

    def joint_chosen() -> None:
        joint = w["joint"].value
        if joint in s.design.joint_index:
            w["angle"].value = round(math.degrees(s.pose[s.design.joint_index[joint]]))

    w["joint"].on_update(tab.guarded(joint_chosen))

    def pose_changed() -> None:
        joint = w["joint"].value
        if joint not in s.design.joint_index:
            return
        s.set_joint(joint, math.radians(w["angle"].value))
        tab.verify_now()  # the verdicts first: the page shows them before it redraws the scene
        tab.pose_view(s.pose)

    w["angle"].on_update(tab.guarded(pose_changed))

    def compose(how: str) -> None:
        text = s.compose_behaviors(w["compose_name"].value.strip(), how, [w["first"].value, w["second"].value])
        tab.refill()
        w["behavior"].value = w["compose_name"].value.strip()
        tab.status(f"added {w['compose_name'].value.strip()}: {text}")

    series_button.on_click(tab.guarded(lambda: compose("series")))
    parallel_button.on_click(tab.guarded(lambda: compose("parallel")))

    def do_add() -> None:
        name = w["compose_name"].value.strip()
        w["text_error"].content = " "
        try:
            s.add_behavior(name, w["text"].value)
        except BehaviorError as error:  # shown where the text is, as well as in the status line
            w["text_error"].content = f"**{_message(error)}**"
            raise
        tab.refill()
        w["behavior"].value = name
        tab.status(f"added behavior {name}")

    add_button.on_click(tab.guarded(do_add))

    def behavior_chosen() -> None:
        name = w["behavior"].value
        if name not in s.behaviors():
            return
        text = s.design.behaviors.get(name)
        if text is not None:
            w["text"].value = text
        tab.run = s.run(name)
        tab.frames = None
        w["time"].max = max(round(tab.run.settled, 2), 0.01)
        w["time"].value = 0.0
        path = Path(tempfile.mkstemp(suffix=".png")[1])
        from PIL import Image

        from modcad.render.timeline import plot_timeline

        plot_timeline(tab.run, path, title=f"{s.design.name} · {name}")
        with Image.open(path) as image:
            w["gantt"].image = np.asarray(image.convert("RGB"))
        path.unlink(missing_ok=True)

    w["behavior"].on_update(tab.guarded(behavior_chosen))

    def show_time() -> None:
        t = float(w["time"].value)
        if tab.frames is not None:
            k = min(int(t * 30), len(tab.frames) - 1)
            tab.pose_view(s.pose, tab.frames[k][None])
            return
        if tab.run is None:
            return
        state = tab.run.sample(np.array([t]))[0]
        tab.pose_view(state)
        tab.show_verdict(s.verdict(state))

    w["time"].on_update(tab.guarded(show_time))

    def player() -> None:
        while tab.playing:
            speed = float(w["speed"].value.rstrip("×"))
            with tab.lock:
                t = float(w["time"].value) + speed / PLAY_FPS
                if t >= w["time"].max:
                    t, tab.playing = float(w["time"].max), False
                w["time"].value = round(t, 2)
            time.sleep(1 / PLAY_FPS)

    def do_play() -> None:
        if tab.run is None and tab.frames is None:
            behavior_chosen()
        if not tab.playing:
            if float(w["time"].value) >= w["time"].max:
                w["time"].value = 0.0
            tab.playing = True
            threading.Thread(target=player, daemon=True).start()

    play_button.on_click(tab.guarded(do_play))
    pause_button.on_click(tab.guarded(lambda: setattr(tab, "playing", False)))
    step_button.on_click(tab.guarded(lambda: setattr(w["time"], "value", min(w["time"].max, w["time"].value + 0.1))))

    findings: list[Any] = []

    def do_check() -> None:
        report = s.behavior_report(w["behavior"].value)
        findings[:] = [f for f in report.findings if f.severity in ("error", "warning")]
        w["findings"].options = [f"{i + 1}. {f.t_start:.2f} s {f.check}: {f.message[:70]}" for i, f in enumerate(findings)] or [
            "no findings: valid"
        ]
        tab.status(f"{w['behavior'].value}: {'valid' if report.valid else 'not valid'}, {len(findings)} findings")

    check_button.on_click(tab.guarded(do_check))

    def do_jump() -> None:
        label = w["findings"].value
        if not findings or not label[0].isdigit():
            return
        finding = findings[int(label.split(".")[0]) - 1]
        if tab.run is None:
            behavior_chosen()
        w["time"].value = round(finding.t_start, 2)
        state = tab.run.sample(np.array([finding.t_start]))[0]
        tab.pose_view(state)
        tab.show_verdict(s.verdict(state))
        tab.paint(set(finding.modules))

    jump_button.on_click(tab.guarded(do_jump))

    def do_simulate() -> None:
        name = w["behavior"].value
        design = s.design
        w["events"].content = f"simulating {name} in MuJoCo…"

        def work() -> None:
            try:
                from modcad.sim import Simulation

                simulation = Simulation(design)
                bodies = _link_bodies(simulation)
                frames: list[Array] = []

                def record(sim: Any) -> None:
                    if sim.data.time * 30 >= len(frames):
                        frames.append(_link_poses(sim, bodies))

                result = simulation.run(design.behavior(name), name=name, on_step=record)
                events = [f"- {e.time:.2f} s {e.kind}: {e.message}" for e in result.events] or ["- no events"]
                with tab.lock:
                    tab.frames, tab.run = frames, None
                    w["time"].max = max(round(len(frames) / 30, 2), 0.01)
                    w["time"].value = 0.0
                    w["events"].content = (
                        f"**simulated {name}**: {'valid' if result.report.valid else 'not valid'}, "
                        f"{result.real_time_factor:.1f}× real time, travelled {result.travelled:.3f} m\n\n" + "\n".join(events)
                    )
            except Exception as error:  # shown, never a dead page
                traceback.print_exc()
                w["events"].content = f"**simulation failed:** {_message(error)}"

        threading.Thread(target=work, daemon=True).start()

    simulate_button.on_click(tab.guarded(do_simulate))

    describe_other()
    tab.refresh()
    return tab


_PREVIEWS: dict[tuple[str, float], NDArray[np.uint8]] = {}


def _preview(session: Session, name: str) -> NDArray[np.uint8]:
    """A small picture of a library or workspace design (cached while its file is unchanged)."""
    from PIL import Image

    from modcad.render.design import render_design

    path = session.path_of(name)
    key = (str(path), path.stat().st_mtime)
    if key not in _PREVIEWS:
        handle, temporary = tempfile.mkstemp(suffix=".png")
        os.close(handle)
        try:
            render_design(session.load_design(name), temporary)
            with Image.open(temporary) as image:
                image.thumbnail((320, 240))
                _PREVIEWS[key] = np.asarray(image.convert("RGB"))
        finally:
            Path(temporary).unlink(missing_ok=True)
    return _PREVIEWS[key]


def _link_bodies(simulation: Any) -> list[list[int]]:
    import mujoco

    model, design = simulation.model, simulation.config
    out = []
    for module, module_type in zip(design.modules, design.module_types, strict=True):
        names = [module if i == 0 else f"{module}.{link}" for i, link in enumerate(module_type.link_names)]
        out.append([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, n) for n in names])
    return out


def _link_poses(simulation: Any, bodies: list[list[int]]) -> Array:
    links = max(len(b) for b in bodies)
    poses = np.tile(np.eye(4), (len(bodies), links, 1, 1))
    for m, ids in enumerate(bodies):
        for li, body in enumerate(ids):
            poses[m, li, :3, :3] = simulation.data.xmat[body].reshape(3, 3)
            poses[m, li, :3, 3] = simulation.data.xpos[body]
    return poses


def serve(workspace: Path, start: str = "module", host: str = "127.0.0.1", port: int = 8080) -> viser.ViserServer:
    """Start the studio server; each connecting tab gets its own session."""
    workspace = Path(workspace).resolve()
    Session(workspace, start)  # fails early, with one message, on a bad start design or workspace
    server = viser.ViserServer(host=host, port=port, label="modcad studio", verbose=False)
    tabs: dict[int, Tab] = {}
    server.tabs = tabs  # type: ignore[attr-defined]

    @server.on_client_connect
    def _(client: viser.ClientHandle) -> None:
        tabs[client.client_id] = build_tab(client, workspace, start)

    @server.on_client_disconnect
    def _(client: viser.ClientHandle) -> None:
        tab = tabs.pop(client.client_id, None)
        if tab is not None:
            tab.playing = False

    return server
