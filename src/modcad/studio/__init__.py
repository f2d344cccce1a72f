"""The design studio: build, pose, program and verify designs in the browser (viser)."""

from modcad.studio.session import Session

__all__ = ["Session"]
