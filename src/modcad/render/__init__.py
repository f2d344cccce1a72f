"""Pictures of designs (matplotlib, off-screen)."""

from modcad.render.design import render_design

__all__ = ["render_design"]
