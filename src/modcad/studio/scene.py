"""The 3D view of one tab: the design, its free faces as dots, the support polygon and the centre of mass;
beside it (to its left as the camera looks) the design chosen to attach, with its faces, and a ghost of the
result before *Attach*.

One batched mesh per kind, size and look of shape and one for the free faces' markers keeps a pose change to a
handful of messages however many modules there are. Colliding modules turn red; the support
polygon and the centre of mass are green when the design stands, red when not. Clicking a module
selects it (its joints get handles, :mod:`modcad.studio.handles`); clicking a face's dot chooses it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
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
GREY = (150, 150, 150)  # a face that cannot be chosen
SELECTED = (90, 170, 250)  # the module whose joints have handles
GHOST = (40, 200, 80)
GAP = 0.3  # metres between the design and the design chosen to attach, beside it (to its −x)
MARKER_M = 0.012  # a face dot's radius
LIFT_M = 0.016  # how far a face dot stands out of its face (outside the module, so a click reaches it first)


def wxyz_of(rotations: Array) -> Array:
    """Quaternions (w, x, y, z) of rotation matrices ``(..., 3, 3)``."""
    x, y, z, w = Rotation.from_matrix(rotations.reshape(-1, 3, 3)).as_quat().T
    return np.stack([w, x, y, z], axis=1)


@dataclass
class _Group:
    """One batched mesh of a drawing: its shapes (rows of the shape table), their modules and colours."""

    handle: Any
    rows: NDArray[np.int64]
    modules: list[str]
    base: NDArray[np.uint8]
    shown: NDArray[np.uint8]


class Drawing:
    """One design's shapes under a scene name: a batched mesh per kind, size and look of shape.
    ``on_module_clicked`` (if given) hears the module whose shape was clicked, and the click's ray (origin, direction)."""

    def __init__(
        self,
        client: viser.ClientHandle,
        name: str,
        design: Configuration,
        *,
        rows: NDArray[np.int64] | None = None,
        colour: tuple[int, int, int] | None = None,
        opacity: float | None = None,
        on_module_clicked: Callable[[str, Array, Array], None] | None = None,
    ) -> None:
        self.design = design
        self.on_module_clicked = on_module_clicked
        self.clicks = on_module_clicked is not None
        table = design.kinematics.shapes
        chosen = np.arange(table.count) if rows is None else rows
        groups: dict[tuple[Any, ...], list[int]] = {}  # shapes of one kind, size and look share a mesh
        for s in chosen:
            groups.setdefault((int(table.kind[s]), *np.round(table.size[s], 6), table.looks[s]), []).append(int(s))
        self.groups: list[_Group] = []
        for g, (key, members) in enumerate(groups.items()):
            kind = KINDS[key[0]]
            vertices, faces = kind.mesh_of(table.size[members[0]], 24)
            base = np.array([_instance(colour or LOOKS[key[-1]])] * len(members), dtype=np.uint8)
            handle = client.scene.add_batched_meshes_simple(
                f"{name}/g{g}",
                vertices,
                triangles(faces),
                batched_wxyzs=np.tile([1.0, 0.0, 0.0, 0.0], (len(members), 1)),
                batched_positions=np.zeros((len(members), 3)),
                batched_colors=base,
                opacity=opacity,
                flat_shading=kind.flat_shaded,
                cast_shadow=False,
                receive_shadow=False,
            )
            group = _Group(handle, np.array(members), [design.modules[table.module[r]] for r in members], base, base.copy())
            if on_module_clicked is not None:
                handle.on_click(_module_click(group.modules, on_module_clicked))
            self.groups.append(group)

    def pose(self, link_poses: Array) -> None:
        """Move every shape to the world link poses ``(1, M, L, 4, 4)``."""
        centres, rotations = self.design.kinematics.shapes.world_frames(link_poses)
        wxyz = wxyz_of(rotations[0])
        for group in self.groups:
            group.handle.batched_positions = centres[0, group.rows]
            group.handle.batched_wxyzs = wxyz[group.rows]

    def paint(self, colours: dict[str, tuple[int, int, int]]) -> None:
        """Modules named in ``colours`` in their colour, the rest their own (only groups that change are sent)."""
        for group in self.groups:
            shown = group.base.copy()
            for i, module in enumerate(group.modules):
                if module in colours:
                    shown[i] = _instance(colours[module])
            if not np.array_equal(shown, group.shown):
                group.handle.batched_colors = shown
                group.shown = shown

    def clickable(self, on: bool) -> None:
        """Whether clicks on the shapes reach ``on_module_clicked``. Off while a module's rings are shown: the
        page gives a press to the nearest thing that takes clicks, and a module in front of a ring would
        take the press meant for the ring."""
        if self.on_module_clicked is None or on == self.clicks:
            return
        self.clicks = on
        for group in self.groups:
            if on:
                group.handle.on_click(_module_click(group.modules, self.on_module_clicked))
            else:
                group.handle.remove_click_callback("all")

    def remove(self) -> None:
        for group in self.groups:
            group.handle.remove()
        self.groups = []


class Markers:
    """Dots on faces (one batched mesh); ``on_clicked`` hears the face whose dot was clicked."""

    def __init__(self, client: viser.ClientHandle, name: str, faces: list[str], on_clicked: Callable[[str], None]) -> None:
        self.faces = list(faces)
        self.positions: Array = np.zeros((len(self.faces), 3))
        vertices, triangles_ = Sphere.mesh_of(np.array([MARKER_M, 0.0, 0.0]), 12)
        self.handle = client.scene.add_batched_meshes_simple(
            name,
            vertices,
            triangles(triangles_),
            batched_wxyzs=np.tile([1.0, 0.0, 0.0, 0.0], (len(self.faces), 1)),
            batched_positions=np.zeros((len(self.faces), 3)),
            batched_colors=np.array([_instance(FACE)] * len(self.faces), dtype=np.uint8),
            cast_shadow=False,
            receive_shadow=False,
        )

        def clicked(event: Any) -> None:
            if event.instance_index is not None:
                on_clicked(self.faces[event.instance_index])

        self.handle.on_click(clicked)

    def place(self, positions: Array) -> None:
        self.positions = positions
        self.handle.batched_positions = positions.astype(np.float32)

    def near(self, origin: Array, direction: Array, within: float) -> str | None:
        """The face whose dot the ray passes closest to, if within ``within`` metres of it (a click that
        the page gave to the module behind a dot is the dot's)."""
        if not self.handle.visible or len(self.faces) == 0:
            return None
        along = np.clip((self.positions - origin) @ direction, 0.0, None)
        gaps = np.linalg.norm(self.positions - (origin + along[:, None] * direction), axis=1)
        near = np.flatnonzero(gaps <= within)
        if len(near) == 0:
            return None
        return self.faces[int(near[np.argmin(along[near])])]  # of the dots on the ray, the first it meets

    def colour(self, colours: list[tuple[int, int, int]]) -> None:
        self.handle.batched_colors = np.array([_instance(c) for c in colours], dtype=np.uint8)

    def show(self, visible: bool) -> None:
        self.handle.visible = visible

    def remove(self) -> None:
        self.handle.remove()


class Scene:
    """What one tab's 3D view shows. ``on_face_clicked`` hears a free face of the design whose dot was
    clicked, ``on_module_clicked`` a module of the design, ``on_part_face_clicked`` a face of the design
    shown beside it to attach."""

    def __init__(
        self,
        client: viser.ClientHandle,
        on_face_clicked: Callable[[str], None],
        on_module_clicked: Callable[[str], None] | None = None,
        on_part_face_clicked: Callable[[str], None] | None = None,
    ) -> None:
        self.client = client
        self.on_face_clicked = on_face_clicked
        self.on_module_clicked = on_module_clicked
        self.on_part_face_clicked = on_part_face_clicked
        self.design: Configuration | None = None  # the design drawn
        self.drawing: Drawing | None = None
        self.markers: Markers | None = None  # the free faces' markers, if any face is free
        self.support: Any = None  # the support polygon's lines
        self.com: Any = None  # the centre of mass's dot
        self.red: frozenset[str] | set[str] = frozenset()
        self.selected: str | None = None  # the module whose joints have handles
        self.part: tuple[Drawing, Markers | None, Array] | None = None  # the design to attach, its faces, its place
        self.part_faces: dict[str, Array] = {}  # where the dots on its free faces are, in the world
        self.ghost: Drawing | None = None
        self.ghost_modules: list[str] = []  # the ghost's modules (of the design it shows)
        self.world: Array | None = None  # the design's link poses as drawn, (1, M, L, 4, 4)
        self.framed: tuple[Array, Array] | None = None
        client.scene.add_grid("/ground", width=2.0, height=2.0, cell_size=0.1, section_size=0.5)
        # Plain lights, no shadows and no environment map: a frame of the centaur then takes a third of
        # the time in a browser drawing without a GPU, and a verdict waits less for the frame in flight.
        client.scene.configure_default_lights(enabled=True, cast_shadow=False)
        client.scene.configure_environment_map(None)
        client.scene.add_light_hemisphere("/sky", sky_color=(255, 255, 255), ground_color=(150, 150, 160), intensity=2.0)
        client.camera.position = (0.75, -0.85, 0.65)
        client.camera.look_at = (0.05, 0.0, 0.12)

    def frame(self) -> None:
        """Point the camera at the design drawn, from the usual side, near enough that it fills the view
        (when a design is opened; building on it keeps the view where the person put it)."""
        if self.world is None:
            return
        centres = self.world[0, :, 0, :3, 3]
        low, high = centres.min(axis=0) - 0.05, centres.max(axis=0) + 0.05
        middle = (low + high) / 2
        radius = float(np.linalg.norm(high - low)) / 2
        direction = np.array([0.75, -0.85, 0.65]) / np.linalg.norm([0.75, -0.85, 0.65])
        distance = max(0.9, 3.6 * radius)  # room around it, and beside it for a design to attach (−x)
        target = middle + np.array([-0.15, 0.0, 0.0])
        self.framed = (target, target + distance * direction)  # where the camera was sent: look-at, position
        with self.client.atomic():  # the position, then the point looked at (the other way round, the page
            self.client.camera.position = tuple(self.framed[1])  # keeps its look direction and misses it)
            self.client.camera.look_at = tuple(target)

    def draw(self, design: Configuration, free_faces: list[str], state: Array) -> None:
        """Draw ``design`` posed at ``state``, with a marker on each of ``free_faces``."""
        if self.drawing is not None:
            self.drawing.remove()
        if self.markers is not None:
            self.markers.remove()
        self.hide_ghost()
        self.design, self.red, self.selected = design, frozenset(), None
        self.drawing = Drawing(self.client, "/design", design, on_module_clicked=self._module_clicked)
        self.markers = Markers(self.client, "/faces", free_faces, self.on_face_clicked) if free_faces else None
        self.pose(state)

    def _module_clicked(self, module: str, origin: Array, direction: Array) -> None:
        """A click on a module, or on a face dot just in front of it (the dot wins: it is what was aimed at)."""
        part = self.part
        for markers, chosen in ((self.markers, self.on_face_clicked), (part[1] if part else None, self.on_part_face_clicked)):
            face = markers.near(origin, direction, 1.5 * MARKER_M) if markers is not None else None
            if face is not None and chosen is not None:
                chosen(face)
                return
        if self.on_module_clicked is not None:
            self.on_module_clicked(module)

    def pose(self, state: Array, link_poses: Array | None = None) -> None:
        """Move every shape and face marker to ``state`` (or to given link poses, from physics)."""
        design = self.design
        assert design is not None and self.drawing is not None, "draw a design before posing it"
        face_poses = None
        if link_poses is None:
            solution = design.kinematics.solve(np.atleast_2d(state))
            link_poses = solution.link_poses
            face_poses = solution.face_poses[0]
        self.world = link_poses
        with self.client.atomic():
            self.drawing.pose(link_poses)
            if self.markers is not None:  # face markers follow the kinematic pose; a physics playback hides them
                self.markers.show(face_poses is not None)
                if face_poses is not None:
                    self.markers.place(dots(design, face_poses, self.markers.faces))

    def show_verdict(self, verdict: Verdict) -> None:
        """Colliding modules red; the support polygon and the centre of mass on the ground. The two marks are
        drawn once and then moved and recoloured (viser sends only the values that changed): a new mark makes
        the page prepare its drawing again, which waits for the frame being drawn."""
        self.paint(verdict.colliding)
        colour = GREEN if verdict.stable else RED
        polygon = verdict.support.polygons[0]
        points = np.zeros((0, 2, 3))
        if len(polygon) >= 2:
            closed = np.vstack([polygon, polygon[:1]]) if len(polygon) > 2 else polygon
            segments = np.stack([closed[:-1], closed[1:]], axis=1)
            points = np.concatenate([segments, np.full(segments.shape[:2] + (1,), 0.002)], axis=2)
        com = verdict.support.centre_of_mass[0]
        position = (float(com[0]), float(com[1]), 0.003)
        if self.support is None:
            self.support = self.client.scene.add_line_segments("/support", points, colour, thickness=0.004)
            self.com = self.client.scene.add_icosphere("/com", radius=0.012, color=colour, position=position)
            return
        self.support.points = points
        self.support.colors = np.array(colour, dtype=np.uint8)
        self.com.color = colour
        self.com.position = position

    def paint(self, red: frozenset[str] | set[str]) -> None:
        """Modules in ``red`` red, the selected module light blue, the rest their own colours."""
        self.red = red
        if self.drawing is not None:
            colours = {self.selected: SELECTED} if self.selected else {}
            self.drawing.paint({**colours, **dict.fromkeys(red, RED)})

    def select(self, module: str | None) -> None:
        """Show ``module`` as the selected one (None: no module); while one is, clicks on modules are off (its
        rings take them; Escape, or choosing a joint in the Pose tab, selects anew)."""
        self.selected = module
        self.paint(self.red)
        if self.drawing is not None:
            self.drawing.clickable(module is None)

    def mark_chosen(self, face: str | None) -> None:
        """The chosen face's marker green, the others yellow."""
        if self.markers is not None:
            self.markers.colour([CHOSEN if f == face else FACE for f in self.markers.faces])

    # --- the design to attach, beside this one -------------------------------------------------
    def show_part(self, part: Configuration, faces: dict[str, str | None], chosen: str | None) -> None:
        """Draw ``part`` beside the design, a dot on each of its free ``faces``: yellow where it can join the
        chosen face of the design (None), grey with the reason where it cannot; ``chosen`` green."""
        self.hide_part()
        solution = part.kinematics.solve(np.atleast_2d(part.default_state))
        link_poses: Array = np.array(solution.link_poses, dtype=np.float64)
        ours = self.world[0, :, 0, :3, 3] if self.world is not None else np.zeros((1, 3))
        theirs = link_poses[0, :, 0, :3, 3]
        # to the design's −x: the left of the view as the camera looks (the panel covers the right)
        shift = np.array([ours[:, 0].min() - GAP - theirs[:, 0].max(), ours[:, 1].mean() - theirs[:, 1].mean(), 0.0])
        link_poses[..., :3, 3] += shift
        drawing = Drawing(self.client, "/part", part, colour=(120, 140, 170))
        drawing.pose(link_poses)
        markers = None
        if faces:
            callback = self.on_part_face_clicked or (lambda _face: None)
            markers = Markers(self.client, "/part_faces", list(faces), callback)
            positions = dots(part, solution.face_poses[0], list(faces)) + shift
            markers.place(positions)
            self.part_faces = dict(zip(faces, positions, strict=True))
            markers.colour([CHOSEN if f == chosen else (FACE if why is None else GREY) for f, why in faces.items()])
        self.part = (drawing, markers, shift)

    def hide_part(self) -> None:
        self.part_faces = {}
        if self.part is not None:
            drawing, markers, _ = self.part
            drawing.remove()
            if markers is not None:
                markers.remove()
            self.part = None

    def show_ghost(self, result: Configuration, modules: list[str], state: Array, root: str) -> None:
        """A see-through ghost of ``modules`` of ``result`` (the design with a part attached) posed at
        ``state``, placed so that module ``root`` sits where the design has it now (the same ghost is moved,
        not drawn again)."""
        design = self.design
        if design is None or self.world is None:
            self.hide_ghost()
            return
        solution = result.kinematics.solve(np.atleast_2d(state))
        here = self.world[0, design.module_index[root], 0]
        there = solution.link_poses[0, result.module_index[root], 0]
        moved = (here @ np.linalg.inv(there)) @ solution.link_poses
        if self.ghost is None or self.ghost.design is not result or self.ghost_modules != modules:
            self.hide_ghost()
            wanted = {result.module_index[m] for m in modules}
            table = result.kinematics.shapes
            rows = np.array([s for s in range(table.count) if int(table.module[s]) in wanted], dtype=np.int64)
            self.ghost = Drawing(self.client, "/ghost", result, rows=rows, colour=GHOST, opacity=0.45)
            self.ghost_modules = list(modules)
        self.ghost.pose(moved)

    def hide_ghost(self) -> None:
        if self.ghost is not None:
            self.ghost.remove()
            self.ghost = None


def dots(design: Configuration, face_poses: Array, faces: list[str]) -> Array:
    """Where the dots of ``faces`` go: out of each face along its normal, from the face frames ``(F, 4, 4)``."""
    index = {f: i for i, f in enumerate(design.faces)}
    frames = face_poses[[index[f] for f in faces]]
    out: Array = frames[:, :3, 3] + LIFT_M * frames[:, :3, 2]
    return out


def _module_click(modules: list[str], on_module_clicked: Callable[[str, Array, Array], None]) -> Callable[[Any], None]:
    def clicked(event: Any) -> None:
        if event.instance_index is not None:
            direction = np.asarray(event.ray_direction, dtype=float)
            on_module_clicked(
                modules[event.instance_index], np.asarray(event.ray_origin, dtype=float), direction / np.linalg.norm(direction)
            )

    return clicked


def _instance(colour: tuple[int, int, int]) -> tuple[int, int, int]:
    """A colour for a batched mesh instance: the page takes these as linear, the others as sRGB."""
    r, g, b = (round(255 * (c / 255) ** 2.2) for c in colour)
    return (r, g, b)
