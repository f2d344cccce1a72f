"""The *Pose* panel: a joint and its angle; the verdicts follow the pose."""

# viser declares its widgets' value setter apart from the getter, which mypy reads as read-only:
# mypy: disable-error-code="misc"

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from modcad.studio.panels import NONE

if TYPE_CHECKING:
    from modcad.studio.app import Tab


class PosePanel:
    def __init__(self, tab: Tab) -> None:
        self.tab = tab
        gui, s = tab.client.gui, tab.session
        self.joint = gui.add_dropdown("Joint", list(s.design.joints) or [NONE])
        self.angle = gui.add_slider("Angle (deg)", min=-180, max=180, step=1, initial_value=0)
        self.joint.on_update(self._joint_event)
        self.angle.on_update(tab.guarded(self.angle_changed))

    def refill(self) -> None:
        self.joint.options = list(self.tab.session.design.joints) or [NONE]

    def _joint_event(self, event: object) -> None:
        chosen_here = getattr(event, "client", None) is not None  # on the page, not set by the studio
        self.tab.guarded(self.joint_chosen)(event)
        joint = self.joint.value
        if chosen_here and joint in self.tab.session.design.joint_index:  # its module's rings in the 3D view
            self.tab.guarded(lambda: self.tab.select_module(joint.rpartition(".")[0], joint))(event)

    def joint_chosen(self) -> None:
        """The slider shows the chosen joint's angle."""
        s = self.tab.session
        if self.joint.value in s.design.joint_index:
            self.angle.value = self._shown(self.joint.value)

    def show_joint(self, joint: str) -> None:
        """Show ``joint`` and its angle (a handle was dragged, or its module selected), posing nothing."""
        if self.joint.value != joint:
            self.joint.value = joint
        self.angle.value = self._shown(joint)

    def _shown(self, joint: str) -> int:
        s = self.tab.session
        return round(math.degrees(s.pose[s.design.joint_index[joint]]))

    def angle_changed(self) -> None:
        """Pose the joint at the slider's angle. Changes that queued while one was checked are taken
        together: the slider holds the newest, and a value the pose already shows is no change (so the
        verdicts never fall behind a fast hand, and showing a joint poses nothing)."""
        s = self.tab.session
        if self.joint.value not in s.design.joint_index or self.angle.value == self._shown(self.joint.value):
            return
        self.tab.pose_joint(self.joint.value, math.radians(self.angle.value))
        self.tab.posed()
