"""The studio's keyboard shortcuts, as viser commands (also in its command palette, Ctrl+K), and the help
overlay that lists them. Keys typed into a text or number field stay there (the page ignores shortcuts
while a field has the focus)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from modcad.studio.app import Tab


@dataclass(frozen=True)
class Key:
    label: str
    key: str  # viser's hotkey name
    modifier: str | None
    shown: str  # as the help overlay writes it
    what: str


KEYS = (
    Key("Undo", "Z", "cmd/ctrl", "Ctrl+Z", "undo the last change of the design"),
    Key("Redo", "Z", "cmd/ctrl+shift", "Ctrl+Shift+Z", "redo what was undone"),
    Key("Remove part", "delete", None, "Delete", "remove the selected module's part, with its connections"),
    Key("Cancel", "escape", None, "Escape", "drop the selection, the chosen faces and the ghost"),
    Key("Next offset", "arrowright", None, "→", "turn the part to attach to the next offset"),
    Key("Previous offset", "arrowleft", None, "←", "turn the part to attach to the previous offset"),
    Key("Attach", "A", "shift", "Shift+A", "attach the chosen design at the two chosen faces"),
    Key("Keyboard shortcuts", "H", None, "H", "show this list"),
)


def help_text() -> str:
    """The help overlay's table of shortcuts, and how to use the 3D view."""
    rows = "\n".join(f"| {k.shown} | {k.what} |" for k in KEYS)
    return (
        "| key | what it does |\n|---|---|\n"
        f"{rows}\n\n"
        "In the 3D view: click a module to select it, then drag a ring to turn that joint (the angle is shown "
        "beside the ring, and the ring stops at the joint's limits); Escape, then click another module (or choose "
        "a joint in the Pose tab) to select anew. Click a yellow dot to choose a free face; "
        "choose a design (Gallery or Build), click a dot on it beside the design, pick the offset with ← →, "
        "and press Attach. Grey dots cannot join the chosen face: clicking one says why."
    )


class Keys:
    """Register the shortcuts for one tab; each runs the tab's action under its lock."""

    def __init__(self, tab: Tab, actions: dict[str, Callable[[], None]]) -> None:
        gui = tab.client.gui
        for key in KEYS:
            command = gui.add_command(key.label, description=f"{key.shown}: {key.what}", hotkey=key.key, modifier=key.modifier)  # type: ignore[arg-type]
            command.on_trigger(tab.guarded(actions[key.label]))
