"""The *Build* panel: the standard-library designs the current design contains, and their behaviors
to adopt; a design of the library or the workspace, or a module type (its size and picture), *Open*
it or *Attach* it at a face of the current design (offered only the faces and offsets the connectors
allow); undo and redo, rename a part, save to the workspace."""

# viser declares its widgets' value setter apart from the getter, which mypy reads as read-only:
# mypy: disable-error-code="misc"

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from modcad import naming
from modcad.configuration.configuration import Configuration
from modcad.errors import ModcadError
from modcad.studio.panels import NONE

if TYPE_CHECKING:
    from modcad.studio.app import Tab

NO_JOIN = "(no free face joins this face)"


class BuildPanel:
    def __init__(self, tab: Tab, start: str) -> None:
        self.tab = tab
        gui, s = tab.client.gui, tab.session
        self.contents = gui.add_markdown("Contains: …")
        self.adoptable = gui.add_dropdown("Adoptable", [NONE])
        adopt_button = gui.add_button("Adopt")
        adopt_all_button = gui.add_button("Adopt all")
        gui.add_markdown("**Library, module types and workspace**")
        self.named: dict[str, str] = {}  # the list's labels -> design names
        self.designs = gui.add_dropdown("Design", self.labels(), initial_value=s.label(start) if start in s.designs() else None)
        self.design_info = gui.add_markdown("")
        self.preview = gui.add_image(np.full((10, 10, 3), 255, dtype=np.uint8), label="Preview")
        open_button = gui.add_button("Open")
        gui.add_markdown("**Attach** a design at a face of this one")
        self.face = gui.add_dropdown("This face", s.free_faces() or [NONE])
        self.other_face = gui.add_dropdown("Its face", ["(choose a design)"])
        self.offset = gui.add_dropdown("Offset", ["0°"])
        attach_button = gui.add_button("Attach")
        with gui.add_folder("Edit"):
            undo_button = gui.add_button("Undo")
            redo_button = gui.add_button("Redo")
            self.part = gui.add_dropdown("Part", [name for name, _ in s.draft.parts])
            self.new_name = gui.add_text("New name", "")
            rename_button = gui.add_button("Rename part")
        with gui.add_folder("File"):
            self.file = gui.add_text("Save as", "my_design")
            self.overwrite = gui.add_checkbox("Overwrite", False)
            save_button = gui.add_button("Save to workspace")

        adopt_button.on_click(tab.guarded(self.adopt))
        adopt_all_button.on_click(tab.guarded(self.adopt_all))
        self.offering = False  # the chosen design is drawn beside this one to attach (chosen, or a face clicked)
        self.designs.on_update(self._design_chosen)
        open_button.on_click(tab.guarded(self.open))
        attach_button.on_click(tab.guarded(self.attach))
        # a face chosen in the list on the page (the studio setting the list, e.g. refilling it, is no choice)
        self.face.on_update(lambda event: tab.choose_face(self.face.value) if event.client is not None else None)
        self.picked = False  # a face of the design to attach chosen by the person (then its ghost is shown)
        self.other_face.on_update(self._other_face_chosen)
        self.offset.on_update(tab.guarded(self.show_ghost))
        self.reasons: dict[str, str | None] = {}  # the faces of the design to attach: why each cannot join
        # the ghost's design, for the draft (by identity) and the choice it was composed for
        self._attached: tuple[object, tuple[object, ...], tuple[Configuration, str]] | None = None
        undo_button.on_click(tab.guarded(self.undo))
        redo_button.on_click(tab.guarded(self.redo))
        rename_button.on_click(tab.guarded(self.rename))
        save_button.on_click(tab.guarded(self.save))

    def refill(self) -> None:
        """The lists, after a change of design."""
        s = self.tab.session
        faces = s.free_faces()
        self.face.options = faces or [NONE]
        if self.tab.chosen_face in faces:
            self.face.value = self.tab.chosen_face
        self.part.options = [name for name, _ in s.draft.parts]
        self.designs.options = self.labels()
        self.offer_faces()

    def labels(self) -> list[str]:
        """The library list: library designs and workspace files by name, module types labelled as such."""
        s = self.tab.session
        self.named = {s.label(name): name for name in s.designs()}
        return list(self.named)

    @property
    def chosen(self) -> str:
        """The name of the design chosen in the library list."""
        return self.named.get(self.designs.value, self.designs.value)

    def offer_faces(self) -> None:
        """The chosen design's free faces that can join this face (their connectors join), or a line
        saying none can; then the offsets the chosen pair allows."""
        s = self.tab.session
        face = self.face.value if self.face.value in s.free_faces() else None
        try:
            faces = s.joinable_faces(face, self.chosen)
        except ModcadError:
            return  # a design that does not load: choosing it said why
        self.other_face.options = faces or [NO_JOIN if s.free_faces(self.chosen) else NONE]
        self.offer_offsets()

    def offer_offsets(self) -> None:
        """The offsets at which the chosen faces join (the list is left as it is when they cannot)."""
        with self.tab.lock:
            s, face, other_face = self.tab.session, self.face.value, self.other_face.value
            try:
                offsets = s.join_offsets(face, self.chosen, other_face)
            except ModcadError:
                return  # no pair chosen, or one that cannot join: Attach says why
            self.offset.options = [f"{o}°" for o in offsets]
            self.show_ghost()

    def show_contents(self) -> None:
        """The library designs the current design contains, and the behaviors it can adopt from them."""
        s = self.tab.session
        self.contents.content = f"**Contains:** {s.contents_text()}"
        self.adoptable.options = list(s.adoptable()) or [NONE]

    def show_face(self, face: str) -> None:
        """Show ``face`` (chosen in the 3D view) as this face."""
        if face in self.face.options and self.face.value != face:
            self.face.value = face
        self.offer_faces()

    def _design_chosen(self, event: Any) -> None:
        if event.client is not None:  # chosen on the page: offer it to attach
            self.offering = True
        self.tab.guarded(self.describe_chosen)(event)

    def describe_chosen(self) -> None:
        """The chosen design's size, faces and picture."""
        s, name = self.tab.session, self.chosen
        self.design_info.content = s.describe(name)
        self.offer_faces()
        self.preview.image = s.preview_image(name)
        self.show_part()

    # --- attaching by clicking: the chosen design beside this one, a ghost of the result -------------
    def show_part(self) -> None:
        """Draw the chosen design beside this one, with its free faces: yellow where they can join the chosen
        face, grey where not (clicking one says why)."""
        s = self.tab.session
        if not self.offering:
            self.tab.scene.hide_part()
            return
        face = self.tab.chosen_face if self.tab.chosen_face in s.free_faces() else None
        try:
            part = s.load_design(self.chosen)
            reasons = s.part_face_reasons(face, self.chosen)
        except ModcadError:
            self.tab.scene.hide_part()
            return  # a design that does not load: choosing it said why
        self.reasons = reasons
        chosen = self.other_face.value if self.picked and self.other_face.value in reasons else None
        self.tab.scene.show_part(part, reasons, chosen)

    def _other_face_chosen(self, event: Any) -> None:
        if event.client is not None:  # chosen on the page, not set by the studio
            self.picked = True
        self.offer_offsets()

    def choose_other_face(self, face: str) -> None:
        """A face of the chosen design, clicked beside this one."""
        if self.tab.chosen_face is None:
            self.tab.status(f"click a yellow dot on this design first (the face to attach at), then {face}")
            return
        why = self.reasons.get(face)
        if why is not None:
            self.tab.status(f"**cannot join here:** {why}")
            return
        if face not in self.other_face.options:
            self.tab.status(f"choose a face of this design first (a yellow dot on it), then {face}")
            return
        self.picked = True
        self.other_face.value = face
        self.offer_offsets()
        self.show_part()
        self.tab.status(f"{self.face.value} ← {face}: ← → turn it, Attach (Shift+A) joins it")

    def turn_offset(self, step: int) -> None:
        """The next (or previous) offset the chosen faces allow."""
        options = list(self.offset.options)
        if len(options) > 1 and self.offset.value in options:
            self.offset.value = options[(options.index(self.offset.value) + step) % len(options)]
            self.show_ghost()

    def show_ghost(self) -> None:
        """A see-through ghost of the chosen design attached at the chosen faces and offset (none while the
        choice is not complete or cannot join)."""
        s, scene = self.tab.session, self.tab.scene
        if not self.picked:
            scene.hide_ghost()
            return
        try:
            offset = float(self.offset.value.rstrip("°"))
            # composed once per choice (and design): a ghost follows every pose change, a drag's included
            key = (self.face.value, self.chosen, self.other_face.value, offset)
            if self._attached is None or self._attached[0] is not s.draft or self._attached[1] != key:
                self._attached = (s.draft, key, s.attached(*key))
            result, instance = self._attached[2]
        except (ModcadError, ValueError):
            scene.hide_ghost()
            return
        state = s.state_for(result)
        root = next((m for m in s.design.modules if m in result.module_index), None)
        if root is None:
            scene.hide_ghost()
            return
        new = [m for m in result.modules if naming.is_within(m, instance)]
        scene.show_ghost(result, new, state, root)

    def forget_faces(self) -> None:
        """Escape: no face chosen on either side, no ghost, nothing drawn beside the design."""
        self.picked = self.offering = False
        self.tab.scene.hide_ghost()
        self.show_part()

    def open(self) -> None:
        self.picked = False
        self.tab.session.open(self.chosen)
        self.tab.chosen_face = None
        self.tab.refresh()
        self.tab.scene.frame()

    def attach(self) -> None:
        s, name, other_face = self.tab.session, self.chosen, self.other_face.value
        if other_face == NO_JOIN:  # no face of it joins this one: the session says why, of its first free face
            other_face = s.free_faces(name)[0]
        offset = float(self.offset.value.rstrip("°"))
        part = s.attach(self.face.value, name, other_face, offset)
        self.tab.chosen_face, self.picked = None, False
        self.tab.refresh()
        self.tab.status(f"attached {name} as part '{part}'")

    def adopt(self) -> None:
        added = self.tab.session.adopt_behavior(self.adoptable.value)
        self.tab.refill()
        self.tab.behaviors.behavior.value = added[-1]
        self.tab.status(f"adopted {', '.join(added)}")

    def adopt_all(self) -> None:
        added = self.tab.session.adopt_all()
        self.tab.refill()
        self.tab.status(f"adopted {len(added)} behaviors" if added else "no behavior to adopt")

    def undo(self) -> None:
        if self.tab.session.undo():
            self.tab.refresh()

    def redo(self) -> None:
        if self.tab.session.redo():
            self.tab.refresh()

    def rename(self) -> None:
        self.tab.session.rename_part(self.part.value, self.new_name.value.strip())
        self.tab.refresh()

    def save(self) -> None:
        path = self.tab.session.save(self.file.value.strip(), overwrite=self.overwrite.value)
        self.tab.refill()
        self.tab.gallery.fill()  # a card for the new file
        self.tab.status(f"saved {path.name} in the workspace")
