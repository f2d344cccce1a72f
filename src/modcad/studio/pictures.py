"""The pictures the studio's page shows: a design's preview and a behavior's timeline, as RGB arrays.

The renderers (:mod:`modcad.render`) write image files; these draw into a temporary folder and read
the picture back, so nothing is left behind.
"""

from __future__ import annotations

import tempfile
import threading
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from modcad.behavior.schedule import Run
from modcad.configuration.configuration import Configuration

if TYPE_CHECKING:
    from modcad.render.timeline import TimeAxis

Picture = NDArray[np.uint8]  # (height, width, 3), RGB, read-only
PREVIEW_SIZE = (320, 240)  # the largest preview, width and height in pixels


def design_preview(config: Configuration, title: str) -> Picture:
    """A small picture of a design in its default state, under ``title``."""
    return design_picture(config, title, PREVIEW_SIZE)


def design_picture(config: Configuration, title: str, fit: tuple[int, int], bare: bool = False) -> Picture:
    """A picture of a design in its default state, under ``title``, at most ``fit`` (width, height) pixels;
    ``bare``: the design alone, filling the picture (a thumbnail)."""
    from modcad.render.design import render_design

    return _drawn(lambda path: render_design(config, path, title=title, bare=bare), fit=fit)


def timeline_with_axis(run: Run, title: str) -> tuple[Picture, TimeAxis]:
    """A behavior's run as its Gantt timeline (structure, actions per joint, joint angles), and where its
    time axis lies in the picture (to draw a cursor and marks on it)."""
    from modcad.render.timeline import plot_timeline

    axis: list[TimeAxis] = []
    picture = _drawn(lambda path: axis.append(plot_timeline(run, path, title=title)))
    return picture, axis[0]


_DRAWING = threading.Lock()  # matplotlib's pyplot is not thread-safe: tabs and the gallery draw one at a time


def _drawn(draw: Callable[[Path], None], fit: tuple[int, int] | None = None) -> Picture:
    from PIL import Image

    with tempfile.TemporaryDirectory(prefix="modcad-studio-") as folder:
        path = Path(folder) / "picture.png"
        with _DRAWING:
            draw(path)
        with Image.open(path) as image:
            if fit is not None:
                image.thumbnail(fit)
            picture = np.asarray(image.convert("RGB"))
    picture.setflags(write=False)
    return picture
