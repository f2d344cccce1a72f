"""Embedding: find designs (library ones first) inside any design, and adopt their behaviors there.

from modcad.embedding import embed, adopt, library_contents
found = embed(load("grasper"), load("walkbot_flat.yaml"))   # one Embedding per set of modules
walker = adopt(design, grasper, found)                      # grasper_<root image>_grasp, ...
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from modcad.embedding.adopt import (
    Contained,
    adopt,
    adopt_all,
    adopted_behaviors,
    adoptions,
    contained,
    contents_text,
    embedding_label,
    embedding_labels,
)
from modcad.embedding.embedding import Embedding, JointMap, reproduces
from modcad.embedding.search import embed
from modcad.embedding.symmetry import Symmetry, face_orbits, symmetries

if TYPE_CHECKING:
    from modcad.configuration.configuration import Configuration


def library_contents(design: Configuration, *, exact: bool = False) -> tuple[Contained, ...]:
    """Which standard-library designs ``design`` contains, and each embedding."""
    from modcad.library import library_names  # noqa: PLC0415
    from modcad.loading import load  # noqa: PLC0415

    return contained(design, {name: load(name) for name in library_names()}, exact=exact)


__all__ = [
    "Contained",
    "Embedding",
    "JointMap",
    "Symmetry",
    "adopt",
    "adopt_all",
    "adopted_behaviors",
    "adoptions",
    "contained",
    "contents_text",
    "embed",
    "embedding_label",
    "embedding_labels",
    "face_orbits",
    "library_contents",
    "reproduces",
    "symmetries",
]
