"""The *Gallery* tab: a thumbnail of every library design, module type and workspace design, with its
size, order, module types and behaviors; *Choose* takes it as the design to open or attach (the Build
tab's choice), and hovering the button shows its description.

Thumbnails come from :mod:`modcad.studio.thumbnails` (drawn once, kept on disk); the page gets the
cards at once and the pictures as they are ready, so a first visit never waits for all of them.
"""

# viser declares its widgets' value setter apart from the getter, which mypy reads as read-only:
# mypy: disable-error-code="misc"

from __future__ import annotations

import threading
from typing import TYPE_CHECKING, Any

import numpy as np

from modcad.errors import ModcadError
from modcad.studio.thumbnails import thumbnail

if TYPE_CHECKING:
    from modcad.studio.app import Tab

BLANK = np.full((30, 40, 3), 245, dtype=np.uint8)


class GalleryPanel:
    def __init__(self, tab: Tab) -> None:
        self.tab = tab
        self.cards: dict[str, tuple[Any, Any, Any]] = {}  # name -> image, line, button
        self.closed = False
        self.folder = tab.client.gui.add_folder("Designs", expand_by_default=True)
        self.fill()

    def fill(self) -> None:
        """A card for every design not shown yet (a new workspace file gets one), then the pictures."""
        s, gui = self.tab.session, self.tab.client.gui
        names = s.designs()
        for name in list(self.cards):
            if name not in names:
                for widget in self.cards.pop(name):
                    widget.remove()
        fresh = [n for n in names if n not in self.cards]
        with self.folder:
            for name in fresh:
                image = gui.add_image(BLANK, label=name)
                line = gui.add_markdown("…")
                # a button group of one: viser shows a hint (on hover) for it, not for a plain button
                button = gui.add_button_group("", (f"Choose {name}",), hint="(reading the design)")
                button.on_click(self.tab.guarded(lambda name=name: self.choose(name)))
                self.cards[name] = (image, line, button)
        threading.Thread(target=self._draw, args=(names,), daemon=True).start()

    def stop(self) -> None:
        """The tab closed: the pictures still to come are not drawn."""
        self.closed = True

    def _draw(self, names: list[str]) -> None:
        """Each card's line, hint and picture (a thumbnail is drawn, or read from the cache)."""
        for name in names:
            if self.closed:
                return
            card = self.cards.get(name)
            if card is not None:
                try:
                    self._draw_card(name, *card)
                except Exception as error:  # a card that cannot be filled says so; the others go on
                    card[1].content = f"**cannot be shown:** {type(error).__name__}: {error}"

    def _draw_card(self, name: str, image: Any, line: Any, button: Any) -> None:
        try:
            config = self.tab.session.load_design(name)
        except ModcadError as error:
            line.content = f"**does not load:** {str(error)[:160]}"
            button.hint = str(error)
            return
        types = ", ".join(sorted({t.name for t in config.module_types}))
        behaviors = ", ".join(config.behaviors) or "no behaviors"
        order = 0 if config.is_module else config.order
        plural = "s" if config.module_count != 1 else ""
        line.content = f"{config.module_count} module{plural}, order {order}, {types}; {behaviors}"
        button.hint = config.description or name
        try:
            image.image = thumbnail(config, name)
        except Exception as error:  # a picture that cannot be drawn: the card says so, the page goes on
            line.content += f" (no picture: {type(error).__name__})"

    def choose(self, name: str) -> None:
        """Take ``name`` as the Build tab's design (to open or attach), and show it beside this design."""
        build = self.tab.build
        self.tab.session.load_design(name)  # one that does not load is refused here, with why
        build.offering = True
        label = self.tab.session.label(name)
        build.designs.options = build.labels()
        if build.designs.value == label:
            build.describe_chosen()
        else:
            build.designs.value = label  # which describes it
        self.tab.status(f"chose {name}: Open it in Build, or click a yellow dot on this design and one on {name} to attach")
