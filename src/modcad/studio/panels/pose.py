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
        self.joint.on_update(tab.guarded(self.joint_chosen))
        self.angle.on_update(tab.guarded(self.angle_changed))

    def refill(self) -> None:
        self.joint.options = list(self.tab.session.design.joints) or [NONE]

    def joint_chosen(self) -> None:
        """The slider shows the chosen joint's angle."""
        s = self.tab.session
        if self.joint.value in s.design.joint_index:
            self.angle.value = round(math.degrees(s.pose[s.design.joint_index[self.joint.value]]))

    def angle_changed(self) -> None:
        s = self.tab.session
        if self.joint.value not in s.design.joint_index:
            return
        s.set_joint(self.joint.value, math.radians(self.angle.value))
        self.tab.verify_now()  # the verdicts first: the page shows them before it redraws the scene
        self.tab.scene.pose(s.pose)
