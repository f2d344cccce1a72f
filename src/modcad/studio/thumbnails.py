"""Thumbnails of designs for the studio's gallery: drawn once, kept on disk, drawn again when the design changes.

A thumbnail is keyed by what it shows: the design's title line and every module's pose and type in its
default state. A design file edited (or a part it names) gives a new key, hence a new picture; an
unchanged one is read back from the cache folder (``$XDG_CACHE_HOME/modcad/thumbnails``, by default
``~/.cache/modcad/thumbnails``; ``MODCAD_CACHE`` overrides the folder) without drawing.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import threading
from pathlib import Path

import numpy as np

from modcad.configuration.configuration import Configuration
from modcad.studio.pictures import Picture, design_picture

SIZE = (200, 150)  # width and height in pixels, at most
STYLE = "bare-1"  # how thumbnails are drawn: a new way of drawing them gives every design a new key
_LOCKS: dict[str, threading.Lock] = {}  # one per key: tabs share the cache, one drawing of each picture
_LOCKS_LOCK = threading.Lock()
_MEMORY: dict[str, Picture] = {}


def cache_folder() -> Path:
    if os.environ.get("MODCAD_CACHE"):
        return Path(os.environ["MODCAD_CACHE"]) / "thumbnails"
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "modcad" / "thumbnails"


def thumbnail_key(config: Configuration, title: str) -> str:
    """What a thumbnail shows, as a hash: the title, each module's type and pose in the default state."""
    poses = config.kinematics.solve(np.atleast_2d(config.default_state)).link_poses[0]
    digest = hashlib.sha256(f"{STYLE} {SIZE} {title}".encode())
    digest.update((np.round(poses, 6) + 0.0).tobytes())  # + 0.0: -0.0 and 0.0 alike
    types = list(dict.fromkeys(config.module_types))
    digest.update(bytes(types.index(t) for t in config.module_types))  # which module is of which type
    for module_type in types:  # the type's data itself (hash() differs from process to process)
        digest.update(module_type.spec.model_dump_json().encode())
    return digest.hexdigest()[:32]


def thumbnail(config: Configuration, title: str) -> Picture:
    """The design's thumbnail: from memory, else from the cache folder, else drawn (and kept)."""
    from PIL import Image

    key = thumbnail_key(config, title)
    if key in _MEMORY:
        return _MEMORY[key]
    with _LOCKS_LOCK:
        lock = _LOCKS.setdefault(key, threading.Lock())
    with lock:
        if key in _MEMORY:
            return _MEMORY[key]
        path = cache_folder() / f"{key}.png"
        picture: Picture | None = None
        if path.is_file():
            try:
                with Image.open(path) as image:
                    picture = np.asarray(image.convert("RGB"))
            except Exception:  # a damaged file (PIL raises several kinds): drawn again below
                picture = None
        if picture is None:
            picture = design_picture(config, title, SIZE, bare=True)
            _keep(picture, path)
        picture.setflags(write=False)
        _MEMORY[key] = picture
        return picture


def _keep(picture: Picture, path: Path) -> None:
    """Write ``picture`` to ``path`` whole or not at all (a file of its own first, then renamed, so two
    studios drawing the same picture never mix their bytes)."""
    from PIL import Image

    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        handle, partial = tempfile.mkstemp(dir=path.parent, prefix=path.stem, suffix=".tmp")
    except OSError:
        return  # a cache that cannot be written: the picture is still shown
    try:
        with os.fdopen(handle, "wb") as file:
            Image.fromarray(picture).save(file, format="PNG")
        os.replace(partial, path)
    except OSError:
        Path(partial).unlink(missing_ok=True)
