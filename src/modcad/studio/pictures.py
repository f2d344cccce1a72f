"""The pictures the studio's page shows: a design's preview and a behavior's timeline, as RGB arrays.

The renderers (:mod:`modcad.render`) write image files; these draw into a temporary folder and read
the picture back, so nothing is left behind.
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from modcad.behavior.schedule import Run
from modcad.configuration.configuration import Configuration

Picture = NDArray[np.uint8]  # (height, width, 3), RGB, read-only
PREVIEW_SIZE = (320, 240)  # the largest preview, width and height in pixels


def design_preview(config: Configuration, title: str) -> Picture:
    """A small picture of a design in its default state, under ``title``."""
    from modcad.render.design import render_design

    return _drawn(lambda path: render_design(config, path, title=title), fit=PREVIEW_SIZE)


def timeline_picture(run: Run, title: str) -> Picture:
    """A behavior's run as its Gantt timeline (structure, actions per joint, joint angles)."""
    from modcad.render.timeline import plot_timeline

    return _drawn(lambda path: plot_timeline(run, path, title=title))


def _drawn(draw: Callable[[Path], None], fit: tuple[int, int] | None = None) -> Picture:
    from PIL import Image

    with tempfile.TemporaryDirectory(prefix="modcad-studio-") as folder:
        path = Path(folder) / "picture.png"
        draw(path)
        with Image.open(path) as image:
            if fit is not None:
                image.thumbnail(fit)
            picture = np.asarray(image.convert("RGB"))
    picture.setflags(write=False)
    return picture
