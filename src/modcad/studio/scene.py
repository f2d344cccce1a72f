"""The 3D view of one tab: the design, its free faces as dots, the support polygon and the centre of mass.

One batched mesh per kind, size and look of shape and one for the free faces' markers keeps a pose change to a
handful of messages however many modules there are. Colliding modules turn red; the support
polygon and the centre of mass are green when the design stands, red when not.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import viser
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from modcad.configuration.configuration import Configuration
from modcad.modules.shape_kinds import KINDS, Sphere, triangles
from modcad.studio.session import Verdict

Array = NDArray[np.float64]
BLUE = (70, 110, 180)
DARK = (60, 60, 60)
LOOKS = {"part": BLUE, "shade": (50, 80, 140), "rubber": DARK}  # a shape's look: its colour
RED = (220, 40, 40)
GREEN = (30, 160, 60)
FACE = (250, 200, 40)
CHOSEN = (40, 200, 80)


class Scene:
    """What one tab's 3D view shows; ``on_face_clicked`` hears the face whose dot was clicked."""

    def __init__(self, client: viser.ClientHandle, on_face_clicked: Callable[[str], None]) -> None:
        self.client = client
        self.on_face_clicked = on_face_clicked
        self.design: Configuration | None = None  # the design drawn
        self.shapes: list[Any] = []  # batched meshes, one per kind of shape
        self.markers: Any = None  # the free faces' markers (one batched mesh), if any face is free
        self.free: list[str] = []  # the free faces, in marker order
        self.overlay: list[Any] = []  # the support polygon and the centre of mass
        client.scene.add_grid("/ground", width=2.0, height=2.0, cell_size=0.1, section_size=0.5)
        # Plain lights, no shadows and no environment map: a frame of the centaur then takes a third of
        # the time in a browser drawing without a GPU, and a verdict waits less for the frame in flight.
        client.scene.configure_default_lights(enabled=True, cast_shadow=False)
        client.scene.configure_environment_map(None)
        client.scene.add_light_hemisphere("/sky", sky_color=(255, 255, 255), ground_color=(150, 150, 160), intensity=2.0)
        client.camera.position = (0.75, -0.85, 0.65)
        client.camera.look_at = (0.05, 0.0, 0.12)

    def draw(self, design: Configuration, free_faces: list[str], state: Array) -> None:
        """Draw ``design`` posed at ``state``, with a marker on each of ``free_faces``."""
        scene = self.client.scene
        for group in self.shapes + ([self.markers] if self.markers is not None else []):
            group.remove()
        self.shapes, self.markers, self.design, self.free = [], None, design, list(free_faces)
        table = design.kinematics.shapes
        groups: dict[tuple[Any, ...], list[int]] = {}  # shapes of one kind, size and look share a mesh
        for s in range(table.count):
            groups.setdefault((int(table.kind[s]), *np.round(table.size[s], 6), table.looks[s]), []).append(s)
        identity = np.tile([1.0, 0.0, 0.0, 0.0], (1, 1))
        for g, (key, rows) in enumerate(groups.items()):
            kind = KINDS[key[0]]
            vertices, faces = kind.mesh_of(table.size[rows[0]], 24)
            base = np.array([_instance(LOOKS[key[-1]])] * len(rows), dtype=np.uint8)
            handle = scene.add_batched_meshes_simple(
                f"/design/g{g}",
                vertices,
                triangles(faces),
                batched_wxyzs=np.repeat(identity, len(rows), axis=0),
                batched_positions=np.zeros((len(rows), 3)),
                batched_colors=base,
                flat_shading=kind.flat_shaded,
                cast_shadow=False,
                receive_shadow=False,
            )
            handle.rows = np.array(rows)  # type: ignore[attr-defined]
            handle.modules = [design.modules[table.module[r]] for r in rows]  # type: ignore[attr-defined]
            handle.base = base  # type: ignore[attr-defined]
            handle.shown = base.copy()  # type: ignore[attr-defined]
            self.shapes.append(handle)
        if self.free:
            vertices, faces = Sphere.mesh_of(np.array([0.012, 0.0, 0.0]), 12)
            self.markers = scene.add_batched_meshes_simple(
                "/faces",
                vertices,
                triangles(faces),
                batched_wxyzs=np.repeat(identity, len(self.free), axis=0),
                batched_positions=np.zeros((len(self.free), 3)),
                batched_colors=np.array([_instance(FACE)] * len(self.free), dtype=np.uint8),
                cast_shadow=False,
                receive_shadow=False,
            )

            def clicked(event: Any) -> None:
                if event.instance_index is not None:
                    self.on_face_clicked(self.free[event.instance_index])

            self.markers.on_click(clicked)
        self.pose(state)

    def pose(self, state: Array, link_poses: Array | None = None) -> None:
        """Move every shape and face marker to ``state`` (or to given link poses, from physics)."""
        design = self.design
        assert design is not None, "draw a design before posing it"
        table = design.kinematics.shapes
        if link_poses is None:
            solution = design.kinematics.solve(np.atleast_2d(state))
            link_poses = solution.link_poses
            face_poses = solution.face_poses[0]
        else:
            face_poses = None
        centres, rotations = table.world_frames(link_poses)
        x, y, z, w = Rotation.from_matrix(rotations[0]).as_quat().T
        wxyz = np.stack([w, x, y, z], axis=1)
        with self.client.atomic():
            for handle in self.shapes:
                handle.batched_positions = centres[0, handle.rows]
                handle.batched_wxyzs = wxyz[handle.rows]
            if self.markers is not None:  # face markers follow the kinematic pose; a physics playback hides them
                self.markers.visible = face_poses is not None
                if face_poses is not None:
                    index = {f: i for i, f in enumerate(design.faces)}
                    self.markers.batched_positions = face_poses[[index[f] for f in self.free], :3, 3]

    def show_verdict(self, verdict: Verdict) -> None:
        """Colliding modules red; the support polygon and the centre of mass on the ground."""
        self.paint(verdict.colliding)
        for node in self.overlay:
            node.remove()
        self.overlay = []
        colour = GREEN if verdict.stable else RED
        polygon = verdict.support.polygons[0]
        if len(polygon) >= 2:
            closed = np.vstack([polygon, polygon[:1]]) if len(polygon) > 2 else polygon
            segments = np.stack([closed[:-1], closed[1:]], axis=1)
            points = np.concatenate([segments, np.full(segments.shape[:2] + (1,), 0.002)], axis=2)
            self.overlay.append(self.client.scene.add_line_segments("/support", points, colour, thickness=0.004))
        com = verdict.support.centre_of_mass[0]
        self.overlay.append(self.client.scene.add_icosphere("/com", radius=0.012, color=colour, position=(com[0], com[1], 0.003)))

    def paint(self, red: frozenset[str] | set[str]) -> None:
        """Modules in ``red`` red, the rest their own colours (only groups that change are sent)."""
        for handle in self.shapes:
            colours = np.where(
                np.array([m in red for m in handle.modules])[:, None], np.array(_instance(RED), np.uint8), handle.base
            )
            if not np.array_equal(colours, handle.shown):
                handle.batched_colors = colours
                handle.shown = colours

    def mark_chosen(self, face: str | None) -> None:
        """The chosen face's marker green, the others yellow."""
        if self.markers is not None:
            colours = [_instance(CHOSEN if f == face else FACE) for f in self.free]
            self.markers.batched_colors = np.array(colours, dtype=np.uint8)


def _instance(colour: tuple[int, int, int]) -> tuple[int, int, int]:
    """A colour for a batched mesh instance: the page takes these as linear, the others as sRGB."""
    r, g, b = (round(255 * (c / 255) ** 2.2) for c in colour)
    return (r, g, b)
