"""Thumbnails of designs for the studio's gallery: drawn once, kept on disk, drawn again when the design changes.

A thumbnail is keyed by what it shows: the design's title line and every module's pose and type in its
default state. A design file edited (or a part it names) gives a new key, hence a new picture; an
unchanged one is read back from the cache folder (``$XDG_CACHE_HOME/modcad/thumbnails``, by default
``~/.cache/modcad/thumbnails``; ``MODCAD_CACHE`` overrides the folder) without drawing.
"""

from __future__ import annotations

import hashlib
import os
import threading
from pathlib import Path

import numpy as np

from modcad.configuration.configuration import Configuration
from modcad.studio.pictures import Picture, design_picture

SIZE = (200, 150)  # width and height in pixels, at most
_LOCK = threading.Lock()  # tabs share the cache: one drawing of each picture
_MEMORY: dict[str, Picture] = {}


def cache_folder() -> Path:
    if os.environ.get("MODCAD_CACHE"):
        return Path(os.environ["MODCAD_CACHE"]) / "thumbnails"
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "modcad" / "thumbnails"


def thumbnail_key(config: Configuration, title: str) -> str:
    """What a thumbnail shows, as a hash: the title, each module's type and pose in the default state."""
    poses = config.kinematics.solve(np.atleast_2d(config.default_state)).link_poses[0]
    digest = hashlib.sha256(title.encode())
    digest.update(np.round(poses, 6).tobytes())
    for module_type in dict.fromkeys(config.module_types):  # the data itself (a hash() differs per process)
        digest.update(module_type.spec.model_dump_json().encode())
    return digest.hexdigest()[:32]


def thumbnail(config: Configuration, title: str) -> Picture:
    """The design's thumbnail: from memory, else from the cache folder, else drawn (and kept)."""
    from PIL import Image

    key = thumbnail_key(config, title)
    with _LOCK:
        if key in _MEMORY:
            return _MEMORY[key]
        path = cache_folder() / f"{key}.png"
        picture: Picture | None = None
        if path.is_file():
            try:
                with Image.open(path) as image:
                    picture = np.asarray(image.convert("RGB"))
            except OSError:
                picture = None  # a damaged file: drawn again below
        if picture is None:
            picture = design_picture(config, title, SIZE, bare=True)
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
                partial = path.with_suffix(".tmp")
                Image.fromarray(picture).save(partial, format="PNG")
                partial.replace(path)  # whole or not at all
            except OSError:
                pass  # a cache that cannot be written: the picture is still shown
        picture.setflags(write=False)
        _MEMORY[key] = picture
        return picture
